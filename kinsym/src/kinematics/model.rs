//! Forward kinematics and task Jacobians: from a [`Chain`] and a [`Task`] to a [`TaskModel`].
//!
//! One walk over the chain multiplies the transforms in order (the DAG stays a product, never
//! expanded) and records, for each joint, its axis and origin in base coordinates. From these:
//! - planar tasks take f = (x, y) or (x, y, φ) of the tip, where φ is the angle of the tip
//!   rotation about z (Σ qᵢ plus constant offsets); J = ∂f/∂q by [`crate::diff`];
//! - `Position` takes f = p and J = ∂p/∂q;
//! - `Orientation` and `Pose` take the geometric Jacobian in base coordinates, linear rows
//!   first: a revolute joint contributes `(zᵢ × (p − pᵢ), zᵢ)`, a prismatic one `(zᵢ, 0)`.
//!
//! A task with m ≥ n is modelled (the derivation reports the missing redundancy); a task the
//! chain cannot perform (planar tasks on a chain that does not move in the base xy plane) is
//! an error.

use super::transform::{self, Transform, Vec3};
use super::{Chain, Element, JointKind, KinematicsError, Task, TaskModel};
use crate::diff::diff;
use crate::expr::{ExprId, Graph, SymbolId};

/// The forward kinematics of a chain at symbolic joint values.
struct Walk {
    /// The tip frame in base coordinates.
    tip: Transform,
    /// Each joint's unit axis in base coordinates.
    axes: Vec<Vec3>,
    /// Each joint frame's origin in base coordinates.
    origins: Vec<Vec3>,
}

impl Chain {
    /// The symbolic forward kinematics and Jacobian of this chain for `task`, with joint
    /// variables `q1 … qn` interned in `graph`.
    pub fn model(&self, graph: &mut Graph, task: Task) -> Result<TaskModel, KinematicsError> {
        let joints: Vec<SymbolId> =
            (1..=self.dof()).map(|i| graph.symbol_id(&format!("q{i}"))).collect();
        let q: Vec<ExprId> = joints.iter().map(|&s| graph.sym(s)).collect();
        let walk = self.walk(graph, &q);
        let kinds: Vec<JointKind> = self.joints().map(|j| j.kind).collect();
        let position = walk.tip.translation;
        let (f, jacobian) = match task {
            Task::PlanarPosition | Task::PlanarPose => {
                let f = self.planar_task(graph, task, &walk)?;
                let jacobian = partials(graph, &f, &joints);
                (Some(f), jacobian)
            }
            Task::Position => {
                let f = position.to_vec();
                let jacobian = partials(graph, &f, &joints);
                (Some(f), jacobian)
            }
            Task::Orientation => (None, geometric(graph, &walk, &kinds)[3..].to_vec()),
            Task::Pose => (None, geometric(graph, &walk, &kinds)),
        };
        Ok(TaskModel {
            task,
            joints,
            joint_names: self.joints().map(|j| j.name.clone()).collect(),
            limits: self.joints().map(|j| j.limits).collect(),
            exact_limits: self.joints().map(|j| j.exact_limits).collect(),
            f,
            jacobian,
            position,
            rotation: walk.tip.rotation,
        })
    }

    /// Multiplies the chain out, joint i at `q[i]`.
    fn walk(&self, graph: &mut Graph, q: &[ExprId]) -> Walk {
        let mut frame = Transform::identity(graph);
        let mut axes = Vec::with_capacity(q.len());
        let mut origins = Vec::with_capacity(q.len());
        let mut q = q.iter().copied();
        for element in self.elements() {
            match element {
                Element::Fixed(t) => frame = frame.then(graph, t),
                Element::Joint(joint) => {
                    axes.push(frame.rotate(graph, &joint.axis));
                    origins.push(frame.translation);
                    // `q` has one entry per joint; a short one leaves the rest at zero.
                    let zero = graph.int(0);
                    let qi = q.next().unwrap_or(zero);
                    let motion = joint.motion(graph, qi);
                    frame = frame.then(graph, &motion);
                }
            }
        }
        Walk { tip: frame, axes, origins }
    }

