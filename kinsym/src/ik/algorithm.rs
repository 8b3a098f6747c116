//! The two phases of [`solve`] and the pseudoinverse-Newton baseline [`pinv_newton`].

use std::cell::Cell;
use std::time::Instant;

use nalgebra::SMatrix;

use super::linear::{broyden, damped_step, damped_step_with, gram, solve_square, transpose_times};
use super::rng::SplitMix64;
use super::task::TaskSpace;
use super::{Budget, IkError, IkOptions, IkSolution, Kernels};
use crate::solve::hadamard_ratio;

type Value<K, const N: usize, const M: usize> = <<K as Kernels<N, M>>::Task as TaskSpace<M>>::Value;

/// The cosine between e and the range of J (|Jᵀe| / (|J| |e|)) below which a stalled phase 1
/// has stopped at a stationary point of the error. A stall (no 2 % decrease in
/// `stall_iterations` Levenberg–Marquardt steps) far from one is rare; this separates a target
/// out of reach (closest approach: e orthogonal to what the joints can do) from a run stuck
/// at the limits.
const STATIONARY: f64 = 1e-3;
/// How close (radians, to first order) G = 0 must be for phase 2 to stop.
const G_DISTANCE: f64 = 1e-10;
/// Gauss–Newton corrections onto the fibre after a phase-2 step.
const CORRECTIONS: usize = 4;
/// How close to the fibre (every component of the task error) a scaled phase-2 step is
/// corrected before its merit is compared: the Newton steps after it remove the rest (phase 2
/// ends only at a task error of 1e-12). Against 1e-12 this took 1–2 % off the instructions of
/// a query under TRAC-IK's protocol (1 000 queries, callgrind), with the same solve and
/// extremal rates.
const ON_FIBRE: f64 = 1e-6;
/// How close to the fibre the steps of [`Query::other_root`]'s walk are corrected: the walk
/// only looks for a sign change of G, and phase 2 from where it finds one corrects the rest.
/// Against [`ON_FIBRE`] (three to four corrections a step instead of one or two), and with the
/// walk stopped where a predicted step already leaves the limits, this took 4–8 % off the
/// instructions of a query under TRAC-IK's protocol (1 000 queries, callgrind; most with
/// `manipulability2`, whose walks are longest), with the same solve and extremal rates.
const WALK_ON_FIBRE: f64 = 1e-3;
/// A Newton step of phase 2 that moves a joint more than this (two full turns, radians) points
/// at no root within any joint's limits: J_e is nearly singular because G has a fold along the
/// fibre here (its slope along the fibre vanishes short of G = 0), and the halved steps would
/// only creep along it. Phase 2 gives up there (after evaluating a Broyden-updated J_e
/// exactly). Under TRAC-IK's protocol (2 000 queries, callgrind) this took 9 % and 6 % off
/// the instructions of a query with `manipulability2` (iiwa 14, Panda; 2 % with
/// `joint_centering`), with the same extremal shares (±0.05 points): the runs it ends took up
/// to twelve halvings, each with corrections onto the fibre, and then failed anyway.
const FOLD_STEP: f64 = 4.0 * std::f64::consts::PI;
/// A phase-2 step this small (radians, every joint) has converged.
const NEWTON_CONVERGED: f64 = 1e-12;
/// How many random configurations a restart of phase 1 draws to start from the nearest (by
/// [`TaskSpace::distance_sq`]); each costs f. Under TRAC-IK's protocol (1 000 queries,
/// callgrind), once slow runs holding a joint restart early ([`SLOW_WINDOW`]) and restarts are
/// about twice as frequent on the Panda, 4 took 5–6 % off the Panda's instructions a query
/// against 8 (and 0.5 % off the iiwa 14's); 3 did as well, 1, 2 and 12 worse. (Before that
/// change 8 had been best, 4–8 % below a single draw.) The solve and extremal rates stayed
/// within ±0.2 points.
const RESTART_CANDIDATES: usize = 4;
/// The most a phase-1 step moves any joint (radians; metres for a prismatic joint), on top of
/// the damping: from a far start the first, lightly damped steps are long, and clamping them
/// pins joints at their bounds where the run then stalls. Under TRAC-IK's protocol (2 000
/// queries, callgrind) 1 rad took 3–8 % off the instructions of a query (phase-1 iterations
/// from the midpoint seed: iiwa 14 11.8 → 9.8, Panda 24.6 → 21.9; 0.3–2 rad did less).
const MAX_REACH_STEP: f64 = 1.0;
/// A phase-1 run is at a constrained stationary point, and restarts without waiting for
/// `stall_iterations`, when (from its third iteration on, above the tolerance's bound on ‖e‖²)
/// a joint is held at its bound and the linear model of the other joints' nearly undamped step
/// (λ at most [`HELD_DAMPING`] times the scale of JJᵀ) predicts less than this share of
/// decrease of ‖e‖², and the step, tried anyway, did not take 2 % off: the joints still free cannot reduce the error,
/// to first order, and the held ones would have to leave the box. (A nearly singular J whose
/// step still reduces the model is not such a point.) On the Panda this took about 10 % off
/// the instructions of a query, with the same number of restarts: the runs it cuts short
/// stalled anyway.
const HELD_STALL_GAIN: f64 = 0.05;
/// The damping (relative to the largest diagonal entry of JJᵀ) below which [`HELD_STALL_GAIN`]
/// applies: with more, a small predicted decrease may be the damping's.
const HELD_DAMPING: f64 = 1e-2;
/// The damping λ of a phase-1 run's first step, relative to the largest diagonal entry of JJᵀ
/// (then divided by 3 after each accepted step, multiplied by 4 after each rejected one).
/// Under TRAC-IK's protocol (2 000 queries, callgrind, two sets of targets) 2e-2 took 7 % off
/// the instructions of a Panda query and 4–5 % off an iiwa 14 one against 1e-3, with the same
/// solve and extremal rates (within ±0.3 points), fewer iterations and no more restarts.
/// (1e-2, 3e-2 and 5e-2 did about as well, 1e-4 worse; dividing by 2 or multiplying by 10
/// instead changed iterations by less than 2 %.)
const INITIAL_DAMPING: f64 = 2e-2;
/// A phase-1 run restarts when the step it just accepted holds a joint at a bound and its last
/// `SLOW_WINDOW` accepted steps together did not take ‖e‖² down by the factor
/// [`SLOW_DECREASE`]. On the Panda most runs that hold a joint crawl along the bounds towards a
/// constrained stationary point, where [`HELD_STALL_GAIN`] ended them after 12 iterations on
/// average (a quarter of a query's iterations went into such runs), while a run that reaches
/// the target with a joint held converges fast once the held joints are the right ones.
/// Rejected steps, which only raise λ, do not count (counting them restarted runs that were
/// about to converge). Under TRAC-IK's protocol (1 000 queries, callgrind) this took 3–4 % off
/// the Panda's instructions a query (about 8 % of its iterations, for 0.2 more restarts), with
/// the same solve and extremal rates. (Windows of 2 to 4 and factors of 0.1 to 0.5 did about
/// as well; a window of 2 restarted a converging planar run in the tests.)
const SLOW_WINDOW: usize = 3;
/// See [`SLOW_WINDOW`].
const SLOW_DECREASE: f64 = 0.5;
/// How many failed phase-1 answers [`solve`] remembers; see [`SAME_STRETCH`].
const FAILED_MEMORY: usize = 8;
/// A later phase-1 answer within this distance (radians, every joint) of one whose phase 2 and
/// walk failed goes straight to the next attempt, without phase 2: it lies on the same stretch
/// of the fibre within the limits, where they would fail again. Under TRAC-IK's protocol
/// (4 000 queries) such answers were about a fifth of the Panda's later attempts, and 2–5 % of
/// them reached G = 0 (against about 60 % of the others); skipping them took 1–4 % off the
/// instructions of a query (1 000 queries, callgrind), the extremal share within 0.1 points.
const SAME_STRETCH: f64 = 0.6;
/// The clock is read once in `CLOCK_EVERY` iterations only (a few microseconds apart; the
/// budget is overrun by at most that): reading it at every iteration took about 3 % of a Panda
/// query's time (side-by-side runs, 4 000 queries).
const CLOCK_EVERY: u32 = 4;
/// A full turn.
const TURN: f64 = 2.0 * std::f64::consts::PI;
/// The most steps [`Query::other_root`] walks along the fibre (at 0.25 rad a step, about two
/// full turns of the joint that moves most).
const WALK_STEPS: usize = 50;

