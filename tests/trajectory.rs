//! The trajectory engine against the paper's claims and against closed forms: Example 4.3's
//! repeatability (the extended Jacobian closes, the generalised-inverse laws drift), (4.3) and
//! (5.2)–(5.3) tracing the same trajectory, the algorithmic singularity at the workspace
//! origin, Newton's start on G = 0, the spatial presets, drift correction, and bad input.
//!
//! The planar 3R with unit links has an exact solution on the branch q2 = q3 = t of G = 0
//! (DESIGN.md, checked facts): the wrist is at x = (1 + 2 cos t)·(cos(q1 + t), sin(q1 + t)), so
//! t = arccos((ρ − 1)/2) and q1 = atan2(y, x) − t for a wrist at distance ρ ∈ (0, 3). Tests
//! compare trajectories with it, not with the derivation that produced them.

use std::f64::consts::{FRAC_PI_3, PI, TAU};

use kinsym::angle::wrap;
use kinsym::derivation::Derivation;
use kinsym::expr::Graph;
use kinsym::kinematics::Chain;
use kinsym::objective::Objective;
use kinsym::solve::{Law, LawSettings, Laws, Model, SolveError, TaskKind, TaskPoint};
use kinsym::trajectory::{
    initial_configuration, simulate, Constant, Ellipse, FnPath, Integrator, LimitPolicy, Options,
    OrientationCone, Path, Polyline, PosePath, Run, TrajectoryError,
};
use nalgebra::{DVector, Vector3};

fn laws(robot: &str, objective: &str) -> (Graph, Derivation, Laws) {
    let mut g = Graph::new();
    let (chain, task) = Chain::preset(&mut g, robot).unwrap();
    let model = chain.model(&mut g, task).unwrap();
    let d = Derivation::new(&mut g, model, Objective::parse(objective).unwrap()).unwrap();
    let laws = Laws::new(&g, &d, &[]).unwrap();
    (g, d, laws)
}

#[track_caller]
fn run(laws: &Laws, law: Law, path: &dyn Path, q0: &DVector<f64>, options: &Options) -> Run {
    let solver = laws.build(law, &LawSettings::default()).unwrap();
    simulate(&*solver, laws.model(), path, q0, options).unwrap()
}

fn sci(values: &[f64]) -> String {
    values.iter().map(|v| format!("{v:.2e}")).collect::<Vec<_>>().join(", ")
}

/// The exact configuration on the branch q2 = q3 for a wrist point (unit links).
fn branch(x: f64, y: f64) -> [f64; 3] {
    let rho = x.hypot(y);
    let t = ((rho - 1.0) / 2.0).acos();
    [y.atan2(x) - t, t, t]
}

/// An independent forward kinematics and G for the unit planar 3R with g = sin²q2 + sin²q3,
/// from DESIGN.md's closed forms.
fn planar3r_f(q: &[f64]) -> (f64, f64) {
    let (a, b, c) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
    (a.cos() + b.cos() + c.cos(), a.sin() + b.sin() + c.sin())
}

fn planar3r_g(q: &[f64]) -> f64 {
    let (q2, q3) = (q[1], q[2]);
    let n2 = -((q2 + q3).sin() + q3.sin());
    let n3 = q2.sin() + (q2 + q3).sin();
    (2.0 * q2).sin() * n2 + (2.0 * q3).sin() * n3
}

/// Example 4.3's circle: centre (1.5, 0), radius 0.5, so the wrist stays at ρ ∈ [1, 2], well
/// inside the annulus 0 < ρ < 3 where the branch q2 = q3 is regular, and away from the origin.
fn example_circle() -> Ellipse {
    Ellipse::circle(&[1.5, 0.0], 0.5, TAU).unwrap()
}

