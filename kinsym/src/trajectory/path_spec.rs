//! The path mini-language of `kinsym simulate --path`: `KIND:NUMBERS`, with the meaning of the
//! numbers fixed by the task. Vector tasks (m coordinates): `circle:C1,…,Cm,R`,
//! `ellipse:C1,…,Cm,A,B`, `line:A1,…,Am,B1,…,Bm` (open), `polyline:X,Y;X,Y;…` (open),
//! `polygon:X,Y;…` (closed), `lissajous:C1,…,Cm,AX,AY,P,Q`. Orientation tasks:
//! `cone:ALPHA[,AX,AY,AZ]` about the reference orientation. Pose tasks: the position paths in 3
//! coordinates at the reference orientation, or `cone:…` at the reference position.
//!
//! ```
//! use kinsym::solve::TaskKind;
//! use kinsym::trajectory::{Path, PathSpec};
//! use nalgebra::{Matrix3, Vector3};
//! let spec: PathSpec = "circle:1.5,0,0.5".parse().unwrap();
//! let reference = (Vector3::zeros(), Matrix3::identity());
//! let path = spec.build(TaskKind::Vector, 2, std::f64::consts::TAU, reference).unwrap();
//! assert!(path.is_closed());
//! ```

use std::f64::consts::TAU;
use std::str::FromStr;

use nalgebra::{DVector, Matrix3, Vector3};

use super::path::{Constant, Ellipse, Lissajous, OrientationCone, Path, Polyline, PosePath};
use super::TrajectoryError;
use crate::solve::{TaskKind, TaskPoint};

/// A path as written, `KIND:NUMBERS`; [`PathSpec::build`] gives it a meaning for a task.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PathSpec {
    kind: String,
    body: String,
}

