//! Tests of the IK algorithm: on a planar 3R written out by hand here (independent of kinsym's
//! derivation), and, in the symbolic build, on interpreted derivations checked against the
//! hand kernels and an independent DH forward kinematics.

use std::f64::consts::PI;

use super::*;

/// The paper's planar 3R (unit links), g = sin²q2 + sin²q3, written out by hand; limits ±π.
pub(super) struct HandPlanar3r;

impl HandPlanar3r {
    fn angles(q: &[f64; 3]) -> [f64; 3] {
        [q[0], q[0] + q[1], q[0] + q[1] + q[2]]
    }

    fn grad_g(q: &[f64; 3]) -> [f64; 3] {
        [0.0, (2.0 * q[1]).sin(), (2.0 * q[2]).sin()]
    }

    /// G = ∇g · n_J with n_J = J row 1 × J row 2.
    fn g_constraint(q: &[f64; 3]) -> f64 {
        let j = Self.jacobian(q);
        let n = [
            j[0][1] * j[1][2] - j[0][2] * j[1][1],
            j[0][2] * j[1][0] - j[0][0] * j[1][2],
            j[0][0] * j[1][1] - j[0][1] * j[1][0],
        ];
        let grad = Self::grad_g(q);
        grad.iter().zip(&n).map(|(a, b)| a * b).sum()
    }
}

impl Kernels<3, 2> for HandPlanar3r {
    type Task = PlanarPosition;

    fn forward(&self, q: &[f64; 3]) -> [f64; 2] {
        let t = Self::angles(q);
        [t.iter().map(|a| a.cos()).sum(), t.iter().map(|a| a.sin()).sum()]
    }

    fn jacobian(&self, q: &[f64; 3]) -> [[f64; 3]; 2] {
        let t = Self::angles(q);
        let mut j = [[0.0; 3]; 2];
        for col in 0..3 {
            j[0][col] = -t[col..].iter().map(|a| a.sin()).sum::<f64>();
            j[1][col] = t[col..].iter().map(|a| a.cos()).sum::<f64>();
        }
        j
    }

    fn constraint(&self, q: &[f64; 3], out: &mut [f64]) {
        out[0] = Self::g_constraint(q);
    }

    fn extended_jacobian(&self, q: &[f64; 3]) -> [[f64; 3]; 3] {
        let j = self.jacobian(q);
        // ∂G/∂q by central differences (h = 1e-6: truncation and rounding both near 1e-11,
        // which slows Newton's last step at most; G itself is exact).
        let h = 1e-6;
        let mut dg = [0.0; 3];
        for (i, d) in dg.iter_mut().enumerate() {
            let (mut a, mut b) = (*q, *q);
            a[i] += h;
            b[i] -= h;
            *d = (Self::g_constraint(&a) - Self::g_constraint(&b)) / (2.0 * h);
        }
        [j[0], j[1], dg]
    }

    fn objective(&self, q: &[f64; 3]) -> f64 {
        q[1].sin().powi(2) + q[2].sin().powi(2)
    }

    fn limits(&self) -> [(f64, f64); 3] {
        [(-PI, PI); 3]
    }
}