fn start_on_branch(laws: &Laws, path: &dyn Path) -> DVector<f64> {
    let (x0, _) = path.sample(0.0);
    // A guess near the branch q2 = q3 (exact start: (−π/3, π/3, π/3) for x0 = (2, 0)).
    let guess = DVector::from_vec(vec![-0.9, 1.2, 0.9]);
    initial_configuration(laws.model(), &x0, &guess).unwrap().q
}

fn tight() -> Options {
    // rtol = atol = 1e-12: the local error per step is ~1e-13, so ~170 steps per cycle leave
    // ~1e-11 per cycle at most, three orders below the 1e-8 the issue asks for.
    Options::default()
        .with_integrator(Integrator::DormandPrince { rtol: 1e-12, atol: 1e-12 })
        .with_periodic(vec![true; 3])
}

/// Acceptance 1: Example 4.3 reproduced.
#[test]
fn example_4_3_extended_jacobian_closes_and_generalized_inverses_drift() {
    let (_, _, laws) = laws("planar3r", "sin_sq(2,3)");
    let path = example_circle();
    let q0 = start_on_branch(&laws, &path);
    let exact = [-FRAC_PI_3, FRAC_PI_3, FRAC_PI_3];
    for i in 0..3 {
        assert!(wrap(q0[i] - exact[i]).abs() < 1e-10, "start {q0} vs {exact:?}");
    }
    // "g is (locally) maximized by setting q2 = q3" (Example 4.3): along the fibre of
    // x0 = (2, 0), parametrised by τ = q3, q2(τ) = arccos((ρ² − 1 − d²)/(2d)) − τ/2 with
    // d = 2 cos(τ/2) (links 2 and 3 as one of length d at angle τ/2), and
    // q1(τ) = −arg(1 + d·e^{i(q2 + τ/2)}). Then d²g/dτ² = g_ss·|dq/dτ|², g_ss being the start's
    // curvature along the unit-speed self-motion (dg/ds = 0 there).
    let fibre = |tau: f64| {
        let (rho, d) = (2.0f64, 2.0 * (tau / 2.0).cos());
        let q2 = ((rho * rho - 1.0 - d * d) / (2.0 * d)).acos() - tau / 2.0;
        let (re, im) = (1.0 + d * (q2 + tau / 2.0).cos(), d * (q2 + tau / 2.0).sin());
        [-im.atan2(re), q2, tau]
    };
    let g = |q: [f64; 3]| q[1].sin().powi(2) + q[2].sin().powi(2);
    let (tau, eps) = (FRAC_PI_3, 1e-3);
    let (lo, mid, hi) = (fibre(tau - eps), fibre(tau), fibre(tau + eps));
    assert!(mid.iter().zip(&exact).all(|(a, b)| (a - b).abs() < 1e-12));
    // Second differences: error ≈ ε²·g⁗/12 ≈ 1e-7.
    let g_tt = (g(hi) - 2.0 * g(mid) + g(lo)) / (eps * eps);
    let speed2: f64 = (0..3).map(|i| ((hi[i] - lo[i]) / (2.0 * eps)).powi(2)).sum();
    let start = initial_configuration(laws.model(), &path.sample(0.0).0, &q0).unwrap();
    let g_ss = start.curvature.unwrap();
    println!(
        "curvature of g along the fibre at q(0): {g_ss:.6} (second differences: {:.6})",
        g_tt / speed2
    );
    assert!(g_ss < 0.0, "q2 = q3 is a maximum of g on its fibre");
    assert!((g_ss * speed2 - g_tt).abs() < 1e-5, "{g_ss} · {speed2} vs {g_tt}");
    let options = tight().with_cycles(10);
    let ej = run(&laws, Law::ExtendedJacobian, &path, &q0, &options);
    assert!(ej.stopped.is_none(), "{:?}", ej.stopped);
    assert_eq!(ej.metrics.closure_error.len(), 10);
    println!("extended_jacobian closure per cycle: {}", sci(&ej.metrics.closure_error));
    for (k, &c) in ej.metrics.closure_error.iter().enumerate() {
        assert!(c <= 1e-8, "cycle {}: closure {c:e}", k + 1);
    }
    // The whole trajectory is the exact branch solution at x(t), not only its endpoints: the
    // integration error (≲ 1e-10 after 10 cycles) is the only difference.
    let mut worst: f64 = 0.0;
    for s in &ej.samples {
        let TaskPoint::Vector(x) = path.sample(s.t).0 else { unreachable!() };
        let e = branch(x[0], x[1]);
        for (qi, ei) in s.q.iter().zip(e) {
            worst = worst.max(wrap(qi - ei).abs());
        }
    }
    assert!(worst < 1e-8, "off the exact branch solution by {worst:e}");
    assert!(ej.metrics.g_max < 1e-9);

    // The generalised-inverse laws of §3 from the same start: measured 0.82 rad (J⁺) and
    // 0.082 rad (Liégeois, k = 1) after 10 cycles.
    for law in [Law::PseudoInverse, Law::NullSpace] {
        let r = run(&laws, law, &path, &q0, &options);
        assert!(r.stopped.is_none());
        let drift = r.metrics.closure_error[9];
        println!("{} drift after 10 cycles: {drift:.3e} rad", law.name());
        assert!(drift >= 1e-3, "{}: drift {drift:e}", law.name());
        // They track the task all the same (J q̇ = ẋ exactly, up to integration).
        assert!(r.metrics.tracking_error_max < 1e-8);
    }
}

