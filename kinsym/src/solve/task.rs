//! The robot and the objective as the numeric laws see them: closures, differentiated by
//! central differences.
//!
//! A [`TaskFunction`] gives the task point f(q) and the task Jacobian J at a configuration.
//! For planar tasks and `position`, f is a vector ([`VectorTask`], J = ∂f/∂q); for
//! `orientation` and `pose` it is not, and [`PoseTask`] takes the tip pose (position and
//! rotation matrix) and builds the geometric Jacobian in base coordinates, the convention of
//! [`crate::kinematics::Task`]: linear rows dp/dq, angular rows from the skew part of dR·Rᵀ.
//! An [`ObjectiveFunction`] is g(q) with ∇g by central differences, or from a closure
//! ([`WithGradient`]). [`TaskPoint`] is a value of f, with the difference that drift correction
//! and tracking errors need (a rotation vector for orientations).
//!
//! Central differences use the step h = ∛ε·max(1, |qᵢ|) ≈ 6e-6 rad, which balances the
//! truncation error h²·f‴/6 against the rounding error ε·f/h: both are about 1e-11 for the
//! unit-scale trigonometric functions of a robot, so J is accurate to ~1e-11.
//!
//! A coordinate in which the function is 2π-periodic (a revolute joint: see
//! [`TaskFunction::periodic`]) is differenced at its angle reduced to (−π, π]
//! ([`crate::angle::wrap`]), with the same step, so that a joint that has turned 1e8 times is
//! differenced as accurately as one that has not (at q = 1e20 the relative step would be 6e14
//! rad, and q ± 6e-6 is not even representable).

use nalgebra::allocator::Allocator;
use nalgebra::{DVector, DefaultAllocator, Dim, Matrix3, OMatrix, OVector, Vector3};

use super::{SolveError, SolverAlloc};

/// ∛ε, the relative step of a central difference (see the module documentation).
pub(crate) const FD_STEP: f64 = 6.055_454_452_393_339_5e-6;

/// The step of a central difference at coordinate value `x` for relative step `scale`.
pub(crate) fn fd_step(x: f64, scale: f64) -> f64 {
    scale * x.abs().max(1.0)
}

/// Where central differences at `q` are centred: `q` with the coordinates the function is
/// 2π-periodic in reduced to (−π, π] (the function and its derivatives are the same there).
pub(crate) fn fd_center<N: Dim>(
    q: &OVector<f64, N>,
    periodic: impl Fn(usize) -> bool,
) -> OVector<f64, N>
where
    DefaultAllocator: Allocator<N>,
{
    let mut center = q.clone();
    for (i, x) in center.iter_mut().enumerate() {
        if periodic(i) {
            *x = crate::angle::wrap(*x);
        }
    }
    center
}

/// A mask of periodic coordinates read at `joint`: false beyond its end.
fn mask_at(mask: &[bool], joint: usize) -> bool {
    mask.get(joint).copied().unwrap_or(false)
}

/// What kind of value the task function has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskKind {
    /// A coordinate vector (planar tasks, position); ẋ is its derivative.
    Vector,
    /// A tip orientation; ẋ is the angular velocity ω in base coordinates.
    Orientation,
    /// A tip position and orientation; ẋ is the twist (v, ω) in base coordinates.
    Pose,
}

impl TaskKind {
    /// The kind of a [`crate::kinematics::Task`].
    #[cfg(feature = "symbolic")]
    pub fn of(task: crate::kinematics::Task) -> TaskKind {
        use crate::kinematics::Task;
        match task {
            Task::PlanarPosition | Task::PlanarPose | Task::Position => TaskKind::Vector,
            Task::Orientation => TaskKind::Orientation,
            Task::Pose => TaskKind::Pose,
        }
    }
}