pub(super) fn lcg(state: &mut u64) -> f64 {
    *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

/// Random configurations within ±`range` of zero.
fn configurations(count: usize, range: f64, mut state: u64) -> Vec<[f64; 3]> {
    (0..count).map(|_| [(); 3].map(|_| range * (2.0 * lcg(&mut state) - 1.0))).collect()
}

#[test]
fn reaches_random_targets_and_lands_on_g_zero() {
    let options = IkOptions { time_limit: f64::INFINITY, ..IkOptions::default() };
    let mut extremal = 0;
    let targets = configurations(200, 3.0, 7);
    for q_true in &targets {
        let target = HandPlanar3r.forward(q_true);
        let s = solve(&HandPlanar3r, &target, &[0.0, 0.5, 0.5], &options).unwrap();
        let reached = HandPlanar3r.forward(&s.q);
        let err = (reached[0] - target[0]).abs().max((reached[1] - target[1]).abs());
        assert!(err <= 1e-5, "{q_true:?} → {s:?}: error {err}");
        assert!((err - s.position_error).abs() < 1e-15, "{err} vs {}", s.position_error);
        assert!(s.within_limits && s.q.iter().all(|v| v.abs() <= PI));
        if s.extremal {
            extremal += 1;
            // G at the answer, relative to its gradient: Newton converged on G = 0.
            let dg = HandPlanar3r.extended_jacobian(&s.q)[2];
            let scale = dg.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!(HandPlanar3r::g_constraint(&s.q).abs() <= 1e-9 * scale.max(1.0), "{s:?}");
            assert!(err <= 1e-12, "Newton on J_e ends at the root: error {err}");
        }
    }
    assert!(extremal >= 190, "only {extremal} of 200 answers extremal");
}

/// [`HandPlanar3r`] with limits of a test's choosing, counting its J_e evaluations and recording
/// where J is evaluated: what the tests of the algorithm's steps observe.
pub(super) struct Watched {
    limits: [(f64, f64); 3],
    /// Every q at which J (alone or with f) was evaluated, in order.
    pub(super) jacobian_at: std::cell::RefCell<Vec<[f64; 3]>>,
    /// How many times J_e was evaluated.
    pub(super) extended: std::cell::Cell<u32>,
}

impl Watched {
    pub(super) fn new(limits: [(f64, f64); 3]) -> Watched {
        Watched { limits, jacobian_at: Default::default(), extended: Default::default() }
    }

    /// Joint 1 limited to [0, π/2], joints 2 and 3 to [−π, π].
    pub(super) fn limited() -> Watched {
        Watched::new([(0.0, PI / 2.0), (-PI, PI), (-PI, PI)])
    }
}

impl Kernels<3, 2> for Watched {
    type Task = PlanarPosition;
    fn forward(&self, q: &[f64; 3]) -> [f64; 2] {
        HandPlanar3r.forward(q)
    }
    fn jacobian(&self, q: &[f64; 3]) -> [[f64; 3]; 2] {
        self.jacobian_at.borrow_mut().push(*q);
        HandPlanar3r.jacobian(q)
    }
    fn constraint(&self, q: &[f64; 3], out: &mut [f64]) {
        HandPlanar3r.constraint(q, out)
    }
    fn extended_jacobian(&self, q: &[f64; 3]) -> [[f64; 3]; 3] {
        self.extended.set(self.extended.get() + 1);
        HandPlanar3r.extended_jacobian(q)
    }
    fn objective(&self, q: &[f64; 3]) -> f64 {
        HandPlanar3r.objective(q)
    }
    fn limits(&self) -> [(f64, f64); 3] {
        self.limits
    }
}

#[test]
fn a_joint_held_at_its_bound_leaves_the_others_to_reach_the_target() {
    // Joint 1 starts at its lower bound and every target lies clockwise of the seed, so the
    // unconstrained step turns joint 1 below 0; clamping alone cuts that step short each time
    // and the run stalls into a restart, while holding joint 1 lets joints 2 and 3 reach the
    // target (reachable with q1 = 0: it is the tip of [0, q2, q3]) in one run.
    let options = IkOptions { time_limit: f64::INFINITY, extremal: false, ..IkOptions::default() };
    let mut state = 5;
    for _ in 0..50 {
        let q_true = [0.0, -0.4 - 0.8 * lcg(&mut state), -0.8 * lcg(&mut state)];
        let limited = Watched::limited();
        let target = limited.forward(&q_true);
        let s = solve(&limited, &target, &[0.0, 0.6, 0.6], &options).unwrap();
        assert_eq!(s.restarts, 0, "{q_true:?} → {s:?}");
        assert!(s.position_error <= 1e-5 && s.within_limits, "{s:?}");
    }
}

#[test]
fn the_same_query_gives_the_same_answer() {
    let options = IkOptions { time_limit: f64::INFINITY, ..IkOptions::default() };
    for q_true in configurations(20, 3.0, 11) {
        let target = HandPlanar3r.forward(&q_true);
        let a = solve(&HandPlanar3r, &target, &[2.5, -2.0, 1.0], &options).unwrap();
        let b = solve(&HandPlanar3r, &target, &[2.5, -2.0, 1.0], &options).unwrap();
        assert_eq!(a.q.map(f64::to_bits), b.q.map(f64::to_bits));
        assert_eq!((a.iterations, a.restarts), (b.iterations, b.restarts));
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let o = IkOptions::default();
    let seed = [0.0, 0.5, 0.5];
    let nan = solve(&HandPlanar3r, &[f64::NAN, 1.0], &seed, &o);
    assert_eq!(nan, Err(IkError::NonFinite("the target")));
    let nan_seed = solve(&HandPlanar3r, &[1.0, 1.0], &[0.0, f64::INFINITY, 0.0], &o);
    assert_eq!(nan_seed, Err(IkError::NonFinite("the seed")));
    let outside = solve(&HandPlanar3r, &[1.0, 1.0], &[0.0, 4.0, 0.0], &o);
    assert!(matches!(outside, Err(IkError::SeedOutsideLimits { joint: 2, .. })), "{outside:?}");
    let bad = IkOptions { tolerance: -1.0, ..o };
    let bad = solve(&HandPlanar3r, &[1.0, 1.0], &seed, &bad);
    assert!(matches!(bad, Err(IkError::InvalidOption { name: "tolerance", .. })), "{bad:?}");
}

#[test]
fn an_unreachable_target_is_reported_with_the_best_residual() {
    // The arm reaches radius 3; a target at radius 4 is 1 m out of reach at best.
    let o = IkOptions { time_limit: f64::INFINITY, max_iterations: 2_000, ..IkOptions::default() };
    let err = solve(&HandPlanar3r, &[4.0, 0.0], &[0.0, 0.5, 0.5], &o).unwrap_err();
    match err {
        IkError::Unreachable { position_error, restarts, .. } => {
            assert!((position_error - 1.0).abs() < 1e-6, "{err}");
            assert!(restarts > 0);
        }
        other => panic!("expected Unreachable, got {other}"),
    }
}

#[test]
fn the_pseudoinverse_baseline_reaches_easy_targets_without_extremising() {
    let o = IkOptions { time_limit: f64::INFINITY, max_iterations: 100, ..IkOptions::default() };
    let target = HandPlanar3r.forward(&[0.3, 0.9, 0.6]);
    let s = pinv_newton(&HandPlanar3r, &target, &[0.2, 1.0, 0.5], &o).unwrap();
    let reached = HandPlanar3r.forward(&s.q);
    assert!((reached[0] - target[0]).abs().max((reached[1] - target[1]).abs()) <= 1e-5);
    assert!(!s.extremal && s.restarts == 0);
}

#[test]
fn pose_errors_are_measured_in_the_target_frame() {
    // A target rotated 90° about z and a current pose 1e-3 m off along the target's x axis
    // (the base's y axis) and turned 2e-3 rad about the target's x axis.
    let rz = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
    let target =
        [[0.0, -1.0, 0.0, 1.0], [1.0, 0.0, 0.0, 2.0], [0.0, 0.0, 1.0, 3.0], [0.0, 0.0, 0.0, 1.0]];
    let (s, c) = 2e-3f64.sin_cos();
    // R = R_target · Rx(2e-3).
    let rx = [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]];
    let mut current = target;
    for i in 0..3 {
        for j in 0..3 {
            current[i][j] = (0..3).map(|k| rz[i][k] * rx[k][j]).sum();
        }
    }
    current[1][3] += 1e-3;
    let (position, orientation) = Pose::error_norms(&current, &target);
    assert!((position - 1e-3).abs() < 1e-15, "{position}");
    assert!((orientation - 2e-3).abs() < 1e-16, "{orientation}");
    // In the base frame the same error is along y and about y.
    let e = Pose::error(&current, &target);
    assert!((e[1] + 1e-3).abs() < 1e-15 && e[0].abs() < 1e-15, "{e:?}");
    assert!((e[4] + 2e-3).abs() < 1e-12 && e[3].abs() < 1e-12, "{e:?}");
}

/// `Pose::distance_sq` is ‖Δp‖² + 2(1 − cos θ) for a pose turned by θ about an axis (built by
/// Rodrigues' formula here) and moved by Δp, and agrees with ‖error‖² to second order.
#[test]
fn the_pose_distance_is_the_offset_and_the_angle() {
    let axis = [2.0f64 / 7.0, 3.0 / 7.0, 6.0 / 7.0];
    let target =
        [[0.0, -1.0, 0.0, 0.3], [1.0, 0.0, 0.0, -0.2], [0.0, 0.0, 1.0, 0.5], [0.0, 0.0, 0.0, 1.0]];
    for (theta, offset) in [(1e-3, 2e-3), (0.7, 0.1), (PI, 0.0), (2.5, 1.5)] {
        let (s, c) = f64::sin_cos(theta);
        let k = [[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]];
        // R = I + sin θ K + (1 − cos θ) K², the turn about `axis`; current = target · R.
        let r: [[f64; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let k2: f64 = (0..3).map(|l| k[i][l] * k[l][j]).sum();
                f64::from(u8::from(i == j)) + s * k[i][j] + (1.0 - c) * k2
            })
        });
        let mut current = target;
        for i in 0..3 {
            for j in 0..3 {
                current[i][j] = (0..3).map(|l| target[i][l] * r[l][j]).sum();
            }
        }
        current[2][3] += offset;
        let d = Pose::distance_sq(&current, &target);
        let expected = offset * offset + 2.0 * (1.0 - c);
        assert!((d - expected).abs() < 1e-14, "θ = {theta}: {d} against {expected}");
        if theta < 1e-2 {
            let e: f64 = Pose::error(&current, &target).iter().map(|v| v * v).sum();
            assert!((d / e - 1.0).abs() < 1e-6, "θ = {theta}: {d} against ‖e‖² = {e}");
        }
    }
}

