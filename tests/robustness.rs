//! Robustness: every velocity law driven into kinematic and algorithmic singularities and fed
//! overflowing inputs returns a [`SolveError`], never a non-finite q̇; the input checks added
//! for issue #9 (G ≡ 0 detected up front, objectives that divide by zero, zero-length and
//! non-finite links); and the inputs the fuzz targets in `fuzz/` found, as regression tests.

use std::f64::consts::FRAC_PI_3;

use kinsym::derivation::{Derivation, DerivationError};
use kinsym::expr::Graph;
use kinsym::kinematics::{Chain, KinematicsError, Task};
use kinsym::objective::{Objective, ObjectiveError};
use kinsym::solve::{BoxedLaw, Dynamic, Law, LawSettings, Laws, SolveError, VelocitySolver};
use nalgebra::{DVector, U2, U3};

fn derivation(g: &mut Graph, robot: &str, objective: &str) -> Result<Derivation, DerivationError> {
    let (chain, task) = Chain::preset(g, robot).unwrap();
    let model = chain.model(g, task).unwrap();
    Derivation::new(g, model, Objective::parse(objective)?)
}

/// Every law of the catalogue for the planar 3R with g = sin²q2 + sin²q3, plus the generated
/// solver for the same problem behind the `Dyn` adaptor.
fn all_laws() -> Vec<(String, BoxedLaw)> {
    let mut g = Graph::new();
    let d = derivation(&mut g, "planar3r", "sin_sq(2,3)").unwrap();
    let laws = Laws::new(&g, &d, &[]).unwrap();
    let mut out: Vec<(String, BoxedLaw)> = Law::ALL
        .iter()
        .map(|&law| (law.name().to_owned(), laws.build(law, &LawSettings::default()).unwrap()))
        .collect();
    let generated = Dynamic::new(generated::planar3r_sin_sq::Solver::default(), U3, U2).unwrap();
    out.push(("generated".to_owned(), Box::new(generated)));
    out
}

fn v(x: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(x)
}

/// The result is an error or a finite velocity: the guard every law must keep.
#[track_caller]
fn guarded(name: &str, r: &Result<DVector<f64>, SolveError>, at: &str) {
    if let Ok(qdot) = r {
        assert!(qdot.iter().all(|x| x.is_finite()), "{name} at {at}: non-finite q̇ {qdot}");
    }
}

#[test]
fn every_law_stops_at_the_kinematic_singularity() {
    // Stretched out (q2 = q3 = 0): J has rank 1. DLS is bounded there by design
    // (‖q̇‖ ≤ ‖ẋ‖/2λ); every other law must refuse.
    let xdot = v(&[0.1, 0.2]);
    for (name, law) in all_laws() {
        for eps in [1e-3, 1e-6, 1e-9, 1e-12, 0.0] {
            let q = v(&[0.2, eps, -eps]);
            let r = law.qdot(&q, &xdot);
            guarded(&name, &r, &format!("q2 = −q3 = {eps:e}"));
            if eps == 0.0 {
                match (name.as_str(), &r) {
                    ("dls", Ok(qdot)) => assert!(qdot.norm() <= xdot.norm() / (2.0 * 0.05) + 1e-12),
                    ("functional" | "generated", Err(_)) => {}
                    (_, Err(SolveError::Kinematic { measure, .. })) => assert!(*measure < 1e-9),
                    (_, other) => panic!("{name} at the stretched arm: {other:?}"),
                }
            }
        }
    }
}

