//! Velocity laws: q, ẋ → q̇, behind one trait shared by the numeric baselines, the
//! derivation-backed solvers and the generated code.
//!
//! [`VelocitySolver`] is generic over nalgebra dimensions, so a generated solver implements it
//! on static vectors (`VelocitySolver<U3, U2>`, no allocation) while the CLI and the trajectory
//! engine work on `Dyn` (the defaults). [`Dynamic`] adapts a static solver to `Dyn`.
//!
//! The laws of the paper, each in its own file:
//! - [`PseudoInverse`] (3.2), via nalgebra's SVD;
//! - [`NullSpaceGradient`] (3.3), Liégeois' q̇ = J⁺ẋ + k(I − J⁺J)∇g;
//! - [`DampedLeastSquares`], q̇ = Jᵀ(JJᵀ + λ²I)⁻¹ẋ with a fixed or adaptive λ;
//! - [`FunctionalConstraint`] (§3), J extended by the gradients of relations h(q) = C;
//! - [`ExtendedJacobianNumeric`] (4.3) with J and ∂G/∂q by finite differences of closures for f
//!   and g: the baseline the generated solvers are benchmarked against;
//! - [`ExtendedJacobian`] (4.3) and [`GeneralizedInverse`] (5.2)–(5.3) on the symbolic
//!   derivation, through an [`crate::evaluator::Evaluator`].
//!
//! None of the numeric laws touches the symbolic engine at run time: they see the robot only
//! through a [`TaskFunction`] (forward kinematics as a closure, or a [`TapeKinematics`]
//! compiled once from the task model) and the objective through an [`ObjectiveFunction`].
//! [`Laws`] builds any of them by name ([`Law`]) from one derivation, for `kinsym simulate`.
//! A [`Model`] is the numeric view of a robot, task and objective (f, J, G, ∂G/∂q, det J_e at a
//! configuration) that the trajectory engine uses for its metrics and for
//! [`crate::trajectory::initial_configuration`].
//!
//! Errors: every law returns [`SolveError`] rather than a non-finite velocity, naming the
//! singularity (kinematic: σ_min(J); algorithmic: det J_e) and its value.

#[cfg(feature = "symbolic")]
mod catalog;
mod dense;
mod dls;
mod extended;
mod functional;
mod law;
pub(crate) mod linalg;
mod model;
mod nullspace;
mod pinv;
pub mod singularity;
#[cfg(feature = "symbolic")]
mod symbolic;
#[cfg(feature = "symbolic")]
mod tape;
mod task;

use nalgebra::allocator::Allocator;
use nalgebra::{DVector, DefaultAllocator, Dim, Dyn, OVector, U1};

#[cfg(feature = "symbolic")]
pub use catalog::{BoxedLaw, Law, LawSettings, Laws};
pub use dense::{extended_jacobian_qdot, generalized_inverse_qdot, pseudo_inverse};
pub use dls::{DampedLeastSquares, Damping};
pub use extended::{ExtendedJacobianNumeric, Stencil};
pub use functional::{FnRelation, FunctionalConstraint, LinearRelation, Relation};
#[cfg(feature = "symbolic")]
pub(crate) use linalg::null_basis;
pub use linalg::{hadamard_ratio, is_singular, sigma_min, SvdAlloc};
pub use model::{Linearization, Model};
pub use nullspace::NullSpaceGradient;
pub use pinv::PseudoInverse;
#[cfg(feature = "symbolic")]
pub use symbolic::{ExtendedJacobian, GeneralizedInverse, SymbolicModel};
#[cfg(feature = "symbolic")]
pub use tape::{TapeFunction, TapeKinematics};
pub use task::{
    rotation_vector, ObjectiveFunction, PoseTask, TaskFunction, TaskKind, TaskPoint, VectorTask,
    WithGradient,
};