/// Acceptance 2: (4.3) and (5.2)–(5.3) are the same law, so the same trajectory.
#[test]
fn generalized_inverse_traces_the_extended_jacobian_trajectory() {
    let (_, _, laws) = laws("planar3r", "sin_sq(2,3)");
    let path = example_circle();
    let q0 = start_on_branch(&laws, &path);
    // Fixed steps: both runs evaluate at the same points, so they differ only by the rounding
    // of the two formulas (≈ 1e-15 per step).
    let rk4 =
        Options::default().with_cycles(2).with_integrator(Integrator::Rk4 { step: TAU / 300.0 });
    let a = run(&laws, Law::ExtendedJacobian, &path, &q0, &rk4);
    let b = run(&laws, Law::GeneralizedInverse, &path, &q0, &rk4);
    assert_eq!(a.samples.len(), b.samples.len());
    let diff =
        a.samples.iter().zip(&b.samples).map(|(x, y)| (&x.q - &y.q).amax()).fold(0.0, f64::max);
    println!("RK4: max |q_EJ − q_GI| = {diff:.2e}");
    assert!(diff <= 1e-9);
    // Adaptive steps: the controller sees errors equal to rounding, so the step sequences may
    // part, but both stay within the tolerance of the one exact trajectory.
    let dp = tight().with_cycles(3);
    let a = run(&laws, Law::ExtendedJacobian, &path, &q0, &dp);
    let b = run(&laws, Law::GeneralizedInverse, &path, &q0, &dp);
    for (x, y) in a.cycle_starts.iter().zip(&b.cycle_starts) {
        assert!((x - y).amax() <= 1e-9);
    }
}

