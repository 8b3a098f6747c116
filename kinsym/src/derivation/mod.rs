//! The extended-Jacobian derivation of §4–§5, computed once and shared by the printers, the
//! pole analysis and the code generator.
//!
//! From a [`TaskModel`] (J, m×n) and an [`Objective`] g:
//! - r = n − m = 1: the null-space vector n_J = J₁ ∧ … ∧ J_m, component i (1-based) being
//!   (−1)^(i+1)·det(J without column i); G = ∇g·n_J (not halved); ∂G/∂q; J_e = [J; ∂G/∂q];
//!   det J_e, which by Laplace expansion along the last row equals (−1)^(n+1)·(∂G/∂q·n_J), so
//!   it vanishes exactly where Prop. 4.2 says.
//! - r > 1: a null-space basis Z (n×r) whose column k is the generalised cross product of the
//!   columns {1, …, m, m+k} of J scattered into those rows; this is the partitioned-adjugate
//!   basis [−adj(J_a)·J_b ; det(J_a)·I_r] with J_a the first m columns, up to the sign (−1)^m,
//!   and it loses rank where det J_a = 0 even if J does not. Where det J_a vanishes
//!   identically (the first three axes of an arm meeting in a point, under a position task),
//!   J_a is the first set of m columns in lexicographic order whose minor does not, and column
//!   k of Z is the cross product of J_a's columns and the k-th of the others
//!   ([`Derivation::basis_columns`]). G = Zᵀ∇g (r constraints), J_e = [J; ∂G/∂q] square.
//! - §3's functional constraint: user relations h(q) = C as the extra rows
//!   ([`Extension::functional`]).
//!
//! All determinants come from one memoised table of minors ([`Minors`]), so n_J, Z, det JJᵀ and
//! det J_e share their sub-minors in the DAG.

use crate::expr::{ExprId, Graph};
use crate::kinematics::{Line, TaskModel};
use crate::matrix::{self, Minors};
use crate::objective::{self, Objective, ObjectiveError};

pub mod show;

/// Why a derivation could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DerivationError {
    /// The task leaves no redundancy (r = n − m ≤ 0).
    #[error("no redundancy: the robot has {dof} joints and the task has {task_dim} coordinates (r = n − m must be at least 1)")]
    NoRedundancy {
        /// n.
        dof: usize,
        /// m.
        task_dim: usize,
    },
    /// The task coordinates are not independent for this robot: J has rank below m at every
    /// configuration, so its null space has no basis of maximal minors (every one is
    /// identically zero) whatever the objective.
    #[error("the task's {task_dim} coordinates are not independent for this robot: every maximal minor of J is identically zero, so J has rank below {task_dim} at every configuration (e.g. a spatial position task on a planar arm); choose a task with independent coordinates")]
    RankDeficientTask {
        /// m.
        task_dim: usize,
    },
    /// More joints than [`MAX_JOINTS`].
    #[error("the robot has {dof} joints; kinsym derives solvers for at most {MAX_JOINTS} (the cost of det J_e grows like n·2ⁿ: 20 joints take about a minute and 3.5 GB)")]
    TooManyJoints {
        /// n.
        dof: usize,
    },
    /// The objective does not depend on the joints, so G ≡ 0 and J_e is singular everywhere.
    #[error("the objective '{}' does not depend on the joint angles: G ≡ 0 and the extended Jacobian is singular everywhere", Line(.0))]
    ConstantObjective(String),
    /// G (or one of its r components) vanishes identically although g depends on the joints:
    /// ∇g is orthogonal to the null space of J (or, for r > 1, to one of its basis vectors zₖ)
    /// everywhere, so g leaves a direction of self-motion unresolved and J_e is singular
    /// everywhere. It happens when g is a function of the task coordinates alone, or for
    /// r > 1 when g involves too few joints (sin²q3 on a 4R).
    #[error("the objective '{}' gives {which} ≡ 0: {reason}, so g leaves a direction of self-motion unresolved and the extended Jacobian is singular everywhere", Line(.objective))]
    VanishingConstraint {
        /// The objective as written.
        objective: String,
        /// `G`, or `G2` for the second of r > 1 components.
        which: String,
        /// Why, in words: `∇g is orthogonal to the null space of J at every configuration`.
        reason: String,
    },
    /// A functional constraint was given with the wrong number of relations.
    #[error("the functional constraint needs r = {expected} relations, got {found}")]
    ConstraintCount {
        /// r.
        expected: usize,
        /// How many were given.
        found: usize,
    },
    /// The objective is malformed.
    #[error(transparent)]
    Objective(#[from] ObjectiveError),
}