/// Why a path text could not be read or built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PathSpecError {
    /// The text is malformed: `kind` names the path kind when the fault is in its numbers.
    #[error("{}{message}", kind.as_ref().map(|k| format!("{k}: ")).unwrap_or_default())]
    Syntax {
        /// The path kind, when known.
        kind: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// The numbers are well formed but do not make a path (a zero radius, a repeated point…).
    #[error(transparent)]
    Path(#[from] TrajectoryError),
}

/// A boxed path that can be shared between the threads that run the laws.
pub type BoxedPath = Box<dyn Path + Send + Sync>;

impl FromStr for PathSpec {
    type Err = PathSpecError;

    fn from_str(text: &str) -> Result<PathSpec, PathSpecError> {
        let (kind, body) = text.split_once(':').ok_or_else(|| PathSpecError::Syntax {
            kind: None,
            message: format!("expected KIND:NUMBERS such as circle:1.5,0,0.5, got '{text}'"),
        })?;
        Ok(PathSpec { kind: kind.trim().to_owned(), body: body.to_owned() })
    }
}

impl PathSpec {
    /// The path kind as written (`circle`, `cone`, …).
    pub fn kind(&self) -> &str {
        &self.kind
    }

    fn error(&self, message: String) -> PathSpecError {
        PathSpecError::Syntax { kind: Some(self.kind.clone()), message }
    }

    /// The path for a task of `kind` with `m` coordinates, one cycle lasting `period`;
    /// `reference` (position, orientation) anchors orientation and pose paths.
    pub fn build(
        &self,
        kind: TaskKind,
        m: usize,
        period: f64,
        reference: (Vector3<f64>, Matrix3<f64>),
    ) -> Result<BoxedPath, PathSpecError> {
        Ok(match kind {
            TaskKind::Vector => self.vector(m, period)?,
            TaskKind::Orientation => match self.kind.as_str() {
                "cone" => self.cone(reference.1, period)?,
                other => {
                    return Err(PathSpecError::Syntax {
                        kind: None,
                        message: format!(
                            "the orientation task takes cone:ALPHA[,AX,AY,AZ], got '{other}'"
                        ),
                    })
                }
            },
            TaskKind::Pose => {
                let (p, r) = reference;
                if self.kind == "cone" {
                    let position = TaskPoint::Vector(DVector::from_column_slice(p.as_slice()));
                    Box::new(PosePath::new(
                        Box::new(Constant::new(position, period)?),
                        self.cone(r, period)?,
                    )?)
                } else {
                    // The orientation is held; the pose path is open if the position path is.
                    let position = self.vector(3, period)?;
                    let orientation = Box::new(Constant::new(TaskPoint::Orientation(r), period)?);
                    Box::new(PosePath::new(position, orientation)?)
                }
            }
        })
    }

    /// A comma-separated list of finite numbers.
    fn list(&self, text: &str) -> Result<Vec<f64>, PathSpecError> {
        text.split(',')
            .map(|s| {
                let s = s.trim();
                let v: f64 = s.parse().map_err(|_| self.error(format!("'{s}' is not a number")))?;
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(self.error(format!("'{s}' is not finite")))
                }
            })
            .collect()
    }

    /// The numbers of the body, their count one of `counts`.
    fn numbers(&self, counts: &[usize], meaning: &str) -> Result<Vec<f64>, PathSpecError> {
        let v = self.list(&self.body)?;
        if !counts.contains(&v.len()) {
            return Err(self.error(format!("expected {meaning}, got {} numbers", v.len())));
        }
        Ok(v)
    }

    /// Points of `dim` coordinates separated by ';'.
    fn points(&self, dim: usize) -> Result<Vec<Vec<f64>>, PathSpecError> {
        self.body
            .split(';')
            .map(|p| {
                let v = self.list(p)?;
                if v.len() != dim {
                    return Err(
                        self.error(format!("each point needs {dim} coordinates, got {}", v.len()))
                    );
                }
                Ok(v)
            })
            .collect()
    }

    /// A vector path in `dim` coordinates.
    fn vector(&self, dim: usize, period: f64) -> Result<BoxedPath, PathSpecError> {
        let path: BoxedPath = match self.kind.as_str() {
            "circle" => {
                let v = self.numbers(&[dim + 1], &format!("{dim} centre coordinates and a radius"))?;
                Box::new(Ellipse::circle(&v[..dim], v[dim], period)?)
            }
            "ellipse" => {
                let v =
                    self.numbers(&[dim + 2], &format!("{dim} centre coordinates and two semi-axes"))?;
                Box::new(Ellipse::new(&v[..dim], v[dim], v[dim + 1], period)?)
            }
            "line" => {
                let v = self.numbers(&[2 * dim], &format!("two points of {dim} coordinates"))?;
                Box::new(Polyline::segment(&v[..dim], &v[dim..], period)?)
            }
            "polyline" => Box::new(Polyline::open(&self.points(dim)?, period)?),
            "polygon" => Box::new(Polyline::closed(&self.points(dim)?, period)?),
            "lissajous" => {
                let v = self
                    .numbers(&[dim + 4], &format!("{dim} centre coordinates, AX, AY, P, Q"))?;
                let freq = |x: f64| {
                    if x >= 1.0 && x.fract() == 0.0 && x <= 1000.0 {
                        Ok(x as u32)
                    } else {
                        Err(self.error(format!(
                            "frequencies must be whole numbers from 1, got {x}"
                        )))
                    }
                };
                let (p, q) = (freq(v[dim + 2])?, freq(v[dim + 3])?);
                Box::new(Lissajous::new(&v[..dim], (v[dim], v[dim + 1]), (p, q), TAU / 4.0, period)?)
            }
            // `cone` is an orientation path: it is offered only for orientation and pose tasks.
            "cone" => return Err(self.error(format!(
                "an orientation path, but this task has {dim} coordinates, not an orientation; known here: circle, ellipse, line, polyline, polygon, lissajous"
            ))),
            other => return Err(PathSpecError::Syntax {
                kind: None,
                message: format!(
                    "unknown path '{other}'; known: circle, ellipse, line, polyline, polygon, lissajous, and cone for orientation and pose tasks"
                ),
            }),
        };
        Ok(path)
    }

    /// An orientation cone about the reference orientation.
    fn cone(&self, reference: Matrix3<f64>, period: f64) -> Result<BoxedPath, PathSpecError> {
        let v = self.numbers(&[1, 4], "ALPHA or ALPHA,AX,AY,AZ")?;
        let axis = if v.len() == 4 { Vector3::new(v[1], v[2], v[3]) } else { Vector3::z() };
        Ok(Box::new(OrientationCone::new(reference, axis, v[0], period)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn build(text: &str, kind: TaskKind, m: usize) -> Result<BoxedPath, PathSpecError> {
        let reference = (Vector3::new(0.1, 0.2, 0.3), Matrix3::identity());
        text.parse::<PathSpec>()?.build(kind, m, TAU, reference)
    }

    #[test]
    fn vector_paths_start_where_their_numbers_say() {
        let circle = build("circle:1.5,0,0.5", TaskKind::Vector, 2).unwrap();
        assert!(circle.is_closed());
        let (x0, _) = circle.sample(0.0);
        let TaskPoint::Vector(x0) = x0 else { panic!("a vector path") };
        // A circle about (1.5, 0) of radius 0.5: its start is at distance 0.5 from the centre.
        assert!(((x0[0] - 1.5).hypot(x0[1]) - 0.5).abs() < 1e-15, "{x0}");
        let line = build("line:0,0,1,2", TaskKind::Vector, 2).unwrap();
        assert!(!line.is_closed());
        let (end, _) = line.sample(TAU);
        let TaskPoint::Vector(end) = end else { panic!("a vector path") };
        assert!((end[0] - 1.0).abs() < 1e-12 && (end[1] - 2.0).abs() < 1e-12, "{end}");
        assert!(build("polygon:0,0;1,0;1,1", TaskKind::Vector, 2).unwrap().is_closed());
        assert!(build("lissajous:0,0,1,1,1,2", TaskKind::Vector, 2).unwrap().is_closed());
    }

    #[test]
    fn pose_paths_hold_the_reference_orientation_or_position() {
        let p = build("circle:0,0,0,0.1", TaskKind::Pose, 6).unwrap();
        let (x, _) = p.sample(1.0);
        let TaskPoint::Pose { rotation: r, .. } = x else { panic!("a pose path") };
        assert!((r - Matrix3::identity()).norm() < 1e-15);
        let cone = build("cone:0.2", TaskKind::Pose, 6).unwrap();
        let (x, _) = cone.sample(1.0);
        let TaskPoint::Pose { position: pos, .. } = x else { panic!("a pose path") };
        assert!((pos - Vector3::new(0.1, 0.2, 0.3)).norm() < 1e-15);
    }

    #[test]
    fn errors_name_the_kind_and_the_fault() {
        let message = |text: &str, kind: TaskKind, m: usize| match build(text, kind, m) {
            Ok(_) => panic!("{text} builds"),
            Err(e) => e.to_string(),
        };
        assert_eq!(
            message("circle", TaskKind::Vector, 2),
            "expected KIND:NUMBERS such as circle:1.5,0,0.5, got 'circle'"
        );
        assert_eq!(
            message("circle:1,2", TaskKind::Vector, 2),
            "circle: expected 2 centre coordinates and a radius, got 2 numbers"
        );
        assert_eq!(message("circle:1,x,2", TaskKind::Vector, 2), "circle: 'x' is not a number");
        assert_eq!(
            message("polyline:0,0;1", TaskKind::Vector, 2),
            "polyline: each point needs 2 coordinates, got 1"
        );
        assert!(message("spiral:1", TaskKind::Vector, 2).starts_with("unknown path 'spiral'"));
        assert!(message("cone:0.1", TaskKind::Vector, 3).starts_with("cone: an orientation path"));
        assert!(message("circle:0,0,0,1", TaskKind::Orientation, 3)
            .starts_with("the orientation task takes cone"));
        assert!(message("lissajous:0,0,1,1,0.5,2", TaskKind::Vector, 2).contains("whole numbers"));
    }
}