/// A value of the task function f(q).
#[derive(Clone, Debug, PartialEq)]
pub enum TaskPoint {
    /// Task coordinates.
    Vector(DVector<f64>),
    /// A rotation matrix (tip frame in base coordinates).
    Orientation(Matrix3<f64>),
    /// A tip position and rotation matrix.
    Pose {
        /// The tip origin in base coordinates.
        position: Vector3<f64>,
        /// The tip rotation in base coordinates.
        rotation: Matrix3<f64>,
    },
}

impl TaskPoint {
    /// The kind of task this is a point of.
    pub fn kind(&self) -> TaskKind {
        match self {
            TaskPoint::Vector(_) => TaskKind::Vector,
            TaskPoint::Orientation(_) => TaskKind::Orientation,
            TaskPoint::Pose { .. } => TaskKind::Pose,
        }
    }

    /// The dimension m of the task velocities at this point.
    pub fn dim(&self) -> usize {
        match self {
            TaskPoint::Vector(v) => v.len(),
            TaskPoint::Orientation(_) => 3,
            TaskPoint::Pose { .. } => 6,
        }
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        match self {
            TaskPoint::Vector(v) => v.iter().all(|x| x.is_finite()),
            TaskPoint::Orientation(r) => r.iter().all(|x| x.is_finite()),
            TaskPoint::Pose { position, rotation } => {
                position.iter().chain(rotation.iter()).all(|x| x.is_finite())
            }
        }
    }

    /// The difference `self ⊖ base` in task-velocity coordinates: for vectors `self − base`,
    /// for rotations the rotation vector of R_self·R_baseᵀ (in base coordinates), for poses
    /// both. It is the e with which base moves to self at velocity e in unit time, the error
    /// of closed-loop correction (CLIK) and of tracking.
    pub fn minus(&self, base: &TaskPoint) -> Result<DVector<f64>, SolveError> {
        match (self, base) {
            (TaskPoint::Vector(a), TaskPoint::Vector(b)) if a.len() == b.len() => Ok(a - b),
            (TaskPoint::Orientation(a), TaskPoint::Orientation(b)) => {
                Ok(DVector::from_column_slice(rotation_vector(&(a * b.transpose())).as_slice()))
            }
            (
                TaskPoint::Pose { position: pa, rotation: ra },
                TaskPoint::Pose { position: pb, rotation: rb },
            ) => {
                let w = rotation_vector(&(ra * rb.transpose()));
                let dp = pa - pb;
                Ok(DVector::from_iterator(6, dp.iter().chain(w.iter()).copied()))
            }
            _ => Err(SolveError::Dimension(format!(
                "cannot compare a {:?} task point of dimension {} with a {:?} one of dimension {}",
                self.kind(),
                self.dim(),
                base.kind(),
                base.dim()
            ))),
        }
    }
}

/// sin²θ below which [`rotation_vector`] takes θ/sin θ from its series (θ < 0.05 rad).
const SMALL_SIN_SQ: f64 = 0.05 * 0.05;

/// The rotation vector θ·a of a rotation matrix (the inverse of the exponential map), robust
/// at small angles (from the skew part, θ/sin θ → 1) and near θ = π (axis from the symmetric
/// part).
pub fn rotation_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    // sin θ · a, from the skew part.
    let s = skew_vee(r);
    let c = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let x = s.norm_squared();
    if c > 0.0 && x < SMALL_SIN_SQ {
        // θ < 0.05: θ / sin θ = arcsin(u)/u for u = sin θ, by its series in u², without the
        // square root, atan2 and division below (IK evaluates its error here at nearly every
        // step near the target); the first term left out, 231u¹²/13312, is below 4e-18.
        let ratio = 1.0
            + x * (1.0 / 6.0
                + x * (3.0 / 40.0 + x * (5.0 / 112.0 + x * (35.0 / 1152.0 + x * (63.0 / 2816.0)))));
        return s * ratio;
    }
    let sn = x.sqrt();
    let theta = sn.atan2(c);
    if c > -0.5 {
        // θ < 120°: sin θ is far from 0 relative to θ, so θ/sin θ is well conditioned.
        return if sn == 0.0 { Vector3::zeros() } else { s * (theta / sn) };
    }
    // θ ≥ 120°: (R + Rᵀ)/2 − cos θ·I = (1 − cos θ)·a·aᵀ gives the axis up to sign.
    let b = (r + r.transpose()) * 0.5 - Matrix3::identity() * c;
    let i = (0..3).max_by(|&i, &j| b[(i, i)].total_cmp(&b[(j, j)])).unwrap_or(0);
    let col = b.column(i).into_owned();
    let norm = col.norm();
    if norm == 0.0 {
        return Vector3::zeros();
    }
    let mut axis = col / norm;
    if axis.dot(&s) < 0.0 {
        axis = -axis;
    }
    axis * theta
}

