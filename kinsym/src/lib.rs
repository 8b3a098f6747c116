//! kinsym: symbolic derivation of extended-Jacobian inverse-kinematics solvers for
//! kinematically redundant robot arms (Baillieul, 1985).
//!
//! The crate is layered; each module uses only those listed before it:
//! [`angle`] (angles reduced to (−π, π]), [`number`] (exact rationals), [`expr`] (the hash-consed expression DAG), [`mod@diff`]
//! (derivatives), [`eval`] (the floating-point interpreter), [`parse`] (text to expressions),
//! [`poly`] (exact polynomials), [`simplify`] (the canonical trigonometric normal form and the
//! display form) and [`mod@print`] (Unicode, plain ASCII, LaTeX and let-form listings).
#![deny(missing_docs)]
// No unwrap()/expect() outside tests: bad input comes back as an error value (the few
// invariants that cannot fail carry a local allow saying why).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
#![doc = include_str!("../../README.md")]

// Lets the checked-in generated kernel of the report name `::kinsym::…` paths exactly as
// generated code outside this crate does.
extern crate self as kinsym;

pub mod angle;
pub mod cse;
pub mod derivation;
pub mod diff;
pub mod emit;
pub mod eval;
pub mod evaluation;
pub mod expr;
pub mod kinematics;
#[cfg(feature = "cli")]
pub mod map;
pub mod matrix;
pub mod number;
pub mod objective;
pub mod output;
pub mod parse;
#[cfg(feature = "cli")]
pub mod plot;
pub mod poles;
pub mod poly;
pub mod print;
pub mod problem;
pub mod rational;
#[cfg(feature = "cli")]
pub mod report;
pub mod show;
pub mod simplify;
pub mod solve;
pub mod trajectory;

pub use diff::diff;
pub use expr::{cos, sin, Context, Ex, ExprError, ExprId, Func, Graph, Node, SymbolId};
pub use number::Rational;

/// Re-exports for generated code, which spells every path out from `::kinsym`. Not public API.
#[doc(hidden)]
pub mod __private {
    pub use nalgebra;
}
