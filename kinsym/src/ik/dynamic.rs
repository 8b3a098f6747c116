//! IK at run-time sizes: [`DynamicIk`] picks the [`Interpreted`] instance for a derivation's
//! task and joint count, so that the CLI and other tools with sizes known only at run time use
//! the one algorithm of [`super::solve`].

use super::interpreted::{flat, FromTape, Interpreted, InterpretedError};
use super::task::{Orientation, PlanarPose, PlanarPosition, Pose, Position};
use super::{pinv_newton, solve, IkError, IkOptions, IkSolution, Kernels};
use crate::derivation::Derivation;
use crate::expr::Graph;
use crate::kinematics::Task;

/// Which algorithm [`DynamicIk::solve`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// [`super::solve`]: onto the target, then onto G = 0 with J_e.
    Extended,
    /// [`super::pinv_newton`]: the KDL-style pseudoinverse Newton baseline.
    PinvNewton,
}

/// [`IkSolution`] with q as a vector.
#[derive(Clone, Debug, PartialEq)]
pub struct DynamicSolution {
    /// The joint values.
    pub q: Vec<f64>,
    /// The largest position error component (metres).
    pub position_error: f64,
    /// The largest orientation error component (radians).
    pub orientation_error: f64,
    /// Iterations of both phases.
    pub iterations: u32,
    /// Restarts from random configurations.
    pub restarts: u32,
    /// Whether G = 0 was reached.
    pub extremal: bool,
    /// Whether q is within the joint limits.
    pub within_limits: bool,
    /// det J_e at q.
    pub det_je: f64,
    /// g at q.
    pub g: f64,
}

impl<const N: usize> From<IkSolution<N>> for DynamicSolution {
    fn from(s: IkSolution<N>) -> Self {
        DynamicSolution {
            q: s.q.to_vec(),
            position_error: s.position_error,
            orientation_error: s.orientation_error,
            iterations: s.iterations,
            restarts: s.restarts,
            extremal: s.extremal,
            within_limits: s.within_limits,
            det_je: s.det_je,
            g: s.g,
        }
    }
}

impl DynamicSolution {
    /// The solution with q as an array of N joints; `None` when q has another length.
    pub fn sized<const N: usize>(&self) -> Option<IkSolution<N>> {
        Some(IkSolution {
            q: self.q.as_slice().try_into().ok()?,
            position_error: self.position_error,
            orientation_error: self.orientation_error,
            iterations: self.iterations,
            restarts: self.restarts,
            extremal: self.extremal,
            within_limits: self.within_limits,
            det_je: self.det_je,
            g: self.g,
        })
    }
}

/// The sized solver behind [`DynamicIk`].
trait Sized_: Send + Sync {
    fn solve(
        &self,
        method: Method,
        target: &[f64],
        seed: &[f64],
        o: &IkOptions,
    ) -> Result<DynamicSolution, IkError>;
    fn forward(&self, q: &[f64]) -> Result<Vec<f64>, IkError>;
    fn limits(&self) -> Vec<(f64, f64)>;
}

impl<T: FromTape<M> + Send + Sync, const N: usize, const M: usize> Sized_ for Interpreted<T, N, M> {
    fn solve(
        &self,
        method: Method,
        target: &[f64],
        seed: &[f64],
        o: &IkOptions,
    ) -> Result<DynamicSolution, IkError> {
        let target = T::from_flat(target).ok_or(IkError::Length {
            what: "the target",
            got: target.len(),
            expected: target_lengths(T::TASK),
        })?;
        let seed = joints::<N>(seed, "the seed")?;
        let s = match method {
            Method::Extended => solve(self, &target, &seed, o)?,
            Method::PinvNewton => pinv_newton(self, &target, &seed, o)?,
        };
        Ok(s.into())
    }

    fn forward(&self, q: &[f64]) -> Result<Vec<f64>, IkError> {
        let q = joints::<N>(q, "the configuration")?;
        if !q.iter().all(|v| v.is_finite()) {
            return Err(IkError::NonFinite("the configuration"));
        }
        Ok(flat::<T, M>(&Kernels::forward(self, &q)))
    }

    fn limits(&self) -> Vec<(f64, f64)> {
        Kernels::limits(self).to_vec()
    }
}

