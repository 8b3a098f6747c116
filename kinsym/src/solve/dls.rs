//! Damped least squares: q̇ = Jᵀ(JJᵀ + λ²I)⁻¹ẋ = Σ σᵢ/(σᵢ² + λ²)·vᵢ uᵢᵀẋ over the SVD of J.
//! It trades tracking accuracy for bounded velocities near singularities: since
//! σ/(σ² + λ²) ≤ 1/(2λ), ‖q̇‖ ≤ ‖ẋ‖/(2λ) everywhere, singular or not. The adaptive variant
//! (Nakamura and Hanafusa 1986; Chiaverini's form) damps only near a singularity:
//! λ² = λ_max²·(1 − (σ_min/ε)²) when σ_min < ε, and 0 (the pseudoinverse) otherwise.

use nalgebra::{DefaultAllocator, DimMin, DimMinimum, DimSub, OVector, U1};

use super::law::{finite_qdot, task_law_accessors};
use super::linalg::SvdAlloc;
use super::pinv::{apply, SvdAt};
use super::{SolveError, SolverAlloc, TaskFunction, VelocitySolver, DEFAULT_SINGULAR_RATIO};

/// How much damping to apply.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Damping {
    /// A constant λ.
    Constant(f64),
    /// λ² = λ_max²(1 − (σ_min/ε)²) below σ_min = ε, zero above.
    Adaptive {
        /// The damping at a singularity.
        lambda_max: f64,
        /// The smallest singular value at which damping starts.
        epsilon: f64,
    },
}

/// Damped least squares, with constant or adaptive damping.
#[derive(Clone, Debug)]
pub struct DampedLeastSquares<T> {
    task: T,
    damping: Damping,
}

fn check_positive(name: &'static str, value: f64, allow_zero: bool) -> Result<(), SolveError> {
    let ok = value.is_finite() && (value > 0.0 || (allow_zero && value == 0.0));
    if ok {
        Ok(())
    } else {
        let reason = if allow_zero { "must be finite and ≥ 0" } else { "must be finite and > 0" };
        Err(SolveError::InvalidParameter { name, value, reason })
    }
}

impl<T> DampedLeastSquares<T> {
    /// Constant damping λ ≥ 0 (λ = 0 is the pseudoinverse, singular where it is).
    pub fn new(task: T, lambda: f64) -> Result<Self, SolveError> {
        check_positive("lambda", lambda, true)?;
        Ok(DampedLeastSquares { task, damping: Damping::Constant(lambda) })
    }

    /// Adaptive damping: λ_max > 0 at a singularity, none while σ_min ≥ ε > 0.
    pub fn adaptive(task: T, lambda_max: f64, epsilon: f64) -> Result<Self, SolveError> {
        check_positive("lambda_max", lambda_max, false)?;
        check_positive("epsilon", epsilon, false)?;
        Ok(DampedLeastSquares { task, damping: Damping::Adaptive { lambda_max, epsilon } })
    }

    /// The damping rule.
    pub fn damping(&self) -> Damping {
        self.damping
    }

    /// λ² for a smallest singular value σ_min.
    pub fn lambda_squared(&self, sigma_min: f64) -> f64 {
        match self.damping {
            Damping::Constant(l) => l * l,
            Damping::Adaptive { lambda_max, epsilon } if sigma_min < epsilon => {
                lambda_max * lambda_max * (1.0 - (sigma_min / epsilon).powi(2))
            }
            Damping::Adaptive { .. } => 0.0,
        }
    }
}

impl<T> VelocitySolver<T::Dof, T::Task> for DampedLeastSquares<T>
where
    T: TaskFunction,
    T::Task: DimMin<T::Dof>,
    DimMinimum<T::Task, T::Dof>: DimSub<U1>,
    DefaultAllocator: SolverAlloc<T::Dof, T::Task> + SvdAlloc<T::Dof, T::Task>,
{
    task_law_accessors!("dls");

    fn qdot(
        &self,
        q: &OVector<f64, T::Dof>,
        xdot: &OVector<f64, T::Task>,
    ) -> Result<OVector<f64, T::Dof>, SolveError> {
        let mut at = SvdAt::new(&self.task, q, xdot)?;
        let lambda2 = self.lambda_squared(at.sigma_min);
        if lambda2 == 0.0 {
            // Undamped here: the pseudoinverse, singular where it is.
            at = at.regular(DEFAULT_SINGULAR_RATIO)?;
        }
        finite_qdot(apply(&at.svd, xdot, |s| s / (s * s + lambda2))?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::testkit::{planar3r_task, regular_q, xdot};
    use crate::solve::TaskFunction;
    use nalgebra::{Vector2, Vector3};

    #[test]
    fn damped_inverse_matches_the_normal_equations() {
        let task = planar3r_task();
        let lambda = 0.3;
        let law = DampedLeastSquares::new(task.clone(), lambda).unwrap();
        let (q, xdot) = (regular_q(), xdot());
        let j = task.jacobian(&q).unwrap();
        let expected = j.transpose()
            * (j * j.transpose() + nalgebra::Matrix2::identity() * lambda * lambda)
                .try_inverse()
                .unwrap()
            * xdot;
        assert!((law.qdot(&q, &xdot).unwrap() - expected).norm() < 1e-12);
    }

    #[test]
    fn bounded_at_a_singularity() {
        let task = planar3r_task();
        let singular = Vector3::new(0.2, 0.0, 0.0);
        let xdot = Vector2::new(0.0, 1.0);
        for law in [
            DampedLeastSquares::new(task.clone(), 0.1).unwrap(),
            DampedLeastSquares::adaptive(task.clone(), 0.1, 0.05).unwrap(),
        ] {
            let qdot = law.qdot(&singular, &xdot).unwrap();
            assert!(qdot.norm() <= xdot.norm() / (2.0 * 0.1) + 1e-12);
        }
        // Far from singularities the adaptive law is the pseudoinverse.
        let q = Vector3::new(0.3, 1.0, 1.0);
        let adaptive = DampedLeastSquares::adaptive(task.clone(), 0.1, 0.05).unwrap();
        let plain = crate::solve::PseudoInverse::new(task.clone());
        assert!(
            (adaptive.qdot(&q, &xdot).unwrap() - plain.qdot(&q, &xdot).unwrap()).norm() < 1e-14
        );
        assert!(DampedLeastSquares::new(task.clone(), -1.0).is_err());
        assert!(DampedLeastSquares::adaptive(task, 0.1, 0.0).is_err());
    }
}