/// Acceptance 3: a line through the workspace origin crosses q2 = q3 = 2π/3, an algorithmic
/// singularity (Example 5.1).
#[test]
fn crossing_the_origin_stops_the_extended_jacobian_but_not_dls() {
    let (_, _, laws) = laws("planar3r", "sin_sq(2,3)");
    // From (1.2, 0.3) to (−1.2, −0.3) in 2 time units at constant speed: the origin is passed
    // at t = 1 exactly.
    let path = Polyline::segment(&[1.2, 0.3], &[-1.2, -0.3], 2.0).unwrap();
    let (x0, _) = path.sample(0.0);
    let TaskPoint::Vector(x) = &x0 else { unreachable!() };
    let guess = DVector::from_row_slice(&branch(x[0], x[1]));
    let q0 = initial_configuration(laws.model(), &x0, &guess).unwrap().q;
    let options =
        Options::default().with_integrator(Integrator::DormandPrince { rtol: 1e-10, atol: 1e-12 });
    for law in [Law::ExtendedJacobian, Law::GeneralizedInverse, Law::ExtendedJacobianNumeric] {
        let r = run(&laws, law, &path, &q0, &options);
        let Some(TrajectoryError::Solve { time, source }) = &r.stopped else {
            panic!("{} did not stop: {:?}", law.name(), r.stopped)
        };
        println!("{} stopped: {}", law.name(), r.stopped.as_ref().unwrap());
        assert!(matches!(source, SolveError::Algorithmic { .. }), "{source}");
        // Located by bisection to 1e-12 of the period for the symbolic laws; the numeric one
        // stops where its extended matrix reaches the Hadamard ratio 1e-6, ~1e-6 earlier.
        assert!((time - 1.0).abs() < 1e-4, "{}: t = {time}", law.name());
        assert!(r.stopped.as_ref().unwrap().to_string().contains("algorithmic singularity"));
        assert!(r.samples.iter().all(|s| s.q.iter().all(|v| v.is_finite()) && s.t <= *time));
    }
    // DLS goes through: ‖q̇‖ ≤ ‖ẋ‖/(2λ) at any configuration.
    let r = run(&laws, Law::Dls, &path, &q0, &options);
    assert!(r.stopped.is_none(), "{:?}", r.stopped);
    let speed = (2.4f64.powi(2) + 0.6f64.powi(2)).sqrt() / 2.0;
    assert!(r.metrics.max_qdot.is_finite() && r.metrics.max_qdot <= speed / (2.0 * 0.05));
    println!("dls max |q̇| = {:.3}", r.metrics.max_qdot);
}

/// Acceptance 4: Newton's start from random guesses over a grid of workspace points.
#[test]
fn initial_configuration_converges_from_random_guesses() {
    let (_, _, laws) = laws("planar3r", "sin_sq(2,3)");
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut uniform = || {
        // xorshift64: reproducible without a dependency.
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut converged, mut total) = (0, 0);
    for ri in 0..7 {
        for ai in 0..8 {
            // ρ from 0.3 to 2.7: inside the annulus 0 < ρ < 3.
            let rho = 0.3 + 0.4 * ri as f64;
            let angle = TAU * ai as f64 / 8.0;
            let (x, y) = (rho * angle.cos(), rho * angle.sin());
            let x0 = TaskPoint::Vector(DVector::from_vec(vec![x, y]));
            for _ in 0..8 {
                let guess = DVector::from_fn(3, |_, _| PI * (2.0 * uniform() - 1.0));
                total += 1;
                let Ok(start) = initial_configuration(laws.model(), &x0, &guess) else { continue };
                // Checked against the closed forms, not the derivation.
                let (fx, fy) = planar3r_f(start.q.as_slice());
                assert!((fx - x).abs() < 1e-10 && (fy - y).abs() < 1e-10);
                assert!(planar3r_g(start.q.as_slice()).abs() < 1e-10);
                converged += 1;
            }
        }
    }
    let rate = converged as f64 / total as f64;
    println!("initial_configuration: {converged}/{total} = {:.1} %", 100.0 * rate);
    assert!(rate >= 0.95);
    // Outside the workspace (ρ = 3.5 > 3) Newton says so, with the distance left (0.5 to the
    // boundary circle ρ = 3).
    let far = TaskPoint::Vector(DVector::from_vec(vec![3.5, 0.0]));
    let err = initial_configuration(laws.model(), &far, &DVector::from_vec(vec![0.1, 0.2, 0.1]))
        .unwrap_err();
    let TrajectoryError::Unreachable { distance, .. } = err else { panic!("{err}") };
    assert!((distance - 0.5).abs() < 1e-3, "{distance}");
    assert!(err.to_string().contains("not reached"));
}