/// The configuration for `target` nearest the extremal set: phase 1 reaches the target from
/// `seed` (restarting from random configurations when it stalls), phase 2 moves along the fibre
/// onto G = 0. See the module documentation for the method and [`IkError`] for failures.
pub fn solve<K, const N: usize, const M: usize>(
    kernels: &K,
    target: &Value<K, N, M>,
    seed: &[f64; N],
    options: &IkOptions,
) -> Result<IkSolution<N>, IkError>
where
    K: Kernels<N, M>,
{
    let query = Query::new(kernels, target, seed, options)?;
    let mut rng = query.rng();
    let mut q = *seed;
    let mut counts = Counts::default();
    let mut best = Best::none();
    let mut first = None;
    // The phase-1 answers whose phase 2 and walk failed (the last FAILED_MEMORY of them).
    let mut failed = [[f64::NAN; N]; FAILED_MEMORY];
    for attempt in 0..options.extremal_attempts.max(1) {
        loop {
            match query.reach(&mut q, &mut counts, &mut best) {
                Reach::Converged => break,
                Reach::Stalled => {
                    counts.restarts += 1;
                    q = query.restart(&mut rng);
                }
                // Out of budget: the first configuration within tolerance, if there is one.
                Reach::Out(budget) => {
                    return match first {
                        Some(reached) => Ok(query.solution(reached, counts, false)),
                        None => Err(best.error(budget, counts.restarts)),
                    };
                }
            }
        }
        let reached = q;
        first.get_or_insert(reached);
        if !options.extremal {
            break;
        }
        // A phase-1 answer near one whose phase 2 failed lies on the same stretch of the fibre
        // within the limits, where phase 2 and the walk would fail again.
        let near = |p: &[f64; N]| p.iter().zip(&q).all(|(a, b)| (a - b).abs() < SAME_STRETCH);
        if failed.iter().any(near) {
            counts.restarts += 1;
            q = query.restart(&mut rng);
            continue;
        }
        failed[attempt as usize % FAILED_MEMORY] = q;
        let from = q;
        // F and J_e at the phase-1 answer, where phase 2 starts and, if it fails, the walk.
        if let Some(start) = query.start(&from) {
            if query.extremise_from(&mut q, start, &mut counts) {
                return Ok(query.solution(q, counts, true));
            }
            // Newton headed for a root outside the limits (or met a singular J_e): with r = 1
            // the fibre is a curve, and the next root the other way along it may lie within
            // them.
            q = from;
            if query.other_root_from(&mut q, start, &mut counts) {
                return Ok(query.solution(q, counts, true));
            }
        }
        // Neither way along the fibre led to a root within the limits: another phase-1
        // answer, from a random configuration, may lie on a branch of the fibre that has one.
        counts.restarts += 1;
        q = query.restart(&mut rng);
    }
    let reached = first.unwrap_or(q);
    Ok(query.solution(reached, counts, false))
}

/// The damping of [`pinv_newton`]'s pseudoinverse, λ in Jᵀ(JJᵀ + λI)⁻¹: singular values of J
/// well above √λ = 1e-5 are inverted as they are, those below it are damped out, as KDL's
/// `ChainIkSolverVel_pinv` zeroes singular values below its default eps = 1e-5 (an undamped
/// inverse fails outright at a singular seed such as the iiwa's straight-up midpoint).
const PINV_DAMPING: f64 = 1e-10;

/// The KDL-style baseline (`ChainIkSolverPos_NR_JL`): Newton with the pseudoinverse,
/// q ← clamp(q + J⁺e) with J⁺ ≈ Jᵀ(JJᵀ + λI)⁻¹ (λ = 1e-10, see `PINV_DAMPING`), from `seed`
/// only (no restarts), until the tolerance, the iteration budget or the time budget. It does
/// not look for G = 0 (`extremal` is false).
pub fn pinv_newton<K, const N: usize, const M: usize>(
    kernels: &K,
    target: &Value<K, N, M>,
    seed: &[f64; N],
    options: &IkOptions,
) -> Result<IkSolution<N>, IkError>
where
    K: Kernels<N, M>,
{
    let query = Query::new(kernels, target, seed, options)?;
    let mut q = *seed;
    let mut counts = Counts::default();
    let mut best = Best::none();
    loop {
        let current = kernels.forward(&q);
        let norms = K::Task::error_norms(&current, target);
        best.offer(norms, false);
        if query.within(norms) {
            return Ok(query.solution(q, counts, false));
        }
        if let Some(budget) = query.out_of_budget(&counts) {
            return Err(best.error(budget, 0));
        }
        counts.iterations += 1;
        let e = K::Task::error(&current, target);
        let j = kernels.jacobian(&q);
        let Some(step) = damped_step(&j, &e, PINV_DAMPING) else {
            return Err(best.error(Budget::Iterations, 0));
        };
        let trial = query.clamp(add(&q, &step, 1.0));
        if !trial.iter().all(|v| v.is_finite()) {
            return Err(best.error(Budget::Iterations, 0));
        }
        q = trial;
    }
}