/// The default threshold below which a matrix counts as singular for the interpreted laws, on
/// the scale-free measures of [`singularity`]: J_e is singular when μ_E < ratio
/// ([`is_singular`]; Hadamard's ratio |det J_e| / Π‖row‖ only shortcuts the regular case), and
/// J when μ_K < √ratio. 1e-10 means the configuration is within about 1e-10 rad of the singular
/// set, where q̇ ≈ 1e10·ẋ is meaningless anyway.
pub const DEFAULT_SINGULAR_RATIO: f64 = 1e-10;

/// Why a velocity could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SolveError {
    /// J is (nearly) rank deficient: a kinematic singularity. Move the task, not the
    /// objective. The measure is μ_K of [`singularity`] (0 when J has lost rank).
    #[error(
        "kinematic singularity: J has nearly lost rank: μ_K = {measure:e} below {threshold:e}"
    )]
    Kinematic {
        /// μ_K = √m / (‖J‖_F ‖J⁺‖_F) at the configuration.
        measure: f64,
        /// The smallest μ_K the solver accepts.
        threshold: f64,
    },
    /// J has full rank but J_e is (nearly) singular: an algorithmic singularity (Prop. 4.2),
    /// where ∂G/∂q falls into J's row space. The measure is μ_E of [`singularity`].
    #[error("algorithmic singularity: J is regular but J_e is not: μ_E = {measure:e} below {threshold:e}, det J_e = {det:e}")]
    Algorithmic {
        /// The determinant of J_e.
        det: f64,
        /// μ_E = 1/‖Ĵ_e⁻¹‖_F (J_e with unit rows) at the configuration.
        measure: f64,
        /// The smallest μ_E the solver accepts.
        threshold: f64,
    },
    /// An input (q, ẋ or a matrix entry) is NaN or infinite.
    #[error("non-finite input: {0}")]
    NonFinite(&'static str),
    /// The result (q̇) is NaN or infinite although the inputs are finite and the matrices
    /// regular: an overflow, from huge inputs, lengths or gains.
    #[error("non-finite result: {0} overflowed")]
    NonFiniteResult(&'static str),
    /// Matrix sizes do not match.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// The relations of a functional constraint are malformed.
    #[error("functional constraint: {0}")]
    Relation(String),
    /// A parameter of a law (a gain, a damping, a step) is out of range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
}

/// The allocator bounds every solver needs for n joints and m task coordinates, in one name.
///
/// `DefaultAllocator` implements it for every pair of dimensions nalgebra can allocate
/// (static `Const<k>` and `Dyn`); a generic caller writes
/// `where DefaultAllocator: SolverAlloc<N, M>` instead of six `Allocator` bounds.
pub trait SolverAlloc<N: Dim, M: Dim>:
    Allocator<N> + Allocator<M> + Allocator<M, N> + Allocator<N, M> + Allocator<N, N> + Allocator<M, M>
{
}

impl<N: Dim, M: Dim, A> SolverAlloc<N, M> for A where
    A: Allocator<N>
        + Allocator<M>
        + Allocator<M, N>
        + Allocator<N, M>
        + Allocator<N, N>
        + Allocator<M, M>
{
}

/// A velocity law: the joint velocity q̇ that moves the task at ẋ from configuration q.
///
/// `N` and `M` are the nalgebra dimensions of the joint and task vectors: `Const<n>` for a
/// solver specialised to one robot (generated code), `Dyn` (the default) for one chosen at run
/// time. Implementations return an error, never a NaN: a singular matrix is
/// [`SolveError::Kinematic`] or [`SolveError::Algorithmic`] with the offending value.
///
/// # Example
/// ```
/// use kinsym::solve::{PseudoInverse, VectorTask, VelocitySolver};
/// use nalgebra::{Vector2, Vector3, U2, U3};
/// // The paper's planar 3R with unit links, wrist point task.
/// let f = |q: &Vector3<f64>| {
///     let (a, b, c) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
///     Vector2::new(a.cos() + b.cos() + c.cos(), a.sin() + b.sin() + c.sin())
/// };
/// let law = PseudoInverse::new(VectorTask::new(U3, U2, f));
/// let qdot = law.qdot(&Vector3::new(0.3, 0.7, -0.4), &Vector2::new(0.1, -0.2)).unwrap();
/// assert!(qdot.iter().all(|v| v.is_finite()));
/// ```
pub trait VelocitySolver<N: Dim = Dyn, M: Dim = Dyn>
where
    DefaultAllocator: Allocator<N> + Allocator<M>,
{
    /// The law's name as `kinsym simulate --law` spells it (`pseudoinverse`, `dls`, …).
    fn name(&self) -> &str;

    /// The number of joints n.
    fn dof(&self) -> usize;

    /// The task dimension m.
    fn task_dim(&self) -> usize;

    /// q̇ at configuration `q` for task velocity `xdot`.
    fn qdot(
        &self,
        q: &OVector<f64, N>,
        xdot: &OVector<f64, M>,
    ) -> Result<OVector<f64, N>, SolveError>;

    /// The law as a solver with constraint rows (extended Jacobian, functional constraint), so
    /// that drift correction can act on them; `None` for the generalised-inverse laws.
    fn constrained(&self) -> Option<&dyn ConstrainedSolver<N, M>> {
        None
    }
}

/// A law that extends J by r constraint rows ∂h/∂q (h = G for the extended Jacobian, the
/// relations for a functional constraint) and solves J_e q̇ = [ẋ; b] with b = 0.
pub trait ConstrainedSolver<N: Dim = Dyn, M: Dim = Dyn>: VelocitySolver<N, M>
where
    DefaultAllocator: Allocator<N> + Allocator<M>,
{
    /// The number r of constraint rows.
    fn rows(&self) -> usize;

    /// The constraint functions h(q) (r values): G for the extended Jacobian.
    fn residual(&self, q: &OVector<f64, N>) -> Result<Vec<f64>, SolveError>;

    /// The value the constraint is held at: zeros for the extended Jacobian (G = 0); `None`
    /// when it is whatever h is at the start (a functional constraint without an explicit C).
    fn target(&self) -> Option<Vec<f64>>;

    /// q̇ with J q̇ = ẋ and ∂h/∂q q̇ = `rows_rhs` (r values); drift correction passes −K·(h − C).
    fn qdot_with_rows(
        &self,
        q: &OVector<f64, N>,
        xdot: &OVector<f64, M>,
        rows_rhs: &[f64],
    ) -> Result<OVector<f64, N>, SolveError>;

    /// det J_e of the law's own extended matrix [J; ∂h/∂q] (continuous in q, so that a change
    /// of sign between two points of a trajectory reveals a singularity crossed between them)
    /// and its Hadamard ratio (how close to singular it is, whatever the units of the rows).
    fn regularity(&self, q: &OVector<f64, N>) -> Result<Regularity, SolveError>;
}

/// A type `#[derive(kinsym_derive::Solver)]` generated a solver for: the trait names that
/// solver's type, which lives in a module the derive keeps out of sight.
///
/// Write the type as [`SolverOf<Planar3r>`](SolverOf) (or `<Planar3r as Derived>::Solver`);
/// `Planar3r::solver()` returns one. It is the generated `Solver` of `kinsym emit`: a public
/// `min_kinematic` and `min_extended` (the thresholds of [`singularity`]'s measures),
/// `solve(&q, &xdot)` on arrays, and [`VelocitySolver`] on static nalgebra
/// vectors (`VelocitySolver<Const<n>, Const<m>>`).
///
/// A controller holds one as `law: kinsym::SolverOf<Planar3r>` (kinsym-derive's documentation
/// has the example, compiled).
pub trait Derived {
    /// The generated solver; `Default` accepts μ_K and μ_E down to 1e-8.
    type Solver: Clone + Copy + std::fmt::Debug + Default + PartialEq;
}

/// The solver type `#[derive(kinsym_derive::Solver)]` generated for `T` (see [`Derived`]).
pub type SolverOf<T> = <T as Derived>::Solver;

/// How far a law's extended matrix J_e is from singular at one configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Regularity {
    /// det J_e.
    pub det: f64,
    /// |det J_e| / Π‖row‖, in [0, 1] (see [`hadamard_ratio`]).
    pub ratio: f64,
}

