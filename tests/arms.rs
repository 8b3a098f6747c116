//! The two 7-joint arms of the position-level IK benchmark, as URDF files written from the
//! manufacturers' data (tests/data/iiwa14_r820.urdf, tests/data/panda.urdf): what kinsym's URDF
//! loader reads from them, checked against a second description of each arm. The KUKA LBR iiwa
//! 14 R820 against the `iiwa7` preset (the same robot in standard DH), up to constant base and
//! tip transforms that are computed from the two chains' joint axes, not assumed; the Franka
//! Emika Panda against Craig's modified DH product of Franka's published table, written out
//! here with nalgebra. Forward kinematics is kinsym's symbolic pose, evaluated on a tape.

use kinsym::expr::Graph;
use kinsym::kinematics::{Chain, JointKind, Task};
use kinsym::tape::{Bindings, Tape};
use nalgebra::{Matrix3, Matrix4, Vector3};
use std::f64::consts::FRAC_PI_2;

const IIWA14: &str = include_str!("data/iiwa14_r820.urdf");
const PANDA: &str = include_str!("data/panda.urdf");

/// A chain's forward kinematics, evaluated numerically.
struct Fk {
    graph: Graph,
    joints: Vec<kinsym::SymbolId>,
    tape: Tape,
    limits: Vec<Option<(f64, f64)>>,
}

impl Fk {
    fn new(mut graph: Graph, chain: &Chain) -> Fk {
        let model = chain.model(&mut graph, Task::Pose).unwrap();
        let mut roots = model.position.to_vec();
        roots.extend(model.rotation.iter().flatten());
        let tape = Tape::new(&graph, &roots);
        Fk { joints: model.joints.clone(), limits: model.limits.clone(), tape, graph }
    }

    fn urdf(text: &str, base: &str, tip: &str) -> Fk {
        let mut g = Graph::new();
        let chain = Chain::from_urdf_str(&mut g, text, Some(base), Some(tip)).unwrap();
        Fk::new(g, &chain)
    }

    /// The tip pose in the base frame at `q`, as a homogeneous matrix.
    fn at(&self, q: &[f64]) -> Matrix4<f64> {
        assert_eq!(q.len(), self.joints.len());
        let mut b = Bindings::new(&self.graph);
        for (&sym, &v) in self.joints.iter().zip(q) {
            b.set(sym, v);
        }
        let v = self.tape.eval(&b);
        let mut t = Matrix4::identity();
        for i in 0..3 {
            t[(i, 3)] = v[i];
            for j in 0..3 {
                t[(i, j)] = v[3 + 3 * i + j];
            }
        }
        t
    }

    /// The finite limits of every joint (each must have them).
    fn limits(&self) -> Vec<(f64, f64)> {
        self.limits.iter().map(|l| l.expect("a joint without limits")).collect()
    }
}

/// xorshift64*, seeded: reproducible configurations without a dependency.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A configuration uniform within the limits (the benchmark protocol's sampling).
    fn within(&mut self, limits: &[(f64, f64)]) -> Vec<f64> {
        limits.iter().map(|&(lo, hi)| lo + (hi - lo) * self.unit()).collect()
    }
}

fn max_abs_diff(a: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
    (a - b).abs().max()
}

fn rigid(r: Matrix3<f64>, p: Vector3<f64>) -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    t.fixed_view_mut::<3, 1>(0, 3).copy_from(&p);
    t
}

fn inverse(t: &Matrix4<f64>) -> Matrix4<f64> {
    let r = t.fixed_view::<3, 3>(0, 0).transpose();
    let p = t.fixed_view::<3, 1>(0, 3).into_owned();
    rigid(r, -(r * p))
}

/// The axis of a rigid motion that is a rotation by +1 rad about a line: its unit direction
/// (from the skew part of R, 2·sin(1)·[ω]×) and its point nearest the origin (the solution of
/// (I − R)·p = t with ω·p = 0).
fn rotation_axis(m: &Matrix4<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let r = m.fixed_view::<3, 3>(0, 0).into_owned();
    let t = m.fixed_view::<3, 1>(0, 3).into_owned();
    let w = r - r.transpose();
    let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]).normalize();
    let a = Matrix3::identity() - r + omega * omega.transpose();
    (omega, a.lu().solve(&t).unwrap())
}