/// A point on the fibre from [`Query::back_to_fibre`], with its task error and J.
type Fibre<const N: usize, const M: usize> = ([f64; N], [f64; M], [[f64; N]; M]);

/// A phase-1 step from [`Query::bounded_step`].
struct BoundedStep<const N: usize, const M: usize> {
    /// δ.
    step: [f64; N],
    /// When a joint is held at its bound, J of the free joints: the held ones' columns zeroed.
    free: Option<[[f64; N]; M]>,
}

/// Iterations and restarts so far.
#[derive(Clone, Copy, Debug, Default)]
struct Counts {
    iterations: u32,
    restarts: u32,
}

/// How one phase-1 run ended.
enum Reach {
    /// Within tolerance.
    Converged,
    /// The error stopped decreasing, or the run is at a constrained stationary point.
    Stalled,
    /// A budget ran out.
    Out(Budget),
}

/// The best errors seen, for the failure report.
struct Best {
    norms: (f64, f64),
    /// Whether the run that found them stopped where the error's gradient vanishes.
    stationary: bool,
}

impl Best {
    fn none() -> Best {
        Best { norms: (f64::INFINITY, f64::INFINITY), stationary: false }
    }

    fn offer(&mut self, norms: (f64, f64), stationary: bool) {
        if norms.0.max(norms.1) < self.norms.0.max(self.norms.1) {
            self.norms = norms;
            self.stationary = stationary;
        }
    }

    /// The failure: unreachable when the best configuration found is a stationary point of
    /// the error (the closest the arm comes, locally) and restarts found nothing better.
    fn error(&self, budget: Budget, restarts: u32) -> IkError {
        let (position_error, orientation_error) = self.norms;
        if self.stationary && restarts > 0 {
            IkError::Unreachable { position_error, orientation_error, restarts }
        } else {
            IkError::Exhausted { budget, position_error, orientation_error, restarts }
        }
    }
}

/// One checked query.
struct Query<'a, K: Kernels<N, M>, const N: usize, const M: usize> {
    kernels: &'a K,
    target: &'a Value<K, N, M>,
    seed: &'a [f64; N],
    options: &'a IkOptions,
    limits: [(f64, f64); N],
    start: Instant,
    /// The iteration count at which the clock is read next (see [`CLOCK_EVERY`]).
    next_clock: Cell<u32>,
    /// Whether the time budget was found spent (every later check says so without the clock).
    expired: Cell<bool>,
}

impl<'a, K: Kernels<N, M>, const N: usize, const M: usize> Query<'a, K, N, M> {
    /// Checks the options, the target, the limits and the seed.
    fn new(
        kernels: &'a K,
        target: &'a Value<K, N, M>,
        seed: &'a [f64; N],
        options: &'a IkOptions,
    ) -> Result<Self, IkError> {
        check_options(options)?;
        K::Task::check(target)?;
        if !seed.iter().all(|v| v.is_finite()) {
            return Err(IkError::NonFinite("the seed"));
        }
        let limits = kernels.limits();
        for (i, (&value, &(lower, upper))) in seed.iter().zip(&limits).enumerate() {
            // NaN limits fail this test too.
            if !(lower <= value && value <= upper) {
                return Err(IkError::SeedOutsideLimits { joint: i + 1, value, lower, upper });
            }
        }
        Ok(Query {
            kernels,
            target,
            seed,
            options,
            limits,
            start: Instant::now(),
            next_clock: Cell::new(0),
            expired: Cell::new(false),
        })
    }

    /// The restarts' generator, from the bits of the target and the seed.
    fn rng(&self) -> SplitMix64 {
        let mut values = [0.0; 32];
        let mut k = 0;
        K::Task::for_each(self.target, &mut |v| {
            if k < values.len() {
                values[k] = v;
                k += 1;
            }
        });
        SplitMix64::from_values(values[..k].iter().chain(self.seed.iter()))
    }

    /// A configuration drawn uniformly from the limits ([−π, π] for an unlimited joint). (Draws
    /// from the middle 70 % of each range took 2–4 % off the iiwa 14's instructions but left
    /// the Panda's targets near its limits harder to reach: one of 10 000 ran out of time.)
    fn random(&self, rng: &mut SplitMix64) -> [f64; N] {
        let mut q = [0.0; N];
        for (qi, &(lower, upper)) in q.iter_mut().zip(&self.limits) {
            let (lo, hi) = if lower.is_finite() && upper.is_finite() {
                (lower, upper)
            } else {
                (-std::f64::consts::PI, std::f64::consts::PI)
            };
            *qi = (lo + (hi - lo) * rng.unit()).clamp(lower, upper);
        }
        q
    }

    /// Where phase 1 restarts: of [`RESTART_CANDIDATES`] configurations drawn by
    /// [`Self::random`], the one nearest the target by [`TaskSpace::distance_sq`] (a draw
    /// costs f, about a hundredth of a stalled run; a start nearer the target stalls less
    /// often).
    fn restart(&self, rng: &mut SplitMix64) -> [f64; N] {
        let cost = |q: &[f64; N]| K::Task::distance_sq(&self.kernels.forward(q), self.target);
        let mut best = self.random(rng);
        let mut lowest = cost(&best);
        for _ in 1..RESTART_CANDIDATES {
            let q = self.random(rng);
            let c = cost(&q);
            // NaN costs lose every comparison.
            if c < lowest || !lowest.is_finite() {
                (best, lowest) = (q, c);
            }
        }
        best
    }

    fn clamp(&self, mut q: [f64; N]) -> [f64; N] {
        for (qi, &(lower, upper)) in q.iter_mut().zip(&self.limits) {
            *qi = qi.clamp(lower, upper);
        }
        q
    }

    fn within_limits(&self, q: &[f64; N]) -> bool {
        q.iter().zip(&self.limits).all(|(v, &(lower, upper))| lower <= *v && *v <= upper)
    }

    fn within(&self, (position, orientation): (f64, f64)) -> bool {
        position <= self.options.tolerance && orientation <= self.options.tolerance
    }

    fn out_of_budget(&self, counts: &Counts) -> Option<Budget> {
        if counts.iterations >= self.options.max_iterations {
            Some(Budget::Iterations)
        } else if self.expired.get() {
            Some(Budget::Time)
        } else if counts.iterations >= self.next_clock.get() {
            self.next_clock.set(counts.iterations.saturating_add(CLOCK_EVERY));
            let expired = self.start.elapsed().as_secs_f64() > self.options.time_limit;
            self.expired.set(expired);
            expired.then_some(Budget::Time)
        } else {
            None
        }
    }