#[test]
fn non_rigid_targets_are_refused() {
    let mut m =
        [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];
    assert!(Pose::check(&m).is_ok());
    m[0][1] = 1e-6;
    assert!(matches!(Pose::check(&m), Err(IkError::NotRigid { .. })));
    m[0][1] = 0.0;
    m[2][2] = -1.0; // a reflection: orthonormal, det −1
    assert!(matches!(
        Pose::check(&m),
        Err(IkError::NotRigid { what: "the determinant of the rotation", .. })
    ));
    m[2][2] = 1.0;
    m[3][0] = 0.5;
    assert!(matches!(
        Pose::check(&m),
        Err(IkError::NotRigid { what: "the last row (0, 0, 0, 1)", .. })
    ));
}

#[cfg(feature = "symbolic")]
mod interpreted {
    use super::*;
    use crate::expr::Graph;
    use crate::problem::{Loaded, ProblemSpec};

    fn load(robot: &str, objective: &str) -> (Graph, Loaded) {
        let mut graph = Graph::new();
        let spec =
            ProblemSpec { robot: robot.into(), objective: objective.into(), ..Default::default() };
        let loaded = spec.derive(&mut graph).unwrap();
        (graph, loaded)
    }

    #[test]
    fn the_interpreted_planar3r_agrees_with_the_hand_kernels() {
        let (graph, loaded) = load("planar3r", "sin_sq(2,3)");
        let k: Interpreted<PlanarPosition, 3, 2> =
            Interpreted::new(&graph, &loaded.derivation, &[]).unwrap();
        for q in configurations(20, 3.0, 5) {
            let (a, b) = (k.forward(&q), HandPlanar3r.forward(&q));
            assert!((a[0] - b[0]).abs() < 1e-13 && (a[1] - b[1]).abs() < 1e-13);
            let (ja, jb) = (k.jacobian(&q), HandPlanar3r.jacobian(&q));
            for (ra, rb) in ja.iter().zip(&jb) {
                for (x, y) in ra.iter().zip(rb) {
                    assert!((x - y).abs() < 1e-13, "{ja:?} vs {jb:?}");
                }
            }
            let mut g = [0.0];
            k.constraint(&q, &mut g);
            // kinsym's G may be a positive multiple of ∇g·n_J's sign convention: compare the
            // hand G exactly (same definition, Prop. 4.1 not halved).
            assert!((g[0] - HandPlanar3r::g_constraint(&q)).abs() < 1e-12, "{g:?}");
        }
        let target = HandPlanar3r.forward(&[0.4, 1.1, -0.7]);
        let o = IkOptions { time_limit: f64::INFINITY, ..IkOptions::default() };
        let a = solve(&k, &target, &[0.0, 0.5, 0.5], &o).unwrap();
        let reached = HandPlanar3r.forward(&a.q);
        assert!((reached[0] - target[0]).abs().max((reached[1] - target[1]).abs()) < 1e-10);
        assert!(a.extremal);
    }