#[test]
fn every_law_with_a_singular_extension_stops_at_its_algorithmic_singularity() {
    // q2 = q3 = 2π/3 (Example 5.1, `kinsym poles … --on "q3 = q2"`: 1 + 2 cos q2 = 0): J has full
    // rank, ∂G/∂q·n_J = 0. The functional law's own singularity (the default relation locks q3:
    // J_e = [J; e3] is singular where the first two columns of J are dependent, where
    // n_J,3 = sin q2 + sin(q2+q3) = 0) is q3 = −2q2, e.g. (0.2, 0.5, −1), where n_J ≠ 0. The
    // laws without an extension (pseudoinverse, null space, DLS) are regular at both points and
    // must give finite velocities there.
    let t = 2.0 * FRAC_PI_3;
    let xdot = v(&[0.1, -0.2]);
    for (name, law) in all_laws() {
        let target = if name == "functional" { [0.2, 0.5, -1.0] } else { [0.2, t, t] };
        for eps in [1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 0.0] {
            let q = v(&[target[0], target[1] + eps, target[2] + eps]);
            let r = law.qdot(&q, &xdot);
            guarded(&name, &r, &format!("{eps:e} from the algorithmic singularity"));
        }
        let r = law.qdot(&v(&target), &xdot);
        match name.as_str() {
            "pseudoinverse" | "null_space" | "dls" => {
                assert!(r.is_ok(), "{name} is regular at {target:?}: {r:?}")
            }
            // Finite differences put ∂G/∂q ≈ 1e-9 off, so at the default threshold the numeric law
            // may still solve there; it must then be finite (checked above).
            "extended_jacobian_numeric" => {}
            _ => assert!(
                matches!(r, Err(SolveError::Algorithmic { .. })),
                "{name} at its algorithmic singularity {target:?}: {r:?}"
            ),
        }
    }
}

/// The planar 3R's J with unit links.
fn planar3r_jacobian(q: &[f64]) -> nalgebra::DMatrix<f64> {
    let (a, b, c) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
    nalgebra::DMatrix::from_row_slice(
        2,
        3,
        &[
            -a.sin() - b.sin() - c.sin(),
            -b.sin() - c.sin(),
            -c.sin(),
            a.cos() + b.cos() + c.cos(),
            b.cos() + c.cos(),
            c.cos(),
        ],
    )
}

/// A configuration 1e-4 from the stretched arm, and a task velocity of 1e308 along J's weak
/// direction: the exact q̇ is about 1e308/σ_min ≈ 1e312, beyond f64.
fn overflowing_case() -> (DVector<f64>, DVector<f64>) {
    let q = v(&[0.2, 1e-4, -1e-4]);
    let svd = planar3r_jacobian(q.as_slice()).svd(true, false);
    let weakest = svd.singular_values.imin();
    let u = svd.u.unwrap().column(weakest).into_owned();
    (q, u * 1e308)
}

#[test]
fn overflowing_inputs_are_errors_not_infinities() {
    let (q, xdot) = overflowing_case();
    for (name, law) in all_laws() {
        let r = law.qdot(&q, &xdot);
        guarded(&name, &r, "ẋ = 1e308 along the weak direction");
        if name == "dls" {
            // Damping bounds the gain along the weak direction by σ/λ² ≈ 0.04: finite and right.
            assert!(r.is_ok(), "dls: {r:?}");
        } else {
            assert!(r.is_err(), "{name}: q̇ ≈ 1e312 cannot be represented: {r:?}");
        }
        // Huge but representable answers stay answers or errors, never infinities.
        for x in [v(&[1e308, -1e308]), v(&[f64::MAX, f64::MAX]), v(&[1e300, 0.0])] {
            guarded(&name, &law.qdot(&v(&[0.3, 0.9, 0.4]), &x), "a huge ẋ");
        }
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let r = law.qdot(&v(&[0.3, bad, 0.4]), &v(&[0.1, 0.1]));
            assert!(matches!(r, Err(SolveError::NonFinite(_))), "{name} at q2 = {bad}: {r:?}");
            let r = law.qdot(&v(&[0.3, 0.9, 0.4]), &v(&[bad, 0.1]));
            assert!(matches!(r, Err(SolveError::NonFinite(_))), "{name} at ẋ1 = {bad}: {r:?}");
        }
    }
}

