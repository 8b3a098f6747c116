//! Single precision (issue 18): the `f32` solvers of `generated/` (`planar3r_sin_sq_f32`,
//! `iiwa7_joint_centering_f32`, the same programs as their `f64` modules) against the `f64`
//! kernels, as a function of cond(J_e); and the `f32` `Solver`'s thresholds, which refuse a
//! configuration whose q̇ single precision cannot resolve and accept every well-conditioned one.
//!
//! Both kernels are evaluated at the same point (q and ẋ single-precision numbers), so the
//! difference is the arithmetic's. The error model is the standard one for a linear solve
//! whose entries carry a relative error of a few units of roundoff u = 2⁻²⁴: the relative error
//! of q̇ is at most about c·u·cond(J_e), with c growing with the length of the computation of
//! J_e's entries (and their cancellation). The test prints the measured c per decade of
//! cond(J_e) (the table in the README) and asserts c ≤ [`F32_BOUND`].

use nalgebra::DMatrix;

/// The unit roundoff of single precision, 2⁻²⁴.
pub const U32: f64 = f32::EPSILON as f64 / 2.0;

/// The largest accepted ‖q̇₃₂ − q̇₆₄‖∞ / ‖q̇₆₄‖∞ in units of u·cond(J_e). The measured maximum
/// over the configurations of `f32_accuracy_table` (random, and approaching singularities
/// along lines) is printed by it; the bound leaves a factor of a few above it.
pub const F32_BOUND: f64 = 1000.0;

/// cond₂ of a square matrix (ratio of its extreme singular values, nalgebra's SVD); infinite
/// when singular.
pub fn cond(rows: &[Vec<f64>]) -> f64 {
    let n = rows.len();
    let m = DMatrix::from_fn(n, n, |i, j| rows[i][j]);
    let s = m.singular_values();
    let (max, min) = (s.max(), s.min());
    if min > 0.0 {
        max / min
    } else {
        f64::INFINITY
    }
}

/// ‖a − b‖∞ / ‖b‖∞.
pub fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    diff / scale
}

// xorshift64 (the benches' generator), so that failures reproduce.
use crate::rng::Rng;

/// A value rounded to single precision and back.
fn single(x: f64) -> f64 {
    f64::from(x as f32)
}

/// Configurations for one arm: `random` uniform ones in [−2.5, 2.5]ⁿ, and for as many random
/// lines q₀ + t·u the point where det J_e changes sign (by bisection in double precision),
/// approached at distances 10⁻¹…10⁻⁷ along the line: cond(J_e) grows like 1/distance there, so
/// every decade up to 1e7 is filled.
fn configurations<const N: usize>(
    det: impl Fn(&[f64; N]) -> f64,
    random: usize,
    lines: usize,
    seed: u64,
) -> Vec<[f64; N]> {
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    for _ in 0..random {
        out.push(std::array::from_fn(|_| single(rng.range(-2.5, 2.5))));
    }
    let mut found = 0;
    while found < lines {
        let q0: [f64; N] = std::array::from_fn(|_| rng.range(-2.5, 2.5));
        let u: [f64; N] = std::array::from_fn(|_| rng.range(-1.0, 1.0));
        let at = |t: f64| -> [f64; N] { std::array::from_fn(|i| q0[i] + t * u[i]) };
        let steps = 64;
        let Some(k) = (0..steps).find(|&k| {
            let (a, b) = (k as f64 / steps as f64 * 2.0, (k + 1) as f64 / steps as f64 * 2.0);
            det(&at(a)).signum() != det(&at(b)).signum()
        }) else {
            continue;
        };
        let (mut a, mut b) = (k as f64 / steps as f64 * 2.0, (k + 1) as f64 / steps as f64 * 2.0);
        for _ in 0..60 {
            let mid = 0.5 * (a + b);
            if det(&at(mid)).signum() == det(&at(a)).signum() {
                a = mid;
            } else {
                b = mid;
            }
        }
        found += 1;
        for e in 1..=7 {
            let q = at(a - 10f64.powi(-e));
            out.push(std::array::from_fn(|i| single(q[i])));
        }
    }
    out
}

/// One row of the table: a decade of cond(J_e) and the errors in it.
#[derive(Default)]
struct Decade {
    errors: Vec<f64>,
    /// max of error / (u·cond).
    worst: f64,
}

