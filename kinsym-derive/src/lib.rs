//! `#[derive(Solver)]`: a thin proc-macro layer over kinsym's derivation and emitter.
//!
//! ```
//! #[derive(kinsym_derive::Solver)]
//! #[kinsym(robot = "planar:1,1,1", objective = "sin(q2)^2 + sin(q3)^2")]
//! struct Planar3r;
//!
//! let (qdot, det_je) = Planar3r::qdot(&[0.3, 0.8, 0.8], &[0.1, 0.2]);
//! assert!(det_je.abs() > 1e-6 && qdot.iter().all(|v| v.is_finite()));
//! ```
//!
//! The attribute takes `robot` (a preset, or a `.toml`/`.urdf` path relative to the crate),
//! `objective`, and optionally `task`, `base` and `tip`. The struct gets the generated solver's
//! associated functions (`qdot`, `qdot_with_bound`, `jacobian`, `objective`, `constraint`,
//! `extended_jacobian`, `solver`), the same code `generated/`'s build script and `kinsym emit`
//! produce. Every problem is a compile error at the offending attribute value. The generated
//! code uses `::kinsym::solve::SolveError`, so users depend on `kinsym` too.
//!
//! The generated items pass `cargo clippy -- -D warnings` with clippy's default lints and
//! need no allow for them. The derive's module allows only `non_snake_case` (the module is
//! named after the struct's own spelling) and two nursery lints, `clippy::suboptimal_flops`
//! and `clippy::imprecise_flops`: they ask for `mul_add` and `hypot`, which would change the
//! rounding the tests compare against and are slow calls on targets without FMA. Pedantic
//! lints need no allow.

// No unwrap()/expect() outside tests: bad input comes back as an error value (the few
// invariants that cannot fail carry a local allow saying why).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod attr;
mod expand;

use proc_macro::TokenStream;
use syn::{parse_macro_input, DeriveInput};

/// Generates an extended-Jacobian solver for the struct; see the crate documentation.
#[proc_macro_derive(Solver, attributes(kinsym))]
pub fn derive_solver(input: TokenStream) -> TokenStream {
    let input = parse_macro_input!(input as DeriveInput);
    expand::derive(&input).unwrap_or_else(syn::Error::into_compile_error).into()
}