/// Acceptance 5: the spatial presets on closed paths of their tasks.
#[test]
fn spatial_presets_close_their_paths() {
    // wrist4 (orientation, r = 1): a cone of half-angle 0.3 about the base z axis through
    // the orientation at the guess; g = det JJᵀ.
    let (_, wrist_d, wrist) = laws("wrist4", "manipulability2");
    let guess = DVector::from_vec(vec![0.3, 0.8, 0.5, 0.9]);
    let (_, r0) = wrist.model().kinematics().pose(guess.as_slice()).unwrap();
    let cone = OrientationCone::new(r0, Vector3::z(), 0.3, TAU).unwrap();
    // iiwa7 (pose, r = 1): a horizontal circle of radius 0.1 m through the tip at the guess,
    // orientation held; g = joint_centering.
    let (_, iiwa_d, iiwa) = laws("iiwa7", "joint_centering");
    let guess7 = DVector::from_vec(vec![0.2, 0.6, 0.1, -1.2, 0.1, 0.9, 0.2]);
    let (p0, r07) = iiwa.model().kinematics().pose(guess7.as_slice()).unwrap();
    let circle = PosePath::new(
        Box::new(Ellipse::circle(&[p0.x - 0.1, p0.y, p0.z], 0.1, TAU).unwrap()),
        Box::new(Constant::new(TaskPoint::Orientation(r07), TAU).unwrap()),
    )
    .unwrap();
    type Case<'a> = (&'a str, &'a Laws, &'a Derivation, &'a dyn Path, &'a DVector<f64>);
    let cases: [Case<'_>; 2] =
        [("wrist4", &wrist, &wrist_d, &cone, &guess), ("iiwa7", &iiwa, &iiwa_d, &circle, &guess7)];
    for (name, laws, d, path, guess) in cases {
        let (x0, _) = path.sample(0.0);
        let start = initial_configuration(laws.model(), &x0, guess).unwrap();
        assert!(start.sigma_min > 0.1 && start.det_je.abs() > 1e-3, "{name}: {start:?}");
        let n = start.q.len();
        // rtol 1e-11: ~1e-12 per cycle, well below the 1e-7 asked for after 5 cycles.
        let options = Options::default()
            .with_cycles(5)
            .with_integrator(Integrator::DormandPrince { rtol: 1e-11, atol: 1e-12 })
            .with_periodic(vec![true; n])
            .with_limits(d.model.limits.clone(), LimitPolicy::Error);
        let ej = run(laws, Law::ExtendedJacobian, path, &start.q, &options);
        assert!(ej.stopped.is_none(), "{name}: {:?}", ej.stopped);
        let closure = ej.metrics.closure_error[4];
        let pinv = run(laws, Law::PseudoInverse, path, &start.q, &options);
        assert!(pinv.stopped.is_none(), "{name}: {:?}", pinv.stopped);
        let drift = pinv.metrics.closure_error[4];
        println!(
            "{name}: extended_jacobian closure after 5 cycles {closure:.2e} rad, pseudoinverse drift {drift:.3e} rad (per cycle {})",
            sci(&pinv.metrics.closure_error)
        );
        assert!(ej.metrics.closure_error.iter().all(|&c| c <= 1e-7), "{name}");
        assert!(ej.metrics.tracking_error_max < 1e-8 && ej.metrics.g_max < 1e-8, "{name}");
        // Measured: 1.0 rad (wrist4), 0.86 rad (iiwa7).
        assert!(drift > 1e-3, "{name}: {drift:e}");
    }
}