    /// Phase 1 from `q`: Levenberg–Marquardt on the task error, iterates clamped to the limits.
    fn reach(&self, q: &mut [f64; N], counts: &mut Counts, best: &mut Best) -> Reach {
        let kernels = self.kernels;
        // f and J come from one program at every trial (J is needed where a trial is
        // accepted, which is most of the time): the iterate's in `slots[at]`, a trial's in the
        // other, so that accepting a trial flips `at` instead of moving f and J (half a
        // kilobyte for a 7-joint pose) into place. With the held-joint copies made only where
        // a joint is held, this took 2–3 % off the instructions of a query (callgrind, TRAC-IK's
        // protocol, the same iterates).
        let first = kernels.forward_jacobian(q);
        let mut slots = [first, first];
        let mut at = 0;
        // JJᵀ, kept with J: a rejected trial changes only λ.
        let mut jjt = gram(&first.1);
        let mut e = K::Task::error(&first.0, self.target);
        let mut cost = norm_sq(&e);
        if !cost.is_finite() {
            return Reach::Stalled;
        }
        let mut lambda = f64::NAN;
        let mut reference = cost;
        let mut since = 0;
        let mut run = 0;
        // ‖e‖² after each of the last SLOW_WINDOW accepted steps (slot accepts % SLOW_WINDOW).
        let mut recent = [f64::INFINITY; SLOW_WINDOW];
        let mut accepts = 0;
        // Within tolerance, every component of the error in the target's frame is at most
        // `tolerance`, and the frame change keeps the length of each 3-vector, so ‖e‖² is at
        // most M·tolerance²: above that (1 % for rounding) the target-frame norms, a rotation
        // log of their own, need not be computed.
        let bound = 1.01 * M as f64 * self.options.tolerance * self.options.tolerance;
        let norms_of = |current: &Value<K, N, M>| K::Task::error_norms(current, self.target);
        loop {
            let [first, second] = &mut slots;
            let ((current, j), trial_slot) =
                if at == 0 { (&*first, second) } else { (&*second, first) };
            if cost <= bound {
                let norms = norms_of(current);
                if self.within(norms) {
                    best.offer(norms, false);
                    return Reach::Converged;
                }
            }
            if let Some(budget) = self.out_of_budget(counts) {
                best.offer(norms_of(current), false);
                return Reach::Out(budget);
            }
            counts.iterations += 1;
            run += 1;
            let scale = largest_diagonal(&jjt);
            if !(scale.is_finite() && scale > 0.0) {
                best.offer(norms_of(current), false);
                return Reach::Stalled;
            }
            if lambda.is_nan() {
                lambda = INITIAL_DAMPING * scale;
            }
            let step = self.bounded_step(q, j, &jjt, &e, lambda);
            let held_stationary = run >= 3
                && cost > bound
                && lambda <= HELD_DAMPING * scale
                && step.as_ref().is_some_and(|bounded| {
                    bounded.free.as_ref().is_some_and(|free| {
                        model_left(free, &bounded.step, &e) >= (1.0 - HELD_STALL_GAIN) * cost
                    })
                });
            let mut accepted = false;
            if let Some(BoundedStep { step, .. }) = step {
                let shorten = (MAX_REACH_STEP / max_abs(&step)).min(1.0);
                let trial = self.clamp(add(q, &step, shorten));
                *trial_slot = kernels.forward_jacobian(&trial);
                let te = K::Task::error(&trial_slot.0, self.target);
                let tc = norm_sq(&te);
                if tc < cost && trial.iter().all(|v| v.is_finite()) {
                    (*q, e, cost) = (trial, te, tc);
                    jjt = gram(&trial_slot.1);
                    at = 1 - at;
                    accepted = true;
                }
            }
            // A run that holds a joint and has not halved ‖e‖² in its last SLOW_WINDOW
            // accepted steps (rejected ones only raise λ).
            let mut slow = false;
            if accepted {
                lambda = (lambda / 3.0).max(1e-12 * scale);
                if cost < 0.98 * reference {
                    reference = cost;
                    since = 0;
                } else {
                    since += 1;
                }
                let held = step.as_ref().is_some_and(|bounded| bounded.free.is_some());
                let slot = &mut recent[accepts % SLOW_WINDOW];
                slow = held && cost > SLOW_DECREASE * *slot;
                *slot = cost;
                accepts += 1;
            } else {
                lambda *= 4.0;
                since += 1;
            }
            if slow
                || since >= self.options.stall_iterations
                || run >= self.options.restart_iterations
                // Unless the trial, taken anyway, made progress after all.
                || (held_stationary && since > 0)
            {
                // Jᵀe at the iterate, only here.
                let grad = transpose_times(&slots[at].1, &e);
                let stationary = norm_sq(&grad).sqrt() <= STATIONARY * (scale * cost).sqrt();
                best.offer(norms_of(&slots[at].0), stationary);
                return Reach::Stalled;
            }
        }
    }

    /// The Levenberg–Marquardt step δ = Jᵀ(JJᵀ + λI)⁻¹e with an active set for the limits: a
    /// joint at a bound that δ would push further out is held (its column of J zeroed, so that
    /// δ leaves it alone) and the step recomputed, until no held joint is pushed out. Without
    /// it, clamping cuts such a step short again and again and the run stalls; with it the
    /// other joints make up for the blocked one (on the iiwa 14 under TRAC-IK's protocol,
    /// phase 1 alone went from 40 to 13 iterations a query, restarts from 0.35 to 0.10).
    fn bounded_step(
        &self,
        q: &[f64; N],
        j: &[[f64; N]; M],
        jjt: &[[f64; M]; M],
        e: &[f64; M],
        lambda: f64,
    ) -> Option<BoundedStep<N, M>> {
        let mut step = damped_step_with(jjt, j, e, lambda)?;
        let pushed_out = |i: usize, step: &[f64; N]| {
            let (lower, upper) = self.limits[i];
            (q[i] <= lower && step[i] < 0.0) || (q[i] >= upper && step[i] > 0.0)
        };
        // Most steps hold no joint: J and JJᵀ are copied only for one that does.
        if !(0..N).any(|i| pushed_out(i, &step)) {
            return Some(BoundedStep { step, free: None });
        }
        let (mut j, mut jjt) = (*j, *jjt);
        let mut any_held = false;
        // Each pass holds at least one more joint, so N passes are enough.
        for _ in 0..N {
            let mut held = false;
            for i in 0..N {
                if pushed_out(i, &step) && j.iter().any(|row| row[i] != 0.0) {
                    // JJᵀ without column i: minus its outer product.
                    for (r, out) in jjt.iter_mut().enumerate() {
                        for (c, v) in out.iter_mut().enumerate() {
                            *v -= j[r][i] * j[c][i];
                        }
                    }
                    j.iter_mut().for_each(|row| row[i] = 0.0);
                    held = true;
                }
            }
            if !held {
                break;
            }
            any_held = true;
            step = damped_step_with(&jjt, &j, e, lambda)?;
        }
        Some(BoundedStep { step, free: any_held.then_some(j) })
    }

