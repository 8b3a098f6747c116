//! Task-space paths t ↦ (x(t), ẋ(t)) with analytic velocities: ellipses and circles,
//! polylines and segments, Lissajous figures, orientation cones, constant points, poses made
//! of a position path and an orientation path, and any closure.
//!
//! Vector paths live in Rᵐ and move in the plane spanned by two directions u and v (the first
//! two coordinates unless given), so the same circle serves a planar position task (m = 2),
//! a planar pose (x, y, φ with φ held) and a position task (m = 3). Time is in the units of the
//! period; a closed path repeats with its period, an open one runs once.

use std::f64::consts::TAU;

use nalgebra::{DVector, Matrix3, Rotation3, Unit, Vector3};

use super::TrajectoryError;
use crate::solve::{TaskKind, TaskPoint};

/// A task-space path.
pub trait Path {
    /// The task dimension m of its velocities.
    fn dim(&self) -> usize;

    /// The kind of its points.
    fn kind(&self) -> TaskKind;

    /// The duration of one cycle: the period of a closed path, the duration of an open one.
    fn period(&self) -> f64;

    /// Whether the path returns to its start after one period (and repeats).
    fn is_closed(&self) -> bool;

    /// x(t) and ẋ(t); for a closed path, periodic in t.
    fn sample(&self, t: f64) -> (TaskPoint, DVector<f64>);

    /// Times in [0, period) at which ẋ jumps (the corners of a polyline): integrators step
    /// exactly onto them.
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }
}

fn invalid(message: String) -> TrajectoryError {
    TrajectoryError::InvalidPath(message)
}

fn check_period(period: f64) -> Result<(), TrajectoryError> {
    if period.is_finite() && period > 0.0 {
        Ok(())
    } else {
        Err(invalid(format!("the period must be finite and positive, got {period}")))
    }
}

fn check_finite(what: &str, values: &[f64]) -> Result<(), TrajectoryError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(invalid(format!("{what} must be finite, got {values:?}")))
    }
}

fn unit(m: usize, i: usize) -> DVector<f64> {
    DVector::from_fn(m, |k, _| if k == i { 1.0 } else { 0.0 })
}

/// An ellipse c + a·cos(ωt)·u + b·sin(ωt)·v, ω = 2π/T, traversed once per period
/// (counter-clockwise in the (u, v) plane), starting at c + a·u.
#[derive(Clone, Debug, PartialEq)]
pub struct Ellipse {
    center: DVector<f64>,
    u: DVector<f64>,
    v: DVector<f64>,
    period: f64,
}

impl Ellipse {
    /// An ellipse with centre `center` (m ≥ 2 coordinates) and semi-axes `a` along the first
    /// coordinate and `b` along the second.
    pub fn new(center: &[f64], a: f64, b: f64, period: f64) -> Result<Ellipse, TrajectoryError> {
        let m = center.len();
        if m < 2 {
            return Err(invalid(format!("an ellipse needs at least 2 coordinates, got {m}")));
        }
        for (name, v) in [("first", a), ("second", b)] {
            // Zero gives a segment or a point, a negative length the same ellipse traced
            // backwards: neither is what the command line says.
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(format!(
                    "the {name} semi-axis must be finite and positive, got {v}"
                )));
            }
        }
        Ellipse::in_plane(center, &(unit(m, 0) * a), &(unit(m, 1) * b), period)
    }

    /// A circle of radius `r` in the plane of the first two coordinates.
    pub fn circle(center: &[f64], r: f64, period: f64) -> Result<Ellipse, TrajectoryError> {
        if !(r.is_finite() && r > 0.0) {
            return Err(invalid(format!("the radius must be finite and positive, got {r}")));
        }
        Ellipse::new(center, r, r, period)
    }

    /// c + cos(ωt)·u + sin(ωt)·v for any semi-axis vectors u and v (lengths included).
    pub fn in_plane(
        center: &[f64],
        u: &DVector<f64>,
        v: &DVector<f64>,
        period: f64,
    ) -> Result<Ellipse, TrajectoryError> {
        check_period(period)?;
        check_finite("the centre", center)?;
        check_finite("the axes", u.as_slice())?;
        check_finite("the axes", v.as_slice())?;
        if u.len() != center.len() || v.len() != center.len() {
            return Err(invalid("the axes must have as many coordinates as the centre".into()));
        }
        Ok(Ellipse {
            center: DVector::from_column_slice(center),
            u: u.clone(),
            v: v.clone(),
            period,
        })
    }
}