/// Found by review: the generated `Solver` called an overflow "algorithmic singularity" with a
/// healthy det J_e, and accepted a threshold of NaN (then refused every q).
#[test]
fn the_generated_solver_names_overflow_and_bad_thresholds() {
    use generated::planar3r_sin_sq::{qdot_with_bound, Solver};
    let (q, xdot) = ([0.3, 0.8, 0.8], [1e308, 1e308]);
    let (_, det, bound) = qdot_with_bound(&q, &[0.0, 0.0]);
    assert!(det.abs() / bound > 1e-3, "q is far from singular: det {det}, bound {bound}");
    let r = Solver::default().solve(&q, &xdot);
    assert!(matches!(r, Err(SolveError::NonFiniteResult(_))), "{r:?}");
    for bad in [f64::NAN, 0.0, 1.0, 2.0, -1e-3] {
        let r = Solver { min_kinematic: bad, ..Solver::default() }.solve(&q, &[0.1, 0.1]);
        assert!(
            matches!(r, Err(SolveError::InvalidParameter { name: "min_kinematic", .. })),
            "{bad}: {r:?}"
        );
        let r = Solver { min_extended: bad, ..Solver::default() }.solve(&q, &[0.1, 0.1]);
        assert!(
            matches!(r, Err(SolveError::InvalidParameter { name: "min_extended", .. })),
            "{bad}: {r:?}"
        );
    }
    assert!(Solver::default().solve(&q, &[0.1, 0.1]).is_ok());
}

#[test]
fn the_svd_laws_report_an_overflow_as_such() {
    use kinsym::solve::{DampedLeastSquares, NullSpaceGradient, PseudoInverse, VectorTask};
    let f = |q: &DVector<f64>| {
        let (a, b, c) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
        v(&[a.cos() + b.cos() + c.cos(), a.sin() + b.sin() + c.sin()])
    };
    let task = VectorTask::new(nalgebra::Dyn(3), nalgebra::Dyn(2), f);
    let (q, xdot) = overflowing_case();
    let overflow = Err(SolveError::NonFiniteResult("q̇"));
    assert_eq!(PseudoInverse::new(task.clone()).qdot(&q, &xdot), overflow);
    // λ = 1e-3 leaves a gain σ/(σ² + λ²) ≈ 100 along the weak direction.
    assert_eq!(DampedLeastSquares::new(task.clone(), 1e-3).unwrap().qdot(&q, &xdot), overflow);
    // A finite gain whose product with ∇g = (0, 2q2, 0) overflows.
    let g = |q: &DVector<f64>| q[1] * q[1];
    let law = NullSpaceGradient::new(task, g, f64::MAX).unwrap();
    let r = law.qdot(&v(&[0.3, 0.9, 0.4]), &v(&[0.1, 0.0]));
    assert_eq!(r, overflow);
}