/// CLIK: the extra rows −K·G pull a start off G = 0 back onto it; without CLIK, (4.3) keeps
/// G at its initial value (dG/dt = ∂G/∂q·q̇ = 0), exactly as Prop. 4.1's argument says.
#[test]
fn drift_correction_restores_g_zero() {
    let (_, _, laws) = laws("planar3r", "sin_sq(2,3)");
    let path = example_circle();
    let q0 = start_on_branch(&laws, &path) + DVector::from_vec(vec![0.0, 0.03, -0.02]);
    let g0 = planar3r_g(q0.as_slice());
    let open = run(&laws, Law::ExtendedJacobian, &path, &q0, &tight().with_cycles(1));
    let g_open = planar3r_g(open.q_final().as_slice());
    assert!(g0.abs() > 1e-3 && (g_open - g0).abs() < 1e-8, "G {g0} → {g_open}");
    let closed_loop = tight().with_cycles(2).with_clik(Some(5.0));
    for law in [Law::ExtendedJacobian, Law::GeneralizedInverse] {
        let r = run(&laws, law, &path, &q0, &closed_loop);
        let q = r.q_final();
        // K = 5 over 4π time units: e^(−5·4π) is far below rounding.
        assert!(planar3r_g(q.as_slice()).abs() < 1e-9, "{}", law.name());
        let (fx, fy) = planar3r_f(q.as_slice());
        assert!((fx - 2.0).abs() < 1e-9 && fy.abs() < 1e-9);
    }
}

/// §3: a functional constraint is repeatable too, and keeps its relation.
#[test]
fn functional_constraint_is_repeatable() {
    let (mut g, d, laws) = laws("planar3r", "sin_sq(2,3)");
    // The paper's relation q2 + q3 = C, from a start off the singular curve q2 = C/2.
    let sum = kinsym::parse::parse(&mut g, "q2 + q3").unwrap();
    let laws = laws.with_relations(&g, &d, &[sum], &[]).unwrap();
    let q0 = DVector::from_vec(vec![-0.5, 0.4, 1.2]);
    let (fx, fy) = planar3r_f(q0.as_slice());
    let path = Ellipse::circle(&[fx - 0.3, fy], 0.3, TAU).unwrap();
    let r = run(&laws, Law::Functional, &path, &q0, &tight().with_cycles(3));
    assert!(r.stopped.is_none(), "{:?}", r.stopped);
    assert!(r.metrics.closure_error.iter().all(|&c| c < 1e-8), "{:?}", r.metrics.closure_error);
    // The central differences of a linear relation are exact to ~1e-10, hence the bound.
    let c = q0[1] + q0[2];
    assert!(r.samples.iter().all(|s| (s.q[1] + s.q[2] - c).abs() < 1e-8));
}

/// The numeric baseline follows the symbolic law: its ∂G/∂q is ~1e-9 off, so it closes to
/// about that (measured 5e-10 after 10 cycles).
#[test]
fn numeric_extended_jacobian_follows_the_symbolic_one() {
    let (_, _, laws) = laws("planar3r", "sin_sq(2,3)");
    let path = example_circle();
    let q0 = start_on_branch(&laws, &path);
    let options = tight().with_cycles(2);
    let a = run(&laws, Law::ExtendedJacobian, &path, &q0, &options);
    let b = run(&laws, Law::ExtendedJacobianNumeric, &path, &q0, &options);
    assert!(b.metrics.closure_error.iter().all(|&c| c < 1e-8), "{:?}", b.metrics.closure_error);
    for (x, y) in a.cycle_starts.iter().zip(&b.cycle_starts) {
        assert!((x - y).amax() < 1e-8);
    }
}

