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
//!
//! For spatial tasks the model also carries J's compact form ([`TaskModel::compact_jacobian`]),
//! from walks that start at other frames of the chain (`Chain::walk_from`), on which the
//! derivation takes its minors.

use super::transform::{self, Transform, Vec3};
use super::{Chain, Element, JointKind, KinematicsError, Task, TaskModel};
use crate::diff::diff;
use crate::expr::{ExprId, Graph, SymbolId};
use crate::matrix::Minors;

/// The forward kinematics of a chain at symbolic joint values, in the coordinates of one of
/// its frames (the base for [`Chain::walk`]).
struct Walk {
    /// The tip frame.
    tip: Transform,
    /// Each joint's unit axis.
    axes: Vec<Vec3>,
    /// The origin of the frame each joint moves in (a point of a revolute joint's axis).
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
            Task::Orientation => (None, geometric(graph, &walk, &kinds, &position)[3..].to_vec()),
            Task::Pose => (None, geometric(graph, &walk, &kinds, &position)),
        };
        let compact_jacobian = self.compact_jacobian(graph, task, &q, &joints, &jacobian);
        Ok(TaskModel {
            task,
            joints,
            joint_names: self.joints().map(|j| j.name.clone()).collect(),
            limits: self.joints().map(|j| j.limits).collect(),
            exact_limits: self.joints().map(|j| j.exact_limits).collect(),
            f,
            jacobian,
            compact_jacobian,
            position,
            rotation: walk.tip.rotation,
        })
    }

    /// Multiplies the chain out, joint i at `q[i]`, in base coordinates.
    fn walk(&self, graph: &mut Graph, q: &[ExprId]) -> Walk {
        self.walk_from(graph, q, 0)
    }

    /// [`Self::walk`] in the coordinates of the frame before element `at` (0: the base;
    /// `elements().len()`: the tip): the elements after it are multiplied out forwards, those
    /// before it backwards by their inverses, so that each joint's axis and origin involve
    /// only the joints between it and that frame.
    fn walk_from(&self, graph: &mut Graph, q: &[ExprId], at: usize) -> Walk {
        let elements = self.elements();
        let zero = graph.int(0);
        // `q` has one entry per joint; a short one leaves the rest at zero.
        let motion = |graph: &mut Graph, joint: &super::Joint, i: usize| {
            joint.motion(graph, q.get(i).copied().unwrap_or(zero))
        };
        let before = elements[..at].iter().filter(|e| matches!(e, Element::Joint(_))).count();
        let n = self.dof();
        let mut axes = vec![[zero; 3]; n];
        let mut origins = vec![[zero; 3]; n];
        let mut frame = Transform::identity(graph);
        let mut i = before;
        for element in &elements[at..] {
            match element {
                Element::Fixed(t) => frame = frame.then(graph, t),
                Element::Joint(joint) => {
                    axes[i] = frame.rotate(graph, &joint.axis);
                    origins[i] = frame.translation;
                    let m = motion(graph, joint, i);
                    frame = frame.then(graph, &m);
                    i += 1;
                }
            }
        }
        let tip = frame;
        let mut frame = Transform::identity(graph);
        let mut i = before;
        for element in elements[..at].iter().rev() {
            let step = match element {
                Element::Fixed(t) => *t,
                Element::Joint(joint) => {
                    i -= 1;
                    motion(graph, joint, i)
                }
            };
            let inverse = step.inverse(graph);
            frame = frame.then(graph, &inverse);
            if let Element::Joint(joint) = element {
                axes[i] = frame.rotate(graph, &joint.axis);
                origins[i] = frame.translation;
            }
        }
        Walk { tip, axes, origins }
    }

    /// [`TaskModel::compact_jacobian`] for `task` (J itself for planar tasks, without
    /// redundancy, or beyond [`SEARCH_MAX_JOINTS`]): of the geometric Jacobians with rows in
    /// the coordinates of a frame of the chain (any frame, base and tip included; for a pose,
    /// linear rows about the tip, the frame's origin or the first joint's origin), the one
    /// whose first m + 1 columns have the cheapest cross product (n_J for r = 1; for r > 1 a
    /// proxy for the columns of Z, which may be built on other columns) as a lowered program,
    /// among those whose cross product agrees with J's at sample configurations. J itself
    /// unless a candidate is strictly cheaper; ties go to the first, base before tip.
    ///
    /// The agreement test is conservative: its reference is J's own cross product in f64, so
    /// where J's form is the one that rounds (a base far from the arm), an accurate candidate
    /// is refused and J kept; `emit::choice`'s scaled-iiwa test shows a candidate it must
    /// refuse.
    fn compact_jacobian(
        &self,
        graph: &mut Graph,
        task: Task,
        q: &[ExprId],
        joints: &[SymbolId],
        jacobian: &[Vec<ExprId>],
    ) -> Vec<Vec<ExprId>> {
        let kinds: Vec<JointKind> = self.joints().map(|j| j.kind).collect();
        let rows = match task {
            Task::PlanarPosition | Task::PlanarPose => return jacobian.to_vec(),
            Task::Position => 0..3,
            Task::Orientation => 3..6,
            Task::Pose => 0..6,
        };
        let m = rows.len();
        let n = kinds.len();
        if n <= m || n > SEARCH_MAX_JOINTS {
            return jacobian.to_vec();
        }
        let roots: Vec<ExprId> = jacobian.iter().flatten().copied().collect();
        let mut symbols = joints.to_vec();
        symbols.extend(
            graph
                .free_symbols(&roots)
                .into_iter()
                .filter(|s| !joints.contains(s) && *s != SymbolId::PI),
        );
        let input = crate::lower::Input { name: "q".into(), symbols };
        let leading: Vec<usize> = (0..=m).collect();
        // A candidate's cross product of the leading m + 1 columns (n_J for r = 1) and the
        // operations of its lowered program.
        let cross = |graph: &mut Graph, candidate: &[Vec<ExprId>]| {
            let mut minors = Minors::new(candidate.to_vec());
            let cross = minors.cross(graph, &leading);
            let program = crate::lower::lower(graph, vec![input.clone()], &cross).ok()?;
            Some((program.op_count().arithmetic(), cross))
        };
        let Some((cost, reference)) = cross(graph, jacobian) else { return jacobian.to_vec() };
        // The same values, computed another way, may round differently: where a column is
        // the cross product of an axis with a long arm nearly along it (a base joint far
        // below the chain's frame), an axis that is exact in the base frame but rotated in
        // another loses the arm's length times ε. At a few sample configurations (and
        // parameter values) a candidate must agree with J's own cross product to 1e-12 of
        // its norm.
        let samples = Samples::new(graph, &roots);
        let expected = samples.values(graph, &reference);
        let mut best = (cost, jacobian.to_vec());
        // The frames before each element (the base and each joint's frame among them) and
        // the tip.
        for at in 0..=self.elements().len() {
            let walk = self.walk_from(graph, q, at);
            // Reference points of the linear rows: for a pose any point will do; the tip, the
            // frame's own origin and the first joint's origin are tried (on the iiwa 14, the
            // Panda, the iiwa7 and the PUMA presets every joint's origin was tried too, and
            // one of these three was the cheapest); a position task keeps the tip.
            let mut points = vec![walk.tip.translation];
            if task == Task::Pose {
                points.push([graph.int(0); 3]);
                points.push(walk.origins[0]);
            }
            points.dedup();
            for point in points {
                let full = geometric(graph, &walk, &kinds, &point);
                let candidate = full[rows.clone()].to_vec();
                let Some((c, values)) = cross(graph, &candidate) else { continue };
                if c < best.0 && samples.agree(&samples.values(graph, &values), &expected) {
                    best = (c, candidate);
                }
            }
        }
        best.1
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

/// Chains with more joints keep J as its own compact form: no derivation is made beyond the
/// derivation's `MAX_JOINTS` (20), and the search would cost seconds there.
const SEARCH_MAX_JOINTS: usize = 20;

/// Sample points of a model's symbols ([`crate::tape::Bindings::samples`]), at which
/// [`Chain::compact_jacobian`] compares candidates' values.
struct Samples(Vec<crate::tape::Bindings>);

impl Samples {
    const COUNT: usize = 4;

    fn new(graph: &Graph, roots: &[ExprId]) -> Samples {
        Samples(crate::tape::Bindings::samples(graph, &graph.free_symbols(roots), Self::COUNT))
    }

    /// `values` at each sample.
    fn values(&self, graph: &Graph, values: &[ExprId]) -> Vec<Vec<f64>> {
        let tape = crate::tape::Tape::new(graph, values);
        self.0.iter().map(|b| tape.eval(b)).collect()
    }

    /// Whether `got` is within 1e-12 of `expected`'s norm at every sample where that norm is
    /// finite and not zero (so also finite there).
    fn agree(&self, got: &[Vec<f64>], expected: &[Vec<f64>]) -> bool {
        got.iter().zip(expected).all(|(g, e)| {
            let norm = e.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !(norm.is_finite() && norm > 0.0) {
                return true;
            }
            g.iter().zip(e).all(|(a, b)| (a - b).abs() <= 1e-12 * norm)
        })
    }
}

/// The geometric Jacobian (6 rows: linear velocity of the point `point`, then angular
/// velocity, both in the walk's coordinates; the task's is about the tip in base coordinates).
fn geometric(
    graph: &mut Graph,
    walk: &Walk,
    kinds: &[JointKind],
    point: &Vec3,
) -> Vec<Vec<ExprId>> {
    let zero = graph.int(0);
    let mut rows = (0..6).map(|_| Vec::with_capacity(kinds.len())).collect::<Vec<_>>();
    for ((axis, origin), kind) in walk.axes.iter().zip(&walk.origins).zip(kinds) {
        let (linear, angular) = match kind {
            JointKind::Revolute => {
                let arm = transform::sub(graph, point, origin);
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

    /// Every m×m minor of the compact Jacobian equals J's, both evaluated at random
    /// configurations and their determinants taken numerically by nalgebra's LU (not by the
    /// symbolic minors the choice compared), to 1e-12 of Hadamard's bound, for the pose,
    /// position and orientation tasks of two 7-joint presets and of a modified-DH chain with a
    /// prismatic joint and a symbolic length; the compact rows are not J's for the pose and
    /// position tasks (so the check is not vacuous), and for the iiwa7's pose n_J lowers to
    /// less than a third of the operations (seen: 77 against 796).
    #[test]
    fn the_compact_jacobian_has_the_minors_of_j_in_fewer_operations() {
        // Craig's convention puts a fixed transform before each joint; a prismatic joint and a
        // symbolic length (bound to 0.7 when evaluated) exercise the other paths of the walk.
        const MIXED: &str = r#"
convention = "modified-dh"
[[joint]]
d = 0.3
[[joint]]
alpha = "-pi/2"
[[joint]]
kind = "prismatic"
alpha = "pi/2"
a = 0.1
[[joint]]
alpha = "-pi/2"
d = "l"
[[joint]]
alpha = "pi/2"
a = 0.05
[[joint]]
alpha = "-pi/2"
d = 0.2
[[joint]]
alpha = "pi/2"
"#;
        for name in ["iiwa7", "puma7", "mixed"] {
            for task in [Task::Pose, Task::Position, Task::Orientation] {
                let mut g = Graph::new();
                let chain = if name == "mixed" {
                    Chain::from_toml_str(&mut g, MIXED, "mixed.toml").unwrap()
                } else {
                    Chain::preset(&mut g, name).unwrap().0
                };
                let params: &[(&str, f64)] = &[("l", 0.7)];
                let model = chain.model(&mut g, task).unwrap();
                let (m, n) = (model.task_dim(), model.dof());
                // (An orientation's rows rotated into another frame are not cheaper on the
                // PUMA, whose J then stays as it is.)
                if task != Task::Orientation {
                    assert_ne!(model.compact_jacobian, model.jacobian, "{name} {task:?}");
                }
                let compact: Vec<ExprId> =
                    model.compact_jacobian.iter().flatten().copied().collect();
                let mut rng = Rng::new(11);
                for _ in 0..10 {
                    let q = rng.config(n);
                    let j = jacobian(&g, &model, &q, params);
                    let c = crate::kinematics::testkit::eval_at(&g, &model, &compact, &q, params);
                    for cols in crate::objective::subsets(n, m) {
                        let a = nalgebra::DMatrix::from_fn(m, m, |i, k| j[i][cols[k]]);
                        let b = nalgebra::DMatrix::from_fn(m, m, |i, k| c[i * n + cols[k]]);
                        let bound: f64 = a.row_iter().map(|row| row.norm()).product();
                        let gap = (a.determinant() - b.determinant()).abs();
                        assert!(gap <= 1e-12 * bound, "{name} {task:?} {cols:?} at {q:?}: {gap:e}");
                    }
                }
                if name == "iiwa7" && task == Task::Pose {
                    let ops = |g: &mut Graph, rows: &[Vec<ExprId>]| {
                        let mut minors = Minors::new(rows.to_vec());
                        let all: Vec<usize> = (0..n).collect();
                        let cross = minors.cross(g, &all);
                        let input =
                            crate::lower::Input { name: "q".into(), symbols: model.joints.clone() };
                        crate::lower::lower(g, vec![input], &cross).unwrap().op_count().arithmetic()
                    };
                    let (full, small) =
                        (ops(&mut g, &model.jacobian), ops(&mut g, &model.compact_jacobian));
                    assert!(3 * small < full, "n_J: {small} operations against {full}");
                }
            }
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