impl Path for Ellipse {
    fn dim(&self) -> usize {
        self.center.len()
    }

    fn kind(&self) -> TaskKind {
        TaskKind::Vector
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn is_closed(&self) -> bool {
        true
    }

    fn sample(&self, t: f64) -> (TaskPoint, DVector<f64>) {
        let w = TAU / self.period;
        let (s, c) = (w * t).sin_cos();
        let x = &self.center + &self.u * c + &self.v * s;
        let xdot = (&self.v * c - &self.u * s) * w;
        (TaskPoint::Vector(x), xdot)
    }
}

/// A Lissajous figure c + a·sin(p·ωt + φ)·e₁ + b·sin(q·ωt)·e₂ with integer frequencies p, q,
/// closed with period T = 2π/ω.
#[derive(Clone, Debug, PartialEq)]
pub struct Lissajous {
    center: DVector<f64>,
    amplitudes: (f64, f64),
    frequencies: (u32, u32),
    phase: f64,
    period: f64,
}

impl Lissajous {
    /// The figure in the plane of the first two coordinates.
    pub fn new(
        center: &[f64],
        amplitudes: (f64, f64),
        frequencies: (u32, u32),
        phase: f64,
        period: f64,
    ) -> Result<Lissajous, TrajectoryError> {
        check_period(period)?;
        check_finite("the centre", center)?;
        check_finite("the amplitudes and phase", &[amplitudes.0, amplitudes.1, phase])?;
        if center.len() < 2 {
            return Err(invalid("a Lissajous figure needs at least 2 coordinates".into()));
        }
        if frequencies.0 == 0 || frequencies.1 == 0 {
            return Err(invalid("Lissajous frequencies must be positive integers".into()));
        }
        Ok(Lissajous {
            center: DVector::from_column_slice(center),
            amplitudes,
            frequencies,
            phase,
            period,
        })
    }
}

impl Path for Lissajous {
    fn dim(&self) -> usize {
        self.center.len()
    }

    fn kind(&self) -> TaskKind {
        TaskKind::Vector
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn is_closed(&self) -> bool {
        true
    }

    fn sample(&self, t: f64) -> (TaskPoint, DVector<f64>) {
        let w = TAU / self.period;
        let (p, q) = (f64::from(self.frequencies.0) * w, f64::from(self.frequencies.1) * w);
        let (a, b) = self.amplitudes;
        let mut x = self.center.clone();
        let mut xdot = DVector::zeros(self.center.len());
        x[0] += a * (p * t + self.phase).sin();
        x[1] += b * (q * t).sin();
        xdot[0] = a * p * (p * t + self.phase).cos();
        xdot[1] = b * q * (q * t).cos();
        (TaskPoint::Vector(x), xdot)
    }
}

/// Straight segments through a list of points at constant speed: open (first to last point,
/// once) or closed (back to the first point, repeating). Two points make a line segment;
/// closed, it goes there and back.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    points: Vec<DVector<f64>>,
    /// Cumulative times at the points, ending at the period.
    times: Vec<f64>,
    closed: bool,
    period: f64,
}

impl Polyline {
    /// An open polyline traversed in time `duration`.
    pub fn open(points: &[Vec<f64>], duration: f64) -> Result<Polyline, TrajectoryError> {
        Polyline::new(points, duration, false)
    }

    /// A closed polyline (back to the first point) with period `period`.
    pub fn closed(points: &[Vec<f64>], period: f64) -> Result<Polyline, TrajectoryError> {
        Polyline::new(points, period, true)
    }

    /// The segment from `a` to `b`, traversed in time `duration`.
    pub fn segment(a: &[f64], b: &[f64], duration: f64) -> Result<Polyline, TrajectoryError> {
        Polyline::open(&[a.to_vec(), b.to_vec()], duration)
    }