/// A basis of the null space of J.
#[derive(Clone, Debug)]
pub enum NullSpace {
    /// r = 1: the vector n_J (n entries).
    Vector(Vec<ExprId>),
    /// r > 1: the columns of Z (r columns of n entries).
    Basis(Vec<Vec<ExprId>>),
}

impl NullSpace {
    /// The basis as columns (one column for r = 1).
    pub fn columns(&self) -> Vec<Vec<ExprId>> {
        match self {
            NullSpace::Vector(v) => vec![v.clone()],
            NullSpace::Basis(z) => z.clone(),
        }
    }
}

/// J extended by r constraint rows, and its determinant.
#[derive(Clone, Debug)]
pub struct Extension {
    /// The r constraint functions (G for the extended Jacobian, h for a functional constraint).
    pub constraint: Vec<ExprId>,
    /// Their gradients ∂G/∂q, r rows of n entries.
    pub constraint_grad: Vec<Vec<ExprId>>,
    /// J_e = [J; ∂G/∂q], n rows of n entries.
    pub extended_jacobian: Vec<Vec<ExprId>>,
    /// det J_e.
    pub det: ExprId,
}

impl Extension {
    /// J extended by the gradients of `constraint` (one relation per redundant degree).
    fn new(graph: &mut Graph, model: &TaskModel, constraint: Vec<ExprId>) -> Extension {
        let constraint_grad: Vec<Vec<ExprId>> = constraint
            .iter()
            .map(|&c| model.joints.iter().map(|&q| crate::diff(graph, c, q)).collect())
            .collect();
        let extended_jacobian: Vec<Vec<ExprId>> =
            model.jacobian.iter().chain(&constraint_grad).cloned().collect();
        // det J_e from J's compact form, which differs from J by a factor of determinant 1 (in
        // the same row order as the derivation's table of minors, so the leading minors are
        // shared nodes).
        let compact: Vec<Vec<ExprId>> =
            model.compact_jacobian.iter().chain(&constraint_grad).cloned().collect();
        let det = matrix::det(graph, &compact);
        Extension { constraint, constraint_grad, extended_jacobian, det }
    }

    /// §3's functional constraint: the extra rows are the gradients of the relations h(q) = C.
    pub fn functional(
        graph: &mut Graph,
        model: &TaskModel,
        relations: Vec<ExprId>,
    ) -> Result<Extension, DerivationError> {
        let r = redundancy(model)?;
        if relations.len() != r {
            return Err(DerivationError::ConstraintCount { expected: r, found: relations.len() });
        }
        Ok(Extension::new(graph, model, relations))
    }
}

/// The most joints a derivation takes on. det J_e by memoised Laplace expansion has n·2ⁿ⁻¹
/// products: a planar 18R derives in 11 s and 0.8 GB, a 20R in 52 s and 3.5 GB (release build),
/// and each two more joints quadruple both, so a 24R would exhaust a 24 GB machine after
/// minutes; beyond 20 joints a derivation is refused up front instead. (Berkowitz's
/// division-free determinant is polynomial in size but loses every digit in f64 from 13 joints
/// on, so it is not a way around: kinsym evaluates det J_e from its expression.)
pub const MAX_JOINTS: usize = 20;

fn redundancy(model: &TaskModel) -> Result<usize, DerivationError> {
    let (dof, task_dim) = (model.dof(), model.task_dim());
    if dof > MAX_JOINTS {
        return Err(DerivationError::TooManyJoints { dof });
    }
    if dof <= task_dim {
        return Err(DerivationError::NoRedundancy { dof, task_dim });
    }
    Ok(dof - task_dim)
}

/// The configurations (and parameter values) at which [`vanishing_constraint`] samples G.
const ZERO_TEST_SAMPLES: usize = 4;

/// |Gₖ| relative to |∇g|·|zₖ| below which a sample counts as a zero of Gₖ: far below any
/// G that is not identically zero at a random point, far above the rounding of one that is.
const ZERO_TEST_RATIO: f64 = 1e-9;

/// The term limit of the exact confirmation: beyond it the numerical verdict stands.
const ZERO_TEST_TERMS: usize = 20_000;

/// `roots` evaluated at [`ZERO_TEST_SAMPLES`] pseudo-random configurations and parameter
/// values, angles and parameters alike in [0.3, 2.3) (away from 0 and from ±π); samples with a
/// non-finite value are left out. Deterministic, so every verdict built on it is reproducible.
fn zero_test_samples(graph: &Graph, roots: &[ExprId]) -> Vec<Vec<f64>> {
    let tape = crate::tape::Tape::new(graph, roots);
    crate::tape::Bindings::samples(graph, tape.symbols(), ZERO_TEST_SAMPLES)
        .iter()
        .map(|bindings| tape.eval(bindings))
        .filter(|v| v.iter().all(|x| x.is_finite()))
        .collect()
}

