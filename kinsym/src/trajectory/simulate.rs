//! The run: integrate a law along a path for some cycles, with drift correction, singularity
//! detection and metrics.
//!
//! The right-hand side at (t, q) is the law at the commanded velocity: ẋ(t), plus K·(x(t) ⊖ f(q))
//! with CLIK, and for a law with constraint rows the extra right-hand side −K·(h(q) − C)
//! (C = 0 for the extended Jacobian's G). Steps land exactly on every cycle end kT (where the
//! closure error ‖q(kT) − q(0)‖ is taken) and on the path's breakpoints. After each accepted
//! step the point is checked (finite, within joint limits, det of the law's extended matrix of
//! the same sign as before) and measured (tracking error, σ_min(J), |det J_e|, |G| from the
//! [`Model`]). A failure ends the run with [`Run::stopped`] set; [`simulate`] itself fails only
//! when nothing could be simulated (inconsistent dimensions, bad options, a start outside the
//! joint limits with [`LimitPolicy::Error`]).
//!
//! Joint limits: with the default [`LimitPolicy::Warn`] a configuration outside the limits is
//! recorded as a [`LimitViolation`] (the first one of each joint) and the run goes on, since
//! the laws of the paper ignore limits and the experiment is about their behaviour; with
//! [`LimitPolicy::Error`] the run stops (or, at t = 0, does not start).

use std::f64::consts::TAU;

use nalgebra::DVector;

use super::integrate::{dormand_prince, rk4, Integrator, Rhs};
use super::{Path, TrajectoryError};
use crate::solve::singularity::{extended_measure, singularity_distance};
use crate::solve::{ConstrainedSolver, Model, SolveError, VelocitySolver};

/// What to do when a joint leaves its limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LimitPolicy {
    /// Do not check.
    Ignore,
    /// Record a [`LimitViolation`] and go on (the default).
    #[default]
    Warn,
    /// Stop with [`TrajectoryError::JointLimit`].
    Error,
}

/// A joint outside its limits.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitViolation {
    /// The time.
    pub time: f64,
    /// The joint, 1-based.
    pub joint: usize,
    /// Its value.
    pub value: f64,
    /// The lower limit.
    pub lower: f64,
    /// The upper limit.
    pub upper: f64,
}

impl std::fmt::Display for LimitViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "at t = {:.6}: joint q{} = {:.6} is outside its limits [{:.6}, {:.6}]",
            self.time, self.joint, self.value, self.lower, self.upper
        )
    }
}

/// How to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// The number of cycles (1 for an open path).
    pub cycles: usize,
    /// The integrator.
    pub integrator: Integrator,
    /// The CLIK gain K (none: open loop, the paper's setting).
    pub clik: Option<f64>,
    /// The longest step, as a fraction of the period (so that the metrics see at least
    /// 1/fraction points per cycle).
    pub max_step_fraction: f64,
    /// Joint limits (lower, upper), one entry per joint; empty for none.
    pub limits: Vec<Option<(f64, f64)>>,
    /// What to do outside them.
    pub limit_policy: LimitPolicy,
    /// The joints whose closure error is taken modulo 2π (revolute joints on the torus Tⁿ);
    /// empty for none.
    pub periodic: Vec<bool>,
    /// The run stops when the Hadamard ratio |det J_e| / Π‖row‖ of the law's extended matrix
    /// (extended Jacobian, functional constraint) falls below this: there q̇ ≈ ẋ/ratio is
    /// meaningless, and a law whose rows carry difference errors (the numeric extended
    /// Jacobian) never reaches an exact zero.
    pub singular_ratio: f64,
    /// The most steps one cycle may take: a step size that stays tiny (but above its floor)
    /// ends the run with [`TrajectoryError::StepLimit`] within a cycle, whatever the number of
    /// cycles, so the budget of a run grows with its cycles.
    pub max_steps_per_cycle: usize,
    /// The most points [`Run::samples`] keeps: beyond it the record is thinned to every
    /// second, fourth, … accepted step (t = 0 and the last step always kept), so that a long
    /// run keeps a bounded trace for figures while its metrics still see every step.
    pub max_samples: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            cycles: 1,
            integrator: Integrator::default(),
            clik: None,
            max_step_fraction: 1.0 / 32.0,
            limits: Vec::new(),
            limit_policy: LimitPolicy::default(),
            periodic: Vec::new(),
            singular_ratio: 1e-6,
            max_steps_per_cycle: 2_000_000,
            max_samples: 100_000,
        }
    }
}

