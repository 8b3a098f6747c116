//! (3.2): the Moore–Penrose law q̇ = J⁺ẋ, via nalgebra's SVD J = U Σ Vᵀ, so that
//! q̇ = V Σ⁻¹ Uᵀ ẋ and the smallest singular value, which names a kinematic singularity, comes
//! for free. The SVD helpers here are shared with the null-space and damped laws.

use nalgebra::{DefaultAllocator, Dim, DimMin, DimMinimum, DimSub, OMatrix, OVector, SVD, U1};

use super::law::{finite_qdot, task_law_accessors, Shape};
use super::linalg::SvdAlloc;
use super::singularity::kinematic_measure_of;
use super::{
    check_finite, SolveError, SolverAlloc, TaskFunction, VelocitySolver, DEFAULT_SINGULAR_RATIO,
};

/// The SVD of J, with U and Vᵀ.
pub(crate) fn svd_of<N: Dim, M: DimMin<N>>(
    j: OMatrix<f64, M, N>,
) -> Result<SVD<f64, M, N>, SolveError>
where
    DimMinimum<M, N>: DimSub<U1>,
    DefaultAllocator: SolverAlloc<N, M> + SvdAlloc<N, M>,
{
    check_finite(&j, "J")?;
    // max_niter = 0: iterate until convergence, which the algorithm guarantees for finite input.
    SVD::try_new(j, true, true, f64::EPSILON, 0)
        .ok_or(SolveError::NonFinite("the SVD of J did not converge"))
}

/// (σ_min, σ_max) of a decomposition.
pub(crate) fn sigma_range<N: Dim, M: DimMin<N>>(svd: &SVD<f64, M, N>) -> (f64, f64)
where
    DimMinimum<M, N>: DimSub<U1>,
    DefaultAllocator: SolverAlloc<N, M> + SvdAlloc<N, M>,
{
    let s = &svd.singular_values;
    (s.iter().copied().fold(f64::INFINITY, f64::min), s.iter().copied().fold(0.0, f64::max))
}

/// V·diag(w(σᵢ))·Uᵀ·x: J⁺x for w(σ) = 1/σ, the damped inverse for w(σ) = σ/(σ² + λ²).
pub(crate) fn apply<N: Dim, M: DimMin<N>>(
    svd: &SVD<f64, M, N>,
    x: &OVector<f64, M>,
    weight: impl Fn(f64) -> f64,
) -> Result<OVector<f64, N>, SolveError>
where
    DimMinimum<M, N>: DimSub<U1>,
    DefaultAllocator: SolverAlloc<N, M> + SvdAlloc<N, M>,
{
    let missing = || SolveError::Dimension("the SVD of J lacks its singular vectors".into());
    let u = svd.u.as_ref().ok_or_else(missing)?;
    let v_t = svd.v_t.as_ref().ok_or_else(missing)?;
    let mut y = u.tr_mul(x);
    for (yi, &s) in y.iter_mut().zip(svd.singular_values.iter()) {
        *yi *= weight(s);
    }
    Ok(v_t.tr_mul(&y))
}

/// The projection (I − J⁺J)·v onto the null space of J: v − V_r V_rᵀ v over the right
/// singular vectors of the nonzero singular values (all of them away from singularities).
pub(crate) fn project_null<N: Dim, M: DimMin<N>>(
    svd: &SVD<f64, M, N>,
    v: &OVector<f64, N>,
) -> Result<OVector<f64, N>, SolveError>
where
    DimMinimum<M, N>: DimSub<U1>,
    DefaultAllocator: SolverAlloc<N, M> + SvdAlloc<N, M>,
{
    let v_t = svd.v_t.as_ref().ok_or_else(|| SolveError::Dimension("the SVD lacks Vᵀ".into()))?;
    let coefficients = v_t * v;
    Ok(v - v_t.tr_mul(&coefficients))
}

/// The SVD of J at q with its singular range: the step every SVD law starts with.
pub(crate) struct SvdAt<N: Dim, M: DimMin<N>>
where
    DimMinimum<M, N>: DimSub<U1>,
    DefaultAllocator: SolverAlloc<N, M> + SvdAlloc<N, M>,
{
    /// J = U Σ Vᵀ.
    pub(crate) svd: SVD<f64, M, N>,
    /// The smallest singular value of J.
    pub(crate) sigma_min: f64,
    /// The largest singular value of J.
    pub(crate) sigma_max: f64,
}

