//! `#[derive(Solver)]` from a user's crate: it generates the same solver as the build script
//! (planar 3R) and a correct one for r = 2 (planar 4R), and its errors read well (trybuild).

use kinsym_derive::Solver;

/// The paper's Example 4.3, written as a user would.
#[derive(Solver)]
#[kinsym(robot = "planar:1,1,1", task = "planar-position", objective = "sin(q2)^2 + sin(q3)^2")]
struct Planar3r;

/// A planar 4R with two redundant degrees.
#[derive(Solver)]
#[kinsym(robot = "planar4r", objective = "sin_sq(2,3,4)")]
struct Planar4r;

/// A raw identifier (the macro's module name once panicked on `r#`) and a name that differs
/// from `Planar3r` only in case (the module names once collided): both must compile.
#[derive(Solver)]
#[kinsym(robot = "planar3r", objective = "sin_sq(2,3)")]
#[allow(non_camel_case_types, reason = "a raw identifier on purpose")]
struct r#match;

#[derive(Solver)]
#[kinsym(robot = "planar3r", objective = "sin_sq(2,3)")]
#[allow(clippy::upper_case_acronyms, reason = "differs from Planar3r only in case, on purpose")]
struct PLANAR3R;

/// From a spec file (its path relative to this crate's manifest; the generated module includes
/// its bytes, so cargo rebuilds when the spec changes).
#[derive(Solver)]
#[kinsym(robot = "kinsym/robots/planar3r.toml", objective = "sin_sq(2,3)")]
struct FromSpec;

/// A generic struct: a lifetime, a bounded type parameter, a const parameter and a where
/// clause (the impl once named the struct without its parameters, rustc's E0107 with the
/// suggestion `struct F<T><T>`). The solver does not depend on them.
#[derive(Solver)]
#[kinsym(robot = "planar3r", objective = "sin_sq(2,3)")]
struct Tagged<'a, T: Copy, const K: usize>
where
    T: Default,
{
    label: &'a str,
    tags: [T; K],
}