#[test]
fn a_constraint_that_vanishes_identically_is_reported_up_front() {
    let mut g = Graph::new();
    // g is the x coordinate of the tip: ∇g = first row of J, so G = ∇g·n_J = (J n_J)₁ ≡ 0.
    let err = derivation(&mut g, "planar3r", "cos(q1) + cos(q1+q2) + cos(q1+q2+q3)").unwrap_err();
    assert!(matches!(err, DerivationError::VanishingConstraint { ref which, .. } if which == "G"));
    assert!(err.to_string().contains("gives G ≡ 0"), "{err}");
    // |x|², a function of the task coordinates; symbolic lengths too.
    let err = derivation(
        &mut g,
        "planar:r1,r2,r3",
        "(r1*cos(q1) + r2*cos(q1+q2) + r3*cos(q1+q2+q3))^2 + (r1*sin(q1) + r2*sin(q1+q2) + r3*sin(q1+q2+q3))^2",
    );
    assert!(matches!(err, Err(DerivationError::VanishingConstraint { .. })), "{err:?}");
    // r = 2, g the y coordinate: both components vanish, the first is named.
    let err =
        derivation(&mut g, "planar4r", "sin(q1) + sin(q1+q2) + sin(q1+q2+q3) + sin(q1+q2+q3+q4)")
            .unwrap_err();
    assert!(matches!(err, DerivationError::VanishingConstraint { ref which, .. } if which == "G1"));
    // Close to such an objective but not one: accepted.
    for fine in [
        "cos(q1) + cos(q1+q2) + cos(q1+q2+q3) + 1e-6*sin(q2)^2",
        "sin_sq(2,3)",
        "manipulability2",
        "cos(q1) + cos(q1+q2)",
    ] {
        let d = derivation(&mut g, "planar3r", fine);
        assert!(d.is_ok(), "{fine}: {d:?}");
    }
    // r = 2, g = sin²q3: z2 (columns 1, 2, 4) has no q3 entry, so G2 = ∇g·z2 ≡ 0 — g fixes
    // only one of the two directions of self-motion.
    let err = derivation(&mut g, "planar4r", "sin(q3)^2").unwrap_err();
    assert!(matches!(err, DerivationError::VanishingConstraint { ref which, .. } if which == "G2"));
    assert!(err.to_string().contains("orthogonal to z2"), "{err}");
    assert!(derivation(&mut g, "planar4r", "sin_sq(2,3,4)").is_ok());
    // On the planar-pose task of a 4R, g = φ = q1 + … + q4 is a task coordinate.
    let (chain, _) = Chain::preset(&mut g, "planar4r").unwrap();
    let model = chain.model(&mut g, Task::PlanarPose).unwrap();
    let err = Derivation::new(&mut g, model, Objective::parse("q1+q2+q3+q4").unwrap());
    assert!(matches!(err, Err(DerivationError::VanishingConstraint { .. })), "{err:?}");
}

#[test]
fn an_objective_that_divides_by_zero_is_reported() {
    let mut g = Graph::new();
    for (objective, denominator) in [
        ("q2 + 1/(sin(q1)^2 + cos(q1)^2 - 1)", "−1 + sin²q1 + cos²q1"),
        ("q3/(cos(2*q2) - cos(q2)^2 + sin(q2)^2)", ""),
    ] {
        match derivation(&mut g, "planar3r", objective) {
            Err(DerivationError::Objective(ObjectiveError::DivisionByZero {
                denominator: d,
                ..
            })) => assert!(d.contains(denominator), "{objective}: {d}"),
            other => panic!("{objective}: {other:?}"),
        }
    }
    // A denominator that vanishes only somewhere is fine.
    assert!(derivation(&mut g, "planar3r", "q2 + 1/(2 + cos(q1))").is_ok());
}

#[test]
fn planar_links_must_be_nonzero_and_finite() {
    let mut g = Graph::new();
    let err = Chain::preset(&mut g, "planar:1,0,1").unwrap_err();
    assert_eq!(
        err,
        KinematicsError::ZeroLength {
            link: 2,
            consequence: "joints 'q2' and 'q3' would coincide".into()
        }
    );
    let err = Chain::preset(&mut g, "planar:1,1,0.0").unwrap_err();
    assert_eq!(err.to_string(), "link 3 has zero length: joint 'q3' would not move the tip");
    for bad in ["planar:1,nan,1", "planar:1,INF,1", "planar:1,-Infinity,1"] {
        let err = Chain::preset(&mut g, bad).unwrap_err().to_string();
        assert!(err.contains("a robot parameter must be finite"), "{bad}: {err}");
    }
    // Symbols that only look alike are still parameters.
    assert!(Chain::preset(&mut g, "planar:1,nanometre,1").is_ok());
    // A spec names the file, line and column of the zero.
    let spec =
        "convention = \"planar\"\n[[joint]]\nname = \"a\"\nlength = 1\n[[joint]]\nname = \"b\"\n\
                length = 0\n[[joint]]\nname = \"c\"\nlength = 1\n";
    let err = Chain::from_toml_str(&mut g, spec, "z.toml").unwrap_err();
    assert_eq!(
        err.to_string(),
        "z.toml:7:10: link 2 has zero length: joints 'b' and 'c' would coincide"
    );
    let err = Chain::from_toml_str(&mut g, "\n# only a comment\n", "e.toml").unwrap_err();
    assert!(err.to_string().starts_with("e.toml:1:1: the spec is empty"), "{err}");
}