impl Options {
    /// Sets the number of cycles.
    #[must_use]
    pub fn with_cycles(mut self, cycles: usize) -> Self {
        self.cycles = cycles;
        self
    }

    /// Sets the integrator.
    #[must_use]
    pub fn with_integrator(mut self, integrator: Integrator) -> Self {
        self.integrator = integrator;
        self
    }

    /// Enables CLIK with gain K (or disables it with `None`).
    #[must_use]
    pub fn with_clik(mut self, gain: Option<f64>) -> Self {
        self.clik = gain;
        self
    }

    /// Sets joint limits and the policy.
    #[must_use]
    pub fn with_limits(mut self, limits: Vec<Option<(f64, f64)>>, policy: LimitPolicy) -> Self {
        self.limits = limits;
        self.limit_policy = policy;
        self
    }

    /// Sets which joints are angles modulo 2π for the closure error.
    #[must_use]
    pub fn with_periodic(mut self, periodic: Vec<bool>) -> Self {
        self.periodic = periodic;
        self
    }

    /// Sets the Hadamard-ratio threshold at which a law's extended matrix counts as singular.
    #[must_use]
    pub fn with_singular_ratio(mut self, ratio: f64) -> Self {
        self.singular_ratio = ratio;
        self
    }

    fn validate(&self, path: &dyn Path, n: usize) -> Result<(), TrajectoryError> {
        let bad = TrajectoryError::InvalidOptions;
        if self.cycles == 0 {
            return Err(bad("the number of cycles must be at least 1".into()));
        }
        if !path.is_closed() && self.cycles > 1 {
            return Err(bad(format!(
                "an open path runs once, but {} cycles were asked for",
                self.cycles
            )));
        }
        self.integrator.validate().map_err(bad)?;
        if let Some(k) = self.clik {
            if !(k.is_finite() && k >= 0.0) {
                return Err(bad(format!("the CLIK gain must be finite and ≥ 0, got {k}")));
            }
        }
        if !(self.singular_ratio.is_finite() && (0.0..1.0).contains(&self.singular_ratio)) {
            return Err(bad(format!(
                "the singular ratio must be in [0, 1), got {}",
                self.singular_ratio
            )));
        }
        if !(self.max_step_fraction.is_finite() && self.max_step_fraction > 0.0) {
            return Err(bad("the maximal step fraction must be positive".into()));
        }
        if self.max_steps_per_cycle == 0 || self.max_samples < 2 {
            return Err(bad(format!(
                "a cycle needs at least one step and the record two samples, got {} and {}",
                self.max_steps_per_cycle, self.max_samples
            )));
        }
        if !self.limits.is_empty() && self.limits.len() != n {
            return Err(bad(format!("{} joint limits for {n} joints", self.limits.len())));
        }
        if !self.periodic.is_empty() && self.periodic.len() != n {
            return Err(bad(format!("{} periodic flags for {n} joints", self.periodic.len())));
        }
        Ok(())
    }
}

/// One recorded point of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// The time.
    pub t: f64,
    /// The configuration.
    pub q: DVector<f64>,
}

/// What a run measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    /// ‖q(kT) − q(0)‖ for each completed cycle k = 1, 2, … (radians; modulo 2π for the
    /// periodic joints). It measures repeatability on closed paths; an open path ends
    /// elsewhere, and [`Metrics::end_error`] is its measure.
    pub closure_error: Vec<f64>,
    /// ‖x(T) ⊖ f(q(T))‖ at the end of the path (the last cycle's end): how far the tip is from
    /// where the path ends (task units; radians for rotations). `None` when the run stopped
    /// before the end.
    pub end_error: Option<f64>,
    /// max ‖x(t) ⊖ f(q(t))‖ over the accepted steps (task units; radians for rotations).
    pub tracking_error_max: f64,
    /// min σ_min(J).
    pub min_sigma_j: f64,
    /// min |det J_e| (the objective's J_e, whatever the law), including the point where a run
    /// stopped at a singularity.
    pub min_abs_det_je: f64,
    /// min μ_E, the scale-free regularity of J_e with unit rows (`solve::singularity`; the
    /// objective's J_e, whatever the law): how near the run came to a singularity of (4.3).
    pub min_mu_e: f64,
    /// max ‖q̇‖.
    pub max_qdot: f64,
    /// max |G| (the largest component).
    pub g_max: f64,
}

