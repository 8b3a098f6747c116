//! Task spaces: the value f(q) takes, how a target is checked, and the error e = target ⊖ f(q)
//! in the coordinates of the task Jacobian.
//!
//! The Jacobian rows are those of kinsym's task models: planar (x, y[, φ]); position p; and for
//! orientation and pose the geometric Jacobian in base coordinates (linear rows first), so the
//! orientation error is the rotation vector of R_target R(q)ᵀ in base coordinates, whose
//! derivative along the joints is the angular rows of J at e = 0.

use nalgebra::{Matrix3, Vector3};

use super::IkError;
use crate::angle;
use crate::solve::rotation_vector;

/// A task's values and errors.
pub trait TaskSpace<const M: usize> {
    /// f(q) and targets.
    type Value: Copy;

    /// Checks a target: finite and, for rotations, rigid to 1e-9.
    fn check(target: &Self::Value) -> Result<(), IkError>;

    /// e = target ⊖ current, M components in the rows' coordinates (base frame).
    fn error(current: &Self::Value, target: &Self::Value) -> [f64; M];

    /// The largest position component (metres) and the largest orientation component
    /// (radians) of the error, both expressed in the target's frame as TRAC-IK does.
    fn error_norms(current: &Self::Value, target: &Self::Value) -> (f64, f64);

    /// Calls `f` with every number of `value`, in order.
    fn for_each(value: &Self::Value, f: &mut dyn FnMut(f64));

    /// A cheap measure of how far `current` is from `target`, zero only at the target and
    /// equal to ‖[`Self::error`]‖² to second order there: what a restart compares between
    /// candidate starting points. The default is ‖error‖² itself.
    fn distance_sq(current: &Self::Value, target: &Self::Value) -> f64 {
        Self::error(current, target).iter().map(|v| v * v).sum()
    }
}

/// The 6-D pose: a homogeneous transform, row-major (`m[i][j]` row i, column j; translation in
/// `m[0][3]`, `m[1][3]`, `m[2][3]`).
#[derive(Clone, Copy, Debug)]
pub struct Pose;

/// The tip position p (3 coordinates).
#[derive(Clone, Copy, Debug)]
pub struct Position;

/// The planar tip position (x, y).
#[derive(Clone, Copy, Debug)]
pub struct PlanarPosition;

/// The planar pose (x, y, φ), φ the tip's angle about z.
#[derive(Clone, Copy, Debug)]
pub struct PlanarPose;

/// The tip orientation, a rotation matrix.
#[derive(Clone, Copy, Debug)]
pub struct Orientation;

const RIGID: f64 = 1e-9;

fn finite<'a>(values: impl IntoIterator<Item = &'a f64>) -> Result<(), IkError> {
    if values.into_iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(IkError::NonFinite("the target"))
    }
}

fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |a, v| a.max(v.abs()))
}

/// Checks that `r` is a rotation: RᵀR = I and det R = 1, to [`RIGID`].
fn check_rotation(r: &Matrix3<f64>) -> Result<(), IkError> {
    let off = (r.transpose() * r - Matrix3::identity()).amax();
    if off > RIGID {
        return Err(IkError::NotRigid {
            what: "the orthonormality of the rotation",
            deviation: off,
        });
    }
    let det = (r.determinant() - 1.0).abs();
    if det > RIGID {
        return Err(IkError::NotRigid { what: "the determinant of the rotation", deviation: det });
    }
    Ok(())
}

/// The rotation vector of `target · currentᵀ` (base frame): the axis times the angle that
/// turns `current` into `target` ([`rotation_vector`], accurate at small angles and near π).
fn rotation_error(current: &Matrix3<f64>, target: &Matrix3<f64>) -> Vector3<f64> {
    rotation_vector(&(target * current.transpose()))
}

fn rotation(m: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[i][j])
}

fn pose_parts(m: &[[f64; 4]; 4]) -> (Vector3<f64>, Matrix3<f64>) {
    (Vector3::new(m[0][3], m[1][3], m[2][3]), Matrix3::from_fn(|i, j| m[i][j]))
}

impl TaskSpace<6> for Pose {
    type Value = [[f64; 4]; 4];

    fn check(target: &[[f64; 4]; 4]) -> Result<(), IkError> {
        finite(target.iter().flatten())?;
        let last = max_abs(&[target[3][0], target[3][1], target[3][2], target[3][3] - 1.0]);
        if last > RIGID {
            return Err(IkError::NotRigid { what: "the last row (0, 0, 0, 1)", deviation: last });
        }
        check_rotation(&pose_parts(target).1)
    }

