//! Position-level IK (`kinsym::ik`) along closed paths: seeded with the previous answer, the
//! extended-Jacobian IK is the position-level form of (4.3) and closes its joint path; the
//! KDL-style pseudoinverse Newton does not.

use kinsym::ik::{DynamicIk, IkOptions, Method};
use kinsym::problem::ProblemSpec;
use kinsym::Graph;

fn solver(robot: &str, objective: &str) -> DynamicIk {
    let mut graph = Graph::new();
    let spec =
        ProblemSpec { robot: robot.into(), objective: objective.into(), ..Default::default() };
    let loaded = spec.derive(&mut graph).unwrap();
    DynamicIk::new(&graph, &loaded.derivation, &[]).unwrap()
}

fn sci(values: &[f64]) -> String {
    values.iter().map(|v| format!("{v:.2e}")).collect::<Vec<_>>().join(" ")
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// Runs `cycles` times around the closed path `target(s)`, s ∈ [0, 1), in `steps` steps per
/// cycle, each query seeded with the previous answer; the start is solved from `seed`. Returns
/// the largest joint change after each cycle, ‖q(k) − q(0)‖∞.
fn track(
    ik: &DynamicIk,
    method: Method,
    seed: &[f64],
    cycles: usize,
    steps: usize,
    target: impl Fn(f64) -> Vec<f64>,
) -> Vec<f64> {
    let options = IkOptions { time_limit: f64::INFINITY, ..IkOptions::default() };
    let start = ik.solve(Method::Extended, &target(0.0), seed, &options).unwrap();
    assert!(start.extremal, "the start is on G = 0: {start:?}");
    let mut q = start.q.clone();
    let mut closure = Vec::new();
    for _ in 0..cycles {
        for k in 1..=steps {
            let s = (k % steps) as f64 / steps as f64;
            let next = ik.solve(method, &target(s), &q, &options).unwrap();
            if method == Method::Extended {
                assert!(
                    next.extremal && next.restarts == 0,
                    "left the branch at s = {s}: {next:?}"
                );
            }
            q = next.q;
        }
        closure.push(max_diff(&q, &start.q));
    }
    closure
}

#[test]
fn extended_jacobian_ik_closes_the_paper_circle_and_the_pseudoinverse_drifts() {
    // Example 4.3's circle: centre (1.5, 0), radius 0.5, g = sin²q2 + sin²q3.
    let ik = solver("planar3r", "sin_sq(2,3)");
    let circle = |s: f64| {
        let a = std::f64::consts::TAU * s;
        vec![1.5 + 0.5 * a.cos(), 0.5 * a.sin()]
    };
    let seed = [-0.6, 0.9, 0.9];
    let extended = track(&ik, Method::Extended, &seed, 10, 100, circle);
    let pinv = track(&ik, Method::PinvNewton, &seed, 10, 100, circle);
    eprintln!("planar 3R circle, closure after each of 10 cycles (rad):");
    eprintln!("  extended-Jacobian IK: {}", sci(&extended));
    eprintln!("  pseudoinverse Newton: {}", sci(&pinv));
    assert!(extended.iter().all(|&c| c <= 1e-9), "{extended:?}");
    // The pseudoinverse moves q along the fibre a little each cycle: its closure error grows.
    assert!(pinv[9] > 1e-4 && pinv[9] > 100.0 * extended[9], "{pinv:?}");
}

#[test]
fn extended_jacobian_ik_closes_a_pose_loop_of_the_iiwa7() {
    let ik = solver("iiwa7", "joint_centering");
    let q0 = [0.2, 0.6, -0.3, -1.1, 0.4, 0.9, 0.1];
    let pose0 = ik.forward(&q0).unwrap();
    // The tip's origin runs a 10 cm circle in the base's yz plane at fixed orientation.
    let pose = |s: f64| {
        let a = std::f64::consts::TAU * s;
        let mut p = pose0.clone();
        p[7] += 0.1 * a.cos() - 0.1;
        p[11] += 0.1 * a.sin();
        p
    };
    let extended = track(&ik, Method::Extended, &q0, 10, 100, pose);
    let pinv = track(&ik, Method::PinvNewton, &q0, 10, 100, pose);
    eprintln!("iiwa7 pose loop, closure after each of 10 cycles (rad):");
    eprintln!("  extended-Jacobian IK: {}", sci(&extended));
    eprintln!("  pseudoinverse Newton: {}", sci(&pinv));
    assert!(extended.iter().all(|&c| c <= 1e-9), "{extended:?}");
    assert!(pinv[9] > 100.0 * extended[9].max(1e-12), "{pinv:?}");
}