/// The result of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// The law's name.
    pub law: String,
    /// Accepted steps, t = 0 first: every one, or for runs longer than
    /// [`Options::max_samples`] every 2ᵏ-th one and the last.
    pub samples: Vec<Sample>,
    /// q(kT) for k = 0, 1, … up to the last completed cycle.
    pub cycle_starts: Vec<DVector<f64>>,
    /// The metrics.
    pub metrics: Metrics,
    /// Joint-limit violations (with [`LimitPolicy::Warn`]).
    pub warnings: Vec<LimitViolation>,
    /// Why the run ended early, if it did.
    pub stopped: Option<TrajectoryError>,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (adaptive integration).
    pub rejected: usize,
}

impl Run {
    /// The last configuration reached (q(0) when the law failed at once).
    pub fn q_final(&self) -> &DVector<f64> {
        match self.samples.last() {
            Some(s) => &s.q,
            None => &self.cycle_starts[0],
        }
    }

    /// Ok(self) for a run that completed, the stopping error otherwise.
    pub fn completed(self) -> Result<Run, TrajectoryError> {
        match self.stopped {
            Some(e) => Err(e),
            None => Ok(self),
        }
    }
}

/// ‖q − q₀‖ with the differences of the `periodic` joints wrapped to (−π, π].
pub fn closure_error(q: &DVector<f64>, q0: &DVector<f64>, periodic: &[bool]) -> f64 {
    q.iter()
        .zip(q0.iter())
        .enumerate()
        .map(|(i, (a, b))| {
            let d = a - b;
            let d = if periodic.get(i).copied().unwrap_or(false) {
                d - TAU * (d / TAU).round()
            } else {
                d
            };
            d * d
        })
        .sum::<f64>()
        .sqrt()
}

/// Runs `law` along `path` from `q0`; see the module documentation.
pub fn simulate(
    law: &dyn VelocitySolver,
    model: &dyn Model,
    path: &dyn Path,
    q0: &DVector<f64>,
    options: &Options,
) -> Result<Run, TrajectoryError> {
    simulate_with_progress(law, model, path, q0, options, &|_| {})
}

/// [`simulate`], calling `progress(t)` after every accepted step.
pub fn simulate_with_progress(
    law: &dyn VelocitySolver,
    model: &dyn Model,
    path: &dyn Path,
    q0: &DVector<f64>,
    options: &Options,
    progress: &dyn Fn(f64),
) -> Result<Run, TrajectoryError> {
    let n = model.dof();
    let bad = TrajectoryError::InvalidOptions;
    if law.dof() != n || q0.len() != n {
        return Err(bad(format!(
            "the law has {} joints, the model {n}, q(0) {} values",
            law.dof(),
            q0.len()
        )));
    }
    if law.task_dim() != model.task_dim() || path.dim() != model.task_dim() {
        return Err(TrajectoryError::InvalidPath(format!(
            "the path has {} task coordinates, the task {}",
            path.dim(),
            model.task_dim()
        )));
    }
    if path.kind() != model.kind() {
        return Err(TrajectoryError::InvalidPath(format!(
            "a {:?} path for a {:?} task",
            path.kind(),
            model.kind()
        )));
    }
    options.validate(path, n)?;
    if !q0.iter().all(|v| v.is_finite()) {
        return Err(TrajectoryError::Solve { time: 0.0, source: SolveError::NonFinite("q(0)") });
    }
    let constrained = law.constrained();
    let target = match constrained {
        Some(c) => Some(match c.target() {
            Some(t) => t,
            None => {
                c.residual(q0).map_err(|source| TrajectoryError::Solve { time: 0.0, source })?
            }
        }),
        None => None,
    };
    let ctx = Context { law, constrained, model, path, options, q0: q0.clone(), target };
    let mut state = State {
        run: Run {
            law: law.name().to_owned(),
            samples: Vec::new(),
            cycle_starts: vec![q0.clone()],
            metrics: Metrics {
                closure_error: Vec::new(),
                end_error: None,
                tracking_error_max: 0.0,
                min_sigma_j: f64::INFINITY,
                min_abs_det_je: f64::INFINITY,
                min_mu_e: f64::INFINITY,
                max_qdot: 0.0,
                g_max: 0.0,
            },
            warnings: Vec::new(),
            stopped: None,
            steps: 0,
            rejected: 0,
        },
        warned: vec![false; n],
        sample_stride: 1,
        unrecorded: None,
    };
    if let Some(violation) = state.check_limits(&ctx, 0.0, q0) {
        if options.limit_policy == LimitPolicy::Error {
            return Err(violation);
        }
    }
    if let Err(e) = run(&ctx, &mut state, progress) {
        state.run.stopped = Some(e);
    }
    // The last step is in the record even when thinning skipped it.
    if let Some(last) = state.unrecorded.take() {
        state.run.samples.push(last);
    }
    Ok(state.run)
}