/// The m columns of J whose minor J_a the basis Z of r > 1 is built on: the first m, unless
/// their minor vanishes identically (the first three axes of an arm meeting in one point, under
/// a position task), then the first m columns in lexicographic order whose minor does not.
/// `None` if every maximal minor vanishes identically: J has rank below m everywhere.
///
/// A minor is nonzero when at one sample it exceeds [`ZERO_TEST_RATIO`] times its Hadamard
/// bound Π‖row of J's compact form on those columns‖ (evaluated numerically); the first m
/// columns are declared zero only by the exact normal form when it is small enough, and by the
/// samples otherwise.
fn basis_columns(graph: &mut Graph, minors: &mut Minors, m: usize, n: usize) -> Option<Vec<usize>> {
    // Numeric minors of J at the samples: nothing enters the graph unless the exact check runs.
    let jacobian: Vec<ExprId> = minors.rows().iter().flatten().copied().collect();
    let samples = zero_test_samples(graph, &jacobian);
    let nonzero = |cols: &[usize]| {
        samples.iter().any(|v| {
            let sub = nalgebra::DMatrix::from_fn(m, m, |i, j| v[i * n + cols[j]]);
            let bound: f64 = sub.row_iter().map(|row| row.norm()).product();
            bound.is_normal() && sub.determinant().abs() > ZERO_TEST_RATIO * bound
        })
    };
    let first: Vec<usize> = (0..m).collect();
    if samples.is_empty() || nonzero(&first) {
        return Some(first);
    }
    let d = minors.minor(graph, &first);
    let zero = graph.int(0);
    if crate::simplify::simplify_with_limit(graph, d, ZERO_TEST_TERMS).is_ok_and(|s| s != zero) {
        return Some(first);
    }
    objective::subsets(n, m).into_iter().find(|cols| nonzero(cols))
}

/// The index of a component Gₖ = ∇g·zₖ that vanishes identically, if one does.
///
/// Exact zeros are recognised structurally. Otherwise Gₖ is evaluated at a few pseudo-random
/// configurations and parameter values (deterministic, so the verdict is reproducible): a
/// nonzero analytic function vanishes on a set of measure zero, so one sample with |Gₖ| above
/// [`ZERO_TEST_RATIO`]·|∇g|·|zₖ| proves it is not identically zero. When every sample is that
/// small, the normal form decides (it is exact); when the normal form is too large to compute,
/// the samples decide.
fn vanishing_constraint(
    graph: &mut Graph,
    grad_g: &[ExprId],
    null_space: &NullSpace,
    constraint: &[ExprId],
) -> Option<usize> {
    let zero = graph.int(0);
    if let Some(k) = constraint.iter().position(|&c| c == zero) {
        return Some(k);
    }
    let columns = null_space.columns();
    let mut roots: Vec<ExprId> = constraint.to_vec();
    roots.extend(grad_g);
    roots.extend(columns.iter().flatten());
    let (r, n) = (constraint.len(), grad_g.len());
    let mut small = vec![true; r];
    // Whether a sample had |∇g|·|zₖ| large enough to compare against (not zero, not
    // subnormal): powers such as cos(q3)^4096 underflow at most configurations, and a sample
    // where everything is zero proves nothing.
    let mut informative = vec![false; r];
    let samples = zero_test_samples(graph, &roots);
    let sampled = !samples.is_empty();
    for v in samples {
        let grad_norm = v[r..r + n].iter().map(|x| x * x).sum::<f64>().sqrt();
        for (k, is_small) in small.iter_mut().enumerate() {
            let z = &v[r + n + k * n..r + n + (k + 1) * n];
            let z_norm = z.iter().map(|x| x * x).sum::<f64>().sqrt();
            let scale = grad_norm * z_norm;
            if !scale.is_normal() {
                continue;
            }
            informative[k] = true;
            if v[k].abs() > ZERO_TEST_RATIO * scale {
                *is_small = false;
            }
        }
    }
    if !sampled {
        return None;
    }
    // Without an informative sample only the exact normal form may claim a zero.
    (0..r).filter(|&k| small[k]).find(|&k| {
        match crate::simplify::simplify_with_limit(graph, constraint[k], ZERO_TEST_TERMS) {
            Ok(s) => s == zero,
            Err(_) => informative[k],
        }
    })
}