/// The vee of the skew part of a 3×3 matrix: ω with \[ω\]× = (A − Aᵀ)/2.
pub(crate) fn skew_vee(a: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(a[(2, 1)] - a[(1, 2)], a[(0, 2)] - a[(2, 0)], a[(1, 0)] - a[(0, 1)]) * 0.5
}

/// The forward kinematics of a task, evaluated numerically: f(q) and J(q).
///
/// Implemented by [`VectorTask`] and [`PoseTask`] (closures, J by central differences) and by
/// [`super::TapeKinematics`] (the task model compiled once).
pub trait TaskFunction
where
    DefaultAllocator: SolverAlloc<Self::Dof, Self::Task>,
{
    /// The joint dimension (n).
    type Dof: Dim;
    /// The task dimension (m).
    type Task: Dim;

    /// The dimensions n and m.
    fn dims(&self) -> (Self::Dof, Self::Task);

    /// The kind of the task's values.
    fn kind(&self) -> TaskKind;

    /// f(q).
    fn point(&self, q: &OVector<f64, Self::Dof>) -> Result<TaskPoint, SolveError>;

    /// The task Jacobian J(q), m×n (the geometric Jacobian for orientation and pose).
    fn jacobian(
        &self,
        q: &OVector<f64, Self::Dof>,
    ) -> Result<OMatrix<f64, Self::Task, Self::Dof>, SolveError>;

    /// Whether f is 2π-periodic in joint `joint` (a revolute joint), so that differences may be
    /// taken at the reduced angle; false by default (nothing is known of a closure).
    fn periodic(&self, joint: usize) -> bool {
        let _ = joint;
        false
    }
}

/// A task whose value is a coordinate vector x = f(q), given as a closure; J by central
/// differences.
#[derive(Clone, Debug)]
pub struct VectorTask<N, M, F> {
    n: N,
    m: M,
    f: F,
    periodic: Vec<bool>,
}

impl<N: Dim, M: Dim, F> VectorTask<N, M, F>
where
    F: Fn(&OVector<f64, N>) -> OVector<f64, M>,
    DefaultAllocator: SolverAlloc<N, M>,
{
    /// The task x = f(q) with n joints and m coordinates (`U3, U2` or `Dyn(3), Dyn(2)`).
    pub fn new(n: N, m: M, f: F) -> Self {
        VectorTask { n, m, f, periodic: Vec::new() }
    }

    /// Declares which joints f is 2π-periodic in (the revolute ones, `true` per joint), so that
    /// J is differenced at their reduced angles (see the module documentation).
    #[must_use]
    pub fn with_periodic_joints(mut self, periodic: &[bool]) -> Self {
        self.periodic = periodic.to_vec();
        self
    }

    fn eval(&self, q: &OVector<f64, N>) -> Result<OVector<f64, M>, SolveError> {
        let x = (self.f)(q);
        super::check_len("f(q)", x.len(), self.m.value())?;
        super::check_finite(&x, "f(q)")?;
        Ok(x)
    }
}

