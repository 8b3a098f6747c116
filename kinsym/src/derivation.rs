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
//!   and it loses rank where det J_a = 0 even if J does not. G = Zᵀ∇g (r constraints),
//!   J_e = [J; ∂G/∂q] square.
//! - §3's functional constraint: user relations h(q) = C as the extra rows
//!   ([`Extension::functional`]).
//!
//! All determinants come from one memoised table of minors ([`Minors`]), so n_J, Z, det JJᵀ and
//! det J_e share their sub-minors in the DAG.

use crate::expr::{ExprId, Graph};
use crate::kinematics::TaskModel;
use crate::matrix::{self, Minors};
use crate::objective::{self, Objective, ObjectiveError};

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
    /// The objective does not depend on the joints, so G ≡ 0 and J_e is singular everywhere.
    #[error("the objective '{0}' does not depend on the joint angles: G ≡ 0 and the extended Jacobian is singular everywhere")]
    ConstantObjective(String),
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
        // Same row order as J's table, so the leading minors are shared nodes.
        let det = matrix::det(graph, &extended_jacobian);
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

fn redundancy(model: &TaskModel) -> Result<usize, DerivationError> {
    let (dof, task_dim) = (model.dof(), model.task_dim());
    if dof <= task_dim {
        return Err(DerivationError::NoRedundancy { dof, task_dim });
    }
    Ok(dof - task_dim)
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
        let mut minors = Minors::new(model.jacobian.clone());
        let (g, g_display) = objective.build(graph, &model, &mut minors)?;
        let grad_g: Vec<ExprId> = model.joints.iter().map(|&q| crate::diff(graph, g, q)).collect();
        let zero = graph.int(0);
        if grad_g.iter().all(|&d| d == zero) {
            return Err(DerivationError::ConstantObjective(objective.source().to_owned()));
        }
        let null_space = if r == 1 {
            let all: Vec<usize> = (0..n).collect();
            NullSpace::Vector(minors.cross(graph, &all))
        } else {
            let columns = (0..r)
                .map(|k| {
                    let cols: Vec<usize> = (0..m).chain(std::iter::once(m + k)).collect();
                    let cross = minors.cross(graph, &cols);
                    let mut column = vec![zero; n];
                    for (&c, &v) in cols.iter().zip(&cross) {
                        column[c] = v;
                    }
                    column
                })
                .collect();
            NullSpace::Basis(columns)
        };
        // G = Zᵀ∇g: one constraint per null-space column (§4, generalised to r > 1).
        let constraint: Vec<ExprId> =
            null_space.columns().iter().map(|z| matrix::dot(graph, &grad_g, z)).collect();
        let det_jjt = objective::manipulability2(graph, &model, &mut minors, false);
        let extension = Extension::new(graph, &model, constraint);
        Ok(Derivation { model, objective, g, g_display, grad_g, null_space, det_jjt, extension })
    }

    /// det JJᵀ with each maximal minor in display form (|n_J|² as a sum of squares for r = 1),
    /// for printing. Built on demand: bringing large minors to display form costs far more than
    /// the rest of the derivation (seconds for a planar 7R), and code generation never needs it.
    pub fn det_jjt_display(&self, graph: &mut Graph) -> ExprId {
        let mut minors = Minors::new(self.model.jacobian.clone());
        objective::manipulability2(graph, &self.model, &mut minors, true)
    }

    /// The degree of redundancy r.
    pub fn redundancy(&self) -> usize {
        self.model.dof() - self.model.task_dim()
    }
}
