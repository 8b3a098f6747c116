//! Robots as serial chains, and the symbolic task model (f, J) the derivation starts from.
//!
//! A [`Chain`] is a sequence of fixed transforms and joints (revolute or prismatic about a unit
//! axis of the current frame), built from a planar description, a Denavit–Hartenberg table
//! (standard or modified), a TOML spec, a URDF file or a named preset. [`Chain::model`] turns a
//! chain and a [`Task`] into a [`TaskModel`]: the symbolic forward kinematics and the task
//! Jacobian as expressions of one [`crate::Graph`], with joint angles named `q1 … qn`.
//!
//! Submodules, lowest first: `transform` (symbolic rigid transforms and their product),
//! `param` (exact numbers from floats and text), `chain` (the chain and its builder), `dh`,
//! `urdf`, `spec` (TOML), `presets`, and `model` (forward kinematics and Jacobians). Nothing
//! here reads files except [`Chain::load`].
//!
//! # Example
//! ```
//! use kinsym::{kinematics::Chain, print, simplify, Graph};
//! let mut g = Graph::new();
//! let (chain, task) = Chain::preset(&mut g, "planar3r").unwrap();
//! let model = chain.model(&mut g, task).unwrap();
//! let x = model.f.as_ref().unwrap()[0];
//! assert_eq!(print::unicode(&g, x), "cos q1 + cos(q1+q2) + cos(q1+q2+q3)");
//! assert_eq!(model.redundancy(), 1);
//! ```

mod chain;
mod dh;
pub(crate) mod error;
mod model;
mod param;
mod presets;
mod spec;
#[cfg(test)]
mod testkit;
mod transform;
mod urdf;

pub use chain::{Chain, Element, Joint};
pub use dh::{DhConvention, DhRow};
pub use error::KinematicsError;
pub(crate) use error::Line;
pub use presets::PRESET_NAMES;
pub use transform::{sin_cos, Transform, Vec3};

use crate::expr::{ExprId, SymbolId};

/// Revolute or prismatic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the joint axis by `q` radians.
    Revolute,
    /// Translation along the joint axis by `q`.
    Prismatic,
}

/// Which end-effector coordinates are controlled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Task {
    /// x, y of the tip in the base plane (m = 2); the chain must be planar about z.
    PlanarPosition,
    /// x, y and the angle φ of the tip in the plane (m = 3).
    PlanarPose,
    /// x, y, z of the tip (m = 3).
    Position,
    /// Orientation only; J is the angular part of the geometric Jacobian (m = 3).
    Orientation,
    /// Full pose; J is the geometric Jacobian, linear rows first (m = 6), as Pinocchio's
    /// LOCAL_WORLD_ALIGNED convention: the twist of the tip origin in base coordinates.
    Pose,
}

impl Task {
    /// The task dimension m.
    pub fn dim(self) -> usize {
        match self {
            Task::PlanarPosition => 2,
            Task::PlanarPose | Task::Position | Task::Orientation => 3,
            Task::Pose => 6,
        }
    }

    /// The name used on the command line and in specs.
    pub fn name(self) -> &'static str {
        match self {
            Task::PlanarPosition => "planar-position",
            Task::PlanarPose => "planar-pose",
            Task::Position => "position",
            Task::Orientation => "orientation",
            Task::Pose => "pose",
        }
    }

    /// The task coordinates in order (the rows of J, the entries of ẋ), for documentation.
    /// Linear quantities are those of the tip point, the origin of the tip frame; everything
    /// is in base coordinates, as [`Chain::model`] builds J.
    pub fn coordinates(self) -> &'static str {
        match self {
            Task::PlanarPosition => {
                "ẋ = (ẋ, ẏ), the velocity of the tip point in the base xy plane"
            }
            Task::PlanarPose => {
                "ẋ = (ẋ, ẏ, φ̇), the velocity of the tip point in the base xy plane, then the rate \
                 of the tip angle φ about the base z axis"
            }
            Task::Position => "ẋ = (ẋ, ẏ, ż), the velocity of the tip point in the base frame",
            Task::Orientation => "ẋ = ω, the angular velocity of the tip in the base frame",
            Task::Pose => {
                "ẋ = (v, ω), the twist in the base frame: the linear velocity v of the tip point \
                 first, then the angular velocity ω"
            }
        }
    }

    /// Every task, in a fixed order.
    pub const ALL: [Task; 5] =
        [Task::PlanarPosition, Task::PlanarPose, Task::Position, Task::Orientation, Task::Pose];

    /// The task with this command-line name.
    pub fn from_name(name: &str) -> Option<Task> {
        Task::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// The symbolic forward kinematics of a chain for one task.
#[derive(Clone, Debug)]
pub struct TaskModel {
    /// The task.
    pub task: Task,
    /// The joint variables `q1 … qn`, in chain order.
    pub joints: Vec<SymbolId>,
    /// Joint names as given by the source (URDF joint names, or `q1 …`).
    pub joint_names: Vec<String>,
    /// Joint limits (lower, upper) where known.
    pub limits: Vec<Option<(f64, f64)>>,
    /// The same limits as exact constant expressions ([`Joint::exact_limits`]); a model built
    /// by hand may leave them `None`, and then the exact decimals of `limits` stand in.
    pub exact_limits: Vec<Option<(ExprId, ExprId)>>,
    /// The task function x = f(q) when it is a vector (planar tasks and `Position`); `None` for
    /// `Orientation` and `Pose`, whose velocities are not derivatives of a coordinate vector.
    pub f: Option<Vec<ExprId>>,
    /// The task Jacobian, m rows of n entries.
    pub jacobian: Vec<Vec<ExprId>>,
    /// A matrix T(q)·J with det T = 1, so with the same maximal minors as J (the same n_J, Z,
    /// det JJᵀ and, extended by ∂G/∂q, det J_e), written as far smaller expressions: the
    /// geometric Jacobian with rows in the coordinates of a frame in the middle of the chain
    /// (T a rotation) and, for a pose, linear rows about a point of the chain rather than the
    /// tip (T = [[I, [p − p']×], [0, I]]), so that each column involves only the joints
    /// between its joint and that frame. Of the frames and points, the one whose n_J lowers
    /// to the cheapest program (and agrees with J's at sample points); for the iiwa 14 it cuts
    /// the emitted G from 800 operations to 52 with `joint_centering` and from 2 744 to 170
    /// with `manipulability2`. The derivation builds its minors on it; J itself is still the
    /// task's. Equal to J for planar tasks, without redundancy, and where no candidate is
    /// cheaper. It is computed from the chain with J: a model whose `jacobian` is edited by
    /// hand must set it too (to J itself, if nothing better is known).
    pub compact_jacobian: Vec<Vec<ExprId>>,
    /// Tip position in the base frame.
    pub position: [ExprId; 3],
    /// Tip orientation in the base frame (rows of the rotation matrix).
    pub rotation: [[ExprId; 3]; 3],
}

impl TaskModel {
    /// The number of joints n.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The task dimension m.
    pub fn task_dim(&self) -> usize {
        self.jacobian.len()
    }

    /// The degree of redundancy r = n − m.
    pub fn redundancy(&self) -> isize {
        self.dof() as isize - self.task_dim() as isize
    }
}