impl<N: Dim, M: Dim, F> TaskFunction for VectorTask<N, M, F>
where
    F: Fn(&OVector<f64, N>) -> OVector<f64, M>,
    DefaultAllocator: SolverAlloc<N, M>,
{
    type Dof = N;
    type Task = M;

    fn dims(&self) -> (N, M) {
        (self.n, self.m)
    }

    fn kind(&self) -> TaskKind {
        TaskKind::Vector
    }

    fn point(&self, q: &OVector<f64, N>) -> Result<TaskPoint, SolveError> {
        let x = self.eval(q)?;
        Ok(TaskPoint::Vector(DVector::from_column_slice(x.as_slice())))
    }

    fn jacobian(&self, q: &OVector<f64, N>) -> Result<OMatrix<f64, M, N>, SolveError> {
        vector_jacobian(self.n, self.m, q, |i| self.periodic(i), |q| self.eval(q))
    }

    fn periodic(&self, joint: usize) -> bool {
        mask_at(&self.periodic, joint)
    }
}

/// A task whose value is the tip pose (position, rotation matrix) of a closure: `pose` for
/// m = 6, `orientation` for m = 3. J is the geometric Jacobian in base coordinates by central
/// differences: the linear rows are dp/dqᵢ, the angular rows the vee of the skew part of
/// (dR/dqᵢ)·Rᵀ (which is exactly skew for exact derivatives).
#[derive(Clone, Debug)]
pub struct PoseTask<N, M, F> {
    n: N,
    m: M,
    kind: TaskKind,
    f: F,
    periodic: Vec<bool>,
}

impl<N: Dim, M: Dim, F> PoseTask<N, M, F>
where
    F: Fn(&OVector<f64, N>) -> (Vector3<f64>, Matrix3<f64>),
    DefaultAllocator: SolverAlloc<N, M>,
{
    /// The full pose task (m must be 6): ẋ is the twist (v, ω).
    pub fn pose(n: N, m: M, f: F) -> Result<Self, SolveError> {
        super::check_len("the pose task", m.value(), 6)?;
        Ok(PoseTask { n, m, kind: TaskKind::Pose, f, periodic: Vec::new() })
    }

    /// The orientation task (m must be 3): ẋ is ω; the closure's position is ignored.
    pub fn orientation(n: N, m: M, f: F) -> Result<Self, SolveError> {
        super::check_len("the orientation task", m.value(), 3)?;
        Ok(PoseTask { n, m, kind: TaskKind::Orientation, f, periodic: Vec::new() })
    }

    /// Declares which joints the pose is 2π-periodic in, as [`VectorTask::with_periodic_joints`].
    #[must_use]
    pub fn with_periodic_joints(mut self, periodic: &[bool]) -> Self {
        self.periodic = periodic.to_vec();
        self
    }

    fn eval(&self, q: &OVector<f64, N>) -> Result<(Vector3<f64>, Matrix3<f64>), SolveError> {
        let (p, r) = (self.f)(q);
        super::check_finite(p.iter().chain(r.iter()), "the tip pose")?;
        Ok((p, r))
    }
}

impl<N: Dim, M: Dim, F> TaskFunction for PoseTask<N, M, F>
where
    F: Fn(&OVector<f64, N>) -> (Vector3<f64>, Matrix3<f64>),
    DefaultAllocator: SolverAlloc<N, M>,
{
    type Dof = N;
    type Task = M;

    fn dims(&self) -> (N, M) {
        (self.n, self.m)
    }

    fn kind(&self) -> TaskKind {
        self.kind
    }

    fn point(&self, q: &OVector<f64, N>) -> Result<TaskPoint, SolveError> {
        let (position, rotation) = self.eval(q)?;
        Ok(match self.kind {
            TaskKind::Orientation => TaskPoint::Orientation(rotation),
            _ => TaskPoint::Pose { position, rotation },
        })
    }

    fn jacobian(&self, q: &OVector<f64, N>) -> Result<OMatrix<f64, M, N>, SolveError> {
        pose_jacobian(self.n, self.m, self.kind, q, |i| self.periodic(i), |q| self.eval(q))
    }

    fn periodic(&self, joint: usize) -> bool {
        mask_at(&self.periodic, joint)
    }
}

