//! Position-level inverse kinematics from the extended Jacobian.
//!
//! For a target x the square system F(q) = [x ⊖ f(q); G(q)] = 0 has the extended Jacobian J_e
//! as its Jacobian; its roots are the configurations on the fibre of x where g is extremal
//! (G = 0), and Newton on it converges quadratically to a locally unique root. [`solve`] runs
//! two phases:
//!
//! 1. **Reach the pose**: Levenberg–Marquardt on the task error alone, δ = Jᵀ(JJᵀ + λI)⁻¹ e,
//!    each iterate projected onto the joint box (clamping: it keeps the iterate feasible
//!    without a barrier's bias on the answer, and the extended-Jacobian phase moves off a
//!    clamped bound anyway), with an active set: a joint at a bound that the step would push
//!    further out is held and the step recomputed without it, so that the other joints make
//!    up for it instead of the clamped step stalling; no step moves a joint more than 1 rad.
//!    When the error stops decreasing, or a joint is held and the others' linear model cannot
//!    reduce the error (a constrained stationary point), or a joint is held and the error falls
//!    slowly (a crawl along the bounds), the phase restarts from the nearest
//!    of a few configurations drawn uniformly from the limits by a PRNG seeded from the
//!    bits of the target and the seed, so the same query always gives the same answer.
//! 2. **Move along the fibre onto G = 0**: Newton on F with J_e, each step scaled to at most
//!    [`IkOptions::max_newton_step`] radians in every joint (a full step across a region where
//!    J_e is nearly singular can land on another branch of G = 0), accepted only while the
//!    iterate stays within the limits and J_e stays regular (|det J_e| over Hadamard's bound
//!    above [`IkOptions::min_relative_det`]). Near the root, where the steps are full, J_e
//!    is not evaluated again: its task rows are J at the new point and its constraint rows
//!    get Broyden's secant update, so a step costs G instead of J_e. If Newton fails and
//!    r = 1 (the fibre is a curve), the fibre is followed from the phase-1 answer the other
//!    way, against the Newton direction, until G changes sign, and Newton runs from there. If
//!    that fails too, phase 1 restarts from a random configuration for another point of the
//!    fibre, up to [`IkOptions::extremal_attempts`] times (an answer close to one that failed
//!    is passed over: it lies on the same stretch of the fibre); after that (or when the
//!    budget runs out) the first phase-1 configuration is returned with
//!    [`IkSolution::extremal`] `false`.
//!
//! Errors are measured the way TRAC-IK measures them: per component, position in metres and
//! the rotation vector of the orientation difference in radians, both in the target's frame;
//! the tolerance applies to each component.
//!
//! The algorithm is written once over [`Kernels`], which generated solvers implement with their
//! branch-free kernels and [`Interpreted`] implements over a derivation's tapes (the symbolic
//! build). Nothing here allocates; no input makes it panic or return a non-finite q.

mod algorithm;
mod linear;
mod rng;
mod task;

#[cfg(feature = "symbolic")]
pub mod batch;
#[cfg(feature = "symbolic")]
mod dynamic;
#[cfg(feature = "symbolic")]
mod interpreted;

pub use algorithm::{pinv_newton, solve};
#[cfg(feature = "symbolic")]
pub use dynamic::{DynamicIk, DynamicSolution, Method};
#[cfg(feature = "symbolic")]
pub use interpreted::{FromTape, Interpreted, InterpretedError};
pub use task::{Orientation, PlanarPose, PlanarPosition, Pose, Position, TaskSpace};

/// What a solver must provide for [`solve`]: N joints, a task of M coordinates, and the
/// constraint G of r = N − M components.
pub trait Kernels<const N: usize, const M: usize> {
    /// The task: the type of f(q) and of targets, and how errors are measured.
    type Task: TaskSpace<M>;

    /// f(q): the tip's task value.
    fn forward(&self, q: &[f64; N]) -> <Self::Task as TaskSpace<M>>::Value;

    /// The task Jacobian J (M×N), in the coordinates of [`TaskSpace::error`].
    fn jacobian(&self, q: &[f64; N]) -> [[f64; N]; M];

    /// f(q) and J(q) together; generated kernels override it with one program that shares
    /// their sines, cosines and link products.
    fn forward_jacobian(
        &self,
        q: &[f64; N],
    ) -> (<Self::Task as TaskSpace<M>>::Value, [[f64; N]; M]) {
        (self.forward(q), self.jacobian(q))
    }

    /// G(q), the N − M components of the constraint, written to `out` (of length N − M).
    fn constraint(&self, q: &[f64; N], out: &mut [f64]);

    /// J_e = [J; ∂G/∂q] (N×N).
    fn extended_jacobian(&self, q: &[f64; N]) -> [[f64; N]; N];

    /// The objective g(q).
    fn objective(&self, q: &[f64; N]) -> f64;

    /// The joint limits (lower, upper) in radians (metres for a prismatic joint); a joint
    /// without limits has (−∞, ∞).
    fn limits(&self) -> [(f64, f64); N];
}

