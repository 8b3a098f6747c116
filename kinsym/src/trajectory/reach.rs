//! Whether a task path stays inside the workspace: the task point of each of a few samples of
//! the path, reached by Levenberg–Marquardt on f(q) ⊖ x alone (no constraint G, whose branches
//! and singularities are the laws' business), warm-started from the previous sample. A sample
//! that is not reached is outside the workspace (or a basin away), and the run would stop
//! there at a kinematic singularity, so [`check_reach`] reports it before any law runs.

use nalgebra::{DMatrix, DVector};

use super::{Path, TrajectoryError};
use crate::solve::{Model, SolveError, TaskPoint};

/// The most iterations per sample.
const MAX_ITERATIONS: usize = 100;

/// The longest step (radians or metres): samples are close, so a step is small.
const MAX_STEP: f64 = 0.5;

/// The configuration closest to `x` found from `guess`, and its task-space distance ‖f(q) ⊖ x‖.
pub fn closest_configuration(
    model: &dyn Model,
    x: &TaskPoint,
    guess: &DVector<f64>,
    tolerance: f64,
) -> Result<(DVector<f64>, f64), SolveError> {
    let n = model.dof();
    let residual = |q: &DVector<f64>| -> Result<(DVector<f64>, DMatrix<f64>), SolveError> {
        let e = model.point(q)?.minus(x)?;
        let j = model.linearize(q)?.jacobian;
        if !(e.iter().all(|v| v.is_finite()) && j.iter().all(|v| v.is_finite())) {
            return Err(SolveError::NonFinite("the task residual"));
        }
        Ok((e, j))
    };
    let mut q = guess.clone();
    let (mut e, mut j) = residual(&q)?;
    let mut cost = 0.5 * e.norm_squared();
    let mut mu = 1e-3 * (j.transpose() * &j).diagonal().max().max(1e-12);
    for _ in 0..MAX_ITERATIONS {
        if e.norm() <= tolerance {
            break;
        }
        let g = j.transpose() * &e;
        let h = j.transpose() * &j;
        let Some(mut delta) = (&h + DMatrix::identity(n, n) * mu).cholesky().map(|c| c.solve(&-&g))
        else {
            mu *= 4.0;
            continue;
        };
        let norm = delta.norm();
        if norm > MAX_STEP {
            delta *= MAX_STEP / norm;
        }
        if delta.norm() <= 1e-15 * (1.0 + q.norm()) || mu > 1e30 {
            break;
        }
        let q_new = &q + &delta;
        match residual(&q_new) {
            Ok((e_new, j_new)) if 0.5 * e_new.norm_squared() < cost => {
                cost = 0.5 * e_new.norm_squared();
                (q, e, j) = (q_new, e_new, j_new);
                mu = (mu / 3.0).max(1e-15);
            }
            _ => mu *= 4.0,
        }
    }
    let distance = e.norm();
    Ok((q, distance))
}

/// Fails with [`TrajectoryError::OutOfReach`] at the first of `samples` evenly spaced times of
/// one period of `path` whose point is not reached from `start` (the configuration at t = 0)
/// to within `1e-6·(1 + ‖ẋ‖·period)`, a distance far below what a law tracks and far above what
/// the iteration leaves at a reachable point.
pub fn check_reach(
    model: &dyn Model,
    path: &dyn Path,
    start: &DVector<f64>,
    samples: usize,
) -> Result<(), TrajectoryError> {
    let period = path.period();
    let (_, v0) = path.sample(0.0);
    let tolerance = 1e-6 * (1.0 + v0.norm() * period);
    let mut q = start.clone();
    for k in 1..=samples {
        let time = period * k as f64 / samples as f64;
        let (x, _) = path.sample(time);
        let (next, distance) = closest_configuration(model, &x, &q, tolerance * 1e-3)
            .map_err(|source| TrajectoryError::Solve { time, source })?;
        if distance > tolerance {
            return Err(TrajectoryError::OutOfReach { time, distance });
        }
        q = next;
    }
    Ok(())
}