/// What a run reads.
struct Context<'a> {
    law: &'a dyn VelocitySolver,
    constrained: Option<&'a dyn ConstrainedSolver>,
    model: &'a dyn Model,
    path: &'a dyn Path,
    options: &'a Options,
    q0: DVector<f64>,
    /// C of the constraint rows, for CLIK.
    target: Option<Vec<f64>>,
}

/// What a run writes.
struct State {
    run: Run,
    warned: Vec<bool>,
    /// Every how many accepted steps a sample is recorded (doubles at each thinning).
    sample_stride: usize,
    /// The last accepted step when thinning did not record it.
    unrecorded: Option<Sample>,
}

fn at(time: f64) -> impl Fn(SolveError) -> TrajectoryError {
    move |source| TrajectoryError::Solve { time, source }
}

impl Context<'_> {
    /// q̇ at (t, q): the law at the commanded velocity.
    fn rhs(&self, t: f64, q: &DVector<f64>) -> Result<DVector<f64>, SolveError> {
        let (x, mut xdot) = self.path.sample(t);
        if !xdot.iter().all(|v| v.is_finite()) {
            return Err(SolveError::NonFinite("ẋ"));
        }
        let Some(k) = self.options.clik else { return self.law.qdot(q, &xdot) };
        if !x.is_finite() {
            return Err(SolveError::NonFinite("x(t)"));
        }
        // CLIK: ẋ + K·(x ⊖ f(q)).
        xdot += x.minus(&self.model.point(q)?)? * k;
        match (self.constrained, &self.target) {
            (Some(c), Some(target)) => {
                let rows: Vec<f64> =
                    c.residual(q)?.iter().zip(target).map(|(h, c)| -k * (h - c)).collect();
                c.qdot_with_rows(q, &xdot, &rows)
            }
            _ => self.law.qdot(q, &xdot),
        }
    }

    /// The event times: path breakpoints and cycle ends (flagged), in order.
    fn events(&self) -> Vec<(f64, bool)> {
        let period = self.path.period();
        let breaks = self.path.breakpoints();
        let mut events = Vec::new();
        for k in 0..self.options.cycles {
            let start = period * k as f64;
            for &b in &breaks {
                if b > 0.0 && b < period {
                    events.push((start + b, false));
                }
            }
            events.push((period * (k + 1) as f64, true));
        }
        events
    }

    /// Bisects the step [t, t + h] for the change of sign of det J_e (one RK4 step from t to
    /// each trial time), and names the singularity found there; with the configuration it
    /// was found at, when a trial step reached one.
    #[allow(clippy::too_many_arguments, reason = "the state of one step, passed once")]
    fn locate_crossing(
        &self,
        c: &dyn ConstrainedSolver,
        t: f64,
        q: &DVector<f64>,
        k1: &DVector<f64>,
        h: f64,
        before: f64,
    ) -> (TrajectoryError, Option<DVector<f64>>) {
        let rhs = |t: f64, q: &DVector<f64>| self.rhs(t, q);
        let (mut lo, mut hi) = (0.0, h);
        let mut q_hi = None;
        let mut det_hi = f64::NAN;
        while hi - lo > 1e-12 * self.path.period() {
            let mid = 0.5 * (lo + hi);
            match rk4(&rhs, t, q, k1, mid).map(|qm| (c.regularity(&qm).map(|r| r.det), qm)) {
                Ok((Ok(d), _)) if d.is_finite() && d * before > 0.0 => lo = mid,
                Ok((Ok(d), qm)) => {
                    hi = mid;
                    det_hi = d;
                    q_hi = Some(qm);
                }
                _ => hi = mid,
            }
        }
        let error = self.singular(t + hi, q_hi.as_ref(), det_hi);
        (error, q_hi)
    }

    /// The error for a singular extended matrix at time t: kinematic when J is rank deficient
    /// at q, algorithmic (Prop. 4.2) otherwise.
    fn singular(&self, time: f64, q: Option<&DVector<f64>>, det: f64) -> TrajectoryError {
        // The measures of `solve::singularity`; J counts as rank deficient below μ_K = 1e-6.
        const KINEMATIC: f64 = 1e-6;
        let distance = q
            .and_then(|q| self.model.linearize(q).ok())
            .map(|l| singularity_distance(&l.extended_jacobian(), l.jacobian.nrows()));
        let source = match distance {
            Some(d) if d.kinematic < KINEMATIC => {
                SolveError::Kinematic { measure: d.kinematic, threshold: KINEMATIC }
            }
            _ => SolveError::Algorithmic {
                det,
                measure: distance.map_or(0.0, |d| d.extended),
                threshold: self.options.singular_ratio,
            },
        };
        TrajectoryError::Solve { time, source }
    }
}