/// J = ∂f/∂q by central differences of a vector function, centred at the reduced angle of
/// each coordinate `periodic` names.
pub(crate) fn vector_jacobian<N: Dim, M: Dim>(
    n: N,
    m: M,
    q: &OVector<f64, N>,
    periodic: impl Fn(usize) -> bool,
    f: impl Fn(&OVector<f64, N>) -> Result<OVector<f64, M>, SolveError>,
) -> Result<OMatrix<f64, M, N>, SolveError>
where
    DefaultAllocator: SolverAlloc<N, M>,
{
    super::check_len("q", q.len(), n.value())?;
    let mut j = OMatrix::<f64, M, N>::zeros_generic(m, n);
    let center = fd_center(q, periodic);
    let mut qs = center.clone();
    for i in 0..q.len() {
        let h = fd_step(center[i], FD_STEP);
        let (plus, minus) = (center[i] + h, center[i] - h);
        qs[i] = plus;
        let fp = f(&qs)?;
        qs[i] = minus;
        let fm = f(&qs)?;
        qs[i] = center[i];
        super::check_len("f(q)", fp.len(), m.value())?;
        // Dividing by the representable step, not 2h, removes one rounding error.
        j.set_column(i, &((fp - fm) / (plus - minus)));
    }
    Ok(j)
}

/// The geometric Jacobian (linear rows for a pose, then angular rows) by central differences
/// of the tip pose: dp/dqᵢ and the vee of the skew part of (dR/dqᵢ)·Rᵀ, centred at the reduced
/// angle of each coordinate `periodic` names.
pub(crate) fn pose_jacobian<N: Dim, M: Dim>(
    n: N,
    m: M,
    kind: TaskKind,
    q: &OVector<f64, N>,
    periodic: impl Fn(usize) -> bool,
    f: impl Fn(&OVector<f64, N>) -> Result<(Vector3<f64>, Matrix3<f64>), SolveError>,
) -> Result<OMatrix<f64, M, N>, SolveError>
where
    DefaultAllocator: SolverAlloc<N, M>,
{
    super::check_len("q", q.len(), n.value())?;
    let linear_rows = if kind == TaskKind::Pose { 3 } else { 0 };
    super::check_len("the task", m.value(), linear_rows + 3)?;
    let center = fd_center(q, periodic);
    let (_, r0) = f(&center)?;
    let mut j = OMatrix::<f64, M, N>::zeros_generic(m, n);
    let mut qs = center.clone();
    for i in 0..q.len() {
        let h = fd_step(center[i], FD_STEP);
        let (plus, minus) = (center[i] + h, center[i] - h);
        qs[i] = plus;
        let (pp, rp) = f(&qs)?;
        qs[i] = minus;
        let (pm, rm) = f(&qs)?;
        qs[i] = center[i];
        let dh = plus - minus;
        if linear_rows == 3 {
            let v = (pp - pm) / dh;
            for k in 0..3 {
                j[(k, i)] = v[k];
            }
        }
        let w = skew_vee(&((rp - rm) / dh * r0.transpose()));
        for k in 0..3 {
            j[(linear_rows + k, i)] = w[k];
        }
    }
    Ok(j)
}

/// The objective g(q) and its gradient. Any closure `Fn(&OVector<f64, N>) -> f64` is one, with
/// ∇g by central differences; [`WithGradient`] supplies ∇g from a second closure.
pub trait ObjectiveFunction<N: Dim>
where
    DefaultAllocator: Allocator<N>,
{
    /// g(q).
    fn value(&self, q: &OVector<f64, N>) -> f64;

    /// Whether g is 2π-periodic in joint `joint`; false by default (see
    /// [`TaskFunction::periodic`]).
    fn periodic(&self, joint: usize) -> bool {
        let _ = joint;
        false
    }

    /// ∇g(q); by default central differences of [`ObjectiveFunction::value`], centred at the
    /// reduced angle of each periodic joint.
    fn gradient(&self, q: &OVector<f64, N>) -> OVector<f64, N> {
        let mut grad = q.clone();
        let center = fd_center(q, |i| self.periodic(i));
        let mut qs = center.clone();
        for i in 0..q.len() {
            let h = fd_step(center[i], FD_STEP);
            let (plus, minus) = (center[i] + h, center[i] - h);
            qs[i] = plus;
            let gp = self.value(&qs);
            qs[i] = minus;
            let gm = self.value(&qs);
            qs[i] = center[i];
            grad[i] = (gp - gm) / (plus - minus);
        }
        grad
    }
}