    /// F = [e; −G] at q (N values), or `None` when it is not finite.
    fn residual(&self, q: &[f64; N]) -> Option<[f64; N]> {
        self.residual_with(q, None)
    }

    /// [`Self::residual`] with the task error at q when it is known already.
    fn residual_with(&self, q: &[f64; N], e: Option<[f64; M]>) -> Option<[f64; N]> {
        let m = M.min(N);
        let mut f = [0.0; N];
        let e = e.unwrap_or_else(|| K::Task::error(&self.kernels.forward(q), self.target));
        f[..m].copy_from_slice(&e[..m]);
        self.kernels.constraint(q, &mut f[m..]);
        for v in &mut f[m..] {
            *v = -*v;
        }
        f.iter().all(|v| v.is_finite()).then_some(f)
    }

    /// Phase 2 from `q` (within tolerance): Newton on F = [e; −G] with J_e, each step scaled to
    /// [`IkOptions::max_newton_step`] and then halved until the merit ‖F‖² decreases, each
    /// G_k weighed by 1/‖∂G_k/∂q‖² (so that it counts as its distance to G_k = 0 in radians,
    /// like the task error; the Newton direction is a descent direction of any such weighted
    /// merit, so this ends unless J_e is singular). True when it converged within the limits
    /// with J_e regular all the way and the target still within tolerance; `q` is then the
    /// root.
    ///
    /// Two savings. Every step, scaled or full, is tried first without the corrections onto
    /// the fibre: Newton removes the second-order task error it leaves at the next step, and
    /// under the weighted merit that error (metres and radians, squared) rarely outweighs the
    /// drop of G; the corrections are the fallback when it does (under TRAC-IK's protocol,
    /// 2 000 queries, callgrind, this took 5–14 % off the instructions of a query against
    /// correcting every scaled step, with the same solve and extremal rates). And near the
    /// root, where Newton takes full steps, J_e is not evaluated again after a step: its task
    /// rows are J at the new point (from the same program as f) and its constraint rows ∂G/∂q
    /// get Broyden's rank-one update from the step s and the change y of G,
    /// row ← row + (y − row·s) sᵀ/(sᵀs). For r = 1, det J_e is the constraint row times the
    /// null vector of J, so the update keeps, from the secant, what the step along the fibre
    /// needs: the slope of G along it. Such a step costs G instead of J_e (three to five times
    /// f and J), for about one step more (superlinear instead of quadratic convergence). After
    /// a scaled or corrected step, and before giving up when a step with updated rows fails,
    /// J_e is evaluated exactly; the convergence test reads the updated rows' norms. Under
    /// TRAC-IK's protocol (2 000 queries, callgrind) this took 4–13 % off the instructions of
    /// a query, with the same solve and extremal rates. A Newton step longer than
    /// [`FOLD_STEP`] ends the run (a fold of G, not a root, lies ahead).
    fn extremise(&self, q: &mut [f64; N], counts: &mut Counts) -> bool {
        self.start(q).is_some_and(|start| self.extremise_from(q, start, counts))
    }

    /// F and J_e at q, where [`Self::extremise_from`] and [`Self::other_root_from`] start;
    /// `None` when F is not finite.
    fn start(&self, q: &[f64; N]) -> Option<([f64; N], [[f64; N]; N])> {
        Some((self.residual(q)?, self.kernels.extended_jacobian(q)))
    }

    /// [`Self::extremise`] with F and J_e at `q` given.
    fn extremise_from(
        &self,
        q: &mut [f64; N],
        (mut f, mut je): ([f64; N], [[f64; N]; N]),
        counts: &mut Counts,
    ) -> bool {
        let m = M.min(N);
        let mut exact = true;
        for _ in 0..self.options.max_newton_iterations {
            if self.out_of_budget(counts) == Some(Budget::Time) {
                return false;
            }
            counts.iterations += 1;
            let step = solve_square(&je, &f).filter(|&(_, det)| {
                hadamard_ratio(det, &SMatrix::<f64, N, N>::from_fn(|i, j| je[i][j]))
                    > self.options.min_relative_det
            });
            let Some((delta, _)) = step else {
                if exact {
                    return false;
                }
                (je, exact) = (self.kernels.extended_jacobian(q), true);
                continue;
            };
            let largest = max_abs(&delta);
            if largest <= NEWTON_CONVERGED || self.on_extremal_set(&f, &je) {
                // The last correction is below rounding: q is the root.
                *q = add(q, &delta, 1.0);
                let norms = K::Task::error_norms(&self.kernels.forward(q), self.target);
                return self.within(norms) && self.within_limits(q);
            }
            if largest > FOLD_STEP {
                if exact {
                    return false;
                }
                (je, exact) = (self.kernels.extended_jacobian(q), true);
                continue;
            }
            let mut scale = (self.options.max_newton_step / largest).min(1.0);
            // ‖F‖² with each G_k divided by ‖∂G_k/∂q‖ (its distance to G_k = 0 in radians, to
            // first order), so that task error and constraint are weighed in comparable units.
            let mut weights = [1.0; N];
            for (w, row) in weights[m..].iter_mut().zip(&je[m..]) {
                *w = 1.0 / norm_sq(row).max(f64::MIN_POSITIVE);
            }
            let merit_of =
                |f: &[f64; N]| -> f64 { f.iter().zip(&weights).map(|(v, w)| v * v * w).sum() };
            let merit = merit_of(&f);
            // The Newton step, scaled to the step limit, is tried first as it is, without
            // corrections: Newton corrects the task error it leaves (second order in the step)
            // at the next step, and the weighted merit lets that error count in radians.
            let trial = self.fold(add(q, &delta, scale));
            let (at, j) = self.kernels.forward_jacobian(&trial);
            let e = K::Task::error(&at, self.target);
            let mut next = self
                .residual_with(&trial, Some(e))
                .filter(|tf| merit_of(tf) < merit)
                .map(|tf| (trial, tf, j));
            let full = next.is_some() && scale == 1.0;
            for _ in 0..12 {
                if next.is_some() {
                    break;
                }
                // The step without corrections was vetoed: a scaled step leaves the fibre by
                // O(step²), and Gauss–Newton on the task error brings it back before the merit
                // is compared (halving the step each time the merit still does not fall).
                next = self
                    .back_to_fibre(self.fold(add(q, &delta, scale)), ON_FIBRE, counts)
                    .and_then(|(t, e, j)| {
                        let tf = self.residual_with(&t, Some(e))?;
                        (merit_of(&tf) < merit).then_some((t, tf, j))
                    });
                scale *= 0.5;
            }
            let Some((trial, tf, j)) = next else {
                if exact {
                    return false;
                }
                (je, exact) = (self.kernels.extended_jacobian(q), true);
                continue;
            };
            if !self.within_limits(&trial) {
                return false;
            }
            if !full {
                // Far from the root (a scaled or corrected step): J_e exactly.
                (*q, f) = (trial, tf);
                (je, exact) = (self.kernels.extended_jacobian(q), true);
                continue;
            }
            // The step, with whole turns of folded joints taken out by `angle::wrap` (G is
            // periodic in them).
            let mut s = [0.0; N];
            for ((si, (t, v)), &(lower, upper)) in
                s.iter_mut().zip(trial.iter().zip(q.iter())).zip(&self.limits)
            {
                *si = if upper - lower >= TURN { crate::angle::wrap(t - v) } else { t - v };
            }
            for (k, row) in je[m..].iter_mut().enumerate() {
                // y = G(trial) − G(q); F holds −G.
                broyden(row, &s, f[m + k] - tf[m + k]);
            }
            je[..m].copy_from_slice(&j[..m]);
            exact = false;
            (*q, f) = (trial, tf);
        }
        false
    }