/// The f32 kernel's q̇ against the f64 kernel's over `configurations`, per decade of cond(J_e);
/// prints the table and returns the largest error / (u·cond) below cond 1e6.
macro_rules! table {
    ($name:literal, $f64:path, $f32:path, $n:literal, $m:literal, $random:expr, $lines:expr) => {{
        use $f32 as single_module;
        use $f64 as double_module;
        let qs = configurations::<$n>(|q| double_module::qdot(q, &[0.0; $m]).1, $random, $lines, 7);
        let mut rng = Rng(11);
        let mut decades: Vec<Decade> = (0..8).map(|_| Decade::default()).collect();
        let mut worst = 0.0f64;
        for q in &qs {
            let x: [f64; $m] = std::array::from_fn(|_| single(rng.range(-1.0, 1.0)));
            let je: Vec<Vec<f64>> =
                double_module::extended_jacobian(q).iter().map(|r| r.to_vec()).collect();
            let kappa = cond(&je);
            if !kappa.is_finite() || kappa >= 1e8 {
                continue;
            }
            let (want, _) = double_module::qdot(q, &x);
            let (got, _) = single_module::qdot(&q.map(|v| v as f32), &x.map(|v| v as f32));
            let got: Vec<f64> = got.iter().map(|&v| f64::from(v)).collect();
            let e = relative_error(&got, &want);
            let decade = (kappa.log10().floor().max(0.0) as usize).min(7);
            let ratio = e / (U32 * kappa);
            decades[decade].errors.push(e);
            decades[decade].worst = decades[decade].worst.max(ratio);
            if kappa < 1e6 {
                worst = worst.max(ratio);
            }
        }
        println!("{} (f32 q̇ vs f64, u = 2^-24 = {U32:.2e}):", $name);
        println!(
            "| cond(J_e) | configurations | median error | max error | max error / (u·cond) |"
        );
        println!("|---|---|---|---|---|");
        for (k, d) in decades.iter_mut().enumerate() {
            if d.errors.is_empty() {
                continue;
            }
            d.errors.sort_by(f64::total_cmp);
            println!(
                "| 1e{k}–1e{} | {} | {:.1e} | {:.1e} | {:.1} |",
                k + 1,
                d.errors.len(),
                d.errors[d.errors.len() / 2],
                d.errors[d.errors.len() - 1],
                d.worst
            );
        }
        // Every decade up to 1e6 is represented, so the bound is checked where it matters.
        for (k, d) in decades.iter().enumerate().take(6).skip(1) {
            assert!(
                !d.errors.is_empty(),
                "{}: no configuration with cond in 1e{k}…1e{}",
                $name,
                k + 1
            );
        }
        worst
    }};
}

/// The table of the README ("On a microcontroller"): single precision loses about
/// log10(cond(J_e)) + 1 digits of q̇'s seven, as the linear-solve model says.
#[test]
fn f32_accuracy_table() {
    let planar = table!(
        "planar3r_sin_sq",
        generated::planar3r_sin_sq,
        generated::planar3r_sin_sq_f32,
        3,
        2,
        2000,
        200
    );
    let iiwa = table!(
        "iiwa7_joint_centering",
        generated::iiwa7_joint_centering,
        generated::iiwa7_joint_centering_f32,
        7,
        6,
        1000,
        100
    );
    println!("max error / (u·cond) below cond 1e6: planar3r {planar:.1}, iiwa7 {iiwa:.1}");
    assert!(planar <= F32_BOUND && iiwa <= F32_BOUND, "{planar} {iiwa} > {F32_BOUND}");
}

/// The f32 `Solver` (thresholds 1e-4) refuses a configuration with cond(J_e) ≈ 1e6, where its
/// q̇ has lost most of its digits, while the f64 one (1e-8) accepts it; and it accepts every
/// configuration with cond(J_e) and cond(Ĵ_e) (unit rows) below 1e3, where μ_K ≥ 1/(√m·1e3)
/// and μ_E ≥ 1/(√n·1e3) are provably above 1e-4.
#[test]
fn the_f32_solver_refuses_near_singular_configurations() {
    use generated::iiwa7_joint_centering as double_module;
    use generated::iiwa7_joint_centering_f32 as single_module;
    let qs = configurations::<7>(|q| double_module::qdot(q, &[0.0; 6]).1, 2000, 40, 3);
    let x = [0.1, -0.2, 0.05, 0.3, 0.1, -0.1];
    let (mut refused, mut accepted) = (0, 0);
    for q in &qs {
        let je: Vec<Vec<f64>> =
            double_module::extended_jacobian(q).iter().map(|r| r.to_vec()).collect();
        let kappa = cond(&je);
        let unit: Vec<Vec<f64>> = je
            .iter()
            .map(|r| {
                let norm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
                r.iter().map(|v| v / norm).collect()
            })
            .collect();
        let kappa_unit = cond(&unit);
        let result =
            single_module::Solver::default().solve(&q.map(|v| v as f32), &x.map(|v| v as f32));
        if kappa < 1e3 && kappa_unit < 1e3 {
            assert!(
                result.is_ok(),
                "refused at cond {kappa:.2e} (unit rows {kappa_unit:.2e}): {result:?}"
            );
            accepted += 1;
        }
        if (5e5..2e6).contains(&kappa) {
            let err = result.expect_err("accepted a configuration with cond(J_e) ≈ 1e6");
            assert!(
                matches!(
                    err,
                    kinsym::solve::SolveError::Kinematic { .. }
                        | kinsym::solve::SolveError::Algorithmic { .. }
                ),
                "{err}"
            );
            assert!(
                double_module::Solver::default().solve(q, &x).is_ok(),
                "f64 refused cond {kappa:.2e}"
            );
            let (want, _) = double_module::qdot(q, &x);
            let (got, _) = single_module::qdot(&q.map(|v| v as f32), &x.map(|v| v as f32));
            let got: Vec<f64> = got.iter().map(|&v| f64::from(v)).collect();
            if refused == 0 {
                println!(
                    "cond(J_e) = {kappa:.2e}: f32 q̇ relative error {:.1e}; f32 Solver: {err}",
                    relative_error(&got, &want)
                );
            }
            refused += 1;
        }
    }
    assert!(refused >= 5 && accepted >= 100, "refused {refused}, accepted {accepted}");
}
