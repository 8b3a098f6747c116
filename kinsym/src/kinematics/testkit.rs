//! Test helpers shared by the kinematics tests: a seeded generator, numeric evaluation of a
//! [`TaskModel`], an independent numeric DH product, and the finite-difference checks of the
//! task Jacobian that every robot source is put through.

use nalgebra::{Matrix3, Matrix4, Vector3};

use super::{Task, TaskModel};
use crate::expr::{ExprId, Graph};
use crate::tape::{Bindings, Tape};

/// xorshift64*: small, seeded, good enough to spread test configurations.
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    /// Uniform in [0, 1).
    pub(crate) fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A configuration with every joint in [−π, π).
    pub(crate) fn config(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| (self.unit() * 2.0 - 1.0) * std::f64::consts::PI).collect()
    }
}

/// Evaluates `roots` with the joints at `q` and the named parameters bound.
pub(crate) fn eval_at(
    graph: &Graph,
    model: &TaskModel,
    roots: &[ExprId],
    q: &[f64],
    params: &[(&str, f64)],
) -> Vec<f64> {
    let mut b = Bindings::new(graph);
    for (&sym, &v) in model.joints.iter().zip(q) {
        b.set(sym, v);
    }
    for &(name, v) in params {
        if let Some(sym) = graph.find_symbol(name) {
            b.set(sym, v);
        }
    }
    Tape::new(graph, roots).eval(&b)
}

/// The tip position and rotation at `q`.
pub(crate) fn pose(
    graph: &Graph,
    model: &TaskModel,
    q: &[f64],
    params: &[(&str, f64)],
) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut roots = model.position.to_vec();
    roots.extend(model.rotation.iter().flatten());
    let v = eval_at(graph, model, &roots, q, params);
    let p = [v[0], v[1], v[2]];
    let r = [[v[3], v[4], v[5]], [v[6], v[7], v[8]], [v[9], v[10], v[11]]];
    (p, r)
}

/// The task Jacobian at `q`, row-major.
pub(crate) fn jacobian(
    graph: &Graph,
    model: &TaskModel,
    q: &[f64],
    params: &[(&str, f64)],
) -> Vec<Vec<f64>> {
    let roots: Vec<ExprId> = model.jacobian.iter().flatten().copied().collect();
    let v = eval_at(graph, model, &roots, q, params);
    v.chunks(model.dof()).map(<[f64]>::to_vec).collect()
}

/// The task Jacobian by central differences of the model's own FK: of f for vector tasks; of
/// the pose for spatial ones, with ω from the skew part of Ṙ·Rᵀ.
///
/// Step and tolerance: with h = 1e-6 the truncation error of a central difference is about
/// h²·|f'''|/6 ≈ 1e-13 for these unit-scale trigonometric polynomials, and the rounding error
/// about ε·|f|/h ≈ 1e-10, so agreement to 1e-6 (relative to max(1, |J|)) leaves four orders of
/// margin while any wrong sign, axis or missing term shows up at order 1.
pub(crate) fn numeric_jacobian(
    graph: &Graph,
    model: &TaskModel,
    q: &[f64],
    params: &[(&str, f64)],
) -> Vec<Vec<f64>> {
    const H: f64 = 1e-6;
    let n = model.dof();
    let mut columns = Vec::with_capacity(n);
    for i in 0..n {
        let mut plus = q.to_vec();
        let mut minus = q.to_vec();
        plus[i] += H;
        minus[i] -= H;
        columns.push(match model.task {
            Task::Orientation | Task::Pose => {
                let (pp, rp) = pose(graph, model, &plus, params);
                let (pm, rm) = pose(graph, model, &minus, params);
                let (_, r) = pose(graph, model, q, params);
                let v: Vec<f64> = (0..3).map(|k| (pp[k] - pm[k]) / (2.0 * H)).collect();
                let m = |a: [[f64; 3]; 3]| Matrix3::from_fn(|i, j| a[i][j]);
                let w = (m(rp) - m(rm)) / (2.0 * H) * m(r).transpose();
                let w = (w - w.transpose()) / 2.0;
                let omega = [w[(2, 1)], w[(0, 2)], w[(1, 0)]];
                if model.task == Task::Pose {
                    v.into_iter().chain(omega).collect()
                } else {
                    omega.to_vec()
                }
            }
            _ => {
                let f = model.f.as_deref().unwrap_or(&[]);
                let fp = eval_at(graph, model, f, &plus, params);
                let fm = eval_at(graph, model, f, &minus, params);
                fp.iter().zip(&fm).map(|(a, b)| (a - b) / (2.0 * H)).collect()
            }
        });
    }
    (0..model.task_dim()).map(|row| columns.iter().map(|c| c[row]).collect()).collect()
}

/// Asserts that two matrices agree to `tol` relative to max(1, |entry|).
#[track_caller]
pub(crate) fn assert_close(a: &[Vec<f64>], b: &[Vec<f64>], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: row count");
    for (i, (ra, rb)) in a.iter().zip(b).enumerate() {
        assert_eq!(ra.len(), rb.len(), "{what}: row {i} length");
        for (j, (x, y)) in ra.iter().zip(rb).enumerate() {
            let scale = 1f64.max(x.abs()).max(y.abs());
            assert!((x - y).abs() <= tol * scale, "{what}: entry ({i}, {j}): {x} vs {y}");
        }
    }
}

/// Checks J against finite differences at `count` seeded random configurations.
#[track_caller]
pub(crate) fn check_jacobian(
    graph: &Graph,
    model: &TaskModel,
    params: &[(&str, f64)],
    count: usize,
) {
    let mut rng = Rng::new(model.dof() as u64 * 31 + model.task_dim() as u64);
    for _ in 0..count {
        let q = rng.config(model.dof());
        let symbolic = jacobian(graph, model, &q, params);
        let numeric = numeric_jacobian(graph, model, &q, params);
        assert_close(&symbolic, &numeric, 1e-6, &format!("{} J at {q:?}", model.task.name()));
    }
}

/// The DH product written out numerically, independent of the symbolic code: rows of
/// (prismatic, d, a, α, θ), with the joint's own parameter offset by q.
pub(crate) fn dh_numeric(
    rows: &[(bool, f64, f64, f64, f64)],
    q: &[f64],
    modified: bool,
) -> Matrix4<f64> {
    let rot_z = |t: f64| Matrix4::new_rotation(Vector3::new(0.0, 0.0, t));
    let rot_x = |t: f64| Matrix4::new_rotation(Vector3::new(t, 0.0, 0.0));
    let trans = |x: f64, z: f64| Matrix4::new_translation(&Vector3::new(x, 0.0, z));
    let mut t = Matrix4::identity();
    for (&(prismatic, d, a, alpha, theta), &qi) in rows.iter().zip(q) {
        let (d, theta) = if prismatic { (d + qi, theta) } else { (d, theta + qi) };
        t *= if modified {
            rot_x(alpha) * trans(a, 0.0) * rot_z(theta) * trans(0.0, d)
        } else {
            rot_z(theta) * trans(0.0, d) * trans(a, 0.0) * rot_x(alpha)
        };
    }
    t
}