impl State {
    /// The first limit violation at q, recorded (once per joint) as a warning.
    fn check_limits(
        &mut self,
        ctx: &Context<'_>,
        time: f64,
        q: &DVector<f64>,
    ) -> Option<TrajectoryError> {
        if ctx.options.limit_policy == LimitPolicy::Ignore {
            return None;
        }
        let mut first = None;
        for (i, limit) in ctx.options.limits.iter().enumerate() {
            let Some((lower, upper)) = *limit else { continue };
            let value = q[i];
            if value < lower || value > upper {
                let v = LimitViolation { time, joint: i + 1, value, lower, upper };
                if !self.warned[i] {
                    self.warned[i] = true;
                    self.run.warnings.push(v);
                }
                first.get_or_insert(TrajectoryError::JointLimit {
                    time,
                    joint: i + 1,
                    value,
                    lower,
                    upper,
                });
            }
        }
        first
    }

    /// Records the metrics at an accepted point, and the point itself (see
    /// [`Options::max_samples`]).
    fn observe(
        &mut self,
        ctx: &Context<'_>,
        t: f64,
        q: &DVector<f64>,
        qdot: &DVector<f64>,
    ) -> Result<(), SolveError> {
        let (x, _) = ctx.path.sample(t);
        let tracking = x.minus(&ctx.model.point(q)?)?.norm();
        self.measure(ctx, q)?;
        let m = &mut self.run.metrics;
        m.tracking_error_max = m.tracking_error_max.max(tracking);
        m.max_qdot = m.max_qdot.max(qdot.norm());
        let sample = Sample { t, q: q.clone() };
        if self.run.steps % self.sample_stride != 0 {
            self.unrecorded = Some(sample);
            return Ok(());
        }
        self.unrecorded = None;
        let samples = &mut self.run.samples;
        samples.push(sample);
        if samples.len() >= ctx.options.max_samples {
            // Keep the samples at multiples of twice the stride (t = 0 among them); the newest
            // may go, and then stays at hand as the last step.
            let newest = samples.last().cloned();
            let mut k = 0;
            samples.retain(|_| {
                k += 1;
                (k - 1) % 2 == 0
            });
            self.sample_stride *= 2;
            if samples.last().map(|s| s.t) != newest.as_ref().map(|s| s.t) {
                self.unrecorded = newest;
            }
        }
        Ok(())
    }

    /// The metrics of the configuration alone: σ_min(J), |det J_e| and |G|.
    fn measure(&mut self, ctx: &Context<'_>, q: &DVector<f64>) -> Result<(), SolveError> {
        let lin = ctx.model.linearize(q)?;
        let m = &mut self.run.metrics;
        m.min_sigma_j = m.min_sigma_j.min(lin.sigma_min());
        m.min_abs_det_je = m.min_abs_det_je.min(lin.det_je.abs());
        m.min_mu_e = m.min_mu_e.min(extended_measure(&lin.extended_jacobian()));
        m.g_max = m.g_max.max(lin.constraint_max());
        Ok(())
    }

