//! Code generation: a derivation as a formatted, branch-free Rust module.
//!
//! [`Kernels`] lowers the quantities a solver needs to straight-line programs
//! ([`crate::cse`]): J, g, G, J_e, det J_e, and q̇ = J_e⁻¹[ẋ; 0] — by Cramer's rule (the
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
//! no negated comparison, constants such as π/2 by name). Pedantic lints pass too; of the
//! nursery, `suboptimal_flops` and `imprecise_flops` ask for `mul_add` and `hypot`, which the
//! code does not use (other rounding, slow without FMA): the derive macro allows those two.

mod choice;
mod rust;

pub use choice::{Accuracy, Candidate, GradientForm, QdotChoice, QdotForm, BOUND_FACTOR};

use crate::kinematics::error::Line;
use std::fmt::Write as _;
use std::path::Path;

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use crate::cse::{self, Input, OpCount, Program};
use crate::derivation::{Derivation, DerivationError};
use crate::expr::{ExprId, Graph, Node, SymbolId};
use crate::kinematics::{KinematicsError, Task};
use crate::matrix::Minors;
use crate::number::Rational;
use crate::objective::ObjectiveError;
use crate::problem::{ProblemError, ProblemSpec};

/// What to generate: a robot, a task, an objective and the solver's name.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// The module / type name of the solver (a Rust identifier).
    pub name: String,
    /// A preset name, a `.toml` spec or a `.urdf` file (relative to the spec's directory).
    pub robot: String,
    /// The task; the robot's own when absent.
    #[serde(default, deserialize_with = "task_from_name")]
    pub task: Option<Task>,
    /// The objective (see [`crate::objective::Objective::parse`]).
    pub objective: String,
    /// URDF base link.
    #[serde(default)]
    pub base: Option<String>,
    /// URDF tip link.
    #[serde(default)]
    pub tip: Option<String>,
}