    /// For r = 1, the root of G along the fibre the other way from the one Newton heads for:
    /// from `q` (within tolerance) the fibre is followed, in steps of
    /// [`IkOptions::max_newton_step`] in the largest joint, against the Newton direction, each
    /// step back onto the fibre, until G changes sign; then phase 2 from there. The tangent is
    /// the null vector t of J normalised by tₚᵀt = 1 against the previous tangent tₚ (one solve
    /// of [J; tₚᵀ] t = [0; 1]), so the walk keeps its direction; the steps are corrected to
    /// [`WALK_ON_FIBRE`] only. False (with `q` unspecified) when r ≠ 1, the walk (or a step
    /// before its correction) leaves the limits, a solve fails, or [`WALK_STEPS`] steps or the
    /// time run out. On the iiwa 14 with `manipulability2` it found a root for 30 % of the
    /// queries whose first Newton run left the limits, and saved that many restarts.
    #[cfg(test)]
    fn other_root(&self, q: &mut [f64; N], counts: &mut Counts) -> bool {
        self.start(q).is_some_and(|start| self.other_root_from(q, start, counts))
    }

    /// [`Self::other_root`] with F and J_e at `q` given (phase 2 started from them: the walk
    /// evaluates nothing before its first step).
    fn other_root_from(
        &self,
        q: &mut [f64; N],
        (f, je): ([f64; N], [[f64; N]; N]),
        counts: &mut Counts,
    ) -> bool {
        if N != M + 1 {
            return false;
        }
        let mut at = *q;
        // J: the task rows of J_e.
        let mut j: [[f64; N]; M] = std::array::from_fn(|i| je[i]);
        let Some((newton, _)) = solve_square(&je, &f) else { return false };
        let sign = f[N - 1] > 0.0;
        let mut tangent = newton.map(|v| -v);
        for _ in 0..WALK_STEPS {
            if self.out_of_budget(counts) == Some(Budget::Time) {
                return false;
            }
            counts.iterations += 1;
            let mut a = [[0.0; N]; N];
            for (row, j) in a.iter_mut().zip(&j) {
                row.copy_from_slice(j);
            }
            a[N - 1] = tangent;
            let mut rhs = [0.0; N];
            rhs[N - 1] = 1.0;
            let Some((t, _)) = solve_square(&a, &rhs) else { return false };
            let largest = max_abs(&t);
            tangent = t.map(|v| v / largest);
            let stepped = self.fold(add(&at, &tangent, self.options.max_newton_step));
            if !self.within_limits(&stepped) {
                return false;
            }
            let Some((next, e, jn)) = self.back_to_fibre(stepped, WALK_ON_FIBRE, counts) else {
                return false;
            };
            if !self.within_limits(&next) {
                return false;
            }
            (at, j) = (next, jn);
            let Some(f) = self.residual_with(&at, Some(e)) else { return false };
            if (f[N - 1] > 0.0) != sign {
                *q = at;
                return self.extremise(q, counts);
            }
        }
        false
    }

    /// Whether every |G_k| is below [`G_DISTANCE`] times ‖∂G_k/∂q‖ (G = 0 lies within about
    /// that many radians, to first order: a scale-free test, where a small det J_e can keep the
    /// Newton step above rounding) and the task error is at most 1e-12 in every component.
    fn on_extremal_set(&self, f: &[f64; N], je: &[[f64; N]; N]) -> bool {
        let m = M.min(N);
        f[..m].iter().all(|v| v.abs() <= 1e-12)
            && f[m..]
                .iter()
                .zip(&je[m..])
                .all(|(g, row)| g.abs() <= G_DISTANCE * norm_sq(row).sqrt())
    }

    /// `q` moved back onto the fibre of the target: minimum-norm Gauss–Newton steps on the task
    /// error (at most [`CORRECTIONS`]) until it is below `tolerance` in every component, with the task
    /// error and J where it stopped (so that the caller does not evaluate them there again);
    /// `None` when that fails (a singular J, a non-finite value).
    fn back_to_fibre(
        &self,
        mut q: [f64; N],
        tolerance: f64,
        counts: &mut Counts,
    ) -> Option<Fibre<N, M>> {
        for pass in 0..=CORRECTIONS {
            let (f, j) = self.kernels.forward_jacobian(&q);
            let e = K::Task::error(&f, self.target);
            if pass == CORRECTIONS || e.iter().all(|v| v.abs() <= tolerance) {
                return q.iter().all(|v| v.is_finite()).then_some((q, e, j));
            }
            counts.iterations += 1;
            let step = damped_step(&j, &e, 0.0)?;
            q = add(&q, &step, 1.0);
        }
        None
    }

    /// `q` with each joint whose range spans a full turn or more moved by whole turns into its
    /// range (the same physical configuration; only such joints may cross ±π).
    fn fold(&self, mut q: [f64; N]) -> [f64; N] {
        for (v, &(lower, upper)) in q.iter_mut().zip(&self.limits) {
            if upper - lower >= TURN && v.is_finite() {
                if *v > upper {
                    *v -= TURN * ((*v - upper) / TURN).ceil();
                } else if *v < lower {
                    *v += TURN * ((lower - *v) / TURN).ceil();
                }
            }
        }
        q
    }

    /// The solution at `q` with its errors, det J_e and g.
    fn solution(&self, q: [f64; N], counts: Counts, extremal: bool) -> IkSolution<N> {
        let kernels = self.kernels;
        let (position_error, orientation_error) =
            K::Task::error_norms(&kernels.forward(&q), self.target);
        let det_je = solve_square(&kernels.extended_jacobian(&q), &[0.0; N]).map_or(0.0, |s| s.1);
        IkSolution {
            q,
            position_error,
            orientation_error,
            iterations: counts.iterations,
            restarts: counts.restarts,
            extremal,
            within_limits: self.within_limits(&q),
            det_je,
            g: kernels.objective(&q),
        }
    }
}