/// A frame attached to a chain's first two joint axes in its zero configuration: x along axis 1,
/// y along the part of axis 2 normal to it, origin midway between the axes' nearest points (the
/// point where they cross, for the iiwa's shoulder). Any base frame that moves the same way
/// under joints 1 and 2 is this frame, moved by one constant transform.
fn shoulder_frame(fk: &Fk) -> Matrix4<f64> {
    let zero = vec![0.0; fk.joints.len()];
    let inverse_at_zero = inverse(&fk.at(&zero));
    let axis = |k: usize| {
        let mut q = zero.clone();
        q[k] = 1.0;
        // The motion of joint k alone, in base coordinates.
        rotation_axis(&(fk.at(&q) * inverse_at_zero))
    };
    let ((w1, p1), (w2, p2)) = (axis(0), axis(1));
    let e2 = (w2 - w1 * w1.dot(&w2)).normalize();
    let e3 = w1.cross(&e2);
    // Nearest points of the lines p1 + s·w1 and p2 + t·w2.
    let (b, d, e) = (w1.dot(&w2), w1.dot(&(p1 - p2)), w2.dot(&(p1 - p2)));
    let (s, t) = ((b * e - d) / (1.0 - b * b), (e - b * d) / (1.0 - b * b));
    let centre = (p1 + w1 * s + p2 + w2 * t) / 2.0;
    rigid(Matrix3::from_columns(&[w1, e2, e3]), centre)
}

/// Constant B and E with T_a(q) = B · T_b(q) · E for all q, if they exist: B moves b's shoulder
/// frame onto a's; then E follows from q = 0. The caller checks them at other configurations.
fn base_and_tip(a: &Fk, b: &Fk) -> (Matrix4<f64>, Matrix4<f64>) {
    let base = shoulder_frame(a) * inverse(&shoulder_frame(b));
    let zero = vec![0.0; a.joints.len()];
    let tip = inverse(&b.at(&zero)) * inverse(&base) * a.at(&zero);
    (base, tip)
}

#[test]
fn iiwa14_urdf_is_the_iiwa7_preset() {
    let urdf = Fk::urdf(IIWA14, "iiwa_link_0", "iiwa_link_ee");
    let mut g = Graph::new();
    let (preset, _) = Chain::preset(&mut g, "iiwa7").unwrap();
    let dh = Fk::new(g, &preset);
    let (base, tip) = base_and_tip(&urdf, &dh);
    let worst = worst_fit(&urdf, &dh, &base, &tip);
    assert!(worst <= 1e-12, "|T_urdf − B·T_dh·E| up to {worst}");
    let limits = urdf.limits();
    // The URDF's base frame and flange frame are DH frames 0 and 7 (the frames of its header
    // comment), which the fit finds: B and E are the identity.
    let identity = Matrix4::identity();
    assert!(max_abs_diff(&base, &identity) <= 1e-12, "B = {base}");
    assert!(max_abs_diff(&tip, &identity) <= 1e-12, "E = {tip}");
    // The same limits, to within an ulp or two: the preset's are `170*pi/180` and the like as
    // kinsym evaluates them, the URDF's those angles rounded to the nearest double.
    for (i, ((lo, hi), (dlo, dhi))) in limits.iter().zip(dh.limits()).enumerate() {
        assert!((lo - dlo).abs() <= 1e-15 && (hi - dhi).abs() <= 1e-15, "joint {}", i + 1);
    }
    let degrees: Vec<f64> = limits.iter().map(|l| l.1.to_degrees()).collect();
    for (i, (&d, e)) in
        degrees.iter().zip([170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0]).enumerate()
    {
        assert!((d - e).abs() < 1e-12 && limits[i].0 == -limits[i].1, "{degrees:?}");
    }
}

/// The largest entry of T_a(q) − B · T_b(q) · E over 50 configurations within a's limits.
fn worst_fit(a: &Fk, b: &Fk, base: &Matrix4<f64>, tip: &Matrix4<f64>) -> f64 {
    let mut rng = Rng(0x1f05_2024_0000_0017);
    let limits = a.limits();
    (0..50)
        .map(|_| rng.within(&limits))
        .map(|q| max_abs_diff(&a.at(&q), &(base * b.at(&q) * tip)))
        .fold(0.0, f64::max)
}