impl<N: Dim, M: DimMin<N>> SvdAt<N, M>
where
    DimMinimum<M, N>: DimSub<U1>,
    DefaultAllocator: SolverAlloc<N, M> + SvdAlloc<N, M>,
{
    /// Checks q and ẋ (sizes, finiteness) and decomposes J(q).
    pub(crate) fn new<T>(
        task: &T,
        q: &OVector<f64, N>,
        xdot: &OVector<f64, M>,
    ) -> Result<Self, SolveError>
    where
        T: TaskFunction<Dof = N, Task = M>,
    {
        Shape::of(task).check_inputs(q, xdot)?;
        let svd = svd_of(task.jacobian(q)?)?;
        let (sigma_min, sigma_max) = sigma_range(&svd);
        Ok(SvdAt { svd, sigma_min, sigma_max })
    }

    /// [`SolveError::Kinematic`] when μ_K < ratio (`singularity::kinematic_measure`; J = 0
    /// included).
    pub(crate) fn regular(self, ratio: f64) -> Result<Self, SolveError> {
        let measure = kinematic_measure_of(self.svd.singular_values.as_slice());
        if self.sigma_max == 0.0 || measure < ratio {
            return Err(SolveError::Kinematic { measure, threshold: ratio });
        }
        Ok(self)
    }
}

/// (3.2): q̇ = J⁺ẋ, the minimum-norm joint velocity. Not repeatable: a closed task path does
/// not in general give a closed joint path (Klein and Huang 1983, quoted in §3).
///
/// Fails with [`SolveError::Kinematic`] when σ_min(J) ≤ ratio·σ_max(J).
#[derive(Clone, Debug)]
pub struct PseudoInverse<T> {
    task: T,
    ratio: f64,
}

impl<T> PseudoInverse<T> {
    /// The law for a task, with the default singularity threshold.
    pub fn new(task: T) -> Self {
        PseudoInverse { task, ratio: DEFAULT_SINGULAR_RATIO }
    }

    /// Sets the threshold on σ_min/σ_max below which J counts as singular.
    #[must_use]
    pub fn with_singular_ratio(mut self, ratio: f64) -> Self {
        self.ratio = ratio;
        self
    }

    /// The task function.
    pub fn task(&self) -> &T {
        &self.task
    }
}

impl<T> VelocitySolver<T::Dof, T::Task> for PseudoInverse<T>
where
    T: TaskFunction,
    T::Task: DimMin<T::Dof>,
    DimMinimum<T::Task, T::Dof>: DimSub<U1>,
    DefaultAllocator: SolverAlloc<T::Dof, T::Task> + SvdAlloc<T::Dof, T::Task>,
{
    task_law_accessors!("pseudoinverse");

    fn qdot(
        &self,
        q: &OVector<f64, T::Dof>,
        xdot: &OVector<f64, T::Task>,
    ) -> Result<OVector<f64, T::Dof>, SolveError> {
        let at = SvdAt::new(&self.task, q, xdot)?.regular(self.ratio)?;
        finite_qdot(apply(&at.svd, xdot, |s| 1.0 / s)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::testkit::{planar3r_task, regular_q, xdot};
    use nalgebra::{Vector2, Vector3};

    #[test]
    fn pseudo_inverse_is_jt_jjt_inverse() {
        let task = planar3r_task();
        let law = PseudoInverse::new(task.clone());
        let (q, xdot) = (regular_q(), xdot());
        let qdot = law.qdot(&q, &xdot).unwrap();
        // Independently: Jᵀ(JJᵀ)⁻¹ẋ with nalgebra's inverse.
        let j = task.jacobian(&q).unwrap();
        let expected = j.transpose() * (j * j.transpose()).try_inverse().unwrap() * xdot;
        assert!((qdot - expected).norm() < 1e-12);
    }

    #[test]
    fn singular_and_bad_inputs_are_errors() {
        let law = PseudoInverse::new(planar3r_task());
        // Stretched out: q2 = q3 = 0 is a kinematic singularity.
        let err = law.qdot(&Vector3::new(0.2, 0.0, 0.0), &Vector2::new(0.1, 0.0)).unwrap_err();
        assert!(matches!(err, SolveError::Kinematic { measure, .. } if measure < 1e-9));
        let err = law.qdot(&Vector3::new(0.2, 1.0, 1.0), &Vector2::new(f64::NAN, 0.0));
        assert_eq!(err, Err(SolveError::NonFinite("ẋ")));
        let err = law.qdot(&Vector3::new(0.2, 1.0, f64::INFINITY), &Vector2::new(0.0, 0.0));
        assert_eq!(err, Err(SolveError::NonFinite("q")));
    }
}