    /// f for a planar task: (x, y) of the tip, and its angle about z for `PlanarPose`.
    fn planar_task(
        &self,
        graph: &mut Graph,
        task: Task,
        walk: &Walk,
    ) -> Result<Vec<ExprId>, KinematicsError> {
        let z = transform::unit(graph, 2);
        for (joint, axis) in self.joints().zip(&walk.axes) {
            if joint.kind != JointKind::Revolute || *axis != z {
                return Err(KinematicsError::UnsupportedTask {
                    task: task.name(),
                    reason: format!(
                        "needs every joint to be revolute about the base z axis; joint '{}' is not",
                        joint.name
                    ),
                });
            }
        }
        let [x, y, _] = walk.tip.translation;
        if task == Task::PlanarPosition {
            return Ok(vec![x, y]);
        }
        let phi = walk.tip.planar_angle(graph).ok_or_else(|| KinematicsError::UnsupportedTask {
            task: task.name(),
            reason: "needs a tip rotation of recognisable angle about z".to_owned(),
        })?;
        Ok(vec![x, y, phi])
    }
}

/// `∂fᵢ/∂qⱼ`, one row per component of f.
fn partials(graph: &mut Graph, f: &[ExprId], q: &[SymbolId]) -> Vec<Vec<ExprId>> {
    f.iter().map(|&fi| q.iter().map(|&qj| diff(graph, fi, qj)).collect()).collect()
}