/// Checks that every entry (of a matrix, a vector or a slice) is finite.
pub(crate) fn check_finite<'a>(
    values: impl IntoIterator<Item = &'a f64>,
    what: &'static str,
) -> Result<(), SolveError> {
    if values.into_iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(SolveError::NonFinite(what))
    }
}

/// Checks a runtime length against a solver's dimension.
pub(crate) fn check_len(what: &str, found: usize, expected: usize) -> Result<(), SolveError> {
    if found == expected {
        Ok(())
    } else {
        Err(SolveError::Dimension(format!("{what} has {found} entries, expected {expected}")))
    }
}

/// Copies a slice into a vector of dimension `D`, checking that the lengths agree.
pub(crate) fn to_dim<D: Dim>(
    values: &[f64],
    dim: D,
    what: &str,
) -> Result<OVector<f64, D>, SolveError>
where
    DefaultAllocator: Allocator<D>,
{
    check_len(what, values.len(), dim.value())?;
    Ok(OVector::<f64, D>::from_iterator_generic(dim, U1, values.iter().copied()))
}

/// A solver on static dimensions seen as one on `Dyn` vectors, for the trajectory engine and
/// the CLI: lengths are checked, then the vectors are copied (two small copies per call).
#[derive(Clone, Debug)]
pub struct Dynamic<S, N: Dim, M: Dim> {
    inner: S,
    n: N,
    m: M,
}