    fn new(points: &[Vec<f64>], period: f64, closed: bool) -> Result<Polyline, TrajectoryError> {
        check_period(period)?;
        if points.len() < 2 {
            return Err(invalid(format!(
                "a polyline needs at least 2 points, got {}",
                points.len()
            )));
        }
        let m = points[0].len();
        let mut vertices: Vec<DVector<f64>> = Vec::with_capacity(points.len() + 1);
        for p in points {
            check_finite("polyline points", p)?;
            if p.len() != m || m == 0 {
                return Err(invalid("polyline points must all have the same dimension".into()));
            }
            vertices.push(DVector::from_column_slice(p));
        }
        if closed {
            vertices.push(vertices[0].clone());
        }
        let lengths: Vec<f64> = vertices.windows(2).map(|w| (&w[1] - &w[0]).norm()).collect();
        let total: f64 = lengths.iter().sum();
        if lengths.contains(&0.0) {
            return Err(invalid("consecutive polyline points must differ".into()));
        }
        let mut times = vec![0.0];
        let mut acc = 0.0;
        for l in &lengths {
            acc += l;
            times.push(period * acc / total);
        }
        if let Some(last) = times.last_mut() {
            *last = period;
        }
        Ok(Polyline { points: vertices, times, closed, period })
    }
}

impl Path for Polyline {
    fn dim(&self) -> usize {
        self.points[0].len()
    }

    fn kind(&self) -> TaskKind {
        TaskKind::Vector
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn is_closed(&self) -> bool {
        self.closed
    }

    fn sample(&self, t: f64) -> (TaskPoint, DVector<f64>) {
        let t = if self.closed { t.rem_euclid(self.period) } else { t.clamp(0.0, self.period) };
        // The segment containing t; at a corner, the outgoing one (an integrator starts there).
        let k = self.times[1..].iter().position(|&end| t < end).unwrap_or(self.times.len() - 2);
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let (a, b) = (&self.points[k], &self.points[k + 1]);
        let velocity = (b - a) / (t1 - t0);
        (TaskPoint::Vector(a + &velocity * (t - t0)), velocity)
    }

    fn breakpoints(&self) -> Vec<f64> {
        self.times[1..self.times.len() - 1].to_vec()
    }
}

/// A point held still: zero velocity.
#[derive(Clone, Debug, PartialEq)]
pub struct Constant {
    point: TaskPoint,
    period: f64,
}

impl Constant {
    /// `point`, with a nominal period.
    pub fn new(point: TaskPoint, period: f64) -> Result<Constant, TrajectoryError> {
        check_period(period)?;
        if !point.is_finite() {
            return Err(invalid("the point must be finite".into()));
        }
        Ok(Constant { point, period })
    }
}

impl Path for Constant {
    fn dim(&self) -> usize {
        self.point.dim()
    }

    fn kind(&self) -> TaskKind {
        self.point.kind()
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn is_closed(&self) -> bool {
        true
    }

    fn sample(&self, _t: f64) -> (TaskPoint, DVector<f64>) {
        (self.point.clone(), DVector::zeros(self.point.dim()))
    }
}

/// An orientation cone: R(t) = R_c(t)·R₀ with R_c = Rot(a, φ)·Rot(b, α)·Rot(a, −φ),
/// φ = 2πt/T, b ⟂ a. Every axis fixed in R₀'s frame sweeps a cone of half-angle α about a's
/// image, and the loop closes after one period. Its angular velocity is ω = φ̇·(a − R_c·a),
/// from Ṙ_c·R_cᵀ = φ̇(\[a\]× − R_c·\[a\]×·R_cᵀ).
#[derive(Clone, Debug, PartialEq)]
pub struct OrientationCone {
    axis: Unit<Vector3<f64>>,
    tilt: Rotation3<f64>,
    base: Matrix3<f64>,
    period: f64,
}

impl OrientationCone {
    /// The cone of half-angle `alpha` (radians) about `axis`, applied to the orientation
    /// `base`; the path starts at Rot(b, α)·base.
    pub fn new(
        base: Matrix3<f64>,
        axis: Vector3<f64>,
        alpha: f64,
        period: f64,
    ) -> Result<OrientationCone, TrajectoryError> {
        check_period(period)?;
        check_finite("the cone", &[axis.x, axis.y, axis.z, alpha])?;
        check_finite("the base orientation", base.as_slice())?;
        let axis = Unit::try_new(axis, 1e-12)
            .ok_or_else(|| invalid("the cone axis must be a nonzero vector".into()))?;
        // b: any unit vector perpendicular to the axis.
        let helper = if axis.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let b = Unit::new_normalize(axis.cross(&helper));
        Ok(OrientationCone { axis, tilt: Rotation3::from_axis_angle(&b, alpha), base, period })
    }

