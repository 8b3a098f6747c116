//! Fixtures of the tests of `solve/`: the paper's planar 3R with unit links and its wrist point
//! task, the objective g = sin²q2 + sin²q3, their closed forms (by hand, to check the numeric
//! differences against), a regular configuration with a task velocity, and, in the symbolic
//! build, a derivation from a preset.

use nalgebra::{Matrix2x3, Vector2, Vector3, U2, U3};

use super::VectorTask;

/// The planar 3R's wrist point as a [`VectorTask`] on static vectors.
pub(crate) type Planar3rTask = VectorTask<U3, U2, fn(&Vector3<f64>) -> Vector2<f64>>;

/// f(q) of the planar 3R with unit links: the wrist point (Σ cos, Σ sin of the link angles).
pub(crate) fn planar3r(q: &Vector3<f64>) -> Vector2<f64> {
    let (a, b, c) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
    Vector2::new(a.cos() + b.cos() + c.cos(), a.sin() + b.sin() + c.sin())
}

/// [`planar3r`] as a task (J by central differences).
pub(crate) fn planar3r_task() -> Planar3rTask {
    VectorTask::new(U3, U2, planar3r as fn(&Vector3<f64>) -> Vector2<f64>)
}

/// J = ∂f/∂q of [`planar3r`], differentiated by hand.
pub(crate) fn planar3r_jacobian(q: &Vector3<f64>) -> Matrix2x3<f64> {
    let (s1, s12, s123) = (q[0].sin(), (q[0] + q[1]).sin(), q.sum().sin());
    let (c1, c12, c123) = (q[0].cos(), (q[0] + q[1]).cos(), q.sum().cos());
    Matrix2x3::new(-s1 - s12 - s123, -s12 - s123, -s123, c1 + c12 + c123, c12 + c123, c123)
}

/// g(q) = sin²q2 + sin²q3, the paper's objective for the planar 3R.
pub(crate) fn sin_sq(q: &Vector3<f64>) -> f64 {
    q[1].sin().powi(2) + q[2].sin().powi(2)
}

/// ∇g of [`sin_sq`] by hand: (0, sin 2q2, sin 2q3).
pub(crate) fn sin_sq_gradient(q: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(0.0, (2.0 * q[1]).sin(), (2.0 * q[2]).sin())
}

/// A configuration away from the planar 3R's kinematic and algorithmic singularities.
pub(crate) fn regular_q() -> Vector3<f64> {
    Vector3::new(0.3, 0.7, -0.4)
}

/// A task velocity ẋ to go with [`regular_q`].
pub(crate) fn xdot() -> Vector2<f64> {
    Vector2::new(0.1, -0.2)
}

/// The graph and derivation of a preset robot (`planar3r`, `wrist4`, …) and an objective
/// (`sin_sq(2,3)`, …).
#[cfg(feature = "symbolic")]
pub(crate) fn derivation(
    robot: &str,
    objective: &str,
) -> (crate::expr::Graph, crate::derivation::Derivation) {
    let mut g = crate::expr::Graph::new();
    let (chain, task) = crate::kinematics::Chain::preset(&mut g, robot).unwrap();
    let model = chain.model(&mut g, task).unwrap();
    let objective = crate::objective::Objective::parse(objective).unwrap();
    let d = crate::derivation::Derivation::new(&mut g, model, objective).unwrap();
    (g, d)
}