impl<S, N: Dim, M: Dim> Dynamic<S, N, M>
where
    S: VelocitySolver<N, M>,
    DefaultAllocator: Allocator<N> + Allocator<M>,
{
    /// Wraps `inner`, whose dimensions are `n` and `m` (`U3`, `U2`, … or `Dyn(k)`); fails when
    /// they disagree with the solver's own `dof` and `task_dim`.
    pub fn new(inner: S, n: N, m: M) -> Result<Self, SolveError> {
        check_len("the joint dimension", n.value(), inner.dof())?;
        check_len("the task dimension", m.value(), inner.task_dim())?;
        Ok(Dynamic { inner, n, m })
    }

    /// The wrapped solver.
    pub fn inner(&self) -> &S {
        &self.inner
    }

    #[allow(clippy::type_complexity, reason = "a pair of vectors, named by their dimensions")]
    fn convert(
        &self,
        q: &DVector<f64>,
        xdot: &DVector<f64>,
    ) -> Result<(OVector<f64, N>, OVector<f64, M>), SolveError> {
        Ok((to_dim(q.as_slice(), self.n, "q")?, to_dim(xdot.as_slice(), self.m, "ẋ")?))
    }
}

impl<S, N: Dim, M: Dim> VelocitySolver for Dynamic<S, N, M>
where
    S: VelocitySolver<N, M>,
    DefaultAllocator: Allocator<N> + Allocator<M>,
{
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn dof(&self) -> usize {
        self.inner.dof()
    }

    fn task_dim(&self) -> usize {
        self.inner.task_dim()
    }

    fn qdot(&self, q: &DVector<f64>, xdot: &DVector<f64>) -> Result<DVector<f64>, SolveError> {
        let (q, xdot) = self.convert(q, xdot)?;
        let v = self.inner.qdot(&q, &xdot)?;
        Ok(DVector::from_column_slice(v.as_slice()))
    }

    fn constrained(&self) -> Option<&dyn ConstrainedSolver> {
        self.inner.constrained().map(|_| self as &dyn ConstrainedSolver)
    }
}