/// Fuzz (target `parse`, first run): powers of decimals that folded to constants of 10⁵–10⁶
/// bits, under the old limit of 2²⁰ bits. Parsing took 23 s and 44 s in the fuzz build, and
/// `kinsym derive` on such an objective ran for minutes or overflowed its stack.
#[test]
fn fuzz_parse_huge_constant_powers() {
    use kinsym::parse::{parse, ParseErrorKind};
    for (text, kind) in [
        ("777777.7777677976779777^(7112)7677976779771", ParseErrorKind::ExponentOverflow),
        ("(qr- 22^-40^3)#-!q1)", ParseErrorKind::ExponentOverflow),
        ("q1*777777.7777677976779777^80", ParseErrorKind::ExponentOverflow),
        ("q1*1e4000", ParseErrorKind::ConstantTooLarge),
        ("q1*(1e300*1e300*1e300)", ParseErrorKind::ConstantTooLarge),
        ("1/7^300/11^300/13^300 + q1", ParseErrorKind::ConstantTooLarge),
        ("1/3^400 + 1/5^400 + 1/7^400 + q1", ParseErrorKind::ConstantTooLarge),
    ] {
        let mut g = Graph::new();
        let err = parse(&mut g, text).unwrap_err();
        assert_eq!(err.kind, kind, "{text}");
    }
    // The largest constants that remain go through the derivation (in well under a second).
    let mut g = Graph::new();
    let d = derivation(&mut g, "planar3r", "q2 + 1e300*sin(q3)^2 - 7^350*sin(q2)^2");
    assert!(d.is_ok(), "{d:?}");
}