/// The geometric Jacobian (6 rows: linear velocity of the tip origin, then angular velocity,
/// both in base coordinates).
fn geometric(graph: &mut Graph, walk: &Walk, kinds: &[JointKind]) -> Vec<Vec<ExprId>> {
    let zero = graph.int(0);
    let mut rows = (0..6).map(|_| Vec::with_capacity(kinds.len())).collect::<Vec<_>>();
    for ((axis, origin), kind) in walk.axes.iter().zip(&walk.origins).zip(kinds) {
        let (linear, angular) = match kind {
            JointKind::Revolute => {
                let arm = transform::sub(graph, &walk.tip.translation, origin);
                (transform::cross(graph, axis, &arm), *axis)
            }
            JointKind::Prismatic => (*axis, [zero; 3]),
        };
        for (row, value) in rows.iter_mut().zip(linear.into_iter().chain(angular)) {
            row.push(value);
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::testkit::{assert_close, check_jacobian, jacobian, Rng};
    use crate::kinematics::DhRow;
    use crate::{print, simplify};

    fn show(g: &mut Graph, e: ExprId) -> String {
        let d = simplify::display(g, e).unwrap();
        print::unicode(g, d)
    }

    #[test]
    fn planar3r_reads_as_angle_sums() {
        let mut g = Graph::new();
        let (chain, task) = Chain::preset(&mut g, "planar3r").unwrap();
        let model = chain.model(&mut g, task).unwrap();
        let f = model.f.clone().unwrap();
        let text: Vec<String> = f.iter().map(|&e| show(&mut g, e)).collect();
        insta::assert_snapshot!(text.join("\n"), @r"
        cos q1 + cos(q1+q2) + cos(q1+q2+q3)
        sin q1 + sin(q1+q2) + sin(q1+q2+q3)
        ");
        let rows: Vec<String> = model
            .jacobian
            .iter()
            .map(|row| row.iter().map(|&e| show(&mut g, e)).collect::<Vec<_>>().join("  |  "))
            .collect();
        insta::assert_snapshot!(rows.join("\n"), @r"
        −(sin q1 + sin(q1+q2) + sin(q1+q2+q3))  |  −(sin(q1+q2) + sin(q1+q2+q3))  |  −sin(q1+q2+q3)
        cos q1 + cos(q1+q2) + cos(q1+q2+q3)  |  cos(q1+q2) + cos(q1+q2+q3)  |  cos(q1+q2+q3)
        ");
        // The DAG itself is already the angle-sum form, before any simplification.
        assert_eq!(print::unicode(&g, f[0]), "cos q1 + cos(q1+q2) + cos(q1+q2+q3)");
    }

    #[test]
    fn planar_pose_angle_is_the_sum_of_the_joints() {
        let mut g = Graph::new();
        let lengths = [g.symbol("r1"), g.symbol("r2"), g.symbol("r3")];
        let chain = Chain::planar(&mut g, &lengths).unwrap();
        let model = chain.model(&mut g, Task::PlanarPose).unwrap();
        let f = model.f.clone().unwrap();
        assert_eq!(show(&mut g, f[0]), "r1 cos q1 + r2 cos(q1+q2) + r3 cos(q1+q2+q3)");
        assert_eq!(print::unicode(&g, f[2]), "q1 + q2 + q3");
        let one = g.int(1);
        assert_eq!(model.jacobian[2], vec![one; 3]);
        assert_eq!(model.redundancy(), 0);
        check_jacobian(&g, &model, &[("r1", 1.0), ("r2", 0.8), ("r3", 0.5)], 100);
    }

    #[test]
    fn planar_tasks_need_a_planar_chain() {
        let mut g = Graph::new();
        let (chain, _) = Chain::preset(&mut g, "wrist4").unwrap();
        let err = chain.model(&mut g, Task::PlanarPosition).unwrap_err();
        insta::assert_snapshot!(err, @"task 'planar-position' needs every joint to be revolute about the base z axis; joint 'q2' is not");
    }

    #[test]
    fn position_jacobian_is_the_linear_part_of_the_geometric_one() {
        for name in ["iiwa7", "puma7", "planar3r"] {
            let mut g = Graph::new();
            let (chain, _) = Chain::preset(&mut g, name).unwrap();
            let position = chain.model(&mut g, Task::Position).unwrap();
            let pose = chain.model(&mut g, Task::Pose).unwrap();
            let mut rng = Rng::new(3);
            for _ in 0..20 {
                let q = rng.config(chain.dof());
                let jp = jacobian(&g, &position, &q, &[]);
                let jg = jacobian(&g, &pose, &q, &[]);
                assert_close(&jp, &jg[..3], 1e-12, name);
            }
        }
        // Exactly, for the planar 3R with symbolic links.
        let mut g = Graph::new();
        let lengths = [g.symbol("r1"), g.symbol("r2"), g.symbol("r3")];
        let chain = Chain::planar(&mut g, &lengths).unwrap();
        let position = chain.model(&mut g, Task::Position).unwrap();
        let pose = chain.model(&mut g, Task::Pose).unwrap();
        for (a, b) in position.jacobian.iter().flatten().zip(pose.jacobian.iter().flatten()) {
            assert!(simplify::equivalent(&mut g, *a, *b).unwrap());
        }
    }

    /// A guard against blow-ups: the whole model (f or J, position, rotation) of a 7-joint arm
    /// stays a DAG of a few hundred nodes (measured: iiwa7 position 270, pose 199).
    #[test]
    fn models_stay_compact() {
        for (name, task, bound) in [("iiwa7", Task::Position, 400), ("iiwa7", Task::Pose, 300)] {
            let mut g = Graph::new();
            let (chain, _) = Chain::preset(&mut g, name).unwrap();
            let m = chain.model(&mut g, task).unwrap();
            let mut roots: Vec<ExprId> = m.jacobian.iter().flatten().copied().collect();
            roots.extend(m.position);
            roots.extend(m.rotation.iter().flatten());
            assert!(g.dag_size(&roots) < bound, "{name} {task:?}: {}", g.dag_size(&roots));
        }
    }

    #[test]
    fn prismatic_joints_move_along_their_axis() {
        let mut g = Graph::new();
        let (zero, one) = (g.int(0), g.int(1));
        let half_pi = crate::parse::parse(&mut g, "pi/2").unwrap();
        let mut rows = vec![
            DhRow::revolute(&mut g, one, zero, half_pi),
            DhRow::revolute(&mut g, zero, one, zero),
        ];
        rows[1].kind = JointKind::Prismatic;
        let chain = Chain::dh(&mut g, &rows, crate::kinematics::DhConvention::Standard).unwrap();
        for task in [Task::Position, Task::Orientation, Task::Pose] {
            let model = chain.model(&mut g, task).unwrap();
            check_jacobian(&g, &model, &[], 100);
        }
        let pose = chain.model(&mut g, Task::Pose).unwrap();
        assert_eq!(pose.redundancy(), -4);
        assert!(pose.jacobian[3..].iter().all(|row| row[1] == zero));
    }
}
