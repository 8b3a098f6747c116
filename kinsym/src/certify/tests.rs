//! The certificates against independent computations: verdicts of the paper's arm, the
//! pseudoinverse's bracket against differences of J⁺ from a hand-written J (nalgebra), the
//! predicted drift against `simulate`, the numeric fallback against the symbolic brackets,
//! and the errors.

use nalgebra::{DMatrix, DVector, Vector3};

use super::*;
use crate::solve::testkit::{derivation, planar3r, planar3r_jacobian};
use crate::solve::{LawSettings, Laws};
use crate::trajectory::{simulate, Ellipse, Integrator, Options as RunOptions};

fn certificate(robot: &str, objective: &str, law: Law) -> Certificate {
    let (mut g, d) = derivation(robot, objective);
    analyse(&mut g, &d, law, &Options::default()).unwrap().certificate().clone()
}

/// Acceptance 1: on the paper's arm, (4.3), (5.2)–(5.3) and the functional constraint are
/// proved repeatable, the pseudoinverse proved not, with an exact witness.
#[test]
fn the_paper_arm_verdicts() {
    for law in [Law::ExtendedJacobian, Law::GeneralizedInverse, Law::Functional] {
        let c = certificate("planar3r", "sin_sq(2,3)", law);
        assert_eq!(c.verdict, Verdict::Repeatable, "{}: {}", law.name(), c.proof);
        assert!(c.proved && c.method == Some(Method::Symbolic), "{}: {}", law.name(), c.proof);
        assert!(c.witness.is_none());
    }
    let c = certificate("planar3r", "sin_sq(2,3)", Law::PseudoInverse);
    assert_eq!(c.verdict, Verdict::NotRepeatable, "{}", c.proof);
    assert!(c.proved && c.method == Some(Method::Symbolic));
    let w = c.witness.expect("a witness");
    assert!(w.exact && w.q_exact.is_some(), "{w:?}");
    // The witness's bracket is the pseudoinverse's, by differences of J⁺ from the hand-written
    // J there, and it leaves D = the row space of J (it lies along n_J, off by its full length).
    let q = Vector3::from_column_slice(&w.q);
    let b = pinv_bracket_by_differences(&q, w.pair);
    let exact = DVector::from_column_slice(&w.bracket);
    assert!((&b - &exact).norm() < 1e-7 * (1.0 + exact.norm()), "{b} vs {exact}");
    assert!(w.off_distribution > 1e-3 && (w.off_distribution - exact.norm()).abs() < 1e-12);
}

/// The paper's own relation q2 + q3 = C is repeatable too, and so are the laws with symbolic
/// link lengths (for every value of them).
#[test]
fn the_paper_relation_and_symbolic_lengths() {
    let (mut g, d) = derivation("planar3r", "sin_sq(2,3)");
    let relation = crate::parse::parse(&mut g, "q2 + q3").unwrap();
    let options = Options { relations: Some(vec![relation]), ..Options::default() };
    let c = analyse(&mut g, &d, Law::Functional, &options).unwrap().certificate().clone();
    assert_eq!((c.verdict, c.proved), (Verdict::Repeatable, true), "{}", c.proof);
    let c = certificate("planar:r1,r2,r3", "sin_sq(2,3)", Law::ExtendedJacobian);
    assert_eq!((c.verdict, c.proved), (Verdict::Repeatable, true), "{}", c.proof);
    assert!(c.proof.contains("for every value of the parameters r1, r2, r3"), "{}", c.proof);
    let c = certificate("planar:r1,r2,r3", "sin_sq(2,3)", Law::PseudoInverse);
    assert_eq!(c.verdict, Verdict::NotRepeatable);
    let w = c.witness.unwrap();
    assert!(w.exact && w.params == ["r1 = 1", "r2 = 1", "r3 = 1"], "{w:?}");
}

/// J⁺ of the planar 3R from the hand-written J, by nalgebra's SVD.
fn pinv(q: &Vector3<f64>) -> DMatrix<f64> {
    let j = planar3r_jacobian(q);
    DMatrix::from_column_slice(2, 3, j.as_slice()).pseudo_inverse(1e-14).unwrap()
}