/// A URDF origin (xyz, then fixed-axis roll, pitch, yaw) as a matrix, by nalgebra.
fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> Matrix4<f64> {
    let r = nalgebra::Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    rigid(*r.matrix(), Vector3::from(xyz))
}

/// The fit of B and E is neither a disguised identity nor vacuous: with the arm mounted on a
/// tilted, offset base and a tool beyond the flange, it finds those two transforms; with one
/// joint's direction reversed, no constant base and tip transforms reconcile the two chains.
#[test]
fn the_iiwa_fit_finds_a_mount_and_a_tool_and_rejects_a_reversed_axis() {
    let mut g = Graph::new();
    let (preset, _) = Chain::preset(&mut g, "iiwa7").unwrap();
    let dh = Fk::new(g, &preset);
    let (mount, tool) =
        (([0.1, -0.2, 0.5], [0.3, -0.4, 1.1]), ([0.0, 0.05, 0.1], [0.2, 0.0, -0.5]));
    let text = |(xyz, rpy): ([f64; 3], [f64; 3])| {
        format!(
            "<origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>",
            xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2]
        )
    };
    let mounted = IIWA14.replace(
        "</robot>",
        &format!(
            "<link name=\"world\"/><link name=\"tool\"/>\
             <joint name=\"mount\" type=\"fixed\"><parent link=\"world\"/>\
             <child link=\"iiwa_link_0\"/>{}</joint>\
             <joint name=\"tool\" type=\"fixed\"><parent link=\"iiwa_link_ee\"/>\
             <child link=\"tool\"/>{}</joint></robot>",
            text(mount),
            text(tool)
        ),
    );
    let urdf = Fk::urdf(&mounted, "world", "tool");
    let (base, tip) = base_and_tip(&urdf, &dh);
    assert!(worst_fit(&urdf, &dh, &base, &tip) <= 1e-12);
    let (b, e) = (origin(mount.0, mount.1), origin(tool.0, tool.1));
    assert!(max_abs_diff(&base, &b) <= 1e-12, "B = {base}, the mount {b}");
    assert!(max_abs_diff(&tip, &e) <= 1e-12, "E = {tip}, the tool {e}");

    let reversed = IIWA14.replacen("<axis xyz=\"0 -1 0\"/>", "<axis xyz=\"0 1 0\"/>", 1);
    assert_ne!(reversed, IIWA14);
    let urdf = Fk::urdf(&reversed, "iiwa_link_0", "iiwa_link_ee");
    let (base, tip) = base_and_tip(&urdf, &dh);
    let worst = worst_fit(&urdf, &dh, &base, &tip);
    assert!(worst > 0.1, "{worst}");
}

/// Craig's modified DH link transform: Rx(α) · Tx(a) · Rz(θ) · Tz(d).
fn craig(alpha: f64, a: f64, d: f64, theta: f64) -> Matrix4<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (st, ct) = theta.sin_cos();
    let rx = Matrix4::new(
        1.0, 0.0, 0.0, 0.0, //
        0.0, ca, -sa, 0.0, //
        0.0, sa, ca, 0.0, //
        0.0, 0.0, 0.0, 1.0,
    );
    let rz = Matrix4::new(
        ct, -st, 0.0, 0.0, //
        st, ct, 0.0, 0.0, //
        0.0, 0.0, 1.0, 0.0, //
        0.0, 0.0, 0.0, 1.0,
    );
    let translation = |x: f64, z: f64| rigid(Matrix3::identity(), Vector3::new(x, 0.0, z));
    rx * translation(a, 0.0) * rz * translation(0.0, d)
}

/// Franka's published table (a_{i−1}, d_i, α_{i−1}) for joints 1–7 and the flange
/// (docs "Robot and interface specifications").
const PANDA_DH: [(f64, f64, f64); 8] = [
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -FRAC_PI_2),
    (0.0, 0.316, FRAC_PI_2),
    (0.0825, 0.0, FRAC_PI_2),
    (-0.0825, 0.384, -FRAC_PI_2),
    (0.0, 0.0, FRAC_PI_2),
    (0.088, 0.0, FRAC_PI_2),
    (0.0, 0.107, 0.0),
];

/// Franka's published joint limits (q_min, q_max).
const PANDA_LIMITS: [(f64, f64); 7] = [
    (-2.8973, 2.8973),
    (-1.7628, 1.7628),
    (-2.8973, 2.8973),
    (-3.0718, -0.0698),
    (-2.8973, 2.8973),
    (-0.0175, 3.7525),
    (-2.8973, 2.8973),
];

