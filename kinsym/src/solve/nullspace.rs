//! (3.3) with Liégeois' choice v = k·∇g: q̇ = J⁺ẋ + (I − J⁺J)·k∇g. The self-motion climbs g
//! (k > 0) or descends it (k < 0) while the task is tracked; it optimises g only locally and
//! with a lag proportional to the speed, and it is not repeatable (§3).

use nalgebra::{DefaultAllocator, DimMin, DimMinimum, DimSub, OVector, U1};

use super::law::{finite_qdot, task_law_accessors};
use super::linalg::SvdAlloc;
use super::pinv::{apply, project_null, SvdAt};
use super::{
    check_finite, ObjectiveFunction, SolveError, SolverAlloc, TaskFunction, VelocitySolver,
    DEFAULT_SINGULAR_RATIO,
};

/// Liégeois' gradient projection, (3.3) with v = k∇g.
#[derive(Clone, Debug)]
pub struct NullSpaceGradient<T, G> {
    task: T,
    objective: G,
    gain: f64,
    ratio: f64,
}

impl<T, G> NullSpaceGradient<T, G> {
    /// The law with gain `gain` (positive to maximise g, negative to minimise it); ∇g comes
    /// from the [`ObjectiveFunction`] (central differences for a plain closure).
    pub fn new(task: T, objective: G, gain: f64) -> Result<Self, SolveError> {
        if !gain.is_finite() {
            return Err(SolveError::InvalidParameter {
                name: "gain",
                value: gain,
                reason: "must be finite",
            });
        }
        Ok(NullSpaceGradient { task, objective, gain, ratio: DEFAULT_SINGULAR_RATIO })
    }

    /// Sets the threshold on σ_min/σ_max below which J counts as singular.
    #[must_use]
    pub fn with_singular_ratio(mut self, ratio: f64) -> Self {
        self.ratio = ratio;
        self
    }

    /// The gain k.
    pub fn gain(&self) -> f64 {
        self.gain
    }
}

impl<T, G> VelocitySolver<T::Dof, T::Task> for NullSpaceGradient<T, G>
where
    T: TaskFunction,
    G: ObjectiveFunction<T::Dof>,
    T::Task: DimMin<T::Dof>,
    DimMinimum<T::Task, T::Dof>: DimSub<U1>,
    DefaultAllocator: SolverAlloc<T::Dof, T::Task> + SvdAlloc<T::Dof, T::Task>,
{
    task_law_accessors!("null_space");

    fn qdot(
        &self,
        q: &OVector<f64, T::Dof>,
        xdot: &OVector<f64, T::Task>,
    ) -> Result<OVector<f64, T::Dof>, SolveError> {
        let at = SvdAt::new(&self.task, q, xdot)?.regular(self.ratio)?;
        let grad = self.objective.gradient(q);
        check_finite(&grad, "∇g")?;
        let particular = apply(&at.svd, xdot, |s| 1.0 / s)?;
        finite_qdot(particular + project_null(&at.svd, &(grad * self.gain))?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::testkit::{planar3r_task, regular_q, sin_sq, sin_sq_gradient, xdot};

    #[test]
    fn the_self_motion_is_the_projected_gradient() {
        let task = planar3r_task();
        let k = 0.7;
        let law = NullSpaceGradient::new(task.clone(), sin_sq, k).unwrap();
        let (q, xdot) = (regular_q(), xdot());
        let qdot = law.qdot(&q, &xdot).unwrap();
        // Independently: J⁺ = Jᵀ(JJᵀ)⁻¹, P = I − J⁺J, exact ∇g.
        let j = task.jacobian(&q).unwrap();
        let jp = j.transpose() * (j * j.transpose()).try_inverse().unwrap();
        let grad = sin_sq_gradient(&q);
        let expected = jp * xdot + (nalgebra::Matrix3::identity() - jp * j) * grad * k;
        assert!((qdot - expected).norm() < 1e-9);
        // The task is still tracked.
        assert!((j * qdot - xdot).norm() < 1e-9);
        assert!(NullSpaceGradient::new(task, sin_sq, f64::NAN).is_err());
    }
}