/// [aᵢ, aⱼ] of the pseudoinverse of the planar 3R by central differences of J⁺ (h = 1e-4 and
/// h/2, Richardson: truncation O(h⁴) ≈ 1e-16, rounding ≈ ε/h ≈ 1e-12).
fn pinv_bracket_by_differences(q: &Vector3<f64>, (i, j): (usize, usize)) -> DVector<f64> {
    let (i, j) = (i - 1, j - 1);
    let column = |q: &Vector3<f64>, k: usize| -> Vector3<f64> {
        let a = pinv(q);
        Vector3::new(a[(0, k)], a[(1, k)], a[(2, k)])
    };
    let derivative = |k: usize, along: &Vector3<f64>| -> Vector3<f64> {
        let c = |h: f64| (column(&(q + along * h), k) - column(&(q - along * h), k)) / (2.0 * h);
        let h = 1e-4;
        (c(h / 2.0) * 4.0 - c(h)) / 3.0
    };
    let (ai, aj) = (column(q, i), column(q, j));
    let b = derivative(j, &ai) - derivative(i, &aj);
    DVector::from_column_slice(b.as_slice())
}

/// Acceptance 2: the pseudoinverse's bracket at a chosen configuration, from its symbolic
/// expression, against differences of J⁺ from the hand-written J, to 1e-7.
#[test]
fn the_pseudoinverse_bracket_matches_differences_of_the_pseudoinverse() {
    let (mut g, d) = derivation("planar3r", "sin_sq(2,3)");
    let a = analyse(&mut g, &d, Law::PseudoInverse, &Options::default()).unwrap();
    for q in [[0.3, 0.7, -0.4], [1.1, -0.9, 2.0]] {
        let values = a.at(&q).unwrap();
        assert_eq!(values.len(), 1);
        let b = &values[0];
        assert_eq!((b.pair, b.error_estimate), ((1, 2), None));
        let expected = pinv_bracket_by_differences(&Vector3::from(q), b.pair);
        let got = DVector::from_column_slice(&b.value);
        assert!((&got - &expected).norm() < 1e-7, "at {q:?}: {got} vs {expected}");
        // For a vector task J·[a₁, a₂] = 0: the bracket lies along n_J, wholly off D.
        let j = planar3r_jacobian(&Vector3::from(q));
        let jb = j * Vector3::from_column_slice(&b.value);
        assert!(jb.norm() < 1e-12 * b.norm, "{jb}");
        assert!((b.off_distribution - b.norm).abs() < 1e-12 * b.norm && b.norm > 0.1);
    }
}

/// The first-cycle drift of a circle of radius `radius` starting at f(q0), traversed
/// counter-clockwise, by `simulate` with the catalog's law.
fn simulated_drift(q0: &[f64; 3], radius: f64, law: Law) -> DVector<f64> {
    let (g, d) = derivation("planar3r", "sin_sq(2,3)");
    let laws = Laws::new(&g, &d, &[]).unwrap();
    let x0 = planar3r(&Vector3::from(*q0));
    let circle = Ellipse::circle(&[x0[0] - radius, x0[1]], radius, std::f64::consts::TAU).unwrap();
    let solver = laws.build(law, &LawSettings::default()).unwrap();
    let options = RunOptions::default()
        .with_cycles(1)
        .with_integrator(Integrator::DormandPrince { rtol: 1e-10, atol: 1e-12 });
    let start = DVector::from_column_slice(q0);
    let run = simulate(solver.as_ref(), laws.model(), &circle, &start, &options).unwrap();
    assert!(run.stopped.is_none());
    &run.cycle_starts[1] - &run.cycle_starts[0]
}

/// Acceptance 2: the predicted drift of the pseudoinverse against `simulate` on small circles
/// from q0 = (0, 1, 1), on the branch q2 = q3 of G = 0: within 5 % at radius 0.01 (1.2 %
/// seen), and the relative error falls linearly with the radius (the neglected term is the
/// bracket's variation across the loop, O(radius) relative to it; the factor in front is
/// larger near singularities: 14 at (0.3, 0.7, −0.4), where 0.01 gives 14 %).
#[test]
fn the_predicted_drift_matches_simulate() {
    let (mut g, d) = derivation("planar3r", "sin_sq(2,3)");
    let a = analyse(&mut g, &d, Law::PseudoInverse, &Options::default()).unwrap();
    let q0 = [0.0, 1.0, 1.0];
    let mut errors = Vec::new();
    for radius in [0.02, 0.01, 0.005] {
        let shape = Ellipse::circle(&[0.0, 0.0], radius, 1.0).unwrap();
        let predicted = DVector::from_vec(a.predict_drift(&q0, &shape).unwrap());
        let simulated = simulated_drift(&q0, radius, Law::PseudoInverse);
        let error = (&predicted - &simulated).norm() / simulated.norm();
        errors.push(error);
    }
    assert!(errors[1] < 0.05, "{errors:?}");
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((1.6..2.4).contains(&ratio), "halving the radius: {errors:?}");
    }
    // The repeatable law: no drift predicted, none simulated (beyond the integration).
    let ej = analyse(&mut g, &d, Law::ExtendedJacobian, &Options::default()).unwrap();
    let shape = Ellipse::circle(&[0.0, 0.0], 0.01, 1.0).unwrap();
    let predicted = DVector::from_vec(ej.predict_drift(&q0, &shape).unwrap());
    assert!(predicted.norm() < 1e-15, "{predicted}");
    assert!(simulated_drift(&q0, 0.01, Law::ExtendedJacobian).norm() < 1e-9);
}