    /// The point where the run stops at a singularity enters the configuration metrics, so
    /// that min |det J_e| includes the value the stop reports; not the samples or the
    /// tracking error, since it is a trial point of the bisection, not an accepted step. A
    /// point where even the model fails leaves the metrics as they were.
    fn observe_stop(&mut self, ctx: &Context<'_>, q: &DVector<f64>) {
        let _ = self.measure(ctx, q);
    }
}

/// One step: the new point and q̇ there, or why there is none. `h` is the controller's
/// proposal, updated in place.
enum Step {
    Accepted(DVector<f64>, DVector<f64>),
    Retry,
    Failed(TrajectoryError),
}

#[allow(clippy::too_many_arguments, reason = "the state of one step, passed once")]
fn step(
    ctx: &Context<'_>,
    t: f64,
    q: &DVector<f64>,
    k1: &DVector<f64>,
    h_try: f64,
    lands: bool,
    h: &mut f64,
    h_min: f64,
) -> Step {
    let rhs = |t: f64, q: &DVector<f64>| ctx.rhs(t, q);
    let rhs: &Rhs<'_> = &rhs;
    match ctx.options.integrator {
        Integrator::Rk4 { .. } => {
            match rk4(rhs, t, q, k1, h_try).and_then(|q_new| {
                rhs(t + h_try, &q_new).map(|k| (q_new, k)).map_err(|e| (t + h_try, e))
            }) {
                Ok((q_new, k)) => Step::Accepted(q_new, k),
                Err((time, e)) => Step::Failed(at(time)(e)),
            }
        }
        Integrator::DormandPrince { rtol, atol } => {
            match dormand_prince(rhs, t, q, k1, h_try, rtol, atol) {
                Ok(s) if s.error <= 1.0 => {
                    // Accepted: grow by at most 5, with Hairer's safety factor 0.9.
                    let grow = if s.error == 0.0 {
                        5.0
                    } else {
                        (0.9 * s.error.powf(-0.2)).clamp(0.2, 5.0)
                    };
                    if !lands {
                        *h = h_try * grow;
                    }
                    Step::Accepted(s.q, s.k_end)
                }
                Ok(s) => {
                    *h = h_try * (0.9 * s.error.powf(-0.2)).clamp(0.1, 0.9);
                    if *h < h_min {
                        Step::Failed(TrajectoryError::StepSize { time: t, step: *h })
                    } else {
                        Step::Retry
                    }
                }
                Err((time, e)) => {
                    // The law failed inside the step: retry closer, and stop when the step
                    // cannot shrink any more.
                    *h = h_try * 0.25;
                    if *h < h_min {
                        Step::Failed(at(time)(e))
                    } else {
                        Step::Retry
                    }
                }
            }
        }
    }
}