/// `values` as one number per joint, or why not.
fn joints<const N: usize>(values: &[f64], what: &'static str) -> Result<[f64; N], IkError> {
    values.try_into().map_err(|_| IkError::Length {
        what,
        got: values.len(),
        expected: "one per joint",
    })
}

/// The counts of numbers a target of `task` may have.
fn target_lengths(task: Task) -> &'static str {
    match task {
        Task::Pose => "16 (a 4×4 homogeneous matrix, row-major) or 12 (without the last row)",
        Task::Position | Task::PlanarPose => "3",
        Task::PlanarPosition => "2",
        Task::Orientation => "9 (a rotation matrix, row-major)",
    }
}

/// Boxes the `Interpreted` instance for `$n` joints of task `$t` (dimension `$m`).
macro_rules! sized {
    ($t:ty, $m:literal, $n:expr, $graph:expr, $d:expr, $params:expr; $($k:literal)*) => {
        match $n {
            $($k => Some(Box::new(Interpreted::<$t, $k, $m>::new($graph, $d, $params)?) as Box<dyn Sized_>),)*
            _ => None,
        }
    };
}

/// IK for a derivation at run-time sizes (1 to [`DynamicIk::MAX_DOF`] joints).
pub struct DynamicIk {
    inner: Box<dyn Sized_>,
    task: Task,
}

impl std::fmt::Debug for DynamicIk {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DynamicIk").field("task", &self.task).finish_non_exhaustive()
    }
}

impl DynamicIk {
    /// The most joints handled (as many as `emit` generates for r > 1).
    pub const MAX_DOF: usize = 12;

    /// Compiles the quantities of `d`; `params` gives values to symbolic robot parameters.
    pub fn new(
        graph: &Graph,
        d: &Derivation,
        params: &[(&str, f64)],
    ) -> Result<DynamicIk, InterpretedError> {
        let (task, n) = (d.model.task, d.model.dof());
        let inner = match task {
            Task::Pose => sized!(Pose, 6, n, graph, d, params; 6 7 8 9 10 11 12),
            Task::Position => sized!(Position, 3, n, graph, d, params; 3 4 5 6 7 8 9 10 11 12),
            Task::PlanarPose => sized!(PlanarPose, 3, n, graph, d, params; 3 4 5 6 7 8 9 10 11 12),
            Task::Orientation => {
                sized!(Orientation, 3, n, graph, d, params; 3 4 5 6 7 8 9 10 11 12)
            }
            Task::PlanarPosition => {
                sized!(PlanarPosition, 2, n, graph, d, params; 2 3 4 5 6 7 8 9 10 11 12)
            }
        };
        let inner =
            inner.ok_or(InterpretedError::Joints { dof: n, m: task.dim(), max: Self::MAX_DOF })?;
        Ok(DynamicIk { inner, task })
    }

    /// The task.
    pub fn task(&self) -> Task {
        self.task
    }

    /// The joint limits, (−∞, ∞) where there are none.
    pub fn limits(&self) -> Vec<(f64, f64)> {
        self.inner.limits()
    }

    /// The midpoint of the limits (0 for an unlimited joint): TRAC-IK's seed.
    pub fn midpoint(&self) -> Vec<f64> {
        self.limits()
            .iter()
            .map(|&(lo, hi)| if lo.is_finite() && hi.is_finite() { 0.5 * (lo + hi) } else { 0.0 })
            .collect()
    }

    /// f(q) as numbers: a pose as its 16 row-major entries, other tasks as in the target.
    pub fn forward(&self, q: &[f64]) -> Result<Vec<f64>, IkError> {
        self.inner.forward(q)
    }

    /// Solves for `target` (numbers as [`DynamicIk::forward`] gives them; a pose may omit the
    /// last row) from `seed`.
    pub fn solve(
        &self,
        method: Method,
        target: &[f64],
        seed: &[f64],
        options: &IkOptions,
    ) -> Result<DynamicSolution, IkError> {
        if self.task == Task::Pose && target.len() == 12 {
            let mut full = [0.0; 16];
            full[..12].copy_from_slice(target);
            full[15] = 1.0;
            return self.inner.solve(method, &full, seed, options);
        }
        self.inner.solve(method, target, seed, options)
    }
}