/// The numeric fallback (a budget too small for any normal form) reaches the symbolic verdicts,
/// labelled numeric and never proved, and its brackets by differences agree with the symbolic
/// ones within their error estimates.
#[test]
fn the_numeric_fallback_agrees_with_the_symbolic_certificate() {
    let (mut g, d) = derivation("planar3r", "sin_sq(2,3)");
    let tiny = Options { budget: Budget { terms: 4, work: 10 }, ..Options::default() };
    for (law, verdict) in [
        (Law::PseudoInverse, Verdict::NotRepeatable),
        (Law::ExtendedJacobian, Verdict::Repeatable),
        (Law::GeneralizedInverse, Verdict::Repeatable),
    ] {
        let numeric = analyse(&mut g, &d, law, &tiny).unwrap();
        let c = numeric.certificate();
        assert_eq!(c.verdict, verdict, "{}: {}", law.name(), c.proof);
        assert_eq!((c.method, c.proved), (Some(Method::Numeric), false), "{}", law.name());
        assert!(c.proof.starts_with("Numeric, not a proof"), "{}", c.proof);
        let symbolic = analyse(&mut g, &d, law, &Options::default()).unwrap();
        let q = [0.3, 0.7, -0.4];
        let (by_differences, exact) = (numeric.at(&q).unwrap(), symbolic.at(&q).unwrap());
        let error = by_differences[0].error_estimate.unwrap();
        let gap: f64 = by_differences[0]
            .value
            .iter()
            .zip(&exact[0].value)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(gap <= error.max(1e-13), "{}: {gap:e} > {error:e}", law.name());
        assert!(error < 1e-8, "{}: {error:e}", law.name());
    }
}

/// Acceptance 3 (the symbolic part): r = 2 and an orientation task get verdicts; the
/// pseudoinverse's exact witnesses, the extended Jacobian proved (for planar4r by the dual
/// form of Frobenius' condition, its brackets being beyond the budget).
#[test]
fn planar4r_and_wrist4_get_verdicts() {
    let c = certificate("planar4r", "sin_sq(2,3,4)", Law::PseudoInverse);
    assert_eq!(c.verdict, Verdict::NotRepeatable);
    assert!(c.proved && c.witness.as_ref().is_some_and(|w| w.exact), "{}", c.proof);
    let c = certificate("planar4r", "sin_sq(2,3,4)", Law::ExtendedJacobian);
    assert_eq!((c.verdict, c.proved), (Verdict::Repeatable, true), "{}", c.proof);
    let c = certificate("planar4r", "sin_sq(2,3,4)", Law::Functional);
    assert_eq!((c.verdict, c.proved), (Verdict::Repeatable, true), "{}", c.proof);
    for (law, verdict) in [
        (Law::PseudoInverse, Verdict::NotRepeatable),
        (Law::ExtendedJacobian, Verdict::Repeatable),
        (Law::GeneralizedInverse, Verdict::Repeatable),
    ] {
        let c = certificate("wrist4", "manipulability2", law);
        assert_eq!((c.verdict, c.proved), (verdict, true), "{}: {}", law.name(), c.proof);
    }
}