/// Fuzz (target `urdf`, first run, after 62k executions): urdf-rs quotes the offending input in
/// its message, line breaks included, so the "one line" error of `kinsym` was several.
#[test]
fn fuzz_urdf_error_quoting_a_line_break() {
    let text = include_str!("data/fuzz/urdf-multiline-error.urdf");
    let mut g = Graph::new();
    let err = Chain::from_urdf_str(&mut g, text, None, None).unwrap_err().to_string();
    assert!(err.starts_with("invalid urdf: ") && err.contains("\\n"), "{err}");
    assert!(!err.contains('\n'), "{err:?}");
    // The same for names that hold line breaks, in every message that quotes them.
    let names = "<robot name=\"t\"><link name=\"a&#10;b\"/></robot>";
    let err = Chain::from_urdf_str(&mut g, names, None, Some("x\ny")).unwrap_err();
    assert!(!err.to_string().contains('\n'), "{err:?}");
    let err = Chain::from_toml_str(
        &mut g,
        "convention = \"planar\"\n[[joint]]\nlength = \"r1\\n+\"\n",
        "t.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(err.starts_with("t.toml:3:") && !err.contains('\n'), "{err:?}");
}

/// Fuzz (target `urdf`, third run, after the URDF loader's other fixes): an attribute with an
/// empty namespace prefix (`:yz`) under a default namespace (`xmlns="revolute"` on a joint)
/// parses in urdf-rs's XML layer and then panics there ("No namespace prefix bound") when urdf-rs
/// writes the document back out. kinsym rejects such names first, with their position.
#[test]
fn fuzz_urdf_attribute_with_an_empty_namespace_prefix() {
    let text = include_str!("data/fuzz/urdf-empty-prefix.urdf");
    let mut g = Graph::new();
    let err = Chain::from_urdf_str(&mut g, text, None, None).unwrap_err().to_string();
    assert_eq!(
        err,
        "invalid urdf: line 2, column 75: attribute ':yz' of <axic> has an empty namespace prefix"
    );
    // Column 75 of line 2 is the `<` of `<axic`. The smallest forms of the same find: the attribute on the element that declares the
    // default namespace, and on the robot itself; and an empty-prefix element name.
    for (text, what) in [
        (
            r#"<robot name="r"><link name="a"/><joint name="j" type="fixed" xmlns="x"><c :y="1"/></joint></robot>"#,
            "attribute ':y' of <c>",
        ),
        (
            r#"<robot name="r" xmlns="u" :x="1"><link name="a"/></robot>"#,
            "attribute ':x' of <robot>",
        ),
        (r#"<robot name="r" xmlns="u"><:link name="a"/></robot>"#, "element <:link>"),
    ] {
        let err = Chain::from_urdf_str(&mut g, text, None, None).unwrap_err().to_string();
        assert!(err.contains(what) && err.contains("empty namespace prefix"), "{err}");
    }
    // Namespaces as URDFs really use them (xacro's declaration and prefixed attributes, a
    // prefixed element that urdf-rs ignores) still load.
    let xacro = r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
        <link name="a"/><link name="b"/>
        <xacro:property name="p" value="1"/>
        <joint name="j" type="revolute" xacro:note="kept"><parent link="a"/><child link="b"/>
          <origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint></robot>"#;
    let chain = Chain::from_urdf_str(&mut g, xacro, None, None).unwrap();
    // Found by review: 30,000 nested elements overflowed the stack inside urdf-rs (an abort,
    // and a rustc crash through the derive macro); nesting is bounded first.
    let deep =
        format!("<robot name=\"r\">{}{}</robot>", "<x>".repeat(30_000), "</x>".repeat(30_000));
    let err = Chain::from_urdf_str(&mut g, &deep, None, None).unwrap_err().to_string();
    // `<robot name="r">` is 16 characters and depth 1, so the 64th `<x>` (depth 65) is at
    // column 17 + 63·3 = 206.
    assert_eq!(err, "invalid urdf: line 1, column 206: elements nested more than 64 deep");
    assert_eq!(chain.joints().map(|j| j.name.as_str()).collect::<Vec<_>>(), ["j"]);
}

#[test]
fn a_path_leaving_the_workspace_is_found_before_the_run() {
    use kinsym::solve::SymbolicModel;
    use kinsym::trajectory::{check_reach, initial_configuration, Ellipse, Path, Polyline};
    let mut g = Graph::new();
    let d = derivation(&mut g, "planar3r", "sin_sq(2,3)").unwrap();
    let model = SymbolicModel::new(&g, &d, &[]).unwrap();
    let tau = std::f64::consts::TAU;
    // Along the x axis from 1.5 to 4 in one period: the reach (3) is crossed at t = 0.6·2π.
    let line = Polyline::segment(&[1.5, 0.0], &[4.0, 0.0], tau).unwrap();
    let start = initial_configuration(&model, &line.sample(0.0).0, &v(&[0.5, 0.5, 0.5])).unwrap();
    match check_reach(&model, &line, &start.q, 64) {
        Err(kinsym::trajectory::TrajectoryError::OutOfReach { time, distance }) => {
            let crossing = 0.6 * tau;
            assert!(time > crossing && time <= crossing + tau / 64.0, "t = {time}");
            // x(t) − 3 at the first sample past the boundary.
            let expected = 1.5 + 2.5 * time / tau - 3.0;
            assert!((distance - expected).abs() < 1e-6, "{distance} vs {expected}");
        }
        other => panic!("{other:?}"),
    }
    // Inside, and touching the boundary at one point: reached everywhere.
    for (centre, radius) in [(1.5, 0.5), (2.5, 0.5), (0.0, 2.0)] {
        let circle = Ellipse::circle(&[centre, 0.0], radius, tau).unwrap();
        let guess = v(&[0.3, 1.0, 0.6]);
        let start = initial_configuration(&model, &circle.sample(0.0).0, &guess).unwrap();
        let r = check_reach(&model, &circle, &start.q, 64);
        assert!(r.is_ok(), "circle at {centre} of radius {radius}: {r:?}");
    }
}

/// Fuzz (target `simplify_parse`, first run): the normal form raised powers by n successive
/// multiplications, so `6/r^666951939` took 407 s to simplify in a debug build (a timeout
/// under the fuzzer) and `sin(41)^22*s` 11 s; now by squaring, with exponents bounded.
#[test]
fn fuzz_simplify_large_powers() {
    use kinsym::simplify::{self, SimplifyError};
    // The parser now refuses powers beyond ±4096 of non-constant bases (a later find: such
    // powers also made the normal form allocate gigabytes), so the normal form's own bounds are
    // checked on expressions built through the graph: `base^n`, times a parsed cofactor.
    let build = |g: &mut Graph, cofactor: &str, base: &str, n: i32| {
        let c = kinsym::parse::parse(g, cofactor).unwrap();
        let b = kinsym::parse::parse(g, base).unwrap();
        let p = g.pow(b, n).unwrap();
        g.mul(&[c, p])
    };
    for text in ["6/ r^666951939", "r^2147483647", "cos(q1)^2000000000", "q1^-2147483648"] {
        let err = kinsym::parse::parse(&mut Graph::new(), text).unwrap_err();
        assert_eq!(err.kind, kinsym::parse::ParseErrorKind::ExponentOverflow, "{text}");
    }
    for (cofactor, base, n, printed) in
        [("6", "r", -666_951_939, "6/r^666951939"), ("1", "r", i32::MAX, "r^2147483647")]
    {
        let mut g = Graph::new();
        let e = build(&mut g, cofactor, base, n);
        let s = simplify::simplify_with_limit(&mut g, e, 2_000).unwrap();
        assert_eq!(kinsym::print::plain(&g, s), printed);
    }
    for text in ["sin(41)^22*s", "sin(40)^22*-i", "(1 + sin(q1))^3000"] {
        let mut g = Graph::new();
        let e = kinsym::parse::parse(&mut g, text).unwrap();
        let r = simplify::simplify_with_limit(&mut g, e, 2_000);
        assert!(matches!(r, Err(SimplifyError::TooLarge { .. })), "{text}: {r:?}");
    }
    let mut g = Graph::new();
    let e = build(&mut g, "1", "cos(q1)", 2_000_000_000);
    let r = simplify::simplify_with_limit(&mut g, e, 2_000);
    assert!(matches!(r, Err(SimplifyError::TooLarge { .. })), "{r:?}");
    // Third run: √0.46^5555501 asked the normal form for 0.46^2777750 exactly (10⁷ bits). The
    // parser now bounds powers of square roots of constants, and the normal form bounds the
    // coefficients of any power it computes.
    let mut g = Graph::new();
    let err = kinsym::parse::parse(&mut g, ".460^(5555501/2)").unwrap_err();
    assert_eq!(err.kind, kinsym::parse::ParseErrorKind::ExponentOverflow);
    let c = g.constant(kinsym::Rational::new(23, 50).unwrap());
    let root = g.sqrt(c);
    let e = g.pow(root, 5_555_501).unwrap();
    let r = simplify::simplify_with_limit(&mut g, e, 2_000);
    assert!(matches!(r, Err(SimplifyError::TooLarge { .. })), "{r:?}");
    // Exponents that would leave i32 in the normal form are an error, not an overflow.
    let mut g = Graph::new();
    let e = build(&mut g, "(q1 + 1/q1)^2", "q1", i32::MAX);
    let r = simplify::simplify_with_limit(&mut g, e, 2_000);
    assert!(matches!(r, Err(SimplifyError::TooLarge { .. })), "{r:?}");
    // Squaring gives the normal form that repeated multiplication gives: the product of seven
    // factors that differ in structure (k·(sin² + cos² − 1) = 0 added) but not in value is
    // multiplied out factor by factor.
    let mut g = Graph::new();
    let a = kinsym::parse::parse(&mut g, "(q1 + sin(q2) - cos(q2)^3/2)^7").unwrap();
    let factors: Vec<String> = (1..=7)
        .map(|k| format!("(q1 + sin(q2) - cos(q2)^3/2 + {k}*(sin(q3)^2 + cos(q3)^2 - 1))"))
        .collect();
    let b = kinsym::parse::parse(&mut g, &factors.join("*")).unwrap();
    assert_ne!(a, b);
    let (sa, sb) = (simplify::simplify(&mut g, a).unwrap(), simplify::simplify(&mut g, b).unwrap());
    assert_eq!(sa, sb);
}

/// Found while reducing a `simplify_parse` timeout: shared subexpressions written out at each
/// use make a small DAG print as megabytes (`tan(x)` is `sin(x)/cos(x)`, so ten nested `tan`s
/// printed 39 MB in 9 s from `kinsym derive`). Such closed forms are now shown by size.
#[test]
fn derive_output_stays_bounded_for_nested_functions() {
    let mut objective = "q1".to_owned();
    for _ in 0..10 {
        objective = format!("tan({objective})");
    }
    let mut g = Graph::new();
    let d = derivation(&mut g, "planar3r", &objective).unwrap();
    let text = kinsym::derivation::show::derivation(
        &mut g,
        &d,
        "planar3r",
        kinsym::derivation::show::Format::Text,
    );
    assert!(text.len() < 2_000_000, "{} bytes", text.len());
    assert!(text.contains("prints as more than"), "the large rows say why");
    // The small rows are still closed forms.
    assert!(text.contains("n_J₁ = sin q3"), "{}", &text[..text.len().min(2000)]);
}

/// Fuzz (target `simplify_parse`, second run): an input whose normal form is a DAG of 969
/// nodes that prints as 98 MB (20 s), which the target now skips printing. The normal form
/// itself is quick.
#[test]
fn fuzz_simplify_normal_form_that_prints_large() {
    let text = "(q1sqrhq1sqaaaaab- tan(322^222-3-22-t39abs-3-32 / θi -sqtrp2*2  +c2))";
    let mut g = Graph::new();
    let e = kinsym::parse::parse(&mut g, text).unwrap();
    let s = kinsym::simplify::simplify_with_limit(&mut g, e, 2_000).unwrap();
    // The same variables, none lost or invented by the normal form.
    assert_eq!(g.free_symbols(&[e]), g.free_symbols(&[s]));
    assert!(g.dag_size(&[s]) < 5_000, "{}", g.dag_size(&[s]));
}

/// Fuzz (target `simplify_parse`, fourth run): `tan` of long products of sums. The structural
/// order the normal form sorts by re-sorted the same products at every comparison and allocated
/// for every name it compared: this input took 3.1 s in a debug build, the run's timeout 58 s
/// (38 s under the fuzzer); now 0.08 s and 2.6 s. The cost itself is checked without a clock
/// by `expr::order`'s unit test `comparisons_of_deeply_shared_dags_are_memoised`; this checks
/// the input's normal form.
#[test]
fn fuzz_simplify_deeply_shared_comparison() {
    let text = include_str!("data/fuzz/simplify-deep-sharing.txt");
    let mut g = Graph::new();
    let e = kinsym::parse::parse(&mut g, text).unwrap();
    let s = kinsym::simplify::simplify_with_limit(&mut g, e, 2_000).unwrap();
    assert_eq!(kinsym::simplify::simplify_with_limit(&mut g, s, 2_000), Ok(s));
    // The same variables (π aside: sin(x − π) = −sin x is evaluated exactly).
    let variables = |e| -> Vec<kinsym::SymbolId> {
        g.free_symbols(&[e]).into_iter().filter(|&v| v != kinsym::SymbolId::PI).collect()
    };
    assert_eq!(variables(e), variables(s));
}