fn check_options(o: &IkOptions) -> Result<(), IkError> {
    let positive = |name, value: f64| {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(IkError::InvalidOption { name, value, reason: "must be finite and positive" })
        }
    };
    positive("tolerance", o.tolerance)?;
    positive("max_newton_step", o.max_newton_step)?;
    let positive_time = o.time_limit > 0.0;
    if !positive_time {
        return Err(IkError::InvalidOption {
            name: "time_limit",
            value: o.time_limit,
            reason: "must be positive (infinity for none)",
        });
    }
    if !(o.min_relative_det > 0.0 && o.min_relative_det < 1.0) {
        return Err(IkError::InvalidOption {
            name: "min_relative_det",
            value: o.min_relative_det,
            reason: "must lie in (0, 1)",
        });
    }
    if o.max_iterations == 0 || o.stall_iterations == 0 || o.restart_iterations == 0 {
        return Err(IkError::InvalidOption {
            name: if o.max_iterations == 0 {
                "max_iterations"
            } else if o.stall_iterations == 0 {
                "stall_iterations"
            } else {
                "restart_iterations"
            },
            value: 0.0,
            reason: "must be at least 1",
        });
    }
    Ok(())
}

fn add<const N: usize>(q: &[f64; N], step: &[f64; N], scale: f64) -> [f64; N] {
    let mut out = *q;
    for (o, s) in out.iter_mut().zip(step) {
        *o += scale * s;
    }
    out
}

fn norm_sq(e: &[f64]) -> f64 {
    e.iter().map(|v| v * v).sum()
}

/// The largest |v| (0 for none; NaN entries are passed over).
fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The largest diagonal entry of JJᵀ: the scale of phase 1's damping λ.
fn largest_diagonal<const M: usize>(jjt: &[[f64; M]; M]) -> f64 {
    (0..M).map(|i| jjt[i][i]).fold(0.0, f64::max)
}

