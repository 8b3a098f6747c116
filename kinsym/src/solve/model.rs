//! The numeric view of a robot, task and objective that the trajectory engine needs besides
//! a law: the task point f(q) for tracking errors and drift correction, and J, G, ∂G/∂q and
//! det J_e for the metrics (min σ(J), min |det J_e|, max |G|) and for the Newton iteration of
//! [`crate::trajectory::initial_configuration`].
//!
//! Implemented by [`super::SymbolicModel`] (the derivation through an
//! [`crate::evaluator::Evaluator`]) and by [`super::ExtendedJacobianNumeric`] (finite
//! differences of closures). It works on `Dyn` vectors: it is the engine's interface, not a
//! hot path.

use nalgebra::{DMatrix, DVector};

use super::linalg;
use super::{SolveError, TaskKind, TaskPoint};

/// J, G, ∂G/∂q and det J_e at one configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// J, m×n.
    pub jacobian: DMatrix<f64>,
    /// G (r values).
    pub constraint: DVector<f64>,
    /// ∂G/∂q, r×n.
    pub constraint_grad: DMatrix<f64>,
    /// det J_e.
    pub det_je: f64,
}

impl Linearization {
    /// J_e = [J; ∂G/∂q], n×n.
    pub fn extended_jacobian(&self) -> DMatrix<f64> {
        let (m, n) = self.jacobian.shape();
        let r = self.constraint_grad.nrows();
        let mut je = DMatrix::zeros(m + r, n);
        je.rows_mut(0, m).copy_from(&self.jacobian);
        je.rows_mut(m, r).copy_from(&self.constraint_grad);
        je
    }

    /// σ_min(J).
    pub fn sigma_min(&self) -> f64 {
        linalg::sigma_min(&self.jacobian)
    }

    /// The Hadamard ratio of J_e (see [`super::hadamard_ratio`]).
    pub fn hadamard_ratio(&self) -> f64 {
        linalg::hadamard_ratio(self.det_je, &self.extended_jacobian())
    }

    /// max |Gₖ|.
    pub fn constraint_max(&self) -> f64 {
        self.constraint.iter().fold(0.0, |a, g| a.max(g.abs()))
    }
}

/// f, J, G, ∂G/∂q at a configuration.
pub trait Model {
    /// The number of joints n.
    fn dof(&self) -> usize;

    /// The task dimension m.
    fn task_dim(&self) -> usize;

    /// The kind of the task's values.
    fn kind(&self) -> TaskKind;

    /// f(q).
    fn point(&self, q: &DVector<f64>) -> Result<TaskPoint, SolveError>;

    /// J, G, ∂G/∂q and det J_e at q.
    fn linearize(&self, q: &DVector<f64>) -> Result<Linearization, SolveError>;
}
