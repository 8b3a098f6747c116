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