/// ‖e − Jδ‖²: what the linear model of the step δ leaves of the error e.
fn model_left<const N: usize, const M: usize>(
    j: &[[f64; N]; M],
    step: &[f64; N],
    e: &[f64; M],
) -> f64 {
    j.iter()
        .zip(e)
        .map(|(row, ei)| {
            let moved: f64 = row.iter().zip(step).map(|(a, b)| a * b).sum();
            (ei - moved) * (ei - moved)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::tests::{lcg, HandPlanar3r, Watched};

    /// Phase 2 with Broyden-updated constraint rows ends on the root that plain Newton with
    /// J_e evaluated at every step reaches from the same point of the fibre, wherever that
    /// Newton converges in steps within [`IkOptions::max_newton_step`] (so that phase 2's step
    /// limit does not send it elsewhere); and for most starts it evaluates J_e once and takes
    /// at most two iterations more than that Newton takes steps, so the updates carried it
    /// (with y of the wrong sign the same roots are reached, through J_e evaluated again after
    /// failed steps, in 18 to 65 iterations).
    #[test]
    fn broyden_phase_two_reaches_the_root_of_exact_newton() {
        let options = IkOptions { time_limit: f64::INFINITY, ..IkOptions::default() };
        let (mut compared, mut saved) = (0, 0);
        let mut state = 0x5eed_u64;
        for _ in 0..200 {
            let start: [f64; 3] = std::array::from_fn(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                -2.5 + 5.0 * (state >> 11) as f64 / (1u64 << 53) as f64
            });
            let target = HandPlanar3r.forward(&start);
            // Plain Newton on F = [x ⊖ f; −G], J_e at every step, until the step is below
            // 1e-12 rad.
            let (mut newton, mut steps, mut short) = (start, 0, true);
            while steps < 50 {
                let mut g = [0.0];
                HandPlanar3r.constraint(&newton, &mut g);
                let x = HandPlanar3r.forward(&newton);
                let f = [target[0] - x[0], target[1] - x[1], -g[0]];
                let Some((d, _)) = solve_square(&HandPlanar3r.extended_jacobian(&newton), &f)
                else {
                    short = false;
                    break;
                };
                steps += 1;
                short &= d.iter().all(|v| v.abs() <= options.max_newton_step);
                newton = add(&newton, &d, 1.0);
                if d.iter().all(|v| v.abs() <= 1e-12) {
                    break;
                }
            }
            let mut g = [0.0];
            HandPlanar3r.constraint(&newton, &mut g);
            if !short || g[0].abs() > 1e-12 || newton.iter().any(|v| v.abs() > std::f64::consts::PI)
            {
                continue;
            }
            let kernels = Watched::new(HandPlanar3r.limits());
            let query = Query::new(&kernels, &target, &start, &options).unwrap();
            let mut counts = Counts::default();
            let mut root = start;
            assert!(query.extremise(&mut root, &mut counts), "{start:?}");
            let gap = root.iter().zip(&newton).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(gap < 1e-9, "{start:?}: Broyden {root:?}, Newton {newton:?}");
            compared += 1;
            saved += u32::from(kernels.extended.get() == 1 && counts.iterations <= steps + 2);
        }
        assert!(compared >= 10, "only {compared} starts compared");
        assert!(
            saved * 2 > compared,
            "only {saved} of {compared} runs were carried by the updates"
        );
    }

    /// No phase-1 trial lies more than 1 rad ([`MAX_REACH_STEP`]) in any joint from the iterate it was
    /// taken from, although the damped step from the start is longer: from the nearly
    /// stretched planar 3R, a target on the far side. Every trial is evaluated where
    /// `forward_jacobian` is called; the run is replayed from the recorded points (a trial
    /// becomes the iterate when it lowers ‖e‖², the algorithm's acceptance rule).
    #[test]
    fn phase_one_steps_are_at_most_one_radian() {
        let options = IkOptions { time_limit: f64::INFINITY, ..IkOptions::default() };
        let start = [0.2, 0.2, 0.2];
        let target = [-1.2, 1.5];
        let x = HandPlanar3r.forward(&start);
        let e = [target[0] - x[0], target[1] - x[1]];
        let j = HandPlanar3r.jacobian(&start);
        let scale = largest_diagonal(&gram(&j));
        let first = damped_step(&j, &e, INITIAL_DAMPING * scale).unwrap();
        assert!(first.iter().any(|v| v.abs() > 2.0), "{first:?}");
        let kernels = Watched::new(HandPlanar3r.limits());
        let query = Query::new(&kernels, &target, &start, &options).unwrap();
        let (mut q, mut counts, mut best) = (start, Counts::default(), Best::none());
        let end = query.reach(&mut q, &mut counts, &mut best);
        let points = kernels.jacobian_at.borrow();
        assert!(points.len() > 2);
        // Replay the run: a trial is accepted when it lowers ‖e‖², and the next is taken from
        // the iterate.
        let cost = |q: &[f64; 3]| {
            let x = HandPlanar3r.forward(q);
            (target[0] - x[0]).powi(2) + (target[1] - x[1]).powi(2)
        };
        let mut iterate = points[0];
        assert_eq!(iterate, start);
        for (k, p) in points.iter().enumerate().skip(1) {
            let moved = iterate.iter().zip(p).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(moved <= 1.0 + 1e-12, "trial {k} at {p:?} is {moved} rad from {iterate:?}");
            if cost(p) < cost(&iterate) {
                iterate = *p;
            }
        }
        assert!(matches!(end, Reach::Converged));
    }

    /// A run that a held joint keeps from the target ends at the constrained stationary point
    /// by the held-joint test ([`HELD_STALL_GAIN`]), not by running out of iterations: with
    /// the stall and restart counters out of reach, phase 1 on the planar 3R with joint 1 in
    /// [0, π/2] ends `Stalled` within 60 iterations (11 to 20 here), with joint 1 held at 0 and
    /// the error the closest approach the box allows. (From some seeds, such as [0.5, 0.3, 0.3],
    /// the run ends instead at the folded saddle, tip at (1, 0), where the free joints' gradient
    /// vanishes too and the stall counter would stop it as well.) By hand: with q1 = 0 the tip lies within 2 of (1, 0),
    /// so the target t is |t − (1, 0)| − 2 away at best (q1 > 0 only turns that circle's centre
    /// away from t, which lies below the x axis).
    #[test]
    fn a_held_joint_that_blocks_the_target_ends_the_run_at_the_closest_approach() {
        let limited = Watched::limited();
        let options = IkOptions {
            time_limit: f64::INFINITY,
            max_iterations: 60,
            stall_iterations: 1_000,
            restart_iterations: 1_000,
            ..IkOptions::default()
        };
        for (radius, angle) in [(2.9f64, -1.0f64), (2.7, -1.3), (2.95, -0.8)] {
            let target = [radius * angle.cos(), radius * angle.sin()];
            let closest = (target[0] - 1.0).hypot(target[1]) - 2.0;
            assert!(closest > 0.1, "{target:?} is within reach");
            let query = Query::new(&limited, &target, &[0.5, -0.3, 0.3], &options).unwrap();
            let (mut q, mut counts, mut best) = ([0.5, -0.3, 0.3], Counts::default(), Best::none());
            let end = query.reach(&mut q, &mut counts, &mut best);
            assert!(matches!(end, Reach::Stalled), "{target:?}: the run was not stopped");
            let reached = limited.forward(&q);
            let error = (reached[0] - target[0]).hypot(reached[1] - target[1]);
            assert!(q[0] == 0.0, "{target:?}: joint 1 not held at its bound, q = {q:?}");
            // The test stops the run once the free joints' model takes less than 5 % off ‖e‖²,
            // so within about 2.5 % of the closest |e| (seen: 0.002 % to 0.24 %).
            assert!(
                error >= closest - 1e-12 && error - closest < 0.025 * closest,
                "{target:?}: error {error}, closest {closest}"
            );
        }
    }

    /// Where the exact Newton step of phase 2 moves a joint more than [`FOLD_STEP`] (J_e nearly
    /// singular with G far from 0: a fold of G along the fibre), phase 2 gives up at its first
    /// iteration with one J_e evaluated, instead of halving the step a dozen times. The
    /// starts are found on the planar 3R by a deterministic search.
    #[test]
    fn phase_two_gives_up_at_a_fold_of_g() {
        let options = IkOptions { time_limit: f64::INFINITY, ..IkOptions::default() };
        let mut state = 0xf01d_u64;
        let mut found = 0;
        for _ in 0..20_000 {
            let start: [f64; 3] = std::array::from_fn(|_| -3.0 + 6.0 * lcg(&mut state));
            let target = HandPlanar3r.forward(&start);
            let kernels = Watched::new(HandPlanar3r.limits());
            let query = Query::new(&kernels, &target, &start, &options).unwrap();
            let f = query.residual(&start).unwrap();
            let je = HandPlanar3r.extended_jacobian(&start);
            let Some((newton, det)) = solve_square(&je, &f) else { continue };
            // Regular by phase 2's own test, so that only the fold exit can end the run at once.
            if hadamard_ratio(det, &SMatrix::<f64, 3, 3>::from_fn(|i, j| je[i][j]))
                <= options.min_relative_det
            {
                continue;
            }
            let g_distance =
                f[2].abs() / norm_sq(&HandPlanar3r.extended_jacobian(&start)[2]).sqrt();
            if newton.iter().all(|v| v.abs() <= FOLD_STEP) || g_distance < 1e-3 {
                continue;
            }
            found += 1;
            let (mut q, mut counts) = (start, Counts::default());
            assert!(!query.extremise(&mut q, &mut counts), "{start:?}");
            assert_eq!((counts.iterations, kernels.extended.get()), (1, 1), "{start:?}");
        }
        assert!(found >= 3, "only {found} starts at a fold");
    }

    /// On the planar 3R's fibre, `other_root` ends on G = 0 on the far side from the root that
    /// Newton heads for: it walked against the Newton direction (checked by the sign of the
    /// first step) and the root differs from Newton's.
    #[test]
    fn the_other_root_lies_the_other_way_along_the_fibre() {
        let options = IkOptions { time_limit: f64::INFINITY, ..IkOptions::default() };
        let mut checked = 0;
        for start in [[0.3, 0.9, 0.6], [-1.0, 1.4, -0.5], [2.0, -0.7, 1.1], [0.1, 2.2, 0.4]] {
            let target = HandPlanar3r.forward(&start);
            let query = Query::new(&HandPlanar3r, &target, &start, &options).unwrap();
            let mut counts = Counts::default();
            let f = query.residual(&start).unwrap();
            let (newton, _) = solve_square(&HandPlanar3r.extended_jacobian(&start), &f).unwrap();
            let mut toward = start;
            let mut other = start;
            if !query.extremise(&mut toward, &mut counts)
                || !query.other_root(&mut other, &mut counts)
            {
                continue;
            }
            checked += 1;
            for root in [toward, other] {
                let mut g = [0.0];
                HandPlanar3r.constraint(&root, &mut g);
                assert!(g[0].abs() < 1e-9, "{start:?} → {root:?}: G = {}", g[0]);
                let reached = HandPlanar3r.forward(&root);
                assert!((reached[0] - target[0]).abs().max((reached[1] - target[1]).abs()) < 1e-12);
            }
            // Displacements along the fibre to the two roots point opposite ways to first
            // order: their projections on the Newton direction have opposite signs.
            let along = |root: [f64; 3]| -> f64 {
                root.iter().zip(&start).zip(&newton).map(|((r, s), n)| (r - s) * n).sum()
            };
            assert!(along(toward) > 0.0 && along(other) < 0.0, "{start:?}: {toward:?} {other:?}");
        }
        assert!(checked >= 3, "only {checked} starts had both roots");
    }
}
