//! The generated singularity guard (issue 17): on planar chains of 3…12 joints it refuses no
//! configuration whose J_e is well conditioned (cond < 1e4, by nalgebra's SVD), it calls a
//! nearly straight arm kinematic and Example 5.1's configuration algorithmic, and its measures
//! stay within the stated factors of the true reciprocal condition numbers.
//!
//! The emitted programs are run by `Program::run` (the arithmetic of the generated code, op for
//! op) for every size, so that planar 9R…12R need not be compiled; the compiled modules of
//! `generated/` are checked too.

use kinsym::emit::Kernels;
use kinsym::problem::ProblemSpec;
use kinsym::solve::singularity::{
    extended_measure, kinematic_measure, Guard, SingularityDistance, DEFAULT_MIN_EXTENDED,
    DEFAULT_MIN_KINEMATIC,
};
use kinsym::solve::SolveError;
use kinsym::Graph;
use nalgebra::DMatrix;
use std::f64::consts::PI;

// xorshift64 (the benches' generator), so that failures reproduce.
use crate::rng::Rng;

/// The planar nR with unit links and g = Σ sin² of joints 2…n, lowered.
fn planar_kernels(n: usize) -> Kernels {
    let links = vec!["1"; n].join(",");
    let joints: Vec<String> = (2..=n).map(|j| j.to_string()).collect();
    let spec = ProblemSpec {
        robot: format!("planar:{links}"),
        objective: format!("sin_sq({})", joints.join(",")),
        ..Default::default()
    };
    let mut graph = Graph::new();
    let loaded = spec.derive(&mut graph).unwrap();
    Kernels::new(&mut graph, &loaded.derivation).unwrap()
}

fn square(values: &[f64], n: usize) -> DMatrix<f64> {
    DMatrix::from_row_slice(n, n, values)
}

/// σ_min/σ_max by SVD.
fn rcond(a: &DMatrix<f64>) -> f64 {
    let s = a.singular_values();
    s.min() / s.max()
}

fn unit_rows(a: &DMatrix<f64>) -> DMatrix<f64> {
    let mut u = a.clone();
    for mut row in u.row_iter_mut() {
        let norm = row.norm();
        row /= norm;
    }
    u
}

/// The distance the emitted `qdot_guarded` computes at q, and det J_e: for a small kernel
/// from its one fused program; for a large one from `singularity_distance`'s program (the
/// emitted code calls it beside `qdot_with_bound`), with det J_e from `je` (only for messages).
fn guard_of(values: &[f64]) -> Guard {
    Guard { kinematic_num: values[0], kinematic_den: values[1], inverse_norm_sq: values[2] }
}

/// The `Solver`'s test on the guard values the emitted code computes at q.
fn guard_check(k: &Kernels, q: &[f64], det: f64) -> Result<(), SolveError> {
    let values = if k.qdot.instrs.len() <= 10_000 {
        k.guarded.run(&[q, &vec![0.3; k.task_dim]])[k.dof + 1..].to_vec()
    } else {
        k.singularity.run(&[q])
    };
    guard_of(&values).check(DEFAULT_MIN_KINEMATIC, DEFAULT_MIN_EXTENDED, det)
}

fn guarded(k: &Kernels, q: &[f64], je: &DMatrix<f64>) -> (SingularityDistance, f64) {
    if k.qdot.instrs.len() <= 10_000 {
        let out = k.guarded.run(&[q, &vec![0.3; k.task_dim]]);
        let n = k.dof;
        (guard_of(&out[n + 1..]).distance(), out[n])
    } else {
        let squares = k.singularity.run(&[q]);
        (guard_of(&squares).distance(), je.determinant())
    }
}

#[test]
fn the_guard_refuses_no_well_conditioned_planar_chain_and_tracks_the_condition_number() {
    let mut rng = Rng(0x1717_2026);
    println!("n | accepted of 1000 | μ_E / rcond(Ĵ_e) range | μ_K / rcond(J) range");
    for n in 3..=12 {
        let k = planar_kernels(n);
        let (mut found, mut draws) = (0, 0);
        let (mut e_lo, mut e_hi, mut k_lo, mut k_hi) = (f64::MAX, 0.0f64, f64::MAX, 0.0f64);
        while found < 1000 {
            draws += 1;
            assert!(draws < 50_000, "n = {n}: only {found} well-conditioned draws");
            let q: Vec<f64> = (0..n).map(|_| rng.range(-PI, PI)).collect();
            let je = square(&k.extended_jacobian.run(&[&q]), n);
            let s = je.singular_values();
            if s.max() / s.min() >= 1e4 {
                continue;
            }
            found += 1;
            let (d, det) = guarded(&k, &q, &je);
            assert!(
                guard_check(&k, &q, det).is_ok(),
                "n = {n}, q = {q:?}: refused with cond(J_e) = {:.1}: {d:?}",
                s.max() / s.min()
            );
            // The fused program's measures are `singularity_distance`'s.
            let squares = k.singularity.run(&[&q]);
            let separate = guard_of(&squares).distance();
            assert!((separate.extended - d.extended).abs() <= 1e-9 * d.extended, "{d:?}");
            // Against the numeric definitions (SVD) and the true condition numbers.
            let j = je.rows(0, 2).into_owned();
            let reference = extended_measure(&je);
            assert!((d.extended - reference).abs() <= 1e-6 * reference, "{d:?} vs {reference}");
            let reference_k = kinematic_measure(&j);
            assert!((d.kinematic - reference_k).abs() <= 1e-9 * reference_k, "{d:?}");
            let ratio_e = d.extended / rcond(&unit_rows(&je));
            let ratio_k = d.kinematic / rcond(&j);
            (e_lo, e_hi) = (e_lo.min(ratio_e), e_hi.max(ratio_e));
            (k_lo, k_hi) = (k_lo.min(ratio_k), k_hi.max(ratio_k));
        }
        let root_n = (n as f64).sqrt();
        println!("{n} | 1000 of {draws} | [{e_lo:.3}, {e_hi:.3}] | [{k_lo:.3}, {k_hi:.3}]");
        assert!(e_lo >= 1.0 / root_n - 1e-9 && e_hi <= root_n + 1e-9, "n = {n}");
        assert!(k_lo >= 1.0 / 2f64.sqrt() - 1e-9 && k_hi <= 2f64.sqrt() + 1e-9, "n = {n}");
    }
}