/// Acceptance 6: bad input stops with a clear error, never a NaN.
#[test]
fn bad_input_gives_clear_errors() {
    let (_, _, laws) = laws("planar3r", "sin_sq(2,3)");
    let circle = example_circle();
    let q0 = start_on_branch(&laws, &circle);
    // ẋ turns NaN, then infinite, at t = 1.
    for bad in [f64::NAN, f64::INFINITY] {
        let c = circle.clone();
        let path = FnPath::new(
            move |t| {
                let (x, mut v) = c.sample(t);
                if t >= 1.0 {
                    v[0] = bad;
                }
                (x, v)
            },
            2,
            TaskKind::Vector,
            TAU,
            true,
        )
        .unwrap();
        let r = run(&laws, Law::ExtendedJacobian, &path, &q0, &Options::default());
        let Some(TrajectoryError::Solve { time, source }) = &r.stopped else {
            panic!("{:?}", r.stopped)
        };
        assert_eq!(*source, SolveError::NonFinite("ẋ"));
        // The first evaluation at t ≥ 1 is within one step of it.
        assert!(*time >= 1.0 && *time < 1.0 + TAU / 32.0, "{time}");
        assert!(r.samples.iter().all(|s| s.q.iter().all(|v| v.is_finite())));
        assert!(r.stopped.as_ref().unwrap().to_string().contains("non-finite input: ẋ"));
    }
    // Wrong dimensions and options.
    let spatial = Ellipse::circle(&[1.5, 0.0, 0.0], 0.5, TAU).unwrap();
    let solver = laws.build(Law::PseudoInverse, &LawSettings::default()).unwrap();
    let err = simulate(&*solver, laws.model(), &spatial, &q0, &Options::default()).unwrap_err();
    assert!(matches!(err, TrajectoryError::InvalidPath(_)), "{err}");
    let line = Polyline::segment(&[2.0, 0.0], &[1.0, 0.0], 1.0).unwrap();
    let err = simulate(&*solver, laws.model(), &line, &q0, &Options::default().with_cycles(2));
    assert!(matches!(err, Err(TrajectoryError::InvalidOptions(_))));
    let nan_start = DVector::from_vec(vec![0.0, f64::NAN, 0.0]);
    assert!(simulate(&*solver, laws.model(), &circle, &nan_start, &Options::default()).is_err());
    let guess = DVector::from_vec(vec![0.0, f64::INFINITY, 0.0]);
    let (x0, _) = circle.sample(0.0);
    assert!(initial_configuration(laws.model(), &x0, &guess).is_err());
}

/// Acceptance 6, joint limits: a start outside them is a warning by default and an error with
/// `LimitPolicy::Error`.
#[test]
fn joint_limits_warn_or_stop() {
    let (_, d, laws) = laws("iiwa7", "joint_centering");
    // q1 = 3.2 rad is beyond the iiwa's ±170°.
    let q0 = DVector::from_vec(vec![3.2, 0.6, 0.1, -1.2, 0.1, 0.9, 0.2]);
    let point = laws.model().point(&q0).unwrap();
    let still = Constant::new(point, 1.0).unwrap();
    let limits = d.model.limits.clone();
    let warn = Options::default().with_limits(limits.clone(), LimitPolicy::Warn);
    let r = run(&laws, Law::PseudoInverse, &still, &q0, &warn);
    assert!(r.stopped.is_none());
    assert_eq!(r.warnings.len(), 1);
    assert_eq!((r.warnings[0].joint, r.warnings[0].time), (1, 0.0));
    assert!(r.warnings[0].to_string().contains("outside its limits"));
    let strict = Options::default().with_limits(limits, LimitPolicy::Error);
    let solver = laws.build(Law::PseudoInverse, &LawSettings::default()).unwrap();
    let err = simulate(&*solver, laws.model(), &still, &q0, &strict).unwrap_err();
    assert!(matches!(err, TrajectoryError::JointLimit { joint: 1, .. }), "{err}");
    // A start far outside the reach (5 m away) is unreachable.
    let far = TaskPoint::Pose {
        position: Vector3::new(5.0, 0.0, 0.0),
        rotation: nalgebra::Matrix3::identity(),
    };
    let err = initial_configuration(laws.model(), &far, &q0).unwrap_err();
    assert!(matches!(err, TrajectoryError::Unreachable { .. }), "{err}");
}