    fn cone(&self, t: f64) -> (Matrix3<f64>, f64) {
        let phi_dot = TAU / self.period;
        let spin = Rotation3::from_axis_angle(&self.axis, phi_dot * t);
        (*(spin * self.tilt * spin.inverse()).matrix(), phi_dot)
    }
}

impl Path for OrientationCone {
    fn dim(&self) -> usize {
        3
    }

    fn kind(&self) -> TaskKind {
        TaskKind::Orientation
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn is_closed(&self) -> bool {
        true
    }

    fn sample(&self, t: f64) -> (TaskPoint, DVector<f64>) {
        let (rc, phi_dot) = self.cone(t);
        let a = self.axis.into_inner();
        let w = (a - rc * a) * phi_dot;
        (TaskPoint::Orientation(rc * self.base), DVector::from_column_slice(w.as_slice()))
    }
}

/// A pose path: a position path (vector, m = 3) and an orientation path with one period;
/// closed when both parts are (an open segment with a held orientation is an open pose path).
pub struct PosePath {
    position: Box<dyn Path + Send + Sync>,
    orientation: Box<dyn Path + Send + Sync>,
}

impl PosePath {
    /// Combines the two; they must have the same period.
    pub fn new(
        position: Box<dyn Path + Send + Sync>,
        orientation: Box<dyn Path + Send + Sync>,
    ) -> Result<PosePath, TrajectoryError> {
        if position.kind() != TaskKind::Vector || position.dim() != 3 {
            return Err(invalid("the position part of a pose path must be a 3-vector path".into()));
        }
        if orientation.kind() != TaskKind::Orientation {
            return Err(invalid(
                "the orientation part of a pose path must be an orientation".into(),
            ));
        }
        let (a, b) = (position.period(), orientation.period());
        if (a - b).abs() > 1e-12 * a.max(b) {
            return Err(invalid(format!(
                "the position and orientation parts need the same period (got {a} and {b})"
            )));
        }
        Ok(PosePath { position, orientation })
    }
}

impl Path for PosePath {
    fn dim(&self) -> usize {
        6
    }

    fn kind(&self) -> TaskKind {
        TaskKind::Pose
    }

    fn period(&self) -> f64 {
        self.position.period()
    }

    fn is_closed(&self) -> bool {
        self.position.is_closed() && self.orientation.is_closed()
    }

    fn sample(&self, t: f64) -> (TaskPoint, DVector<f64>) {
        let (p, v) = self.position.sample(t);
        let (r, w) = self.orientation.sample(t);
        let position = match p {
            TaskPoint::Vector(p) if p.len() == 3 => Vector3::new(p[0], p[1], p[2]),
            _ => Vector3::repeat(f64::NAN),
        };
        let rotation = match r {
            TaskPoint::Orientation(r) => r,
            _ => Matrix3::repeat(f64::NAN),
        };
        let xdot = DVector::from_iterator(6, v.iter().chain(w.iter()).copied());
        (TaskPoint::Pose { position, rotation }, xdot)
    }