    fn error(current: &[[f64; 4]; 4], target: &[[f64; 4]; 4]) -> [f64; 6] {
        let (p, r) = pose_parts(current);
        let (pt, rt) = pose_parts(target);
        let dp = pt - p;
        let w = rotation_error(&r, &rt);
        [dp.x, dp.y, dp.z, w.x, w.y, w.z]
    }

    fn error_norms(current: &[[f64; 4]; 4], target: &[[f64; 4]; 4]) -> (f64, f64) {
        let (p, r) = pose_parts(current);
        let (pt, rt) = pose_parts(target);
        let back = rt.transpose();
        let dp = back * (p - pt);
        let w = back * rotation_error(&rt, &r);
        (dp.amax(), w.amax())
    }

    fn for_each(value: &[[f64; 4]; 4], f: &mut dyn FnMut(f64)) {
        value.iter().flatten().for_each(|&v| f(v));
    }

    /// ‖Δp‖² + 3 − tr(R_targetᵀ R): the rotation part is 2(1 − cos θ) for the angle θ between
    /// the two orientations, θ² to second order, without the rotation log.
    fn distance_sq(current: &[[f64; 4]; 4], target: &[[f64; 4]; 4]) -> f64 {
        let mut d = 3.0;
        for i in 0..3 {
            let dp = target[i][3] - current[i][3];
            d += dp * dp;
            for j in 0..3 {
                d -= target[i][j] * current[i][j];
            }
        }
        d
    }
}

impl TaskSpace<3> for Position {
    type Value = [f64; 3];

    fn check(target: &[f64; 3]) -> Result<(), IkError> {
        finite(target)
    }

    fn error(current: &[f64; 3], target: &[f64; 3]) -> [f64; 3] {
        [target[0] - current[0], target[1] - current[1], target[2] - current[2]]
    }

    fn error_norms(current: &[f64; 3], target: &[f64; 3]) -> (f64, f64) {
        (max_abs(&Self::error(current, target)), 0.0)
    }

    fn for_each(value: &[f64; 3], f: &mut dyn FnMut(f64)) {
        value.iter().for_each(|&v| f(v));
    }
}

impl TaskSpace<2> for PlanarPosition {
    type Value = [f64; 2];

    fn check(target: &[f64; 2]) -> Result<(), IkError> {
        finite(target)
    }

    fn error(current: &[f64; 2], target: &[f64; 2]) -> [f64; 2] {
        [target[0] - current[0], target[1] - current[1]]
    }

    fn error_norms(current: &[f64; 2], target: &[f64; 2]) -> (f64, f64) {
        (max_abs(&Self::error(current, target)), 0.0)
    }

    fn for_each(value: &[f64; 2], f: &mut dyn FnMut(f64)) {
        value.iter().for_each(|&v| f(v));
    }
}

impl TaskSpace<3> for PlanarPose {
    type Value = [f64; 3];

    fn check(target: &[f64; 3]) -> Result<(), IkError> {
        finite(target)
    }

    fn error(current: &[f64; 3], target: &[f64; 3]) -> [f64; 3] {
        [target[0] - current[0], target[1] - current[1], angle::wrap(target[2] - current[2])]
    }

    fn error_norms(current: &[f64; 3], target: &[f64; 3]) -> (f64, f64) {
        let e = Self::error(current, target);
        // In the target's frame the position error turns by −φ_target: the same largest
        // component only up to rotation, so it is rotated as TRAC-IK would.
        let (s, c) = target[2].sin_cos();
        let local = [c * e[0] + s * e[1], -s * e[0] + c * e[1]];
        (max_abs(&local), e[2].abs())
    }

    fn for_each(value: &[f64; 3], f: &mut dyn FnMut(f64)) {
        value.iter().for_each(|&v| f(v));
    }
}

impl TaskSpace<3> for Orientation {
    type Value = [[f64; 3]; 3];

    fn check(target: &[[f64; 3]; 3]) -> Result<(), IkError> {
        finite(target.iter().flatten())?;
        check_rotation(&rotation(target))
    }

    fn error(current: &[[f64; 3]; 3], target: &[[f64; 3]; 3]) -> [f64; 3] {
        let w = rotation_error(&rotation(current), &rotation(target));
        [w.x, w.y, w.z]
    }

    fn error_norms(current: &[[f64; 3]; 3], target: &[[f64; 3]; 3]) -> (f64, f64) {
        let (r, rt) = (rotation(current), rotation(target));
        (0.0, (rt.transpose() * rotation_error(&rt, &r)).amax())
    }

    fn for_each(value: &[[f64; 3]; 3], f: &mut dyn FnMut(f64)) {
        value.iter().flatten().for_each(|&v| f(v));
    }
}
