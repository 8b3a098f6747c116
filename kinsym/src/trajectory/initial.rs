//! The start of a trajectory: a configuration on the path's first point that extremises g on
//! its fibre, i.e. solves F(q) = [f(q) ⊖ x₀; G(q)] = 0 (Prop. 4.1), as (4.3) requires of its
//! initial condition.
//!
//! The solver is damped Newton in the Levenberg–Marquardt form: δ = −(AᵀA + μI)⁻¹AᵀF with
//! A = J_e = [J; ∂G/∂q] (the Jacobian of F; for rotations f ⊖ x₀ is a rotation vector whose
//! derivative is J's angular rows at the solution), μ adapted by Nielsen's rule from the ratio
//! of actual to predicted decrease of ½‖F‖², and steps clipped to a maximal length so that a
//! guess is not thrown across the torus. Near a regular solution μ → 0 and the iteration is
//! Newton's, with quadratic convergence.
//!
//! G = 0 has several branches (for the planar 3R with sin²q2 + sin²q3: q2 = q3, q2 = −q3 and a
//! curve of degree 8 in half-angle tangents), and the iteration finds the one whose basin holds
//! the guess: start on the branch you want.

use nalgebra::{DMatrix, DVector};

use super::TrajectoryError;
use crate::solve::{Model, SolveError, TaskPoint};

/// Settings of the Newton iteration.
#[derive(Clone, Debug, PartialEq)]
pub struct NewtonOptions {
    /// The most iterations.
    pub max_iterations: usize,
    /// Convergence: max |Fᵢ| at most this.
    pub tolerance: f64,
    /// The longest step ‖δ‖ (radians).
    pub max_step: f64,
}

impl Default for NewtonOptions {
    /// 200 iterations, tolerance 1e-12, steps of at most 0.5 rad.
    fn default() -> Self {
        NewtonOptions { max_iterations: 200, tolerance: 1e-12, max_step: 0.5 }
    }
}

/// A converged initial configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Start {
    /// The configuration.
    pub q: DVector<f64>,
    /// Newton iterations used.
    pub iterations: usize,
    /// max |[f(q) ⊖ x₀; G(q)]| at q.
    pub residual: f64,
    /// σ_min(J) at q: near 0, the start is a kinematic singularity (where G = 0 trivially).
    pub sigma_min: f64,
    /// det J_e at q: near 0, the start is an algorithmic singularity.
    pub det_je: f64,
    /// For r = 1, d²g/ds² along the unit-speed self-motion through q, (∂G/∂q·n_J)/|n_J|²
    /// (since dg/ds = G/|n_J| and G = 0 there): negative at a maximum of g on the fibre,
    /// positive at a minimum. `None` for r > 1.
    pub curvature: Option<f64>,
}

impl Start {
    /// The start at q with J_e = `a` (J in its first m rows).
    fn new(
        q: DVector<f64>,
        iterations: usize,
        residual: f64,
        a: &DMatrix<f64>,
        m: usize,
        det_je: f64,
    ) -> Start {
        let n = a.nrows();
        let j = a.rows(0, m).into_owned();
        let curvature = (n == m + 1).then(|| {
            let n_j = crate::solve::null_basis(&j, None).column(0).into_owned();
            a.row(m).transpose().dot(&n_j) / n_j.norm_squared()
        });
        Start { q, iterations, residual, sigma_min: crate::solve::sigma_min(&j), det_je, curvature }
    }
}

/// Newton with the default settings; see the module documentation.
pub fn initial_configuration(
    model: &dyn Model,
    x0: &TaskPoint,
    guess: &DVector<f64>,
) -> Result<Start, TrajectoryError> {
    initial_configuration_with(model, x0, guess, &NewtonOptions::default())
}

