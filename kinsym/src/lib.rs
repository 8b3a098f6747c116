//! kinsym: symbolic derivation of extended-Jacobian inverse-kinematics solvers for
//! kinematically redundant robot arms (Baillieul, 1985).
//!
//! Two builds: the default features (`symbolic`, `cli`) are the whole tool; without them
//! (`default-features = false`) kinsym is the small runtime that generated solvers name:
//! [`solve`] (`SolveError`, the `VelocitySolver` trait, the numeric laws), [`angle`] (angles
//! reduced to (−π, π]), [`Derived`] and [`SolverOf`] for the derive's solver type, and
//! [`nalgebra`].
#![cfg_attr(
    feature = "symbolic",
    doc = "\n\nThe crate is layered; each module uses only those listed before it in
ARCHITECTURE.md's codemap (a test checks it), from [`number`] (exact rationals), [`expr`] (the
hash-consed expression DAG), [`mod@diff`] (derivatives), [`tape`] (the floating-point
interpreter), [`parse`] (text to expressions), [`poly`] (exact polynomials), [`simplify`] (the
canonical trigonometric normal form and the display form) and [`mod@print`] up to
[`derivation`], [`problem`], [`poles`], [`solve`], [`trajectory`], [`certify`] and [`emit`].\n\n"
)]
#![deny(missing_docs)]
// No unwrap()/expect() outside tests: bad input comes back as an error value (the few
// invariants that cannot fail carry a local allow saying why).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
// The README is the crate page of the full build; its examples are doctests of the symbolic API.
#![cfg_attr(feature = "symbolic", doc = include_str!("../../README.md"))]
// The runtime's docs still mention the symbolic items it leaves out (the laws on a derivation,
// the trajectory engine); the full build's docs resolve every one of those links.
#![cfg_attr(not(feature = "symbolic"), allow(rustdoc::broken_intra_doc_links))]

// Lets the checked-in generated kernel of the report name `::kinsym::…` paths exactly as
// generated code outside this crate does.
extern crate self as kinsym;

pub mod angle;
#[cfg(feature = "symbolic")]
pub mod atomic_write;
#[cfg(feature = "symbolic")]
pub mod certify;
#[cfg(feature = "symbolic")]
pub mod derivation;
#[cfg(feature = "symbolic")]
pub mod diagnostic;
#[cfg(feature = "symbolic")]
pub mod diff;
#[cfg(feature = "symbolic")]
pub mod emit;
#[cfg(feature = "symbolic")]
pub mod evaluator;
#[cfg(feature = "symbolic")]
pub mod expr;
#[cfg(feature = "symbolic")]
pub mod half_angle;
pub mod ik;
#[cfg(feature = "symbolic")]
pub mod kinematics;
#[cfg(feature = "symbolic")]
pub mod lower;
#[cfg(feature = "cli")]
pub mod map;
#[cfg(feature = "symbolic")]
pub mod matrix;
#[cfg(feature = "symbolic")]
pub mod number;
#[cfg(feature = "symbolic")]
pub mod objective;
#[cfg(feature = "symbolic")]
pub mod parse;
#[cfg(feature = "cli")]
pub mod plot;
#[cfg(feature = "symbolic")]
pub mod poles;
#[cfg(feature = "symbolic")]
pub mod poly;
#[cfg(feature = "symbolic")]
pub mod print;
#[cfg(feature = "symbolic")]
pub mod problem;
#[cfg(feature = "cli")]
pub mod report;
#[cfg(feature = "symbolic")]
pub mod simplify;
pub mod solve;
#[cfg(feature = "symbolic")]
pub mod tape;
#[cfg(feature = "symbolic")]
pub mod trajectory;

// The modules' former names, kept for one release so that code written against them builds.
#[cfg(feature = "symbolic")]
#[doc(hidden)]
pub use crate::{
    atomic_write as output, derivation::show, evaluator as evaluation, half_angle as rational,
    lower as cse, tape as eval,
};

#[cfg(feature = "symbolic")]
pub use diff::diff;
#[cfg(feature = "symbolic")]
pub use expr::{cos, sin, Context, Ex, ExprError, ExprId, Func, Graph, Node, SymbolId};
#[cfg(feature = "symbolic")]
pub use number::Rational;

/// The linear-algebra crate of [`solve`]'s vectors and matrices, for naming them in the version
/// kinsym uses (`kinsym::nalgebra::SVector<f64, 3>`) without a dependency of one's own.
pub use nalgebra;
pub use solve::{Derived, SolverOf};

/// Re-exports for generated code, which spells every path out from `::kinsym`. Not public API.
#[doc(hidden)]
pub mod __private {

    pub use nalgebra;
}
