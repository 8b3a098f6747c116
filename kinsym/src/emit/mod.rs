//! Code generation: a derivation as a formatted, branch-free Rust module.
//!
//! [`Kernels`] lowers the quantities a solver needs to straight-line programs
//! ([`crate::lower`]): J, g, G, J_e, det J_e, and q̇ = J_e⁻¹[ẋ; 0] — by Cramer's rule (the
//! cofactors of J_e's task rows) or, for r = 1, by the generalised-inverse form (5.2)–(5.3), with ∂G/∂q
//! taken forward, by a reverse sweep, or by a second sweep through the shared adjoints of ∇g —
//! so that the hot function is a fixed sequence of arithmetic with one `sin_cos` per joint.
//! Every combination, and for J the raw DAG against the display form (angle sums contracted,
//! common factors out), is lowered; for q̇ the cheapest candidate that is accurate on the robot
//! at hand is kept ([`QdotChoice`], `choice.rs`), elsewhere the cheapest program. [`emit_rust`] turns the kernels into a module (tokens built with
//! `quote`, formatted by `prettyplease`) with a safe `Solver` wrapper; the build script of
//! `generated/`, `kinsym emit` and `#[derive(Solver)]` all go through it.
//!
//! The emitted code is meant to sit in a user's crate as it is: it builds in the default dev
//! profile at every size [`check_size`] accepts (values declared in groups, see `rust.rs`), and
//! passes `cargo clippy -- -D warnings` with clippy's default lints and no `allow` (no `x - x`,
//! no negated comparison, constants such as π/2 by name). The derive macro's output passes
//! pedantic lints too (`tests/user_crate.rs`); an emitted module file does not (`similar_names`,
//! `too_many_lines`, `doc_markdown`, `missing_errors_doc`, `unnecessary_literal_bound` fire).
//! Of the nursery, `suboptimal_flops` and `imprecise_flops` ask for `mul_add` and `hypot`, which
//! the code does not use (other rounding, slow without FMA): the derive macro allows those two.
//!
//! The files, one concern each: `kernels.rs` ([`Kernels`], the size limit [`check_size`]),
//! `choice.rs` (the q̇ candidates weighed), `rust.rs` (a program as statements), `module.rs`
//! (the module's tokens: [`emit_rust`], [`solver_tokens`], [`stats`]), `spec.rs` ([`SolverSpec`]
//! files) and `write.rs` ([`write_solvers`] for build scripts); the symbolic linear algebra they
//! use is `matrix`'s.

pub mod c;
mod choice;
mod docs;
mod kernels;
mod module;
mod rust;
mod spec;
mod target;
mod write;

pub use choice::{Accuracy, Candidate, GradientForm, QdotChoice, QdotForm, BOUND_FACTOR};
pub use kernels::{check_size, cramer_products, Kernels, MAX_CRAMER_PRODUCTS};
pub use module::{
    emit_rust, emit_rust_for, format_tokens, solver_tokens, stats, task_type, task_value,
};
pub use spec::{derive_spec, parse_spec, robot_file, SolverSpec};
pub use target::{Float, Lang, Target};
pub use write::write_solvers;

/// q̇ numerators by Cramer's rule (`matrix`'s), as emission uses them for J_e's task rows:
/// N_i = Σ_{j<m} ẋ_j·C_ji, then q̇_i = N_i / det J_e.
pub use crate::matrix::cramer_numerators;

use crate::derivation::DerivationError;
use crate::kinematics::KinematicsError;
use crate::lower;
use crate::objective::ObjectiveError;
use crate::problem::ProblemError;

/// Why code could not be generated.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EmitError {
    /// The robot could not be loaded.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// The objective is malformed.
    #[error(transparent)]
    Objective(#[from] ObjectiveError),
    /// The derivation failed (no redundancy, constant objective…).
    #[error(transparent)]
    Derivation(#[from] DerivationError),
    /// An expression uses a symbol without a value (a symbolic link length).
    #[error(transparent)]
    Lower(#[from] lower::LowerError),
    /// The solver name is not a Rust identifier.
    #[error("solver name '{0}' is not a Rust identifier")]
    Name(String),
    /// The C prefix is not a C identifier.
    #[error(
        "C prefix '{0}' is not a C identifier (letters, digits and _, not starting with a digit)"
    )]
    CName(String),
    /// The options do not go together (`no_std` with C).
    #[error("{0}")]
    Options(&'static str),
    /// A spec file is malformed.
    #[error("{file}: {message}")]
    Spec {
        /// The file.
        file: String,
        /// What is wrong, with line and column.
        message: String,
    },
    /// Reading a spec or writing a module failed.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// The q̇ program would be too large to build or compile (r > 1 and many joints).
    #[error("a solver for {dof} joints with redundancy {redundancy} needs about {products} products for q̇ by Cramer's rule on J_e (growing like n·2ⁿ); kinsym emits at most {MAX_CRAMER_PRODUCTS}: use the interpreted laws (kinsym eval, kinsym simulate) for this robot")]
    TooLarge {
        /// n.
        dof: usize,
        /// r.
        redundancy: usize,
        /// The estimate of [`cramer_products`].
        products: u64,
    },
    /// The generated tokens did not parse (a bug in the emitter).
    #[error("internal error: generated code does not parse: {0}")]
    Syntax(String),
}

impl From<ProblemError> for EmitError {
    fn from(e: ProblemError) -> EmitError {
        match e {
            ProblemError::Robot(e) | ProblemError::Task(e) => EmitError::Kinematics(e),
            ProblemError::Objective(e) => EmitError::Objective(e),
            ProblemError::Derivation(e) => EmitError::Derivation(e),
        }
    }
}

/// ` at line L, column C` for a byte span of `text`.
fn location(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    let Some(span) = span else { return String::new() };
    let (line, column) = crate::diagnostic::line_column(text, span.start);
    format!(" at line {line}, column {column}")
}