    /// Standard DH forward kinematics of the iiwa7 preset's table, written out here.
    fn iiwa_dh(q: &[f64; 7]) -> [[f64; 4]; 4] {
        let d = [0.36, 0.0, 0.42, 0.0, 0.40, 0.0, 0.126];
        let alpha = [-PI / 2.0, PI / 2.0, PI / 2.0, -PI / 2.0, -PI / 2.0, PI / 2.0, 0.0];
        let mut t = nalgebra::Matrix4::<f64>::identity();
        for i in 0..7 {
            let (st, ct) = q[i].sin_cos();
            let (sa, ca) = alpha[i].sin_cos();
            #[rustfmt::skip]
            let a = nalgebra::Matrix4::new(
                ct, -st * ca, st * sa, 0.0,
                st, ct * ca, -ct * sa, 0.0,
                0.0, sa, ca, d[i],
                0.0, 0.0, 0.0, 1.0,
            );
            t *= a;
        }
        let mut out = [[0.0; 4]; 4];
        for (i, row) in out.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = t[(i, j)];
            }
        }
        out
    }

    #[test]
    fn iiwa7_pose_ik_checked_by_an_independent_forward_kinematics() {
        let (graph, loaded) = load("iiwa7", "joint_centering");
        let k: Interpreted<Pose, 7, 6> = Interpreted::new(&graph, &loaded.derivation, &[]).unwrap();
        let limits = k.limits();
        let mid = limits.map(|(lo, hi)| 0.5 * (lo + hi));
        let o = IkOptions { time_limit: f64::INFINITY, ..IkOptions::default() };
        let mut state = 3u64;
        let (mut solved, mut extremal) = (0, 0);
        for _ in 0..30 {
            let q_true = limits.map(|(lo, hi)| lo + (hi - lo) * lcg(&mut state));
            let target = iiwa_dh(&q_true);
            let Ok(s) = solve(&k, &target, &mid, &o) else { continue };
            solved += 1;
            extremal += usize::from(s.extremal);
            let (p, r) = Pose::error_norms(&iiwa_dh(&s.q), &target);
            assert!(p <= 1e-5 && r <= 1e-5, "{s:?}: {p} m, {r} rad by the DH check");
            assert!(s.q.iter().zip(&limits).all(|(v, (lo, hi))| lo <= v && v <= hi));
        }
        eprintln!("iiwa7 interpreted: solved {solved} of 30, extremal {extremal}");
        assert!(solved >= 29, "solved {solved} of 30");
        assert!(extremal >= 25, "extremal {extremal} of {solved}");
    }
}