    fn breakpoints(&self) -> Vec<f64> {
        let mut b = self.position.breakpoints();
        b.extend(self.orientation.breakpoints());
        b.sort_by(f64::total_cmp);
        b
    }
}

/// Any closure t ↦ (x(t), ẋ(t)).
pub struct FnPath<F> {
    f: F,
    dim: usize,
    kind: TaskKind,
    period: f64,
    closed: bool,
}

impl<F> FnPath<F>
where
    F: Fn(f64) -> (TaskPoint, DVector<f64>),
{
    /// A path of `dim` task velocities of kind `kind`, with one cycle lasting `period`.
    pub fn new(
        f: F,
        dim: usize,
        kind: TaskKind,
        period: f64,
        closed: bool,
    ) -> Result<FnPath<F>, TrajectoryError> {
        check_period(period)?;
        Ok(FnPath { f, dim, kind, period, closed })
    }
}

impl<F> Path for FnPath<F>
where
    F: Fn(f64) -> (TaskPoint, DVector<f64>),
{
    fn dim(&self) -> usize {
        self.dim
    }

    fn kind(&self) -> TaskKind {
        self.kind
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn is_closed(&self) -> bool {
        self.closed
    }

    fn sample(&self, t: f64) -> (TaskPoint, DVector<f64>) {
        (self.f)(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẋ against central differences of x (error ≈ h²·x‴/6 ≈ 1e-9 for h = 1e-4).
    #[track_caller]
    fn check_velocity(path: &dyn Path) {
        let h = 1e-4;
        for k in 0..17 {
            let t = path.period() * (k as f64 + 0.31) / 17.0;
            let (_, v) = path.sample(t);
            let (plus, _) = path.sample(t + h);
            let (minus, _) = path.sample(t - h);
            let fd = plus.minus(&minus).unwrap() / (2.0 * h);
            assert!((fd - &v).norm() < 1e-6 * v.norm().max(1.0), "t = {t}: {v} vs fd");
        }
    }

    #[test]
    fn velocities_are_derivatives() {
        check_velocity(&Ellipse::circle(&[1.5, 0.0], 0.5, 2.0).unwrap());
        check_velocity(&Ellipse::new(&[1.0, 0.2, 0.3], 0.5, 0.2, 3.0).unwrap());
        check_velocity(&Lissajous::new(&[1.0, 1.0], (0.3, 0.2), (1, 2), 0.5, 4.0).unwrap());
        check_velocity(
            &Polyline::closed(&[vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 1.0]], 3.0).unwrap(),
        );
        let cone = OrientationCone::new(Matrix3::identity(), Vector3::new(0.2, 0.1, 1.0), 0.3, 2.0);
        check_velocity(&cone.unwrap());
        let pose = PosePath::new(
            Box::new(Ellipse::circle(&[0.5, 0.0, 0.4], 0.1, 5.0).unwrap()),
            Box::new(OrientationCone::new(Matrix3::identity(), Vector3::z(), 0.2, 5.0).unwrap()),
        );
        check_velocity(&pose.unwrap());
    }

    #[test]
    fn closed_paths_close_and_open_ones_end() {
        let paths: Vec<Box<dyn Path>> = vec![
            Box::new(Ellipse::circle(&[1.5, 0.0], 0.5, 2.0).unwrap()),
            Box::new(Lissajous::new(&[1.0, 1.0], (0.3, 0.2), (3, 2), 0.5, 4.0).unwrap()),
            Box::new(Polyline::closed(&[vec![0.0, 0.0], vec![1.0, 0.0]], 3.0).unwrap()),
            Box::new(OrientationCone::new(Matrix3::identity(), Vector3::z(), 0.4, 2.0).unwrap()),
        ];
        for p in &paths {
            let (a, _) = p.sample(0.0);
            let (b, _) = p.sample(p.period());
            assert!(b.minus(&a).unwrap().norm() < 1e-12);
        }
        let seg = Polyline::segment(&[-1.0, 0.0], &[1.0, 0.0], 2.0).unwrap();
        assert!(!seg.is_closed());
        let (end, v) = seg.sample(2.0);
        assert_eq!(end, TaskPoint::Vector(DVector::from_vec(vec![1.0, 0.0])));
        assert_eq!(v.as_slice(), &[1.0, 0.0]);
        let square = Polyline::closed(&[vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 1.0]], 3.0);
        assert_eq!(square.unwrap().breakpoints().len(), 2);
    }

    #[test]
    fn bad_paths_are_errors() {
        assert!(Ellipse::circle(&[0.0, 0.0], -1.0, 1.0).is_err());
        assert!(Ellipse::circle(&[0.0, f64::NAN], 1.0, 1.0).is_err());
        assert!(Ellipse::circle(&[0.0, 0.0], 1.0, 0.0).is_err());
        assert!(Ellipse::circle(&[0.0], 1.0, 1.0).is_err());
        assert!(Polyline::open(&[vec![0.0, 0.0]], 1.0).is_err());
        assert!(Polyline::open(&[vec![0.0, 0.0], vec![0.0, 0.0]], 1.0).is_err());
        assert!(Lissajous::new(&[0.0, 0.0], (1.0, 1.0), (0, 1), 0.0, 1.0).is_err());
        assert!(OrientationCone::new(Matrix3::identity(), Vector3::zeros(), 0.1, 1.0).is_err());
    }
}