/// Every quantity of the extended-Jacobian technique for one robot, task and objective.
#[derive(Clone, Debug)]
pub struct Derivation {
    /// The robot and task.
    pub model: TaskModel,
    /// The objective as stated.
    pub objective: Objective,
    /// g(q).
    pub g: ExprId,
    /// An expression equal to g in the form a reader expects (e.g. |n_J|² as a sum of squares).
    pub g_display: ExprId,
    /// ∇g, n entries.
    pub grad_g: Vec<ExprId>,
    /// n_J (r = 1) or Z (r > 1).
    pub null_space: NullSpace,
    /// The m columns of J (0-based) that Z is built on for r > 1, the first m unless their
    /// minor vanishes identically; all n for r = 1 (n_J is the cross product of every column).
    pub basis_columns: Vec<usize>,
    /// det JJᵀ by Cauchy–Binet (Σ of squared maximal minors): zero at kinematic singularities.
    pub det_jjt: ExprId,
    /// G, ∂G/∂q, J_e and det J_e.
    pub extension: Extension,
}

impl Derivation {
    /// Derives everything for `model` and `objective`.
    pub fn new(
        graph: &mut Graph,
        model: TaskModel,
        objective: Objective,
    ) -> Result<Derivation, DerivationError> {
        let r = redundancy(&model)?;
        let (n, m) = (model.dof(), model.task_dim());
        // J's minors on the compact form: the same values, far smaller expressions.
        let mut minors = Minors::new(model.compact_jacobian.clone());
        let (g, g_display) = objective.build(graph, &model, &mut minors)?;
        let grad_g: Vec<ExprId> = model.joints.iter().map(|&q| crate::diff(graph, g, q)).collect();
        let zero = graph.int(0);
        if grad_g.iter().all(|&d| d == zero) {
            return Err(DerivationError::ConstantObjective(objective.source().to_owned()));
        }
        let (null_space, basis) = if r == 1 {
            let all: Vec<usize> = (0..n).collect();
            (NullSpace::Vector(minors.cross(graph, &all)), all)
        } else {
            let basis = basis_columns(graph, &mut minors, m, n)
                .ok_or(DerivationError::RankDeficientTask { task_dim: m })?;
            let others: Vec<usize> = (0..n).filter(|c| !basis.contains(c)).collect();
            let columns = others
                .iter()
                .map(|&other| {
                    let mut cols = basis.clone();
                    cols.push(other);
                    cols.sort_unstable();
                    let cross = minors.cross(graph, &cols);
                    let mut column = vec![zero; n];
                    for (&c, &v) in cols.iter().zip(&cross) {
                        column[c] = v;
                    }
                    column
                })
                .collect();
            (NullSpace::Basis(columns), basis)
        };
        // G = Zᵀ∇g: one constraint per null-space column (§4, generalised to r > 1).
        let constraint: Vec<ExprId> =
            null_space.columns().iter().map(|z| matrix::dot(graph, &grad_g, z)).collect();
        if null_space.columns().iter().any(|z| z.iter().all(|&x| x == zero)) {
            return Err(DerivationError::RankDeficientTask { task_dim: model.task_dim() });
        }
        if let Some(k) = vanishing_constraint(graph, &grad_g, &null_space, &constraint) {
            let (which, reason) = if r == 1 {
                let reason = "∇g is orthogonal to the null space of J at every configuration (as when g depends on the joints only through the task coordinates)";
                ("G".to_owned(), reason.to_owned())
            } else {
                let reason = format!("∇g is orthogonal to z{}, a vector of the null space of J, at every configuration (as when g depends on the joints only through the task coordinates, or on too few joints)", k + 1);
                (format!("G{}", k + 1), reason)
            };
            return Err(DerivationError::VanishingConstraint {
                objective: objective.source().to_owned(),
                which,
                reason,
            });
        }
        let det_jjt = objective::manipulability2(graph, &model, &mut minors, false);
        let extension = Extension::new(graph, &model, constraint);
        Ok(Derivation {
            model,
            objective,
            g,
            g_display,
            grad_g,
            null_space,
            basis_columns: basis,
            det_jjt,
            extension,
        })
    }

    /// det JJᵀ with each maximal minor in display form (|n_J|² as a sum of squares for r = 1),
    /// for printing. Built on demand: bringing large minors to display form costs far more than
    /// the rest of the derivation (seconds for a planar 7R), and code generation never needs it.
    pub fn det_jjt_display(&self, graph: &mut Graph) -> ExprId {
        let mut minors = Minors::new(self.model.compact_jacobian.clone());
        objective::manipulability2(graph, &self.model, &mut minors, true)
    }

    /// The degree of redundancy r.
    pub fn redundancy(&self) -> usize {
        self.model.dof() - self.model.task_dim()
    }
}
