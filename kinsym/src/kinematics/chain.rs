//! The serial chain: fixed transforms and joints in order from the base to the tip.
//!
//! Every source of robots (planar lengths, DH tables, URDF, TOML specs, presets) ends in a
//! [`ChainBuilder`], which folds consecutive fixed transforms into one and drops identities,
//! so that chains describing the same geometry the same way are equal element for element, and
//! the forward kinematics multiplies as few matrices as possible. A [`Chain`] checks its own
//! invariants when it is finished: at least one joint, unique and non-blank joint names.

use rustc_hash::FxHashSet;

use super::transform::{self, Transform, Vec3};
use super::{JointKind, KinematicsError, Task};
use crate::expr::{ExprId, Graph};

/// One joint of a chain: a motion about (revolute) or along (prismatic) a unit axis of the
/// current frame, by the joint variable plus a constant offset.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The name given by the source (a URDF joint name), or `qN`.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// The unit axis, in the frame just before the joint.
    pub axis: Vec3,
    /// The joint coordinate at q = 0: the DH θ₀ (revolute) or d₀ (prismatic), usually 0.
    pub offset: ExprId,
    /// Position limits (lower, upper), in radians or metres, where known.
    pub limits: Option<(f64, f64)>,
    /// The same limits as exact constant expressions, as the source wrote them (a spec's
    /// `"pi/2"` stays π/2; URDF's decimals are exact rationals): `Some` exactly when `limits`
    /// is, with `limits` their values. Symbolic quantities such as `joint_centering`'s
    /// midpoints are built from these, so they print as the author wrote them.
    pub exact_limits: Option<(ExprId, ExprId)>,
}

impl Joint {
    /// The motion of the joint at joint variable `q`: the rotation by `q + offset` about the
    /// axis, or the translation by `q + offset` along it.
    pub fn motion(&self, graph: &mut Graph, q: ExprId) -> Transform {
        let amount = graph.add(&[q, self.offset]);
        match self.kind {
            JointKind::Revolute => Transform::rotation_about(graph, self.axis, amount),
            JointKind::Prismatic => {
                let t = transform::scale(graph, amount, &self.axis);
                Transform::translation(graph, t)
            }
        }
    }
}

/// One element of a chain.
#[derive(Clone, Debug, PartialEq)]
pub enum Element {
    /// A constant transform (link geometry, a folded fixed joint, a tool frame).
    Fixed(Transform),
    /// A joint.
    Joint(Joint),
}

/// A serial chain: elements from the base frame to the tip frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    name: String,
    elements: Vec<Element>,
    default_task: Option<Task>,
}

impl Chain {
    /// A chain of the given elements; fails without joints, with a blank joint name or with
    /// duplicate joint names.
    pub fn new(name: &str, elements: Vec<Element>) -> Result<Chain, KinematicsError> {
        let mut seen = FxHashSet::default();
        for joint in elements.iter().filter_map(|e| match e {
            Element::Joint(j) => Some(j),
            Element::Fixed(_) => None,
        }) {
            if joint.name.trim().is_empty() {
                return Err(KinematicsError::EmptyJointName);
            }
            if !seen.insert(joint.name.as_str()) {
                return Err(KinematicsError::DuplicateJoint(joint.name.clone()));
            }
        }
        if seen.is_empty() {
            return Err(KinematicsError::NoJoints);
        }
        Ok(Chain { name: name.to_owned(), elements, default_task: None })
    }

    /// The planar chain of the paper's Fig. 3.1: joint i turns about z, then link i translates
    /// along the new x by `lengths[i]` (a constant or a symbol such as `r1`).
    ///
    /// # Example
    /// ```
    /// use kinsym::{kinematics::{Chain, Task}, Graph};
    /// let mut g = Graph::new();
    /// let lengths = [g.int(1), g.symbol("r2")];
    /// let chain = Chain::planar(&mut g, &lengths).unwrap();
    /// let model = chain.model(&mut g, Task::PlanarPosition).unwrap();
    /// assert_eq!((model.dof(), model.task_dim()), (2, 2));
    /// ```
    ///
    /// A length that is exactly zero is an error ([`KinematicsError::ZeroLength`]).
    pub fn planar(graph: &mut Graph, lengths: &[ExprId]) -> Result<Chain, KinematicsError> {
        let names: Vec<String> = (1..=lengths.len()).map(|i| format!("q{i}")).collect();
        if let Some(i) =
            lengths.iter().position(|&l| graph.as_const(l).is_some_and(|c| c.is_zero()))
        {
            return Err(KinematicsError::zero_length(i, &names));
        }
        let mut builder = ChainBuilder::default();
        let z = transform::unit(graph, 2);
        let zero = graph.int(0);
        for (i, &length) in lengths.iter().enumerate() {
            builder.joint(Joint {
                name: format!("q{}", i + 1),
                kind: JointKind::Revolute,
                axis: z,
                offset: zero,
                limits: None,
                exact_limits: None,
            });
            let link = Transform::translation(graph, [length, zero, zero]);
            builder.fixed(graph, link);
        }
        builder.finish("planar", Some(Task::PlanarPosition))
    }

    /// The chain's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The elements, base first.
    pub fn elements(&self) -> &[Element] {
        &self.elements
    }

