//! Tests of the map's geometry and contouring against hand-made cases.

use super::contour::marching_squares;
use super::workspace::{fibre_solutions, PlanarArm, C};
use super::*;
use crate::kinematics::Chain;
use crate::objective::Objective;

fn planar(lengths: &str) -> (Graph, Derivation) {
    let mut g = Graph::new();
    let (chain, task) = Chain::load(&mut g, lengths, None, None).unwrap();
    let model = chain.model(&mut g, task).unwrap();
    let d = Derivation::new(&mut g, model, Objective::parse("sin_sq(2,3)").unwrap()).unwrap();
    (g, d)
}

#[test]
fn planar_arm_is_recovered_and_its_fibre_solves_f() {
    let (g, d) = planar("planar:1,0.8,0.5");
    let f = Numeric::new(&g, d.model.f.as_ref().unwrap(), &d, &[]).unwrap();
    let arm = PlanarArm::from_numeric(&f).unwrap();
    assert!((arm.a.norm() - 1.0).abs() < 1e-12 && (arm.c.norm() - 0.5).abs() < 1e-12);
    let x = C::new(0.9, 0.6);
    for phi in [0.0, 1.0, 2.5, 4.0] {
        for elbow in [1.0, -1.0] {
            if let Some(q) = arm.config(x, phi, elbow) {
                assert!((arm.tip(q) - x).norm() < 1e-12, "config on the fibre");
            }
        }
    }
}

#[test]
fn fibre_solutions_are_zeros_of_g() {
    let (g, d) = planar("planar3r");
    let f = Numeric::new(&g, d.model.f.as_ref().unwrap(), &d, &[]).unwrap();
    let gn = Numeric::new(&g, &[d.extension.constraint[0]], &d, &[]).unwrap();
    let arm = PlanarArm::from_numeric(&f).unwrap();
    let (mut s, mut v) = (Vec::new(), Vec::new());
    let mut out = [0.0];
    let mut g_at = |q: [f64; 3]| {
        gn.eval(&q, &mut s, &mut v, &mut out);
        out[0]
    };
    // On q2 = q3 (a branch for unit links) the wrist distance is 1 + 2 cos t (DESIGN §1).
    let t: f64 = 0.9;
    let rho = 1.0 + 2.0 * t.cos();
    let (reachable, sols) = fibre_solutions(&arm, C::new(rho, 0.0), 256, &mut g_at);
    assert!(reachable && !sols.is_empty());
    assert!(sols.iter().any(|q| (q[1] - t).abs() < 1e-6 && (q[2] - t).abs() < 1e-6), "{sols:?}");
    for q in &sols {
        assert!(g_at(*q).abs() < 1e-6, "G = {} at {q:?}", g_at(*q));
    }
    let far = fibre_solutions(&arm, C::new(3.5, 0.0), 64, &mut g_at);
    assert!(!far.0, "beyond the reach");
}

#[test]
fn marching_squares_traces_a_circle() {
    let n = 40;
    let coord = |i: usize| -2.0 + 4.0 * i as f64 / n as f64;
    let v = |r: usize, c: usize| coord(c).powi(2) + coord(r).powi(2) - 1.0;
    let segs = marching_squares(n, &v, &coord);
    assert!(segs.len() > 20);
    for (a, b) in segs {
        for p in [a, b] {
            assert!((p.0.hypot(p.1) - 1.0).abs() < 0.02);
        }
    }
}
