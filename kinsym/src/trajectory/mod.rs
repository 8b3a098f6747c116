//! The trajectory engine: integrate q̇ = law(q, ẋ(t)) along a task-space path and measure
//! what the paper's argument is about — whether a closed path in x lifts to a closed path in q.
//!
//! - `path`: [`Path`]s with analytic velocities (circles, ellipses, polylines and segments,
//!   Lissajous figures, orientation cones, poses, any closure).
//! - `path_spec`: [`PathSpec`], the `KIND:NUMBERS` path language of `kinsym simulate`.
//! - `integrate`: fixed-step RK4 and adaptive Dormand–Prince 5(4) steps.
//! - `simulate`: [`simulate`] runs a law for some cycles with optional closed-loop drift
//!   correction (CLIK: ẋ + K·(x ⊖ f(q)), and −K·(h(q) − C) in the constraint rows of the
//!   extended Jacobian or a functional constraint), stops with a [`TrajectoryError`] naming the
//!   time, the kind of singularity and its value (never a NaN), and returns a [`Run`] with its
//!   [`Metrics`]: the closure error ‖q(kT) − q(0)‖ of every cycle, the task-space tracking
//!   error, min σ(J), min |det J_e|, max ‖q̇‖ and max |G|.
//! - `experiment`: [`Experiment`] runs several laws along one path from one start.
//! - `run_spec`: [`RunSpec`], the numbers of a `kinsym simulate` run (cycles, period,
//!   integrator, gains) checked by [`RunSpec::validate`] before any robot is loaded, and
//!   [`parse_laws`] for its `--law` list.
//! - `initial`: [`initial_configuration`], damped Newton on [f(q) ⊖ x₀; G(q)] = 0, so that the
//!   start extremises g on its fibre as §4 requires.
//!
//! Crossing a singularity of the law's own extended matrix is detected as a change of sign of
//! its determinant between two accepted steps (det J_e is continuous in q), and located by
//! bisection; this catches the removable crossings too, where q̇ stays bounded but the
//! constrained extremum changes type (the paper's advice: avoid them).

mod experiment;
#[cfg(feature = "cli")]
mod figure;
mod initial;
mod integrate;
mod path;
mod path_spec;
mod reach;
mod run_spec;
mod simulate;

pub use experiment::{Experiment, LawRun};
#[cfg(feature = "cli")]
pub use figure::{arm_points, figure};
pub use initial::{initial_configuration, initial_configuration_with, NewtonOptions, Start};
pub use integrate::Integrator;
pub use path::{Constant, Ellipse, FnPath, Lissajous, OrientationCone, Path, Polyline, PosePath};
pub use path_spec::{BoxedPath, PathSpec, PathSpecError};
pub use reach::{check_reach, closest_configuration};
pub use run_spec::{parse_laws, IntegratorKind, RunSpec, RunSpecError, MAX_CYCLES};
pub use simulate::{
    closure_error, simulate, simulate_with_progress, LimitPolicy, LimitViolation, Metrics, Options,
    Run, Sample,
};

use crate::solve::SolveError;

/// Why a trajectory could not be started or continued.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrajectoryError {
    /// The law failed at time `time` (a singularity, a non-finite input): the run stops there.
    #[error("at t = {time:.6}: {source}")]
    Solve {
        /// The time of the failure.
        time: f64,
        /// The law's error, naming the singularity and its value.
        source: SolveError,
    },
    /// A joint left its limits (with [`LimitPolicy::Error`]).
    #[error("at t = {time:.6}: joint q{joint} = {value:.6} is outside its limits [{lower:.6}, {upper:.6}]")]
    JointLimit {
        /// The time.
        time: f64,
        /// The joint, 1-based.
        joint: usize,
        /// Its value.
        value: f64,
        /// The lower limit.
        lower: f64,
        /// The upper limit.
        upper: f64,
    },
    /// The adaptive step fell below its minimum without the law failing outright.
    #[error(
        "at t = {time:.6}: the step size fell to {step:e}: the motion is too fast to follow here"
    )]
    StepSize {
        /// The time.
        time: f64,
        /// The step that was rejected.
        step: f64,
    },
    /// One cycle took more steps than allowed ([`Options::max_steps_per_cycle`]).
    #[error("at t = {time:.6}: gave up after {steps} steps within one cycle: the step size stays too small to finish it")]
    StepLimit {
        /// The time reached.
        time: f64,
        /// The number of steps taken in the cycle.
        steps: usize,
    },
    /// Newton could not reach the task point: it is outside the workspace, or the guess is in
    /// another basin.
    #[error("the start of the path is not reached: the closest configuration found is {distance:.3e} away after {iterations} iterations (the point is unreachable, or try another initial guess)")]
    Unreachable {
        /// The task-space distance left.
        distance: f64,
        /// Newton iterations.
        iterations: usize,
    },
    /// A point of the path is outside the workspace: the closest configuration found, following
    /// the path from its start, is `distance` away from it ([`check_reach`]).
    #[error("the path leaves the workspace at t = {time:.6}: the closest configuration found is {distance:.3e} away from its point there")]
    OutOfReach {
        /// The time of the first point not reached.
        time: f64,
        /// The task-space distance left.
        distance: f64,
    },
    /// Newton reached the task point but not G = 0.
    #[error("the initial configuration did not converge: residual {residual:.3e} after {iterations} iterations; try another initial guess")]
    NotConverged {
        /// Newton iterations.
        iterations: usize,
        /// The residual max |[f(q) ⊖ x₀; G(q)]|.
        residual: f64,
    },
    /// The path is malformed or does not fit the task.
    #[error("invalid path: {0}")]
    InvalidPath(String),
    /// The options or dimensions do not fit.
    #[error("invalid options: {0}")]
    InvalidOptions(String),
}

impl TrajectoryError {
    /// The time at which the run stopped, for errors during a run.
    pub fn time(&self) -> Option<f64> {
        match self {
            TrajectoryError::Solve { time, .. }
            | TrajectoryError::JointLimit { time, .. }
            | TrajectoryError::StepSize { time, .. }
            | TrajectoryError::StepLimit { time, .. } => Some(*time),
            _ => None,
        }
    }
}