/// Settings of [`solve`]. The default is TRAC-IK's benchmark protocol: 10⁻⁵ per error
/// component and at most 5 ms a query (seeding at the midpoint of the limits is the caller's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkOptions {
    /// The largest accepted error per component (metres, radians).
    pub tolerance: f64,
    /// The wall-clock budget of one query, in seconds; `f64::INFINITY` for none.
    pub time_limit: f64,
    /// The budget of phase-1 iterations over all restarts.
    pub max_iterations: u32,
    /// Phase-1 iterations without a 2 % decrease of the error before a restart. (A run that
    /// reaches a constrained stationary point, a joint held at its bound with the others unable
    /// to reduce the error, restarts at once, without waiting for these.)
    pub stall_iterations: u32,
    /// Phase-1 iterations of one run before a restart, even while the error decreases (a run
    /// that crawls is cheaper to restart than to finish).
    pub restart_iterations: u32,
    /// The budget of phase-2 (Newton on J_e) iterations.
    pub max_newton_iterations: u32,
    /// The largest phase-2 step in any joint, in radians.
    pub max_newton_step: f64,
    /// The smallest |det J_e| relative to Hadamard's bound that phase 2 accepts.
    pub min_relative_det: f64,
    /// Whether to run phase 2 at all (`false`: the first configuration within tolerance).
    pub extremal: bool,
    /// How many phase-1 answers [`solve`] tries before giving up on G = 0: the first from the
    /// seed, the others from random configurations (Newton from one point of the fibre may
    /// head for a root outside the limits). Phase 2 starts from each, except from one that
    /// lies within 0.6 rad (every joint) of an earlier answer whose phase 2 failed: that one
    /// counts without it. The default, 6, is where more attempts stop paying: under TRAC-IK's
    /// protocol (2 000 queries, with an earlier, costlier walk and restart) 8 raised the
    /// extremal share by 0.05–0.5 points for 1–5 % more instructions a query, 5 lowered it by
    /// 0.15–0.9 points.
    pub extremal_attempts: u32,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            tolerance: 1e-5,
            time_limit: 5e-3,
            max_iterations: 10_000,
            stall_iterations: 8,
            restart_iterations: 40,
            max_newton_iterations: 60,
            max_newton_step: 0.25,
            min_relative_det: 1e-9,
            extremal: true,
            extremal_attempts: 6,
        }
    }
}

/// A configuration that reaches the target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolution<const N: usize> {
    /// The joint values.
    pub q: [f64; N],
    /// The largest position error component, in metres (0 for an orientation task).
    pub position_error: f64,
    /// The largest orientation error component, in radians (0 for a position task).
    pub orientation_error: f64,
    /// Iterations of both phases.
    pub iterations: u32,
    /// Restarts of phase 1 from random configurations.
    pub restarts: u32,
    /// Whether G = 0 was reached (g extremal on the fibre of the target).
    pub extremal: bool,
    /// Whether q is within the joint limits (always, for [`solve`]; the baseline may not be).
    pub within_limits: bool,
    /// det J_e at q.
    pub det_je: f64,
    /// g at q.
    pub g: f64,
}

/// Which budget ran out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Budget {
    /// [`IkOptions::time_limit`].
    #[error("time")]
    Time,
    /// [`IkOptions::max_iterations`].
    #[error("iteration")]
    Iterations,
}

/// Why [`solve`] found no configuration.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum IkError {
    /// The target, the seed or an option is NaN or infinite.
    #[error("non-finite input: {0}")]
    NonFinite(&'static str),
    /// A target or seed given as numbers has the wrong count (run-time sizes only).
    #[error("{what} has {got} numbers; {expected} expected")]
    Length {
        /// The target or the seed.
        what: &'static str,
        /// The count given.
        got: usize,
        /// The counts accepted.
        expected: &'static str,
    },
    /// The seed violates a joint limit.
    #[error("the seed's joint {joint} = {value} lies outside its limits [{lower}, {upper}]")]
    SeedOutsideLimits {
        /// The joint (1-based).
        joint: usize,
        /// Its value in the seed.
        value: f64,
        /// The lower limit.
        lower: f64,
        /// The upper limit.
        upper: f64,
    },
    /// The target's rotation is not a rotation matrix, or its last row is not (0, 0, 0, 1).
    #[error(
        "the target is not a rigid transform: {what} is off by {deviation:e} (tolerance 1e-9)"
    )]
    NotRigid {
        /// What fails: orthonormality, the determinant or the last row.
        what: &'static str,
        /// How far off it is.
        deviation: f64,
    },
    /// An option is out of range.
    #[error("invalid option {name} = {value}: {reason}")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
    /// Every restart ended at a configuration where the error no longer decreases: the target
    /// is out of reach (or within reach only outside the limits).
    #[error("unreachable: the best configuration found is {position_error:.3e} m and {orientation_error:.3e} rad off after {restarts} restarts")]
    Unreachable {
        /// The best position error found (largest component, metres).
        position_error: f64,
        /// The best orientation error found (largest component, radians).
        orientation_error: f64,
        /// Restarts tried.
        restarts: u32,
    },
    /// The budget ran out while the error was still decreasing.
    #[error("{budget} budget exhausted: the best configuration found is {position_error:.3e} m and {orientation_error:.3e} rad off after {restarts} restarts")]
    Exhausted {
        /// Which budget.
        budget: Budget,
        /// The best position error found (largest component, metres).
        position_error: f64,
        /// The best orientation error found (largest component, radians).
        orientation_error: f64,
        /// Restarts tried.
        restarts: u32,
    },
}

#[cfg(test)]
mod tests;