fn task_from_name<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<Task>, D::Error> {
    let name: Option<String> = serde::Deserialize::deserialize(d)?;
    match name {
        None => Ok(None),
        Some(n) => Task::from_name(&n)
            .map(Some)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown task '{n}'"))),
    }
}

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
    Lower(#[from] cse::LowerError),
    /// The solver name is not a Rust identifier.
    #[error("solver name '{0}' is not a Rust identifier")]
    Name(String),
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

/// The straight-line programs of one solver.
#[derive(Clone, Debug)]
pub struct Kernels {
    /// n.
    pub dof: usize,
    /// m.
    pub task_dim: usize,
    /// q, xdot → q̇ (n), det J_e, and the Hadamard bound Π‖row of J_e‖.
    pub qdot: Program,
    /// q → J, row by row.
    pub jacobian: Program,
    /// q → g.
    pub objective: Program,
    /// q → G (r entries).
    pub constraint: Program,
    /// q → J_e, row by row.
    pub extended_jacobian: Program,
    /// Every q̇ candidate, its cost and accuracy, and which one `qdot` is.
    pub qdot_choice: QdotChoice,
}

/// The symbols `xdot1 … xdotm` standing for the task velocity.
fn xdot_symbols(graph: &mut Graph, m: usize) -> Vec<SymbolId> {
    (1..=m).map(|j| graph.symbol_id(&format!("xdot{j}"))).collect()
}

/// The most products [`Kernels::new`] builds for one q̇ candidate by Cramer's rule, chosen so
/// that every solver it lets through compiles quickly in a user's crate in the default dev
/// profile: a planar 12R (73,728; its `qdot` has about 136,000 operations and builds in about
/// 20 s of CPU time, derive macro included) and a 12-joint arm with a 3-dimensional task
/// (98,304) are below it, a planar 13R (159,744) above; the cost quadruples every two joints.
/// (A planar 15R took 21 s and 2.4 GB to emit 20 MB of Rust, far too much for rustc.)
pub const MAX_CRAMER_PRODUCTS: u64 = 1 << 17;

/// The products of q̇ by Cramer's rule for n joints and an m-dimensional task at r > 1: the
/// table of J_e's minors (n·2ⁿ⁻¹ products) and one table per task row for the cofactors.
/// (For r = 1 q̇ needs only n_J and ∂G: no tables.) Saturates for very large n.
pub fn cramer_products(n: usize, m: usize) -> u64 {
    let half_subsets = 1u64.checked_shl(n.saturating_sub(1) as u32).unwrap_or(u64::MAX);
    half_subsets.saturating_mul(n as u64).saturating_mul(m as u64 + 1)
}

/// Refuses a solver whose q̇ by Cramer's rule would exceed [`MAX_CRAMER_PRODUCTS`] (r > 1 only:
/// at r = 1 q̇ needs no table of minors), before any of it is built.
pub fn check_size(dof: usize, task_dim: usize) -> Result<(), EmitError> {
    let redundancy = dof.saturating_sub(task_dim);
    let products = cramer_products(dof, task_dim);
    if redundancy > 1 && products > MAX_CRAMER_PRODUCTS {
        return Err(EmitError::TooLarge { dof, redundancy, products });
    }
    Ok(())
}

/// q̇ numerators by Cramer's rule: N_i = Σ_{j<m} ẋ_j·C_ji, where C_ji = (−1)^(i+j)·M_ji is the
/// cofactor of J_e for task row j and column i (the right-hand side [ẋ; 0] is zero in the
/// constraint rows). Then q̇_i = N_i / det J_e.
pub fn cramer_numerators(graph: &mut Graph, je: &[Vec<ExprId>], xdot: &[ExprId]) -> Vec<ExprId> {
    let n = je.len();
    let mut terms: Vec<Vec<ExprId>> = vec![Vec::new(); n];
    for (j, &xd) in xdot.iter().enumerate() {
        let rows: Vec<Vec<ExprId>> =
            je.iter().enumerate().filter(|&(k, _)| k != j).map(|(_, r)| r.clone()).collect();
        let mut minors = Minors::new(rows);
        for (i, t) in terms.iter_mut().enumerate() {
            let cols: Vec<usize> = (0..n).filter(|&c| c != i).collect();
            let m = minors.minor(graph, &cols);
            let signed = if (i + j) % 2 == 0 { m } else { graph.neg(m) };
            t.push(graph.mul(&[xd, signed]));
        }
    }
    terms.iter().map(|t| graph.add(t)).collect()
}

/// √(Σ rowᵢ²) products: Hadamard's bound on |det J_e|, the scale for a relative determinant.
fn hadamard(graph: &mut Graph, je: &[Vec<ExprId>]) -> ExprId {
    let norms: Vec<ExprId> = je
        .iter()
        .map(|row| {
            let sq = crate::matrix::dot(graph, row, row);
            graph.sqrt(sq)
        })
        .collect();
    graph.mul(&norms)
}

/// The rational content of a row read off the top level of its entries: the gcd of the
/// coefficients of their terms (zero for a zero row).
fn row_content(graph: &mut Graph, row: &[ExprId]) -> Rational {
    let mut content = Rational::ZERO;
    for &e in row {
        let terms: Vec<ExprId> = match graph.node(e) {
            Node::Add(t) => t.to_vec(),
            _ => vec![e],
        };
        for t in terms {
            content = content.gcd(&graph.split_coefficient(t).0);
        }
    }
    content
}

/// `k · e` with `k` multiplied into the coefficient of each top-level term, so that a content
/// divided out leaves no multiplication behind.
fn scale_terms(graph: &mut Graph, e: ExprId, k: &Rational) -> ExprId {
    if k.is_one() {
        return e;
    }
    let terms: Vec<ExprId> = match graph.node(e) {
        Node::Add(t) => t.to_vec(),
        _ => vec![e],
    };
    let scaled: Vec<ExprId> = terms
        .into_iter()
        .map(|t| {
            let (c, rest) = graph.split_coefficient(t);
            graph.scale_by(c.mul(k), rest)
        })
        .collect();
    graph.add(&scaled)
}

/// `entries` as built or in display form (angle sums contracted, common factors out),
/// whichever lowers to the cheaper program, with that program.
fn cheaper_entries(
    graph: &mut Graph,
    inputs: &[Input],
    entries: &[ExprId],
) -> Result<(Vec<ExprId>, Program), EmitError> {
    let raw = cse::lower(graph, inputs.to_vec(), entries)?;
    // Display forms are worth trying only while the expansion stays small.
    const TIDY_TERMS: usize = 400;
    let tidy: Option<Vec<ExprId>> = entries
        .iter()
        .map(|&e| crate::simplify::display_with_limit(graph, e, TIDY_TERMS).ok())
        .collect();
    if let Some(tidy) = tidy {
        let p = cse::lower(graph, inputs.to_vec(), &tidy)?;
        if cost(&p) < cost(&raw) {
            return Ok((tidy, p));
        }
    }
    Ok((entries.to_vec(), raw))
}

/// The weighted cost used to choose between programs (a division or a function call counts as
/// several multiplications).
fn cost(p: &Program) -> usize {
    let c = p.op_count();
    c.adds + c.muls + c.negs + 8 * c.divs + 20 * (c.sin_cos + c.funcs)
}

/// Solves `A x = b` for a small symmetric positive-definite `A` of expressions without
/// branches: by the adjugate for m ≤ 2, by Cholesky (no pivoting needed for SPD) otherwise.
fn solve_spd(graph: &mut Graph, a: &[Vec<ExprId>], b: &[ExprId]) -> Vec<ExprId> {
    let m = a.len();
    if m <= 2 {
        return solve_small(graph, a, b);
    }
    let mut l = vec![vec![graph.int(0); m]; m];
    let mut inv_diag = vec![graph.int(0); m];
    for j in 0..m {
        let sq: Vec<ExprId> = (0..j).map(|k| graph.pow(l[j][k], 2).unwrap_or(l[j][k])).collect();
        let sq = graph.add(&sq);
        let d = graph.sub(a[j][j], sq);
        l[j][j] = graph.sqrt(d);
        inv_diag[j] = graph.pow(l[j][j], -1).unwrap_or(l[j][j]);
        for i in j + 1..m {
            let dot: Vec<ExprId> = (0..j).map(|k| graph.mul(&[l[i][k], l[j][k]])).collect();
            let dot = graph.add(&dot);
            let num = graph.sub(a[i][j], dot);
            l[i][j] = graph.mul(&[num, inv_diag[j]]);
        }
    }
    // L u = b, then Lᵀ x = u.
    let mut u = vec![graph.int(0); m];
    for i in 0..m {
        let dot: Vec<ExprId> = (0..i).map(|k| graph.mul(&[l[i][k], u[k]])).collect();
        let dot = graph.add(&dot);
        let num = graph.sub(b[i], dot);
        u[i] = graph.mul(&[num, inv_diag[i]]);
    }
    let mut x = vec![graph.int(0); m];
    for i in (0..m).rev() {
        let dot: Vec<ExprId> = (i + 1..m).map(|k| graph.mul(&[l[k][i], x[k]])).collect();
        let dot = graph.add(&dot);
        let num = graph.sub(u[i], dot);
        x[i] = graph.mul(&[num, inv_diag[i]]);
    }
    x
}

/// Solves a small linear system by Cramer's rule: x_i = det(A with column i = b) / det A.
fn solve_small(graph: &mut Graph, a: &[Vec<ExprId>], b: &[ExprId]) -> Vec<ExprId> {
    let det = crate::matrix::det(graph, a);
    let inv = graph.pow(det, -1).unwrap_or(det);
    (0..a.len())
        .map(|i| {
            let replaced: Vec<Vec<ExprId>> = a
                .iter()
                .zip(b)
                .map(|(row, &bi)| {
                    let mut r = row.clone();
                    r[i] = bi;
                    r
                })
                .collect();
            let num = crate::matrix::det(graph, &replaced);
            graph.mul(&[num, inv])
        })
        .collect()
}

/// (5.2)–(5.3) generalised to r ≥ 1: q̇ = y − Z (∂G Z)⁻¹ ∂G y with y = Jᵀ (JJᵀ)⁻¹ ẋ.
fn generalized_inverse_qdot(
    graph: &mut Graph,
    j: &[Vec<ExprId>],
    z: &[Vec<ExprId>],
    dg: &[Vec<ExprId>],
    xdot: &[ExprId],
) -> Vec<ExprId> {
    let jt = crate::matrix::transpose(j);
    let a = crate::matrix::mat_mul(graph, j, &jt);
    let w = solve_spd(graph, &a, xdot);
    let y: Vec<ExprId> = jt.iter().map(|row| crate::matrix::dot(graph, row, &w)).collect();
    // z holds the columns of Z.
    let b: Vec<Vec<ExprId>> = dg
        .iter()
        .map(|g| z.iter().map(|col| crate::matrix::dot(graph, g, col)).collect())
        .collect();
    let c: Vec<ExprId> = dg.iter().map(|g| crate::matrix::dot(graph, g, &y)).collect();
    let v = solve_small(graph, &b, &c);
    (0..y.len())
        .map(|i| {
            let zv: Vec<ExprId> =
                z.iter().zip(&v).map(|(col, &vk)| graph.mul(&[col[i], vk])).collect();
            let zv = graph.add(&zv);
            graph.sub(y[i], zv)
        })
        .collect()
}

impl Kernels {
    /// Lowers the quantities of a derivation.
    pub fn new(graph: &mut Graph, d: &Derivation) -> Result<Kernels, EmitError> {
        let (n, m) = (d.model.dof(), d.model.task_dim());
        check_size(n, m)?;
        let q = Input { name: "q".into(), symbols: d.model.joints.clone() };
        let xd_syms = xdot_symbols(graph, m);
        let xd = Input { name: "xdot".into(), symbols: xd_syms.clone() };
        let xd_exprs: Vec<ExprId> = xd_syms.iter().map(|&s| graph.sym(s)).collect();
        let qs = [q.clone()];
        let jac_flat: Vec<ExprId> = d.model.jacobian.iter().flatten().copied().collect();
        let (jac_entries, jacobian) = cheaper_entries(graph, &qs, &jac_flat)?;
        let jac: Vec<Vec<ExprId>> = jac_entries.chunks(n).map(<[ExprId]>::to_vec).collect();
        // ∂G/∂q two ways: forward derivatives in their cheaper form, or one reverse sweep per
        // constraint with shared adjoints.
        let dg_flat: Vec<ExprId> = d.extension.constraint_grad.iter().flatten().copied().collect();
        let (dg_forward, _) = cheaper_entries(graph, &qs, &dg_flat)?;
        let mut reverse_rows = Vec::new();
        let mut lets = Vec::new();
        for &c in &d.extension.constraint {
            let sg = crate::diff::gradient_shared(graph, c, &d.model.joints);
            reverse_rows.extend(sg.entries);
            lets.extend(sg.lets);
        }
        let z = d.null_space.columns();
        // Third way: ∇g by a reverse sweep, G = Zᵀ∇g on its shared adjoints, and ∂G/∂q by a
        // second sweep through them (second-order reverse mode), for objectives such as
        // det JJᵀ whose forward gradient is n times their size.
        let sg = crate::diff::gradient_shared(graph, d.g, &d.model.joints);
        let mut lets2 = sg.lets.clone();
        let mut second_rows = Vec::new();
        let mut second_g = Vec::new();
        for col in &z {
            let c = crate::matrix::dot(graph, &sg.entries, col);
            second_g.push(c);
            let rows = crate::diff::gradient_through_lets(graph, c, &d.model.joints, &lets2);
            second_rows.extend(rows.entries);
            lets2.extend(rows.lets);
        }
        let mut built: Vec<choice::Built> = Vec::new();
        let mut best_je: Option<Program> = None;
        for (gradient, dg_flat, lets) in [
            (GradientForm::Forward, dg_forward, Vec::new()),
            (GradientForm::Reverse, reverse_rows, lets),
            (GradientForm::SecondOrder, second_rows, lets2.clone()),
        ] {
            let dg: Vec<Vec<ExprId>> = dg_flat.chunks(n).map(<[ExprId]>::to_vec).collect();
            let je: Vec<Vec<ExprId>> = jac.iter().chain(&dg).cloned().collect();
            let je_flat: Vec<ExprId> = je.iter().flatten().copied().collect();
            let je_program = cse::lower_with_lets(graph, qs.to_vec(), &lets, &je_flat)?;
            if best_je.as_ref().is_none_or(|b| cost(&je_program) < cost(b)) {
                best_je = Some(je_program);
            }
            // q̇ is unchanged when a row of ∂G/∂q is divided by a constant, and the rows often
            // share one (the 2 of d(sin²q)/dq): solve with the rows divided by their rational
            // content, then scale det J_e and its bound back (one multiplication each).
            let contents: Vec<Rational> = dg.iter().map(|row| row_content(graph, row)).collect();
            let dg_q: Vec<Vec<ExprId>> = dg
                .iter()
                .zip(&contents)
                .map(|(row, c)| match c.recip() {
                    Some(inv) if !c.is_one() => {
                        row.iter().map(|&e| scale_terms(graph, e, &inv)).collect()
                    }
                    _ => row.clone(),
                })
                .collect();
            let je_q: Vec<Vec<ExprId>> = jac.iter().chain(&dg_q).cloned().collect();
            let content =
                contents
                    .iter()
                    .fold(Rational::ONE, |acc, c| if c.is_zero() { acc } else { acc.mul(c) });
            // det J_e: for r = 1 it is (−1)^(n+1) ∂G·n_J (Prop. 4.2), otherwise by minors.
            let det_q = if z.len() == 1 {
                let dot = crate::matrix::dot(graph, &dg_q[0], &z[0]);
                if n % 2 == 1 {
                    dot
                } else {
                    graph.neg(dot)
                }
            } else {
                crate::matrix::det(graph, &je_q)
            };
            let bound_q = hadamard(graph, &je_q);
            let det = graph.scale_by(content.clone(), det_q);
            let bound = graph.scale_by(content.abs(), bound_q);
            // q̇ two ways: Cramer on J_e, or the generalised-inverse form; both branch-free.
            let det_inv = graph.pow(det_q, -1).unwrap_or(det_q);
            let cramer: Vec<ExprId> = cramer_numerators(graph, &je_q, &xd_exprs)
                .into_iter()
                .map(|num| graph.mul(&[num, det_inv]))
                .collect();
            let mut candidates = vec![(QdotForm::Cramer, cramer)];
            if z.len() == 1 {
                let gi = generalized_inverse_qdot(graph, &jac, &z, &dg_q, &xd_exprs);
                candidates.push((QdotForm::GeneralizedInverse, gi));
            }
            for (form, mut outputs) in candidates {
                outputs.push(det);
                outputs.push(bound);
                let program =
                    cse::lower_with_lets(graph, vec![q.clone(), xd.clone()], &lets, &outputs)?;
                built.push(choice::Built { form, gradient, program });
            }
        }
        let extended_jacobian =
            best_je.ok_or_else(|| EmitError::Syntax("no J_e program".into()))?;
        // The cheapest candidate whose q̇ matches a stable solve of J_e at sample points.
        let (qdot, qdot_choice) = choice::choose(built, &extended_jacobian, n, m)
            .ok_or_else(|| EmitError::Syntax("no q̇ program".into()))?;
        let (_, objective) = cheaper_entries(graph, &qs, &[d.g])?;
        let (_, mut constraint) = cheaper_entries(graph, &qs, &d.extension.constraint)?;
        let shared_constraint = cse::lower_with_lets(graph, qs.to_vec(), &sg.lets, &second_g)?;
        if cost(&shared_constraint) < cost(&constraint) {
            constraint = shared_constraint;
        }
        Ok(Kernels {
            dof: n,
            task_dim: m,
            qdot,
            jacobian,
            objective,
            constraint,
            extended_jacobian,
            qdot_choice,
        })
    }

    /// The cost of q̇ (the `qdot` function: q̇ and det J_e, without the Hadamard bound).
    pub fn qdot_op_count(&self) -> OpCount {
        self.qdot_core().op_count()
    }

    /// The q̇ program without the Hadamard output (what `qdot` computes).
    fn qdot_core(&self) -> Program {
        let mut p = self.qdot.clone();
        p.outputs.pop();
        cse::compact(p)
    }
}

/// The robot file a spec names (`.toml` or `.urdf`, any case, as [`crate::kinematics::Chain::load`] tells
/// them from presets), relative to the spec's directory `dir`; `None` for a preset.
pub fn robot_file(spec: &SolverSpec, dir: &Path) -> Option<std::path::PathBuf> {
    let lower = spec.robot.to_ascii_lowercase();
    (lower.ends_with(".toml") || lower.ends_with(".urdf")).then(|| dir.join(&spec.robot))
}

/// Loads the robot of a spec (paths relative to `dir`) and derives everything, through the
/// one problem path ([`ProblemSpec::derive`]).
pub fn derive_spec(
    graph: &mut Graph,
    spec: &SolverSpec,
    dir: &Path,
) -> Result<Derivation, EmitError> {
    Ok(spec.problem().relative_to(dir).derive(graph)?.derivation)
}

impl SolverSpec {
    /// The problem the spec states (robot, links, task, objective), robot paths as written.
    pub fn problem(&self) -> ProblemSpec {
        ProblemSpec {
            robot: self.robot.clone(),
            base: self.base.clone(),
            tip: self.tip.clone(),
            task: self.task,
            objective: self.objective.clone(),
        }
    }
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

/// Formats a token stream as a Rust file with prettyplease.
pub fn format_tokens(tokens: TokenStream) -> Result<String, EmitError> {
    let file: syn::File = syn::parse2(tokens).map_err(|e| EmitError::Syntax(e.to_string()))?;
    Ok(prettyplease::unparse(&file))
}

/// An unsuffixed integer literal (`3`, not `3usize`) for array lengths.
fn int(k: usize) -> proc_macro2::Literal {
    proc_macro2::Literal::usize_unsuffixed(k)
}

/// `#[doc = "…"]` attributes, one per line, so prettyplease prints `///` comments.
fn doc_lines(text: &str) -> TokenStream {
    let lines = text.lines().map(|l| format!(" {l}"));
    quote!(#(#[doc = #lines])*)
}

fn names(prefix: &str, k: usize) -> Vec<String> {
    (1..=k).map(|i| format!("{prefix}{i}")).collect()
}

/// A function `fn name(q: &[f64; n]) -> T` whose body is a program over q.
fn function(
    doc: &str,
    name: &str,
    n: usize,
    p: &Program,
    ret: TokenStream,
    shape: &[usize],
) -> TokenStream {
    let q_names = names("q", n);
    let body = rust::body(p, &[q_names]);
    let statements = body.statements;
    let q_pattern = &body.patterns[0];
    let value = match shape {
        [] => body.outputs[0].clone(),
        [len] => {
            let items = &body.outputs[..*len];
            quote!([#(#items),*])
        }
        [rows, cols] => {
            let rows: Vec<TokenStream> = (0..*rows)
                .map(|i| {
                    let items = &body.outputs[i * cols..(i + 1) * cols];
                    quote!([#(#items),*])
                })
                .collect();
            quote!([#(#rows),*])
        }
        _ => quote!(()),
    };
    let fn_name = format_ident!("{}", name);
    let doc = doc_lines(doc);
    let n = int(n);
    quote! {
        #doc
        #[must_use]
        pub fn #fn_name(q: &[f64; #n]) -> #ret {
            let #q_pattern = *q;
            #statements
            #value
        }
    }
}

/// The generated module for a derivation, as formatted Rust source.
pub fn emit_rust(
    graph: &mut Graph,
    d: &Derivation,
    name: &str,
    source: &str,
) -> Result<(String, OpCount), EmitError> {
    let kernels = Kernels::new(graph, d)?;
    let tokens = module_tokens(d, &kernels, name)?;
    let mut text = format!(
        "// @generated by kinsym {} from {}. Do not edit.\n",
        env!("CARGO_PKG_VERSION"),
        // Control characters (a line break in a command-line objective) escaped, so the header
        // stays one comment line.
        Line(source)
    );
    text.push_str(&format_tokens(tokens)?);
    Ok((text, kernels.qdot_op_count()))
}

/// The generated items (consts, kernels, `Solver`) as unformatted tokens, for the derive macro.
pub fn solver_tokens(
    graph: &mut Graph,
    d: &Derivation,
    name: &str,
) -> Result<TokenStream, EmitError> {
    let kernels = Kernels::new(graph, d)?;
    module_tokens(d, &kernels, name)
}

fn module_tokens(d: &Derivation, k: &Kernels, name: &str) -> Result<TokenStream, EmitError> {
    if syn::parse_str::<syn::Ident>(name).is_err() {
        return Err(EmitError::Name(name.to_owned()));
    }
    let (n, m) = (k.dof, k.task_dim);
    let r = n - m;
    let model = &d.model;
    let summary = format!(
        "Extended-Jacobian solver `{name}`: {n} joints, task {} (m = {m}), objective `{}`, redundancy r = {r}.",
        model.task.name(),
        Line(d.objective.source())
    );
    let qdot_doc = doc_lines(&format!(
        "Joint velocity of the extended Jacobian (4.3), q̇ = J_e⁻¹ [ẋ; 0], and det J_e.\n\n\
         Form: {} — {}\n\
         (`kinsym emit --stats` lists every candidate, its cost and its error against a stable solve).\n\n\
         Branch-free: at a singularity det J_e = 0 and q̇ is not finite; check the determinant,\n\
         or use [`Solver`], which does. ẋ is in the task coordinates of [`jacobian`].\n\n\
         Cost: {}.",
        k.qdot_choice.winner().name(),
        k.qdot_choice.reason(),
        k.qdot_op_count()
    ));
    let summary_doc = doc_lines(&summary);
    let q_names = names("q", n);
    let x_names = names("xdot", m);
    let core = k.qdot_core();
    let body = rust::body(&core, &[q_names.clone(), x_names.clone()]);
    let statements = body.statements;
    let qdot_values = &body.outputs[..n];
    let det = &body.outputs[n];
    let (q_pattern, x_pattern) = (&body.patterns[0], &body.patterns[1]);
    let qd_idents: Vec<_> = (1..=n).map(|i| format_ident!("qdot{}", i)).collect();
    let scaled = rust::body(&k.qdot, &[q_names.clone(), x_names.clone()]);
    let scaled_statements = scaled.statements;
    let scaled_num = &scaled.outputs[..n];
    let scaled_det = &scaled.outputs[n];
    let scaled_bound = &scaled.outputs[n + 1];
    let (q_pattern_b, x_pattern_b) = (&scaled.patterns[0], &scaled.patterns[1]);
    let (nl, ml, rl) = (int(n), int(m), int(r));
    let jacobian = function(
        &format!(
            "The task Jacobian J, row-major (m rows of n entries): ẋ = J·q̇, and row\n\
             `jacobian(q)[i]` gives entry i of {}.",
            model.task.coordinates()
        ),
        "jacobian",
        n,
        &k.jacobian,
        quote!([[f64; #nl]; #ml]),
        &[m, n],
    );
    let objective = function(
        &format!("The objective g(q) = `{}`.", d.objective.source()),
        "objective",
        n,
        &k.objective,
        quote!(f64),
        &[],
    );
    let constraint = function(
        "The constraint G(q) = ∇g · n_J (Prop. 4.1; Zᵀ∇g for r > 1), zero along the solver's\ntrajectories.",
        "constraint",
        n,
        &k.constraint,
        quote!([f64; #rl]),
        &[r],
    );
    let extended = function(
        "The extended Jacobian J_e = [J; ∂G/∂q] (4.3), n rows of n entries.",
        "extended_jacobian",
        n,
        &k.extended_jacobian,
        quote!([[f64; #nl]; #nl]),
        &[n, n],
    );
    // Small kernels are worth inlining into the caller; large ones are not, and an inlined
    // large one would be compiled (with debug info) again in every crate that calls it.
    let small = k.qdot.instrs.len() <= 300;
    let inline = if small { quote!(#[inline]) } else { quote!() };
    let (n, m) = (nl, ml);
    // Small kernels get their own body without the bound (the fastest path); a large one
    // forwards to `qdot_with_bound`, whose extra n square roots cost little next to it, so
    // the source is not doubled.
    let qdot_body = if small {
        quote! {
            let #q_pattern = *q;
            let #x_pattern = *xdot;
            #statements
            #(let #qd_idents = #qdot_values;)*
            ([#(#qd_idents),*], #det)
        }
    } else {
        quote! {
            let (qdot, det_je, _bound) = qdot_with_bound(q, xdot);
            (qdot, det_je)
        }
    };
    Ok(quote! {
        #summary_doc
        pub const SUMMARY: &str = #summary;
        /// The number of joints n.
        pub const DOF: usize = #n;
        /// The task dimension m.
        pub const TASK_DIM: usize = #m;

        #qdot_doc
        #[must_use]
        #inline
        pub fn qdot(q: &[f64; #n], xdot: &[f64; #m]) -> ([f64; #n], f64) {
            #qdot_body
        }

        /// [`qdot`] plus Hadamard's bound Π‖row of J_e‖ ≥ |det J_e|, the scale that makes the
        /// determinant relative: `det_je / bound` lies in [−1, 1].
        #[must_use]
        #inline
        pub fn qdot_with_bound(q: &[f64; #n], xdot: &[f64; #m]) -> ([f64; #n], f64, f64) {
            let #q_pattern_b = *q;
            let #x_pattern_b = *xdot;
            #scaled_statements
            #(let #qd_idents = #scaled_num;)*
            ([#(#qd_idents),*], #scaled_det, #scaled_bound)
        }

        #jacobian
        #objective
        #constraint
        #extended

        /// The safe form of [`qdot`]: an error instead of a non-finite velocity.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Solver {
            /// The smallest accepted |det J_e| relative to Hadamard's bound (in (0, 1)).
            pub min_relative_det: f64,
        }

        impl Default for Solver {
            fn default() -> Self {
                Solver { min_relative_det: 1e-10 }
            }
        }

        impl Solver {
            /// q̇ at q for the task velocity ẋ, or why it cannot be had: `min_relative_det` outside
            /// (0, 1), a non-finite input, |det J_e| below `min_relative_det` times its bound (an
            /// algorithmic or kinematic singularity), or a q̇ that overflows.
            pub fn solve(&self, q: &[f64; #n], xdot: &[f64; #m]) -> ::core::result::Result<[f64; #n], ::kinsym::solve::SolveError> {
                // Comparisons written so that NaN fails them (no `!(a > b)`: clippy's
                // `neg_cmp_op_on_partial_ord`).
                let valid = self.min_relative_det > 0.0 && self.min_relative_det < 1.0;
                if !valid {
                    return ::core::result::Result::Err(::kinsym::solve::SolveError::InvalidParameter {
                        name: "min_relative_det",
                        value: self.min_relative_det,
                        reason: "must lie in (0, 1)",
                    });
                }
                if !q.iter().chain(xdot.iter()).all(|x| x.is_finite()) {
                    return ::core::result::Result::Err(::kinsym::solve::SolveError::NonFinite("q or ẋ"));
                }
                let (qd, det, bound) = qdot_with_bound(q, xdot);
                let relative = det.abs() / bound;
                let regular = relative > self.min_relative_det;
                if !regular {
                    return ::core::result::Result::Err(::kinsym::solve::SolveError::Algorithmic { det });
                }
                if !qd.iter().all(|x| x.is_finite()) {
                    return ::core::result::Result::Err(::kinsym::solve::SolveError::NonFiniteResult("q̇"));
                }
                ::core::result::Result::Ok(qd)
            }
        }

        impl ::kinsym::solve::VelocitySolver<::kinsym::__private::nalgebra::Const<#n>, ::kinsym::__private::nalgebra::Const<#m>> for Solver {
            fn name(&self) -> &str {
                "generated"
            }
            fn dof(&self) -> usize {
                #n
            }
            fn task_dim(&self) -> usize {
                #m
            }
            fn qdot(
                &self,
                q: &::kinsym::__private::nalgebra::SVector<f64, #n>,
                xdot: &::kinsym::__private::nalgebra::SVector<f64, #m>,
            ) -> ::core::result::Result<::kinsym::__private::nalgebra::SVector<f64, #n>, ::kinsym::solve::SolveError> {
                let q: [f64; #n] = (*q).into();
                let xdot: [f64; #m] = (*xdot).into();
                self.solve(&q, &xdot).map(::kinsym::__private::nalgebra::SVector::from)
            }
        }
    })
}

/// The op-count table of `kinsym emit --stats`.
pub fn stats(graph: &mut Graph, d: &Derivation) -> Result<String, EmitError> {
    let k = Kernels::new(graph, d)?;
    let mut s = String::new();
    let _ = writeln!(s, "qdot:              {}", k.qdot_op_count());
    let _ = writeln!(s, "jacobian:          {}", k.jacobian.op_count());
    let _ = writeln!(s, "objective:         {}", k.objective.op_count());
    let _ = writeln!(s, "constraint:        {}", k.constraint.op_count());
    let _ = writeln!(s, "extended_jacobian: {}", k.extended_jacobian.op_count());
    s.push_str(&choice::describe(&k.qdot_choice, k.dof));
    Ok(s)
}

/// Reads a solver spec from TOML text (see [`SolverSpec`]); the message has line and column.
pub fn parse_spec(text: &str) -> Result<SolverSpec, String> {
    toml::from_str(text).map_err(|e| e.message().to_owned() + &location(text, e.span()))
}

/// Reads every `*.toml` solver spec in `spec_dir` and writes `<name>.rs` for each into
/// `out_dir`, only where the contents changed (so cargo does not rebuild needlessly). Returns
/// the solver names in file-name order. The build script of `generated/` calls this.
///
/// For cargo, it prints `cargo:rerun-if-changed=` for every file it reads, as it reads it: the
/// spec directory (a spec added or removed), each spec, and each robot `.toml` / `.urdf` a spec
/// names; so editing a robot file rebuilds its solver. (Once a build script prints such a
/// line, cargo reruns it only for the files named: a build script that reads more files must
/// name them too.)
pub fn write_solvers(spec_dir: &Path, out_dir: &Path) -> Result<Vec<String>, EmitError> {
    write_solvers_tracked(spec_dir, out_dir, &mut |path| {
        println!("cargo:rerun-if-changed={}", path.display());
    })
}

/// [`write_solvers`] with `track` called on each file or directory before it is read.
fn write_solvers_tracked(
    spec_dir: &Path,
    out_dir: &Path,
    track: &mut dyn FnMut(&Path),
) -> Result<Vec<String>, EmitError> {
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |source| EmitError::Io { path, source }
    };
    track(spec_dir);
    let mut files: Vec<_> = std::fs::read_dir(spec_dir)
        .map_err(io(spec_dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut names = Vec::new();
    for file in files {
        track(&file);
        let text = std::fs::read_to_string(&file).map_err(io(&file))?;
        let shown = format!(
            "{}/{}",
            spec_dir.file_name().map(|f| f.to_string_lossy()).unwrap_or_default(),
            file.file_name().map(|f| f.to_string_lossy()).unwrap_or_default()
        );
        let spec: SolverSpec = toml::from_str(&text).map_err(|e| EmitError::Spec {
            file: shown.clone(),
            message: e.message().to_owned() + &location(&text, e.span()),
        })?;
        if let Some(robot) = robot_file(&spec, spec_dir) {
            track(&robot);
        }
        let mut graph = Graph::new();
        let d = derive_spec(&mut graph, &spec, spec_dir)?;
        let (source, _) = emit_rust(&mut graph, &d, &spec.name, &shown)?;
        let target = out_dir.join(format!("{}.rs", spec.name));
        let unchanged = std::fs::read_to_string(&target).is_ok_and(|old| old == source);
        if !unchanged {
            crate::output::write_whole(&target, source.as_bytes()).map_err(io(&target))?;
        }
        names.push(spec.name);
    }
    Ok(names)
}

/// ` at line L, column C` for a byte span of `text`.
fn location(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    let Some(span) = span else { return String::new() };
    let (line, column) = crate::diagnostic::line_column(text, span.start);
    format!(" at line {line}, column {column}")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A robot spec file named by a solver spec is reported to cargo with the spec directory
    /// and the spec itself, so that editing the robot rebuilds the solver; a preset names no
    /// file. The robot's extension is matched in any case, as `Chain::load` does.
    #[test]
    fn write_solvers_tracks_every_file_it_reads() {
        let dir = std::env::temp_dir().join(format!("kinsym-emit-track-{}", std::process::id()));
        let (specs, out) = (dir.join("specs"), dir.join("out"));
        std::fs::create_dir_all(&specs).unwrap();
        std::fs::create_dir_all(&out).unwrap();
        let arm = "convention = \"planar\"\n".to_owned() + &"[[joint]]\nlength = 1\n".repeat(3);
        std::fs::write(specs.join("ARM.TOML"), arm).unwrap();
        std::fs::write(
            specs.join("a.toml"),
            "name = \"a\"\nrobot = \"ARM.TOML\"\nobjective = \"sin_sq(2,3)\"\n",
        )
        .unwrap();
        std::fs::write(
            specs.join("b.toml"),
            "name = \"b\"\nrobot = \"planar3r\"\nobjective = \"sin_sq(2,3)\"\n",
        )
        .unwrap();
        let mut tracked = Vec::new();
        let names = write_solvers_tracked(&specs, &out, &mut |p| tracked.push(p.to_owned()));
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(names.unwrap(), ["a", "b"]);
        // The upper-case ARM.TOML is not a spec (extension `toml` only), but it is a robot file.
        assert_eq!(
            tracked,
            [specs.clone(), specs.join("a.toml"), specs.join("ARM.TOML"), specs.join("b.toml")]
        );
    }
}