#[test]
fn a_nearly_straight_arm_is_a_kinematic_singularity() {
    let mut rng = Rng(0x5a5a);
    for n in 3..=12 {
        let k = planar_kernels(n);
        for _ in 0..20 {
            // Every relative angle within 1e-10 of 0: the arm is 1e-10 from straight.
            let mut q: Vec<f64> = (0..n).map(|_| rng.range(-1e-10, 1e-10)).collect();
            q[0] = rng.range(-3.0, 3.0);
            let je = square(&k.extended_jacobian.run(&[&q]), n);
            let (d, det) = guarded(&k, &q, &je);
            let e = guard_check(&k, &q, det);
            assert!(matches!(e, Err(SolveError::Kinematic { .. })), "n = {n}, {q:?}: {e:?}");
            // μ_K is of the order of the distance, far below the threshold, not rounding noise
            // at it.
            assert!(d.kinematic < 1e-9, "n = {n}: {d:?}");
        }
    }
}

#[test]
fn the_compiled_solvers_classify_as_the_programs_do() {
    // Example 5.1: q2 = q3 = 2π/3 is an algorithmic singularity of planar3r + sin_sq(2,3).
    use generated::planar3r_sin_sq::{qdot_guarded, singularity_distance, Solver};
    for q1 in [0.0, 0.7, -2.0] {
        let q = [q1, 2.0 * PI / 3.0, 2.0 * PI / 3.0];
        let e = Solver::default().solve(&q, &[0.1, 0.2]);
        assert!(
            matches!(e, Err(SolveError::Algorithmic { measure, .. }) if measure < 1e-12),
            "{e:?}"
        );
        assert!(singularity_distance(&q).kinematic > 0.1);
    }
    // Straight: kinematic.
    let e = Solver::default().solve(&[0.4, 1e-11, -1e-11], &[0.1, 0.2]);
    assert!(matches!(e, Err(SolveError::Kinematic { .. })), "{e:?}");
    // The compiled fused kernel equals the separate one and the bare q̇.
    let mut rng = Rng(77);
    for _ in 0..1000 {
        let q = [rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)];
        let (qd, det, guard) = qdot_guarded(&q, &[0.1, 0.2]);
        let d = guard.distance();
        let (bare, bare_det) = generated::planar3r_sin_sq::qdot(&q, &[0.1, 0.2]);
        let scale = bare.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        for (a, b) in qd.iter().zip(&bare) {
            assert!((a - b).abs() <= 1e-12 * scale, "{qd:?} vs {bare:?}");
        }
        assert!((det - bare_det).abs() <= 1e-12 * det.abs().max(1.0));
        let separate = singularity_distance(&q);
        assert!((d.extended - separate.extended).abs() <= 1e-12 * separate.extended.max(1e-300));
    }
}

/// The compiled planar solvers of `generated/` refuse no configuration with cond(J_e) < 1e4.
macro_rules! compiled_accepts {
    ($test:ident, $module:ident, $n:literal) => {
        #[test]
        fn $test() {
            use generated::$module as solver;
            let mut rng = Rng(0xacce_0000 + $n);
            let mut found = 0;
            while found < 1000 {
                let q: [f64; $n] = std::array::from_fn(|_| rng.range(-PI, PI));
                let je = DMatrix::from_fn($n, $n, |i, j| solver::extended_jacobian(&q)[i][j]);
                let s = je.singular_values();
                if s.max() / s.min() >= 1e4 {
                    continue;
                }
                found += 1;
                let r = solver::Solver::default().solve(&q, &[0.2, -0.1]);
                assert!(r.is_ok(), "{q:?}, cond {}: {r:?}", s.max() / s.min());
            }
        }
    };
}

compiled_accepts!(planar3r_accepts_well_conditioned_configurations, planar3r_sin_sq, 3);
compiled_accepts!(planar4r_accepts_well_conditioned_configurations, planar4r_sin_sq, 4);
compiled_accepts!(planar5r_accepts_well_conditioned_configurations, planar5r_sin_sq, 5);
compiled_accepts!(planar6r_accepts_well_conditioned_configurations, planar6r_sin_sq, 6);
compiled_accepts!(planar7r_accepts_well_conditioned_configurations, planar7r_sin_sq, 7);
compiled_accepts!(planar8r_accepts_well_conditioned_configurations, planar8r_sin_sq, 8);