/// On the orientation task the rotations do not commute, so even the repeatable law's brackets
/// are nonzero — but they lie in D, and (I − A·J) removes them from the predicted drift; the
/// pseudoinverse's prediction for a small cone matches `simulate`.
#[test]
fn orientation_loops_drift_as_predicted() {
    let (mut g, d) = derivation("wrist4", "manipulability2");
    let laws = Laws::new(&g, &d, &[]).unwrap();
    let q0 = [-0.84, 0.16, 1.57, 1.39];
    let reference = laws.model().kinematics().pose(&q0).unwrap();
    let spec: crate::trajectory::PathSpec = "cone:0.02".parse().unwrap();
    let cone = spec
        .build(crate::solve::TaskKind::Orientation, 3, std::f64::consts::TAU, reference)
        .unwrap();
    // The cone starts tilted from the reference: start the arm there.
    let (x0, _) = cone.sample(0.0);
    let guess = DVector::from_column_slice(&q0);
    let (start, distance) =
        crate::trajectory::closest_configuration(laws.model(), &x0, &guess, 1e-14).unwrap();
    assert!(distance < 1e-12, "{distance}");
    let start_q: Vec<f64> = start.as_slice().to_vec();
    let ej = analyse(&mut g, &d, Law::ExtendedJacobian, &Options::default()).unwrap();
    let b = &ej.at(&start_q).unwrap()[0];
    assert!(b.norm > 0.1 && b.off_distribution < 1e-12 * b.norm, "{b:?}");
    let predicted = ej.predict_drift(&start_q, cone.as_ref()).unwrap();
    assert!(predicted.iter().all(|v| v.abs() < 1e-15), "{predicted:?}");
    let pinv = analyse(&mut g, &d, Law::PseudoInverse, &Options::default()).unwrap();
    let predicted = DVector::from_vec(pinv.predict_drift(&start_q, cone.as_ref()).unwrap());
    let solver = laws.build(Law::PseudoInverse, &LawSettings::default()).unwrap();
    let options = RunOptions::default()
        .with_cycles(1)
        .with_integrator(Integrator::DormandPrince { rtol: 1e-10, atol: 1e-12 });
    let run = simulate(solver.as_ref(), laws.model(), cone.as_ref(), &start, &options).unwrap();
    let simulated = &run.cycle_starts[1] - &run.cycle_starts[0];
    let error = (&predicted - &simulated).norm() / simulated.norm();
    assert!(error < 0.05, "{predicted} vs {simulated}: {error}");
}

/// The laws that are not analysed say why, and refuse values; bad configurations are errors
/// naming what is wrong.
#[test]
fn errors_name_the_problem() {
    let (mut g, d) = derivation("planar3r", "sin_sq(2,3)");
    for law in [Law::NullSpace, Law::Dls, Law::ExtendedJacobianNumeric] {
        let a = analyse(&mut g, &d, law, &Options::default()).unwrap();
        assert_eq!(a.certificate().verdict, Verdict::NotAnalysed);
        assert!(a.certificate().proof.contains(not_analysed_reason(law).unwrap()));
        assert!(matches!(a.at(&[0.3, 0.7, -0.4]), Err(CertifyError::NotAnalysed { .. })));
    }
    let a = analyse(&mut g, &d, Law::PseudoInverse, &Options::default()).unwrap();
    let err = a.at(&[0.3, 0.7]).unwrap_err();
    assert_eq!(err.to_string(), "the robot has 3 joints, got 2 values");
    let err = a.at(&[0.3, f64::NAN, 1.0]).unwrap_err();
    assert_eq!(err.to_string(), "q2 = NaN is not finite");
    // The arm stretched out: J loses rank.
    let err = a.at(&[0.3, 0.0, 0.0]).unwrap_err().to_string();
    assert!(
        err.starts_with("pseudoinverse is singular at q = (0.3, 0, 0): kinematic singularity"),
        "{err}"
    );
    // An algorithmic singularity of (4.3): q2 = q3 = 2π/3 (Example 5.1).
    let ej = analyse(&mut g, &d, Law::ExtendedJacobian, &Options::default()).unwrap();
    let t = 2.0 * std::f64::consts::FRAC_PI_3;
    let err = ej.at(&[0.1, t, t]).unwrap_err().to_string();
    assert!(err.contains("extended_jacobian is singular") && err.contains("algorithmic"), "{err}");
    let open = crate::trajectory::Polyline::segment(&[0.0, 0.0], &[0.1, 0.0], 1.0).unwrap();
    let err = a.predict_drift(&[0.3, 0.7, -0.4], &open).unwrap_err();
    assert!(err.to_string().contains("is open"), "{err}");
}

/// The budget holds: the iiwa7's pseudoinverse and extended Jacobian exceed a small one and get
/// numeric verdicts, labelled so: the pseudoinverse drifts, (4.3) is consistent with
/// repeatability.
#[test]
fn spatial_arms_fall_back_to_numeric_verdicts() {
    let (mut g, d) = derivation("iiwa7", "joint_centering");
    let small = Options { budget: Budget { terms: 2_000, work: 200_000 }, ..Options::default() };
    for (law, verdict) in
        [(Law::PseudoInverse, Verdict::NotRepeatable), (Law::ExtendedJacobian, Verdict::Repeatable)]
    {
        let c = analyse(&mut g, &d, law, &small).unwrap().certificate().clone();
        assert_eq!(c.verdict, verdict, "{}: {}", law.name(), c.proof);
        assert_eq!((c.method, c.proved), (Some(Method::Numeric), false), "{}", c.proof);
        assert!(c.proof.contains("exceed the symbolic budget"), "{}", c.proof);
    }
}
