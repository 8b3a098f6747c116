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
//! `objective`, and optionally `task`, `base`, `tip`, `float = "f32"` (single-precision
//! arithmetic; no `ik`) and the flag `no_std` (kernels on `core` and the `libm` crate, which
//! the user's crate then depends on; no `solver`, no `ik`, no `kinsym` needed at run time, and
//! `qdot_guarded` returns the guard as an array). The struct gets the generated solver's
//! associated functions (`qdot`, `qdot_with_bound`, `jacobian`, `objective`, `constraint`,
//! `extended_jacobian`, `solver`), the same code `generated/`'s build script and `kinsym emit`
//! produce. A generic struct gets them for every choice of its parameters (they read no field).
//! Every problem is a compile error at the offending attribute value.
//!
//! `jacobian` is row-major, `[[f64; n]; m]`: ẋ = J·q̇, and row i gives entry i of ẋ (one row
//! per task coordinate). For a pose task ẋ is the twist in the base frame, the linear velocity of the tip
//! point first and then the angular velocity; the docs of the struct's `jacobian` say which
//! coordinates its task has.
//!
//! The safe solver `solver()` returns is of a type the derive generates in a hidden module; its
//! name is `kinsym::SolverOf<Planar3r>` (the derive implements `kinsym::Derived` for the
//! struct). It checks its inputs and the determinant and implements
//! `kinsym::solve::VelocitySolver` on static vectors:
//!
//! ```
//! # #[derive(kinsym_derive::Solver)]
//! # #[kinsym(robot = "planar:1,1,1", objective = "sin(q2)^2 + sin(q3)^2")]
//! # struct Planar3r;
//! use kinsym::nalgebra::{Vector2, Vector3, U2, U3};
//! use kinsym::solve::VelocitySolver;
//!
//! struct Controller {
//!     law: kinsym::SolverOf<Planar3r>,
//! }
//!
//! let c = Controller { law: Planar3r::solver() };
//! let q = [0.3, 0.8, 0.8];
//! let qdot = c.law.solve(&q, &[0.1, 0.2]).unwrap();
//! let same = VelocitySolver::<U3, U2>::qdot(&c.law, &Vector3::from(q), &Vector2::new(0.1, 0.2));
//! assert_eq!(same.unwrap().as_slice(), &qdot[..]);
//!
//! // Row-major: the first row is ∂x/∂q of the tip x = cos q1 + cos(q1+q2) + cos(q1+q2+q3).
//! let j = Planar3r::jacobian(&q);
//! let (a, b, c) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
//! let dx = [-a.sin() - b.sin() - c.sin(), -b.sin() - c.sin(), -c.sin()];
//! for (entry, expected) in j[0].iter().zip(dx) {
//!     assert!((entry - expected).abs() < 1e-14);
//! }
//! ```
//!
//! The generated code names only kinsym's runtime (`SolveError`, `VelocitySolver`,
//! nalgebra), so a user's crate depends on `kinsym = { default-features = false }` next to
//! this crate; the symbolic engine is built for the macro alone, on the host.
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