impl<S, N: Dim, M: Dim> ConstrainedSolver for Dynamic<S, N, M>
where
    S: VelocitySolver<N, M>,
    DefaultAllocator: Allocator<N> + Allocator<M>,
{
    fn rows(&self) -> usize {
        self.inner.constrained().map_or(0, |c| c.rows())
    }

    fn residual(&self, q: &DVector<f64>) -> Result<Vec<f64>, SolveError> {
        let q = to_dim(q.as_slice(), self.n, "q")?;
        match self.inner.constrained() {
            Some(c) => c.residual(&q),
            None => Ok(Vec::new()),
        }
    }

    fn target(&self) -> Option<Vec<f64>> {
        self.inner.constrained().and_then(|c| c.target())
    }

    fn qdot_with_rows(
        &self,
        q: &DVector<f64>,
        xdot: &DVector<f64>,
        rows_rhs: &[f64],
    ) -> Result<DVector<f64>, SolveError> {
        let (q, xdot) = self.convert(q, xdot)?;
        let v = match self.inner.constrained() {
            Some(c) => c.qdot_with_rows(&q, &xdot, rows_rhs)?,
            None => self.inner.qdot(&q, &xdot)?,
        };
        Ok(DVector::from_column_slice(v.as_slice()))
    }

    fn regularity(&self, q: &DVector<f64>) -> Result<Regularity, SolveError> {
        let q = to_dim(q.as_slice(), self.n, "q")?;
        match self.inner.constrained() {
            Some(c) => c.regularity(&q),
            None => Err(SolveError::Dimension(format!(
                "the law {} has no constraint rows",
                self.name()
            ))),
        }
    }
}

#[cfg(test)]
pub(crate) mod testkit;

#[cfg(test)]
mod tests {
    use super::testkit::{planar3r, planar3r_task, regular_q, sin_sq, xdot};
    use super::*;
    use nalgebra::{Vector3, U2, U3};

    #[test]
    fn dynamic_adapts_a_static_solver() {
        let task = planar3r_task();
        let law = PseudoInverse::new(task.clone());
        let (q, xdot) = (regular_q(), xdot());
        let expected = law.qdot(&q, &xdot).unwrap();
        let dynamic = Dynamic::new(law.clone(), U3, U2).unwrap();
        let v = dynamic
            .qdot(&DVector::from_column_slice(q.as_slice()), &DVector::from_vec(vec![0.1, -0.2]))
            .unwrap();
        assert_eq!(v.as_slice(), expected.as_slice());
        assert!(dynamic.constrained().is_none());
        let short = DVector::from_vec(vec![0.3, 0.7]);
        assert!(matches!(
            dynamic.qdot(&short, &DVector::from_vec(vec![0.1, -0.2])),
            Err(SolveError::Dimension(_))
        ));
        // Static dimensions are checked by the types; dynamic ones at construction.
        let f = |q: &DVector<f64>| {
            DVector::from_column_slice(planar3r(&Vector3::new(q[0], q[1], q[2])).as_slice())
        };
        let dyn_law = PseudoInverse::new(VectorTask::new(Dyn(3), Dyn(2), f));
        assert!(Dynamic::new(dyn_law, Dyn(3), Dyn(3)).is_err());
        let _ = law;
        // A law with constraint rows keeps them through the adaptor.
        let ej = ExtendedJacobianNumeric::new(task, sin_sq).unwrap();
        let direct = ej.regularity(&q).unwrap();
        let dynamic = Dynamic::new(ej, U3, U2).unwrap();
        let c = dynamic.constrained().unwrap();
        let qd = DVector::from_column_slice(q.as_slice());
        assert_eq!(c.rows(), 1);
        assert_eq!(c.regularity(&qd).unwrap(), direct);
        assert!(direct.ratio > 0.0 && direct.ratio <= 1.0);
        assert_eq!(c.target(), Some(vec![0.0]));
    }
}