fn panda_dh(q: &[f64]) -> Matrix4<f64> {
    let angles = q.iter().copied().chain([0.0]);
    PANDA_DH
        .iter()
        .zip(angles)
        .fold(Matrix4::identity(), |t, (&(a, d, alpha), theta)| t * craig(alpha, a, d, theta))
}

#[test]
fn panda_urdf_is_frankas_modified_dh_table() {
    let urdf = Fk::urdf(PANDA, "panda_link0", "panda_link8");
    assert_eq!(urdf.limits(), PANDA_LIMITS);
    let mut rng = Rng(0x1f05_2024_0000_0016);
    for _ in 0..50 {
        let q = rng.within(&PANDA_LIMITS);
        let (a, b) = (urdf.at(&q), panda_dh(&q));
        assert!(max_abs_diff(&a, &b) <= 1e-12, "at {q:?}: URDF {a} vs DH {b}");
    }
    // Two configurations by hand, from the table's lengths: at q = 0 the arm stands up with
    // the elbow offsets a4 and a5 cancelling and the flange pointing down, at
    // x = a7, z = d1 + d3 + d5 − d_flange; in the "ready"-like pose q4 = −π/2, q6 = π/2 the
    // forearm is horizontal: x = a4 + d5 + a7, z = d1 + d3 − a5 − d_flange.
    for (q, x, z) in [
        ([0.0; 7], 0.088, 0.333 + 0.316 + 0.384 - 0.107),
        (
            [0.0, 0.0, 0.0, -FRAC_PI_2, 0.0, FRAC_PI_2, std::f64::consts::FRAC_PI_4],
            0.0825 + 0.384 + 0.088,
            0.333 + 0.316 + 0.0825 - 0.107,
        ),
    ] {
        let t = urdf.at(&q);
        let expected = Vector3::new(x, 0.0, z);
        assert!((t.fixed_view::<3, 1>(0, 3) - expected).abs().max() <= 1e-12, "{t}");
        assert!((t[(2, 2)] + 1.0).abs() <= 1e-12, "the flange's z points down: {t}");
    }
}

/// What the benchmark relies on: both files load through the path the CLI takes (a file name,
/// base and tip links), and also with the ends left to the loader; 7 revolute joints named as
/// in the file, every one with its limits, and the pose task by default.
#[test]
fn both_arms_load_with_seven_limited_revolute_joints() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/");
    for (file, text, base, tip, prefix) in [
        ("iiwa14_r820.urdf", IIWA14, "iiwa_link_0", "iiwa_link_ee", "iiwa_joint_"),
        ("panda.urdf", PANDA, "panda_link0", "panda_link8", "panda_joint"),
    ] {
        let mut g = Graph::new();
        let path = format!("{dir}{file}");
        let (chain, task) = Chain::load(&mut g, &path, Some(base), Some(tip)).unwrap();
        assert_eq!(task, Task::Pose);
        assert_eq!(chain.dof(), 7, "{file}");
        let names: Vec<String> = (1..=7).map(|i| format!("{prefix}{i}")).collect();
        assert_eq!(chain.joints().map(|j| j.name.clone()).collect::<Vec<_>>(), names);
        for joint in chain.joints() {
            assert_eq!(joint.kind, JointKind::Revolute, "{file}: {}", joint.name);
            let (lo, hi) = joint.limits.unwrap_or_else(|| panic!("{file}: {}", joint.name));
            assert!(lo < hi && joint.exact_limits.is_some(), "{file}: {}", joint.name);
        }
        let model = chain.model(&mut g, task).unwrap();
        assert!(model.limits.iter().all(Option::is_some), "{file}");
        assert_eq!(model.redundancy(), 1);
        // The base is the only root and the tip the only leaf: the defaults find them.
        let (a, b) = (Fk::urdf(text, base, tip), {
            let mut g = Graph::new();
            let chain = Chain::from_urdf_str(&mut g, text, None, None).unwrap();
            Fk::new(g, &chain)
        });
        let q = [0.3, -0.2, 0.1, -1.0, 0.5, 1.2, -0.7];
        assert_eq!(a.at(&q), b.at(&q), "{file}");
    }
}