impl<N: Dim, F> ObjectiveFunction<N> for F
where
    F: Fn(&OVector<f64, N>) -> f64,
    DefaultAllocator: Allocator<N>,
{
    fn value(&self, q: &OVector<f64, N>) -> f64 {
        self(q)
    }
}

/// An objective with an exact gradient: `value` is g, `gradient` is ∇g.
#[derive(Clone, Debug)]
pub struct WithGradient<F, D> {
    /// g.
    pub value: F,
    /// ∇g.
    pub gradient: D,
}

impl<N: Dim, F, D> ObjectiveFunction<N> for WithGradient<F, D>
where
    F: Fn(&OVector<f64, N>) -> f64,
    D: Fn(&OVector<f64, N>) -> OVector<f64, N>,
    DefaultAllocator: Allocator<N>,
{
    fn value(&self, q: &OVector<f64, N>) -> f64 {
        (self.value)(q)
    }

    fn gradient(&self, q: &OVector<f64, N>) -> OVector<f64, N> {
        (self.gradient)(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::testkit::{
        planar3r, planar3r_jacobian, planar3r_task, regular_q, sin_sq, sin_sq_gradient,
    };
    use nalgebra::{Rotation3, U2, U3};

    #[test]
    fn vector_jacobian_matches_the_closed_form() {
        let q = regular_q();
        let j = planar3r_task().jacobian(&q).unwrap();
        // Central differences with h ≈ 6e-6: truncation and rounding both ≈ 1e-11.
        assert!((j - planar3r_jacobian(&q)).abs().max() < 1e-9);
    }

    /// See: issue #14, defect 5. A closure declared periodic in its joints is differenced at
    /// the reduced angle: J at q1 = 1e8 … 1e20 is J at q1 reduced by hand (to the ~1e-10 that an
    /// ulp of π in the centre becomes after one difference); undeclared, the step is relative
    /// to |q1| and J is meaningless there.
    #[test]
    fn periodic_joints_are_differenced_at_the_reduced_angle() {
        let task = planar3r_task().with_periodic_joints(&[true; 3]);
        assert!(task.periodic(0) && !task.periodic(3));
        let plain = VectorTask::new(U3, U2, planar3r);
        for (q1, reduced) in crate::angle::REDUCED_BY_HAND {
            let hand = task.jacobian(&Vector3::new(reduced, 0.7, 0.1)).unwrap();
            let big = task.jacobian(&Vector3::new(q1, 0.7, 0.1)).unwrap();
            assert!((big - hand).abs().max() < 1e-10, "q1 = {q1:e}");
            let undeclared = plain.jacobian(&Vector3::new(q1, 0.7, 0.1));
            assert!(undeclared.map_or(true, |j| (j - hand).abs().max() > 1e-3), "q1 = {q1:e}");
        }
    }

    #[test]
    fn pose_jacobian_is_the_geometric_one() {
        // A spherical wrist z–y–z: ω = z·q̇1 + R_z(q1)·y·q̇2 + R_z(q1)R_y(q2)·z·q̇3.
        let f = |q: &Vector3<f64>| {
            let r = Rotation3::from_axis_angle(&Vector3::z_axis(), q[0])
                * Rotation3::from_axis_angle(&Vector3::y_axis(), q[1])
                * Rotation3::from_axis_angle(&Vector3::z_axis(), q[2]);
            (r * Vector3::new(0.0, 0.0, 1.0), *r.matrix())
        };
        let task = PoseTask::pose(U3, nalgebra::U6, f).unwrap();
        let q = Vector3::new(0.4, -0.9, 1.3);
        let j = task.jacobian(&q).unwrap();
        let r1 = Rotation3::from_axis_angle(&Vector3::z_axis(), q[0]);
        let r12 = r1 * Rotation3::from_axis_angle(&Vector3::y_axis(), q[1]);
        let axes = [Vector3::z(), r1 * Vector3::y(), r12 * Vector3::z()];
        let tip = f(&q).0;
        for (i, axis) in axes.iter().enumerate() {
            // All axes pass through the origin: v = a × p.
            let v = axis.cross(&tip);
            for k in 0..3 {
                assert!((j[(k, i)] - v[k]).abs() < 1e-9);
                assert!((j[(3 + k, i)] - axis[k]).abs() < 1e-9);
            }
        }
        assert!(PoseTask::orientation(U3, U2, f).is_err());
    }

    #[test]
    fn rotation_vector_inverts_the_exponential() {
        for (axis, angle) in [
            (Vector3::new(1.0, 2.0, -0.5), 1e-9),
            (Vector3::new(1.0, 2.0, -0.5), 0.7),
            (Vector3::new(-0.3, 0.1, 1.0), 2.5),
            (Vector3::new(0.0, 1.0, 1.0), std::f64::consts::PI - 1e-7),
        ] {
            let w = axis.normalize() * angle;
            let r = Rotation3::new(w);
            let back = rotation_vector(r.matrix());
            assert!((back - w).norm() < 1e-9 * angle.max(1.0), "{w} vs {back}");
        }
        assert_eq!(rotation_vector(&Matrix3::identity()), Vector3::zeros());
    }

    /// The series used below 0.05 rad agrees with θ = atan2(sin θ, cos θ) (the path above it)
    /// to a few ulps on both sides of the switch, and with the angle the rotation was made of.
    #[test]
    fn small_angle_series_meets_the_atan2_path() {
        let axis = Vector3::new(0.3, -0.8, 0.52).normalize();
        for angle in [1e-12, 1e-9, 1e-6, 0.01, 0.0499, 0.04999999, 0.0500001, 0.0501, 0.2] {
            let r = Rotation3::new(axis * angle);
            let back = rotation_vector(r.matrix());
            let s = skew_vee(r.matrix());
            let c = (r.matrix().trace() - 1.0) * 0.5;
            let by_atan2 = s * (s.norm().atan2(c) / s.norm());
            assert!(
                (back - by_atan2).norm() <= 4.0 * f64::EPSILON * angle,
                "{angle}: {back} vs {by_atan2}"
            );
            assert!(
                (back.norm() - angle).abs() <= 1e-15 * angle.max(1e-3),
                "{angle}: {}",
                back.norm()
            );
        }
    }

    #[test]
    fn objective_gradients() {
        let q = Vector3::new(0.1, 0.5, -1.2);
        let grad = ObjectiveFunction::gradient(&sin_sq, &q);
        let exact = sin_sq_gradient(&q);
        assert!((grad - exact).norm() < 1e-9);
        let with = WithGradient { value: sin_sq, gradient: sin_sq_gradient };
        assert_eq!(with.gradient(&q), exact);
    }

    #[test]
    fn task_points_subtract() {
        let a = TaskPoint::Vector(DVector::from_vec(vec![1.0, 2.0]));
        let b = TaskPoint::Vector(DVector::from_vec(vec![0.5, 2.5]));
        assert_eq!(a.minus(&b).unwrap().as_slice(), &[0.5, -0.5]);
        assert!(a.minus(&TaskPoint::Orientation(Matrix3::identity())).is_err());
        let w = Vector3::new(0.1, -0.2, 0.05);
        let ra = *Rotation3::new(w).matrix();
        let e = TaskPoint::Orientation(ra).minus(&TaskPoint::Orientation(Matrix3::identity()));
        assert!((e.unwrap() - DVector::from_column_slice(w.as_slice())).norm() < 1e-15);
    }
}