#[test]
fn a_generic_struct_derives_the_solver_for_every_parameter() {
    let (q, xdot) = ([0.3, 0.7, -0.4], [0.1, -0.2]);
    let arm = Tagged { label: "left", tags: [1u8; 2] };
    assert_eq!((arm.label, arm.tags.len()), ("left", 2));
    assert_eq!(Tagged::<'_, u8, 2>::qdot(&q, &xdot), Planar3r::qdot(&q, &xdot));
    assert_eq!(Tagged::<'_, f64, 0>::qdot(&q, &xdot), Planar3r::qdot(&q, &xdot));
    assert_eq!(Tagged::<'_, u8, 2>::DOF, 3);
    let solver = Tagged::<'_, i32, 1>::solver();
    assert_eq!(solver.solve(&q, &xdot).ok(), Some(Planar3r::qdot(&q, &xdot).0));
}

#[test]
fn raw_and_case_differing_names_derive_the_same_solver() {
    let (q, xdot) = ([0.3, 0.7, -0.4], [0.1, -0.2]);
    assert_eq!(r#match::qdot(&q, &xdot), Planar3r::qdot(&q, &xdot));
    assert_eq!(PLANAR3R::qdot(&q, &xdot), Planar3r::qdot(&q, &xdot));
    assert_eq!(FromSpec::qdot(&q, &xdot), Planar3r::qdot(&q, &xdot));
}

#[test]
fn derived_planar3r_equals_the_build_script_solver() {
    let mut s = 0x1234_5678_u64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 6.0 - 3.0
    };
    for _ in 0..1000 {
        let q = [next(), next(), next()];
        let xdot = [next(), next()];
        let (a, da) = Planar3r::qdot(&q, &xdot);
        let (b, db) = generated::planar3r_sin_sq::qdot(&q, &xdot);
        // The same derivation and the same emitter: bit-identical results.
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
        assert_eq!(da.to_bits(), db.to_bits());
    }
    assert_eq!(Planar3r::DOF, 3);
}

#[test]
fn derived_ik_reaches_the_target_by_a_hand_forward_kinematics() {
    // Unit links: x = Σ cos(q1 + … + qk), y = Σ sin(…), written out here.
    let hand = |q: &[f64; 3]| {
        let t = [q[0], q[0] + q[1], q[0] + q[1] + q[2]];
        [t.iter().map(|a| a.cos()).sum::<f64>(), t.iter().map(|a| a.sin()).sum::<f64>()]
    };
    let q_true = [0.4, 1.1, -0.7];
    assert!(Planar3r::forward(&q_true)
        .iter()
        .zip(hand(&q_true))
        .all(|(a, b)| (a - b).abs() < 1e-14));
    let target = hand(&q_true);
    let options = kinsym::ik::IkOptions { time_limit: f64::INFINITY, ..Default::default() };
    let s = Planar3r::ik(&target, &[0.0, 0.5, 0.5], &options).unwrap();
    let reached = hand(&s.q);
    assert!((reached[0] - target[0]).abs().max((reached[1] - target[1]).abs()) < 1e-12, "{s:?}");
    // The same algorithm on the build script's module: the same kernels, the same answer.
    let b = generated::planar3r_sin_sq::ik(&target, &[0.0, 0.5, 0.5], &options).unwrap();
    assert_eq!(s.q.map(f64::to_bits), b.q.map(f64::to_bits));
    assert!(s.extremal && Planar3r::LIMITS == generated::planar3r_sin_sq::LIMITS);
    // The derive takes the Planar4r's r = 2 as well.
    let t4 = Planar4r::forward(&[0.3, 0.7, -0.5, 0.9]);
    let s4 = Planar4r::ik(&t4, &[0.1, 0.2, 0.3, 0.4], &options).unwrap();
    let r4 = Planar4r::forward(&s4.q);
    assert!((r4[0] - t4[0]).abs().max((r4[1] - t4[1]).abs()) < 1e-9, "{s4:?}");
}

#[test]
fn derived_planar4r_solves_its_rows() {
    let q = [0.3, 0.7, -0.5, 0.9];
    let xdot = [0.2, -0.1];
    let qd = Planar4r::solver().solve(&q, &xdot).unwrap();
    // J_e q̇ = [ẋ; 0; 0], checked with the derived J_e (independent of how q̇ was solved).
    let je = Planar4r::extended_jacobian(&q);
    for (i, row) in je.iter().enumerate() {
        let v: f64 = row.iter().zip(&qd).map(|(a, b)| a * b).sum();
        let target = if i < 2 { xdot[i] } else { 0.0 };
        assert!((v - target).abs() < 1e-12, "row {i}: {v}");
    }
}

#[test]
fn derive_errors_point_at_the_attribute() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}

/// Example 4.3 in single precision (issue 18).
#[derive(Solver)]
#[kinsym(robot = "planar3r", objective = "sin_sq(2,3)", float = "f32")]
struct Planar3rSingle;

/// The `float = "f32"` derive is the same program in single precision: its q̇ is within the
/// single-precision bound of `single_precision.rs` of the f64 derive's, its `Solver` (of type
/// `kinsym::SolverOf<Planar3rSingle>`, on f64 vectors) has the f32 thresholds (1e-4) and
/// refuses a nearly straight arm the f64 one accepts.
#[test]
fn the_f32_derive_is_the_f64_program_in_single_precision() {
    use crate::single_precision::{cond, relative_error, F32_BOUND, U32};
    use kinsym::solve::VelocitySolver as _;
    let q = [0.3f32, 0.8, -1.1];
    let x = [0.1f32, 0.2];
    let (q64, x64) = (q.map(f64::from), x.map(f64::from));
    let (want, _) = Planar3r::qdot(&q64, &x64);
    let (got, _) = Planar3rSingle::qdot(&q, &x);
    let je: Vec<Vec<f64>> = Planar3r::extended_jacobian(&q64).iter().map(|r| r.to_vec()).collect();
    let e = relative_error(&got.map(f64::from), &want);
    assert!(e > 0.0 && e <= F32_BOUND * U32 * cond(&je), "{e}");
    let solver: kinsym::SolverOf<Planar3rSingle> = Planar3rSingle::solver();
    assert_eq!((solver.min_kinematic, solver.min_extended), (1e-4, 1e-4));
    let through_trait =
        solver.qdot(&nalgebra::SVector::from(q64), &nalgebra::SVector::from(x64)).unwrap();
    assert!(through_trait.iter().zip(&got).all(|(a, b)| *a == f64::from(*b)));
    // Nearly straight: μ_K ≈ 1e-6, below 1e-4 and above 1e-8.
    let straight = [0.3, 1e-6, 1e-6];
    assert!(Planar3r::solver().solve(&straight, &x64).is_ok());
    let refused = Planar3rSingle::solver().solve(&straight.map(|v| v as f32), &x);
    assert!(matches!(refused, Err(kinsym::solve::SolveError::Kinematic { .. })), "{refused:?}");
}
