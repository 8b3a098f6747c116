//! A problem: robot, task and objective, and the one path from it to a [`Derivation`].
//!
//! Every front end — the CLI's subcommands, `kinsym paper`, build-time emission from spec files
//! and `#[derive(Solver)]` — states its problem as a [`ProblemSpec`] and calls
//! [`ProblemSpec::derive`], so that loading, the default task, relative paths and the errors
//! (with which part of the problem is at fault) are the same everywhere.

use std::path::Path;

use crate::derivation::{Derivation, DerivationError};
use crate::expr::Graph;
use crate::kinematics::{Chain, KinematicsError, Task};
use crate::objective::{Objective, ObjectiveError};

/// What to derive: a robot, optionally the links that bound it and a task, and an objective.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ProblemSpec {
    /// A preset (`planar3r`, `planar:1,0.8,0.5`, …), a `.toml` spec or a `.urdf` file.
    pub robot: String,
    /// The URDF base link (the root when absent).
    pub base: Option<String>,
    /// The URDF tip link (the only leaf when absent).
    pub tip: Option<String>,
    /// The task; the robot's own when absent (pose for URDF).
    pub task: Option<Task>,
    /// The objective (see [`Objective::parse`]).
    pub objective: String,
}

/// The part of a problem an error is about, so that a front end can point at it (the derive
/// macro puts the error on that attribute's span).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The robot (or its base/tip links).
    Robot,
    /// The task.
    Task,
    /// The objective.
    Objective,
}

/// Why a problem could not be derived. The messages are those of the underlying errors.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ProblemError {
    /// The robot could not be loaded.
    #[error(transparent)]
    Robot(KinematicsError),
    /// The task does not fit the robot.
    #[error(transparent)]
    Task(KinematicsError),
    /// The objective is malformed.
    #[error(transparent)]
    Objective(#[from] ObjectiveError),
    /// The derivation failed (no redundancy, a constant objective, too many joints…).
    #[error(transparent)]
    Derivation(#[from] DerivationError),
}

impl ProblemError {
    /// The part of the problem at fault.
    pub fn part(&self) -> Part {
        match self {
            ProblemError::Robot(_) => Part::Robot,
            ProblemError::Task(_) => Part::Task,
            ProblemError::Objective(_) => Part::Objective,
            ProblemError::Derivation(e) => match e {
                DerivationError::NoRedundancy { .. }
                | DerivationError::RankDeficientTask { .. } => Part::Task,
                DerivationError::TooManyJoints { .. } => Part::Robot,
                _ => Part::Objective,
            },
        }
    }
}

/// A derived problem: the chain (for drawing the arm, numeric views) and the derivation.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The kinematic chain as loaded.
    pub chain: Chain,
    /// Everything derived for the task and objective.
    pub derivation: Derivation,
}

/// Whether a robot value names a file (a `.toml` spec or a `.urdf`, in any letter case) rather
/// than a preset.
pub(crate) fn is_robot_file(robot: &str) -> bool {
    let lower = robot.to_ascii_lowercase();
    lower.ends_with(".toml") || lower.ends_with(".urdf")
}

impl ProblemSpec {
    /// A problem on a robot's own task.
    pub fn new(robot: impl Into<String>, objective: impl Into<String>) -> ProblemSpec {
        ProblemSpec { robot: robot.into(), objective: objective.into(), ..ProblemSpec::default() }
    }

    /// With a task other than the robot's own.
    #[must_use]
    pub fn with_task(mut self, task: Task) -> ProblemSpec {
        self.task = Some(task);
        self
    }

    /// With a robot file named relative to `dir` (a spec file's directory, a crate's manifest
    /// directory); presets and absolute paths are left as they are.
    #[must_use]
    pub fn relative_to(mut self, dir: &Path) -> ProblemSpec {
        if is_robot_file(&self.robot) {
            self.robot = dir.join(&self.robot).to_string_lossy().into_owned();
        }
        self
    }

    /// The robot file the problem names (as `is_robot_file` tells: a `.toml` or `.urdf` name), `None` for a preset: the
    /// file a build reads, and so must track.
    pub fn robot_file(&self) -> Option<&Path> {
        is_robot_file(&self.robot).then(|| Path::new(&self.robot))
    }

    /// Loads the robot, selects the task and derives everything for the objective.
    pub fn derive(&self, graph: &mut Graph) -> Result<Loaded, ProblemError> {
        let (chain, default_task) =
            Chain::load(graph, &self.robot, self.base.as_deref(), self.tip.as_deref())
                .map_err(ProblemError::Robot)?;
        let model =
            chain.model(graph, self.task.unwrap_or(default_task)).map_err(ProblemError::Task)?;
        let objective = Objective::parse(&self.objective)?;
        let derivation = Derivation::new(graph, model, objective)?;
        Ok(Loaded { chain, derivation })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derives_a_preset_on_its_own_task_and_on_another() {
        let mut g = Graph::new();
        let d = ProblemSpec::new("planar3r", "sin_sq(2,3)").derive(&mut g).unwrap().derivation;
        assert_eq!((d.model.dof(), d.model.task_dim(), d.model.task), (3, 2, Task::PlanarPosition));
        let spec = ProblemSpec::new("planar4r", "sin_sq(2,3)").with_task(Task::PlanarPose);
        let d = spec.derive(&mut g).unwrap().derivation;
        assert_eq!((d.model.task_dim(), d.redundancy()), (3, 1));
    }

    #[test]
    fn errors_name_the_part_at_fault() {
        let mut g = Graph::new();
        let part = |spec: ProblemSpec, g: &mut Graph| spec.derive(g).unwrap_err().part();
        assert_eq!(part(ProblemSpec::new("no_such_robot", "sin_sq(2,3)"), &mut g), Part::Robot);
        assert_eq!(part(ProblemSpec::new("planar3r", "sin_sq(2,"), &mut g), Part::Objective);
        // A planar pose task leaves a 3R no redundancy.
        let no_redundancy = ProblemSpec::new("planar3r", "sin_sq(2,3)").with_task(Task::PlanarPose);
        assert_eq!(part(no_redundancy, &mut g), Part::Task);
        // A spatial task on a planar chain.
        let spatial = ProblemSpec::new("planar3r", "sin_sq(2,3)").with_task(Task::Orientation);
        assert!(matches!(part(spatial, &mut g), Part::Task));
    }

    #[test]
    fn relative_robot_files_are_joined_and_presets_kept() {
        let dir = Path::new("/specs");
        let file = ProblemSpec::new("robots/arm.TOML", "g").relative_to(dir);
        assert_eq!(file.robot, Path::new("/specs/robots/arm.TOML").to_string_lossy());
        assert_eq!(ProblemSpec::new("planar3r", "g").relative_to(dir).robot, "planar3r");
        assert_eq!(file.robot_file(), Some(Path::new("/specs/robots/arm.TOML")));
        assert_eq!(ProblemSpec::new("planar3r", "g").robot_file(), None);
        assert!(ProblemSpec::new("arm.Urdf", "g").robot_file().is_some());
    }
}
