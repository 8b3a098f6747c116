//! One step of the two integrators over q̇ = rhs(t, q): classical fixed-step RK4, and the
//! Dormand–Prince 5(4) pair (Hairer, Nørsett and Wanner, *Solving ODEs I*, §II.5) with its
//! embedded error estimate, first-same-as-last, so an accepted step costs six evaluations.
//!
//! A failing evaluation is reported with the time at which it happened; the step controller in
//! `simulate` decides whether to shrink the step or stop.

use nalgebra::DVector;

use crate::solve::SolveError;

/// The right-hand side q̇ = rhs(t, q).
pub(crate) type Rhs<'a> = dyn Fn(f64, &DVector<f64>) -> Result<DVector<f64>, SolveError> + 'a;

/// How to integrate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integrator {
    /// Classical Runge–Kutta of order 4 with a fixed step (shortened to land on cycle ends).
    Rk4 {
        /// The step, in time units.
        step: f64,
    },
    /// Dormand–Prince 5(4) with step control on the mixed error
    /// |e| / (atol + rtol·|q|) (RMS over joints).
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance (radians).
        atol: f64,
    },
}

impl Default for Integrator {
    /// Dormand–Prince with rtol = 1e-10, atol = 1e-12.
    fn default() -> Self {
        Integrator::DormandPrince { rtol: 1e-10, atol: 1e-12 }
    }
}

impl Integrator {
    /// Checks the parameters: positive and finite.
    pub(crate) fn validate(&self) -> Result<(), String> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        match *self {
            Integrator::Rk4 { step } if !ok(step) => {
                Err(format!("the RK4 step must be finite and positive, got {step}"))
            }
            Integrator::DormandPrince { rtol, atol } if !ok(rtol) || !ok(atol) => {
                Err(format!("tolerances must be finite and positive, got rtol {rtol}, atol {atol}"))
            }
            _ => Ok(()),
        }
    }
}

/// A failure inside a step: the time of the failing evaluation and the law's error.
pub(crate) type StepFailure = (f64, SolveError);

/// One RK4 step of size h from (t, q), with k1 = rhs(t, q) given.
pub(crate) fn rk4(
    rhs: &Rhs<'_>,
    t: f64,
    q: &DVector<f64>,
    k1: &DVector<f64>,
    h: f64,
) -> Result<DVector<f64>, StepFailure> {
    let at = |s: f64, y: &DVector<f64>| rhs(t + s, y).map_err(|e| (t + s, e));
    let k2 = at(h / 2.0, &(q + k1 * (h / 2.0)))?;
    let k3 = at(h / 2.0, &(q + &k2 * (h / 2.0)))?;
    let k4 = at(h, &(q + &k3 * h))?;
    Ok(q + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0))
}

/// The Dormand–Prince tableau: nodes c, matrix a (rows 2–7), 5th-order weights b (= row 7)
/// and the error weights e = b − b̂.
#[rustfmt::skip]
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
#[rustfmt::skip]
const A: [[f64; 6]; 6] = [
    [1.0 / 5.0,        0.0,               0.0,              0.0,            0.0,              0.0],
    [3.0 / 40.0,       9.0 / 40.0,        0.0,              0.0,            0.0,              0.0],
    [44.0 / 45.0,      -56.0 / 15.0,      32.0 / 9.0,       0.0,            0.0,              0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0,              0.0],
    [9017.0 / 3168.0,  -355.0 / 33.0,     46732.0 / 5247.0, 49.0 / 176.0,   -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0,     0.0,               500.0 / 1113.0,   125.0 / 192.0,  -2187.0 / 6784.0, 11.0 / 84.0],
];
#[rustfmt::skip]
const E: [f64; 7] = [
    71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0,
    -1.0 / 40.0,
];

/// An accepted or rejected Dormand–Prince step: the new point, q̇ there (the next k1), and
/// the scaled error norm (≤ 1 to accept).
pub(crate) struct DpStep {
    pub q: DVector<f64>,
    pub k_end: DVector<f64>,
    pub error: f64,
}

/// One Dormand–Prince step of size h from (t, q), with k1 = rhs(t, q) given.
pub(crate) fn dormand_prince(
    rhs: &Rhs<'_>,
    t: f64,
    q: &DVector<f64>,
    k1: &DVector<f64>,
    h: f64,
    rtol: f64,
    atol: f64,
) -> Result<DpStep, StepFailure> {
    let mut k: Vec<DVector<f64>> = Vec::with_capacity(7);
    k.push(k1.clone());
    for (row, &c) in A.iter().zip(&C[1..]) {
        let mut y = q.clone();
        for (a, kj) in row.iter().zip(&k) {
            if *a != 0.0 {
                y.axpy(h * a, kj, 1.0);
            }
        }
        let kn = rhs(t + c * h, &y).map_err(|e| (t + c * h, e))?;
        if k.len() == 6 {
            // Row 7 of A is b: y is the 5th-order solution and kn = rhs there (FSAL).
            let mut err = DVector::zeros(q.len());
            for (e, kj) in E.iter().zip(k.iter().chain(std::iter::once(&kn))) {
                err.axpy(h * e, kj, 1.0);
            }
            let n = q.len().max(1) as f64;
            let sum: f64 = err
                .iter()
                .zip(q.iter().zip(y.iter()))
                .map(|(e, (a, b))| (e / (atol + rtol * a.abs().max(b.abs()))).powi(2))
                .sum();
            return Ok(DpStep { q: y, k_end: kn, error: (sum / n).sqrt() });
        }
        k.push(kn);
    }
    Err((t, SolveError::Dimension("the Dormand–Prince tableau has 7 stages".into())))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// q̇ = (−q₂, q₁): a rotation, exact solution (cos t, sin t) from (1, 0).
    fn rotation(_t: f64, q: &DVector<f64>) -> Result<DVector<f64>, SolveError> {
        Ok(DVector::from_vec(vec![-q[1], q[0]]))
    }

    #[test]
    fn rk4_has_order_four() {
        let run = |steps: usize| {
            let h = 1.0 / steps as f64;
            let mut q = DVector::from_vec(vec![1.0, 0.0]);
            for i in 0..steps {
                let k1 = rotation(0.0, &q).unwrap();
                q = rk4(&rotation, i as f64 * h, &q, &k1, h).unwrap();
            }
            (q - DVector::from_vec(vec![1f64.cos(), 1f64.sin()])).norm()
        };
        let ratio = run(10) / run(20);
        assert!((ratio - 16.0).abs() < 1.5, "error ratio {ratio}");
    }

    #[test]
    fn dormand_prince_estimates_its_error() {
        let q = DVector::from_vec(vec![1.0, 0.0]);
        let k1 = rotation(0.0, &q).unwrap();
        let step = dormand_prince(&rotation, 0.0, &q, &k1, 0.1, 1e-12, 1e-12).unwrap();
        let exact = DVector::from_vec(vec![0.1f64.cos(), 0.1f64.sin()]);
        // The 5th-order local error is ≈ h⁶/720·… ≈ 1e-9 here; the estimate is of the 4th-order
        // solution, larger, and the scaled norm must say "reject" at 1e-12.
        assert!((&step.q - exact).norm() < 1e-8);
        assert!(step.error > 1.0);
        assert!((step.k_end - rotation(0.1, &step.q).unwrap()).norm() < 1e-15);
        assert!(Integrator::Rk4 { step: 0.0 }.validate().is_err());
        assert!(Integrator::DormandPrince { rtol: f64::NAN, atol: 1.0 }.validate().is_err());
    }
}