fn run(
    ctx: &Context<'_>,
    state: &mut State,
    progress: &dyn Fn(f64),
) -> Result<(), TrajectoryError> {
    let period = ctx.path.period();
    let h_max = period * ctx.options.max_step_fraction;
    let h_min = period * 1e-13;
    let mut t = 0.0;
    let mut q = ctx.q0.clone();
    let mut k1 = ctx.rhs(0.0, &q).map_err(at(0.0))?;
    state.observe(ctx, 0.0, &q, &k1).map_err(at(0.0))?;
    let mut det_prev = match ctx.constrained {
        Some(c) => {
            let reg = c.regularity(&q).map_err(at(0.0))?;
            if reg.ratio < ctx.options.singular_ratio {
                return Err(ctx.singular(0.0, Some(&q), reg.det));
            }
            Some(reg.det)
        }
        None => None,
    };
    let mut h = match ctx.options.integrator {
        Integrator::Rk4 { step } => step,
        Integrator::DormandPrince { .. } => h_max.min(period * 1e-3),
    };
    let mut cycle_steps = 0;
    for (t_event, is_cycle_end) in ctx.events() {
        while t < t_event {
            let remaining = t_event - t;
            let mut h_try = h.min(h_max);
            let lands = h_try >= remaining * (1.0 - 1e-12);
            if lands {
                h_try = remaining;
            }
            let (q_new, k_new) = match step(ctx, t, &q, &k1, h_try, lands, &mut h, h_min) {
                Step::Accepted(q_new, k_new) => (q_new, k_new),
                Step::Retry => {
                    state.run.rejected += 1;
                    continue;
                }
                Step::Failed(TrajectoryError::StepSize { time, step }) => {
                    // A collapsing step at a near-singular extended matrix is that singularity.
                    if let Some(c) = ctx.constrained {
                        if let Ok(reg) = c.regularity(&q) {
                            if reg.ratio < ctx.options.singular_ratio.sqrt() {
                                return Err(ctx.singular(time, Some(&q), reg.det));
                            }
                        }
                    }
                    return Err(TrajectoryError::StepSize { time, step });
                }
                Step::Failed(e) => return Err(e),
            };
            let t_new = if lands { t_event } else { t + h_try };
            if !q_new.iter().all(|v| v.is_finite()) {
                return Err(at(t_new)(SolveError::NonFinite("q")));
            }
            if let (Some(c), Some(before)) = (ctx.constrained, det_prev) {
                let reg = c.regularity(&q_new).map_err(at(t_new))?;
                let after = reg.det;
                if before * after <= 0.0 || !after.is_finite() {
                    let (error, stop) = ctx.locate_crossing(c, t, &q, &k1, h_try, before);
                    if let Some(q_stop) = stop {
                        state.observe_stop(ctx, &q_stop);
                    }
                    return Err(error);
                }
                if reg.ratio < ctx.options.singular_ratio {
                    state.observe_stop(ctx, &q_new);
                    return Err(ctx.singular(t_new, Some(&q_new), after));
                }
                det_prev = Some(after);
            }
            t = t_new;
            q = q_new;
            k1 = k_new;
            state.run.steps += 1;
            state.observe(ctx, t, &q, &k1).map_err(at(t))?;
            cycle_steps += 1;
            if cycle_steps > ctx.options.max_steps_per_cycle {
                return Err(TrajectoryError::StepLimit { time: t, steps: cycle_steps });
            }
            if let Some(violation) = state.check_limits(ctx, t, &q) {
                if ctx.options.limit_policy == LimitPolicy::Error {
                    return Err(violation);
                }
            }
            progress(t);
        }
        if is_cycle_end {
            state.run.metrics.closure_error.push(closure_error(&q, &ctx.q0, &ctx.options.periodic));
            state.run.cycle_starts.push(q.clone());
            cycle_steps = 0;
        }
    }
    let (x_end, _) = ctx.path.sample(t);
    let end = ctx.model.point(&q).and_then(|x| x_end.minus(&x)).map_err(at(t))?;
    state.run.metrics.end_error = Some(end.norm());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::derivation::Derivation;
    use crate::kinematics::Chain;
    use crate::objective::Objective;
    use crate::solve::{Law, LawSettings, Laws};
    use crate::trajectory::{initial_configuration, Ellipse, Polyline};
    use crate::Graph;

    /// The paper's planar 3R with g = sin²q2 + sin²q3, the extended Jacobian, and the start
    /// on `path` from `guess`.
    fn planar3r_on(
        path: &dyn Path,
        guess: [f64; 3],
    ) -> (Laws, Box<dyn VelocitySolver>, DVector<f64>) {
        let mut g = Graph::new();
        let (chain, task) = Chain::preset(&mut g, "planar3r").unwrap();
        let model = chain.model(&mut g, task).unwrap();
        let d = Derivation::new(&mut g, model, Objective::parse("sin_sq(2,3)").unwrap()).unwrap();
        let laws = Laws::new(&g, &d, &[]).unwrap();
        let law = laws.build(Law::ExtendedJacobian, &LawSettings::default()).unwrap();
        let (x0, _) = path.sample(0.0);
        let q0 =
            initial_configuration(laws.model(), &x0, &DVector::from_row_slice(&guess)).unwrap().q;
        (laws, law, q0)
    }

    #[test]
    fn the_step_budget_is_per_cycle_and_long_runs_keep_a_bounded_trace() {
        let circle = Ellipse::circle(&[1.5, 0.0], 0.5, TAU).unwrap();
        let (laws, law, q0) = planar3r_on(&circle, [-0.9, 1.2, 0.9]);
        // RK4 at T/40 (below the longest step T/32): exactly 40 steps a cycle, 240 in all.
        let mut options =
            Options::default().with_cycles(6).with_integrator(Integrator::Rk4 { step: TAU / 40.0 });
        options.max_steps_per_cycle = 40;
        options.max_samples = 50;
        let run = simulate(&*law, laws.model(), &circle, &q0, &options).unwrap();
        assert!(run.stopped.is_none(), "{:?}", run.stopped);
        assert_eq!((run.steps, run.metrics.closure_error.len()), (240, 6));
        // 241 points thinned to every 8th step: t = 0, T/5, …, 6T, within the bound.
        let times: Vec<f64> = run.samples.iter().map(|s| s.t).collect();
        assert!(times.len() < 50 && times.len() > 25, "{} samples", times.len());
        assert_eq!(times[0], 0.0);
        assert!((times[times.len() - 1] - 6.0 * TAU).abs() < 1e-9, "{times:?}");
        assert!(times.windows(2).all(|w| w[1] > w[0]));
        // Whatever the bound, the trace ends at the last step, q_final.
        let last = run.q_final().clone();
        for max_samples in [2, 3, 7, 16, 24, 61] {
            options.max_samples = max_samples;
            let thinned = simulate(&*law, laws.model(), &circle, &q0, &options).unwrap();
            let t_last = thinned.samples.last().map(|s| s.t);
            assert_eq!(t_last, Some(6.0 * TAU), "max_samples {max_samples}");
            assert!(thinned.samples.len() <= max_samples, "max_samples {max_samples}");
            assert_eq!(thinned.q_final(), &last, "max_samples {max_samples}");
        }
        options.max_samples = 50;
        // The end error is the tracking error at t = 6T: within RK4's error of a few 1e-9.
        let end = run.metrics.end_error.unwrap();
        assert!(end <= run.metrics.tracking_error_max && end < 1e-6, "{end}");
        // A cycle that needs more steps than the budget stops within the first cycle.
        options.max_steps_per_cycle = 30;
        let run = simulate(&*law, laws.model(), &circle, &q0, &options).unwrap();
        assert!(
            matches!(run.stopped, Some(TrajectoryError::StepLimit { steps: 31, time }) if time < TAU),
            "{:?}",
            run.stopped
        );
        assert_eq!(run.metrics.end_error, None);
    }

    #[test]
    fn min_det_je_includes_the_point_where_the_run_stops() {
        // Example 5.1: a line through the origin meets q2 = q3 = 2π/3 at half time, where the
        // extended Jacobian stops; the smallest |det J_e| seen is the one it stops on.
        let line = Polyline::segment(&[1.2, 0.3], &[-1.2, -0.3], TAU).unwrap();
        let (laws, law, q0) = planar3r_on(&line, [0.3, 1.4, 1.4]);
        let run = simulate(&*law, laws.model(), &line, &q0, &Options::default()).unwrap();
        let Some(TrajectoryError::Solve { source: SolveError::Algorithmic { det, .. }, .. }) =
            run.stopped
        else {
            panic!("{:?}", run.stopped)
        };
        // The law's J_e and the model's are the same matrix: equal to rounding.
        let reported = det.abs();
        assert!(reported < 1e-8, "{reported}");
        let min = run.metrics.min_abs_det_je;
        assert!((min - reported).abs() <= 1e-6 * reported, "{min} vs {reported}");
    }

    #[test]
    fn closure_error_wraps_periodic_joints_only() {
        let q0 = DVector::from_vec(vec![0.1, 0.2]);
        let q = DVector::from_vec(vec![0.1 + TAU + 1e-3, 0.2 + TAU]);
        assert!((closure_error(&q, &q0, &[true, true]) - 1e-3).abs() < 1e-12);
        assert!((closure_error(&q, &q0, &[true, false]) - (1e-6 + TAU * TAU).sqrt()).abs() < 1e-9);
        assert!(
            (closure_error(&q, &q0, &[]) - closure_error(&q, &q0, &[false, false])).abs() == 0.0
        );
    }
}
