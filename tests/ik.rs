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

/// A deterministic generator for test targets (not the solver's).
struct Lcg(u64);

impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A generated pose solver's `ik`.
type PoseIk<const N: usize> = fn(
    &[[f64; 4]; 4],
    &[f64; N],
    &IkOptions,
) -> Result<kinsym::ik::IkSolution<N>, kinsym::ik::IkError>;

/// The generated `ik` of one arm on `count` targets of TRAC-IK's protocol (configurations
/// uniform within the limits, target = their pose, seed = the midpoint of the limits): every
/// answer is checked by the interpreted forward kinematics of the same URDF (tapes of the
/// symbolic model, not the generated code) to be within tolerance and within the limits.
/// Returns (solved, extremal).
fn generated_ik_checked_independently<const N: usize>(
    urdf: &str,
    forward: fn(&[f64; N]) -> [[f64; 4]; 4],
    ik: PoseIk<N>,
    limits: [(f64, f64); N],
    count: usize,
) -> (usize, usize) {
    let interpreted = solver(urdf, "joint_centering");
    assert_eq!(interpreted.limits(), limits.to_vec(), "the generated limits are the URDF's");
    let seed = limits.map(|(lo, hi)| 0.5 * (lo + hi));
    // No time limit: the count must not depend on the machine's load (the benchmark applies
    // the 5 ms budget).
    let options = IkOptions { time_limit: f64::INFINITY, ..IkOptions::default() };
    let mut rng = Lcg(0x1234_5678);
    let (mut solved, mut extremal) = (0, 0);
    for _ in 0..count {
        let q_true = limits.map(|(lo, hi)| lo + (hi - lo) * rng.unit());
        let target = forward(&q_true);
        let independent: Vec<f64> = interpreted.forward(&q_true).unwrap();
        let flat: Vec<f64> = target.iter().flatten().copied().collect();
        assert!(max_diff(&independent, &flat) < 1e-12, "generated and interpreted f differ");
        let Ok(s) = ik(&target, &seed, &options) else { continue };
        solved += 1;
        extremal += usize::from(s.extremal);
        let check = interpreted.solve(
            Method::PinvNewton,
            &flat,
            &s.q,
            &IkOptions { max_iterations: 1, ..options },
        );
        // A pseudoinverse Newton started at the answer stops there at once when the answer is
        // within tolerance by the interpreted kinematics: iterations 0, q unchanged.
        let check = check.unwrap();
        assert_eq!(check.iterations, 0, "{s:?} is not within tolerance by the interpreted f");
        assert!(check.position_error <= 1e-5 && check.orientation_error <= 1e-5);
        assert!(s.q.iter().zip(&limits).all(|(v, (lo, hi))| lo <= v && v <= hi), "{s:?}");
        assert!(s.q.iter().all(|v| v.is_finite()));
        // Same query, same answer.
        let again = ik(&target, &seed, &options).unwrap();
        assert_eq!(again.q.map(f64::to_bits), s.q.map(f64::to_bits));
    }
    (solved, extremal)
}

#[test]
fn generated_ik_of_the_iiwa14_is_checked_by_the_interpreted_kinematics() {
    use generated::iiwa14_joint_centering as arm;
    let (solved, extremal) = generated_ik_checked_independently(
        "tests/data/iiwa14_r820.urdf",
        arm::forward,
        arm::ik,
        arm::LIMITS,
        300,
    );
    eprintln!("iiwa14: solved {solved} of 300, extremal {extremal}");
    assert!(solved >= 299, "solved {solved} of 300");
    assert!(extremal * 100 >= 95 * solved, "extremal {extremal} of {solved}");
}

#[test]
fn generated_ik_of_the_panda_is_checked_by_the_interpreted_kinematics() {
    use generated::panda_joint_centering as arm;
    let (solved, extremal) = generated_ik_checked_independently(
        "tests/data/panda.urdf",
        arm::forward,
        arm::ik,
        arm::LIMITS,
        300,
    );
    eprintln!("panda: solved {solved} of 300, extremal {extremal}");
    assert!(solved >= 299, "solved {solved} of 300");
    assert!(extremal * 100 >= 95 * solved, "extremal {extremal} of {solved}");
}