/// [`HandPlanar3r`] whose J_e takes `delay` to evaluate, counting its evaluations: a phase 2
/// that outlasts the time budget.
struct SlowExtended {
    delay: std::time::Duration,
    extended: std::cell::Cell<u32>,
}

impl Kernels<3, 2> for SlowExtended {
    type Task = PlanarPosition;
    fn forward(&self, q: &[f64; 3]) -> [f64; 2] {
        HandPlanar3r.forward(q)
    }
    fn jacobian(&self, q: &[f64; 3]) -> [[f64; 3]; 2] {
        HandPlanar3r.jacobian(q)
    }
    fn constraint(&self, q: &[f64; 3], out: &mut [f64]) {
        HandPlanar3r.constraint(q, out)
    }
    fn extended_jacobian(&self, q: &[f64; 3]) -> [[f64; 3]; 3] {
        self.extended.set(self.extended.get() + 1);
        std::thread::sleep(self.delay);
        HandPlanar3r.extended_jacobian(q)
    }
    fn objective(&self, q: &[f64; 3]) -> f64 {
        HandPlanar3r.objective(q)
    }
    fn limits(&self) -> [(f64, f64); 3] {
        HandPlanar3r.limits()
    }
}

/// The time budget, read once in a few iterations, still ends a query: spent before phase 1
/// reaches the target it is the `Exhausted` error of the time budget; spent in phase 2 (each
/// J_e takes twice the budget) the first phase-1 answer comes back, not extremal, after at
/// most a clock stride of J_e evaluations.
#[test]
fn a_spent_time_budget_ends_the_query() {
    let target = HandPlanar3r.forward(&[0.3, -1.1, 0.7]);
    let seed = [2.0, 1.0, -1.0];
    let at_once = IkOptions { time_limit: 1e-12, ..IkOptions::default() };
    match solve(&HandPlanar3r, &target, &seed, &at_once) {
        Err(IkError::Exhausted { budget: Budget::Time, position_error, .. }) => {
            assert!(position_error.is_finite() && position_error > 1e-5, "{position_error}")
        }
        other => panic!("{other:?}"),
    }
    let slow = SlowExtended {
        delay: std::time::Duration::from_millis(100),
        extended: std::cell::Cell::new(0),
    };
    let options = IkOptions { time_limit: 0.05, ..IkOptions::default() };
    let s = solve(&slow, &target, &seed, &options).unwrap();
    assert!(!s.extremal && s.position_error <= 1e-5 && s.within_limits, "{s:?}");
    // J_e at the phase-1 answer, in at most CLOCK_EVERY phase-2 iterations, and for det J_e.
    assert!(slow.extended.get() <= 6, "{} evaluations of J_e", slow.extended.get());
}