    /// The joints, base first.
    pub fn joints(&self) -> impl Iterator<Item = &Joint> {
        self.elements.iter().filter_map(|e| match e {
            Element::Joint(j) => Some(j),
            Element::Fixed(_) => None,
        })
    }

    /// The number of joints n.
    pub fn dof(&self) -> usize {
        self.joints().count()
    }

    /// The task the source suggests (a spec's or preset's), if any; URDF has none.
    pub fn default_task(&self) -> Option<Task> {
        self.default_task
    }

    /// The chain with another suggested task.
    #[must_use]
    pub fn with_default_task(mut self, task: Option<Task>) -> Chain {
        self.default_task = task;
        self
    }

    /// The chain with another name.
    #[must_use]
    pub fn with_name(mut self, name: &str) -> Chain {
        name.clone_into(&mut self.name);
        self
    }

    /// Loads a robot and its default task: a preset name (see [`Chain::preset`]), a `.toml`
    /// spec or a `.urdf` file. `base` and `tip` choose the links of a URDF file and are an
    /// error for other robots. The task is the spec's or preset's; a URDF file has none, and
    /// gets [`Task::Pose`].
    pub fn load(
        graph: &mut Graph,
        robot: &str,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<(Chain, Task), KinematicsError> {
        let read = |path: &str| {
            std::fs::read_to_string(path)
                .map_err(|e| KinematicsError::Io { path: path.to_owned(), message: e.to_string() })
        };
        let lower = robot.to_ascii_lowercase();
        let chain = if lower.ends_with(".urdf") {
            Chain::from_urdf_str(graph, &read(robot)?, base, tip)?
        } else if base.is_some() || tip.is_some() {
            return Err(KinematicsError::LinksWithoutUrdf { robot: robot.to_owned() });
        } else if lower.ends_with(".toml") {
            Chain::from_toml_str(graph, &read(robot)?, robot)?
        } else {
            Chain::preset(graph, robot)?.0
        };
        let task = chain.default_task().unwrap_or(Task::Pose);
        Ok((chain, task))
    }
}

/// Collects elements, folding consecutive fixed transforms into one and dropping identities.
#[derive(Default)]
pub(crate) struct ChainBuilder {
    elements: Vec<Element>,
}

impl ChainBuilder {
    /// Appends a fixed transform.
    pub(crate) fn fixed(&mut self, graph: &mut Graph, t: Transform) {
        let folded = match self.elements.last() {
            Some(Element::Fixed(previous)) => {
                let folded = previous.then(graph, &t);
                self.elements.pop();
                folded
            }
            _ => t,
        };
        if !folded.is_identity(graph) {
            self.elements.push(Element::Fixed(folded));
        }
    }

    /// Appends a joint.
    pub(crate) fn joint(&mut self, joint: Joint) {
        self.elements.push(Element::Joint(joint));
    }

    /// The chain, checked.
    pub(crate) fn finish(
        self,
        name: &str,
        default_task: Option<Task>,
    ) -> Result<Chain, KinematicsError> {
        Ok(Chain::new(name, self.elements)?.with_default_task(default_task))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_transforms_fold_and_identities_vanish() {
        let mut g = Graph::new();
        let (one, zero) = (g.int(1), g.int(0));
        let z = transform::unit(&mut g, 2);
        let mut b = ChainBuilder::default();
        let id = Transform::identity(&mut g);
        b.fixed(&mut g, id);
        let tx = Transform::translation(&mut g, [one, zero, zero]);
        b.fixed(&mut g, tx);
        b.fixed(&mut g, tx);
        let joint = Joint {
            name: "a".into(),
            kind: JointKind::Revolute,
            axis: z,
            offset: zero,
            limits: None,
            exact_limits: None,
        };
        b.joint(joint.clone());
        let chain = b.finish("t", None).unwrap();
        let two = g.int(2);
        let tx2 = Transform::translation(&mut g, [two, zero, zero]);
        assert_eq!(chain.elements(), &[Element::Fixed(tx2), Element::Joint(joint.clone())]);
        assert_eq!(chain.dof(), 1);
        let blank = Joint { name: " \t".into(), ..joint.clone() };
        assert_eq!(
            Chain::new("t", vec![Element::Joint(blank)]),
            Err(KinematicsError::EmptyJointName)
        );
        let twice = vec![Element::Joint(joint.clone()), Element::Joint(joint)];
        assert_eq!(Chain::new("t", twice), Err(KinematicsError::DuplicateJoint("a".into())));
        assert_eq!(Chain::planar(&mut g, &[]), Err(KinematicsError::NoJoints));
    }

    #[test]
    fn load_reports_io_errors_with_the_path() {
        let mut g = Graph::new();
        let err = Chain::load(&mut g, "/nonexistent/arm.urdf", None, None).unwrap_err();
        assert!(err.to_string().starts_with("/nonexistent/arm.urdf: "), "{err}");
        let err = Chain::load(&mut g, "planar3r", Some("base"), None).unwrap_err();
        assert_eq!(
            err.to_string(),
            "base and tip links apply only to urdf robots, not to 'planar3r'"
        );
        let (chain, task) = Chain::load(&mut g, "planar3r", None, None).unwrap();
        assert_eq!((chain.dof(), task), (3, Task::PlanarPosition));
    }
}