/// `DynamicIk` is the sized `Interpreted` solver behind a run-time shape: the same answer, bit
/// for bit, and `sized` gives it back as an `IkSolution` of the right length only.
#[test]
fn dynamic_ik_is_the_sized_interpreted_solver() {
    use kinsym::ik::{solve, Interpreted, PlanarPosition};
    let mut graph = Graph::new();
    let spec = ProblemSpec {
        robot: "planar3r".into(),
        objective: "sin_sq(2,3)".into(),
        ..Default::default()
    };
    let d = spec.derive(&mut graph).unwrap().derivation;
    let dynamic = DynamicIk::new(&graph, &d, &[]).unwrap();
    let sized: Interpreted<PlanarPosition, 3, 2> = Interpreted::new(&graph, &d, &[]).unwrap();
    let options = IkOptions { time_limit: f64::INFINITY, ..IkOptions::default() };
    let (target, seed) = ([1.2, 0.9], [0.0, 0.5, 0.5]);
    let a = dynamic.solve(Method::Extended, &target, &seed, &options).unwrap();
    let b = solve(&sized, &target, &seed, &options).unwrap();
    let a3 = a.sized::<3>().unwrap();
    assert_eq!(a3.q.map(f64::to_bits), b.q.map(f64::to_bits));
    assert_eq!(
        (a3.iterations, a3.extremal, a3.g.to_bits()),
        (b.iterations, b.extremal, b.g.to_bits())
    );
    assert!(a.sized::<4>().is_none());
}

/// The fused `forward_jacobian` kernel IK evaluates at every trial is `forward` and `jacobian`
/// (the same expressions in one program, so at most rounding apart), on the arms of the IK
/// benchmark and a planar one, at 200 random configurations each.
#[test]
fn the_fused_forward_jacobian_is_forward_and_jacobian() {
    fn check<const N: usize, const M: usize>(
        name: &str,
        fused: impl Fn(&[f64; N]) -> (Vec<f64>, [[f64; N]; M]),
        forward: impl Fn(&[f64; N]) -> Vec<f64>,
        jacobian: fn(&[f64; N]) -> [[f64; N]; M],
    ) {
        let mut rng = crate::rng::Rng(0x1f0e_2026);
        for _ in 0..200 {
            let q: [f64; N] = std::array::from_fn(|_| rng.range(-3.0, 3.0));
            let (f, j) = fused(&q);
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * b.abs().max(1.0);
            assert!(f.iter().zip(&forward(&q)).all(|(a, b)| close(*a, *b)), "{name} f at {q:?}");
            for (r, s) in j.iter().zip(&jacobian(&q)) {
                assert!(r.iter().zip(s).all(|(a, b)| close(*a, *b)), "{name} J at {q:?}");
            }
        }
    }
    let flat = |m: [[f64; 4]; 4]| m.iter().flatten().copied().collect::<Vec<f64>>();
    use generated::planar3r_sin_sq as planar;
    use generated::{iiwa14_manipulability2 as iiwa, panda_joint_centering as panda};
    let pose = |(f, j)| (flat(f), j);
    check(
        "iiwa14",
        |q| pose(iiwa::forward_jacobian(q)),
        |q| flat(iiwa::forward(q)),
        iiwa::jacobian,
    );
    check(
        "panda",
        |q| pose(panda::forward_jacobian(q)),
        |q| flat(panda::forward(q)),
        panda::jacobian,
    );
    let planar_fused = |q: &[f64; 3]| {
        let (f, j) = planar::forward_jacobian(q);
        (f.to_vec(), j)
    };
    check("planar3r", planar_fused, |q| planar::forward(q).to_vec(), planar::jacobian);
}