/// F(q) = [f(q) ⊖ x₀; G(q)] and its Jacobian J_e.
fn residual(
    model: &dyn Model,
    x0: &TaskPoint,
    q: &DVector<f64>,
) -> Result<(DVector<f64>, DMatrix<f64>, f64), SolveError> {
    let task = model.point(q)?.minus(x0)?;
    let lin = model.linearize(q)?;
    let f = DVector::from_iterator(q.len(), task.iter().chain(lin.constraint.iter()).copied());
    if !f.iter().all(|v| v.is_finite()) {
        return Err(SolveError::NonFinite("the Newton residual"));
    }
    let je = lin.extended_jacobian();
    if !je.iter().all(|v| v.is_finite()) {
        return Err(SolveError::NonFinite("J_e"));
    }
    Ok((f, je, lin.det_je))
}

/// Newton with explicit settings.
pub fn initial_configuration_with(
    model: &dyn Model,
    x0: &TaskPoint,
    guess: &DVector<f64>,
    options: &NewtonOptions,
) -> Result<Start, TrajectoryError> {
    let (n, m) = (model.dof(), model.task_dim());
    if guess.len() != n {
        return Err(TrajectoryError::InvalidOptions(format!(
            "the initial guess has {} values for {n} joints",
            guess.len()
        )));
    }
    if x0.dim() != m || x0.kind() != model.kind() {
        return Err(TrajectoryError::InvalidPath(format!(
            "the start point is a {:?} of dimension {}, the task a {:?} of dimension {m}",
            x0.kind(),
            x0.dim(),
            model.kind()
        )));
    }
    if !guess.iter().all(|v| v.is_finite()) || !x0.is_finite() {
        return Err(TrajectoryError::Solve {
            time: 0.0,
            source: SolveError::NonFinite("the initial guess or start point"),
        });
    }
    if !(options.tolerance > 0.0 && options.max_step > 0.0) {
        return Err(TrajectoryError::InvalidOptions(
            "the Newton tolerance and step must be positive".into(),
        ));
    }
    let fail = |source| TrajectoryError::Solve { time: 0.0, source };
    let mut q = guess.clone();
    let (mut f, mut a, mut det_je) = residual(model, x0, &q).map_err(fail)?;
    let mut cost = 0.5 * f.norm_squared();
    let mut mu = 1e-3 * (a.transpose() * &a).diagonal().max().max(1e-12);
    let mut nu = 2.0;
    let mut iterations = 0;
    while iterations < options.max_iterations {
        let residual_max = f.amax();
        if residual_max <= options.tolerance {
            return Ok(Start::new(q, iterations, residual_max, &a, m, det_je));
        }
        iterations += 1;
        let g = a.transpose() * &f;
        let h = a.transpose() * &a;
        let damped = &h + DMatrix::identity(n, n) * mu;
        let Some(mut delta) = damped.cholesky().map(|c| c.solve(&(-&g))) else {
            mu *= nu;
            nu *= 2.0;
            continue;
        };
        let norm = delta.norm();
        if norm > options.max_step {
            delta *= options.max_step / norm;
        }
        if delta.norm() <= 1e-15 * (1.0 + q.norm()) || mu > 1e30 {
            break; // stalled: no further decrease is possible from here
        }
        let predicted = -(g.dot(&delta) + 0.5 * delta.dot(&(&h * &delta)));
        let q_new = &q + &delta;
        match residual(model, x0, &q_new) {
            Ok((f_new, a_new, d_new)) if predicted > 0.0 => {
                let cost_new = 0.5 * f_new.norm_squared();
                let rho = (cost - cost_new) / predicted;
                if rho > 0.0 {
                    (q, f, a, det_je, cost) = (q_new, f_new, a_new, d_new, cost_new);
                    mu *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                    nu = 2.0;
                } else {
                    mu *= nu;
                    nu *= 2.0;
                }
            }
            _ => {
                mu *= nu;
                nu *= 2.0;
            }
        }
    }
    let residual_max = f.amax();
    if residual_max <= options.tolerance {
        return Ok(Start::new(q, iterations, residual_max, &a, m, det_je));
    }
    let distance = f.rows(0, m).norm();
    if distance > 1e-6 {
        Err(TrajectoryError::Unreachable { distance, iterations })
    } else {
        Err(TrajectoryError::NotConverged { iterations, residual: residual_max })
    }
}
