//! URDF robots: the serial path from a base link to a tip link, read with `urdf-rs`.
//!
//! The links and joints of a URDF form a tree. The chain is the path from the base down to the
//! tip: every joint's origin (`xyz`, then `rpy` as fixed-axis roll, pitch, yaw) is a fixed
//! transform, a fixed joint is only that, and a revolute, continuous or prismatic joint adds its
//! motion about (or along) its normalised axis. Consecutive fixed transforms fold into one, so
//! base mounts and tool frames cost nothing. Floats are converted to the exact decimals they
//! print as, with values within 1e-12 of 0, ±1 (lengths, axes) or of a whole number of quarter
//! turns (angles) snapped to exact values, so that a `rpy="1.5707963267948966 0 0"` gives exact
//! zeros and ones. Limits are kept for revolute and prismatic joints when they are finite and
//! span a non-empty range (urdf-rs reports a `<limit>` without bounds as [0, 0] before URDF 1.2
//! and as ±∞ after; neither is a limit).
//!
//! Links that are not on the path (sensor mounts, other branches) are ignored, but the whole
//! document must be a tree: unique joint names, known links, one parent per link, no cycles.
//! The text is screened with quick-xml first (`screen`): for what urdf-rs cannot take, and for
//! the line and column of what urdf-rs rejects without saying where.

use rustc_hash::FxHashMap;

use super::chain::{ChainBuilder, Joint};
use super::param::{snapped, snapped_angle};
use super::transform::{Transform, Vec3};
use super::{Chain, JointKind, KinematicsError};
use crate::expr::Graph;
use crate::number::Rational;

mod screen;

/// The tree structure of a URDF document: for each link, the index of its parent joint.
struct Tree<'r> {
    robot: &'r urdf_rs::Robot,
    parent_joint: FxHashMap<&'r str, usize>,
}

impl<'r> Tree<'r> {
    /// Checks names and tree shape.
    fn new(robot: &'r urdf_rs::Robot) -> Result<Tree<'r>, KinematicsError> {
        let links: FxHashMap<&str, ()> =
            robot.links.iter().map(|l| (l.name.as_str(), ())).collect();
        let mut joint_names: FxHashMap<&str, ()> = FxHashMap::default();
        let mut parent_joint: FxHashMap<&str, usize> = FxHashMap::default();
        for (index, joint) in robot.joints.iter().enumerate() {
            if joint_names.insert(joint.name.as_str(), ()).is_some() {
                return Err(KinematicsError::DuplicateJoint(joint.name.clone()));
            }
            for (link, role) in [(&joint.parent.link, "parent"), (&joint.child.link, "child")] {
                if !links.contains_key(link.as_str()) {
                    return Err(KinematicsError::UnknownLink {
                        link: link.clone(),
                        context: format!("{role} of joint '{}'", joint.name),
                    });
                }
            }
            if let Some(&first) = parent_joint.get(joint.child.link.as_str()) {
                return Err(KinematicsError::TwoParents {
                    link: joint.child.link.clone(),
                    first: robot.joints[first].name.clone(),
                    second: joint.name.clone(),
                });
            }
            parent_joint.insert(joint.child.link.as_str(), index);
        }
        let tree = Tree { robot, parent_joint };
        for link in &robot.links {
            tree.ancestors(&link.name)?;
        }
        Ok(tree)
    }

    /// The joints from the root down to `link` (root first); an error on a cycle.
    fn ancestors(&self, link: &str) -> Result<Vec<usize>, KinematicsError> {
        let mut path = Vec::new();
        let mut current = link;
        while let Some(&joint) = self.parent_joint.get(current) {
            if path.len() > self.robot.joints.len() {
                return Err(KinematicsError::Cycle { link: link.to_owned() });
            }
            path.push(joint);
            current = &self.robot.joints[joint].parent.link;
        }
        path.reverse();
        Ok(path)
    }

    fn check_link(&self, link: &str) -> Result<(), KinematicsError> {
        if self.robot.links.iter().any(|l| l.name == link) {
            Ok(())
        } else {
            Err(KinematicsError::UnknownLink { link: link.to_owned(), context: String::new() })
        }
    }

    /// The given base, or the only root link.
    fn base(&self, base: Option<&str>) -> Result<String, KinematicsError> {
        if let Some(base) = base {
            self.check_link(base)?;
            return Ok(base.to_owned());
        }
        let roots: Vec<&str> = self
            .robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| !self.parent_joint.contains_key(l))
            .collect();
        match roots.as_slice() {
            [root] => Ok((*root).to_owned()),
            // With links, a root exists: a cycle, the only other way to have none, is an error
            // of `Tree::new` already.
            [] => Err(KinematicsError::NoLinks),
            _ => Err(KinematicsError::AmbiguousBase { roots: roots.join(", ") }),
        }
    }

    /// The given tip, or the only leaf link below `base`.
    fn tip(&self, base: &str, tip: Option<&str>) -> Result<String, KinematicsError> {
        if let Some(tip) = tip {
            self.check_link(tip)?;
            return Ok(tip.to_owned());
        }
        let is_parent = |l: &str| self.robot.joints.iter().any(|j| j.parent.link == l);
        let mut leaves = Vec::new();
        for link in &self.robot.links {
            let below = self.path(base, &link.name).is_ok();
            if below && link.name != base && !is_parent(&link.name) {
                leaves.push(link.name.as_str());
            }
        }
        match leaves.as_slice() {
            [leaf] => Ok((*leaf).to_owned()),
            [] => Err(KinematicsError::NoTip { base: base.to_owned() }),
            _ => Err(KinematicsError::AmbiguousTip {
                base: base.to_owned(),
                tips: leaves.join(", "),
            }),
        }
    }

    /// The joints from `base` down to `tip`.
    fn path(&self, base: &str, tip: &str) -> Result<Vec<usize>, KinematicsError> {
        let ancestors = self.ancestors(tip)?;
        if base == tip {
            return Ok(Vec::new());
        }
        let start =
            ancestors.iter().position(|&j| self.robot.joints[j].parent.link == base).ok_or_else(
                || KinematicsError::Unreachable { base: base.to_owned(), tip: tip.to_owned() },
            )?;
        Ok(ancestors[start..].to_vec())
    }
}

impl Chain {
    /// The chain from `base` to `tip` of a URDF document. Without `base`, the document's only
    /// root link; without `tip`, the only leaf link below the base.
    pub fn from_urdf_str(
        graph: &mut Graph,
        text: &str,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<Chain, KinematicsError> {
        screen::check(text)?;
        // urdf-rs's schema errors have no place; the screen finds it, or urdf-rs's text stays.
        let robot = urdf_rs::read_from_string(text).map_err(|e| {
            screen::locate(text).unwrap_or_else(|| KinematicsError::Urdf(e.to_string()))
        })?;
        let tree = Tree::new(&robot)?;
        let base = tree.base(base)?;
        let tip = tree.tip(&base, tip)?;
        let mut builder = ChainBuilder::default();
        for index in tree.path(&base, &tip)? {
            add_joint(graph, &mut builder, &robot.joints[index])?;
        }
        builder.finish(&robot.name, None)
    }
}

/// Appends one URDF joint: its origin, then its motion if it moves.
fn add_joint(
    graph: &mut Graph,
    builder: &mut ChainBuilder,
    joint: &urdf_rs::Joint,
) -> Result<(), KinematicsError> {
    let name = &joint.name;
    let kind = match joint.joint_type {
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => Some(JointKind::Revolute),
        urdf_rs::JointType::Prismatic => Some(JointKind::Prismatic),
        urdf_rs::JointType::Fixed => None,
        ref other => {
            return Err(KinematicsError::UnsupportedJoint {
                joint: name.clone(),
                kind: format!("{other:?}").to_lowercase(),
            })
        }
    };
    let xyz = lengths(graph, joint.origin.xyz.0, &format!("origin xyz of joint '{name}'"))?;
    let mut rpy = [graph.int(0); 3];
    for (angle, &value) in rpy.iter_mut().zip(&joint.origin.rpy.0) {
        *angle = snapped_angle(graph, value)
            .ok_or_else(|| non_finite(format!("origin rpy of joint '{name}'"), value))?;
    }
    let origin = Transform::from_xyz_rpy(graph, xyz, rpy);
    builder.fixed(graph, origin);
    let Some(kind) = kind else { return Ok(()) };
    if let Some(mimic) = &joint.mimic {
        return Err(KinematicsError::Mimic { joint: name.clone(), of: mimic.joint.clone() });
    }
    let l = &joint.limit;
    let continuous = joint.joint_type == urdf_rs::JointType::Continuous;
    if !continuous {
        for (which, value) in [("lower", l.lower), ("upper", l.upper)] {
            if value.is_nan() {
                return Err(non_finite(format!("{which} limit of joint '{name}'"), value));
            }
        }
        if l.lower > l.upper {
            return Err(KinematicsError::BadLimits {
                joint: name.clone(),
                lower: l.lower,
                upper: l.upper,
            });
        }
    }
    let bounded = l.lower.is_finite() && l.upper.is_finite() && l.lower < l.upper;
    let limits = (bounded && !continuous).then_some((l.lower, l.upper));
    let axis = unit_axis(graph, joint)?;
    let offset = graph.int(0);
    let exact_limits = limits.and_then(|limits| super::param::exact_limits(graph, limits));
    builder.joint(Joint { name: name.clone(), kind, axis, offset, limits, exact_limits });
    Ok(())
}

/// Three URDF lengths as exact constants.
fn lengths(graph: &mut Graph, values: [f64; 3], what: &str) -> Result<Vec3, KinematicsError> {
    let mut out = [graph.int(0); 3];
    for (e, &v) in out.iter_mut().zip(&values) {
        let r = snapped(v).ok_or_else(|| non_finite(what.to_owned(), v))?;
        *e = graph.constant(r);
    }
    Ok(out)
}

/// The joint axis, normalised exactly: divided by √(x² + y² + z²), which folds to a rational
/// when the squared norm is a rational square.
fn unit_axis(graph: &mut Graph, joint: &urdf_rs::Joint) -> Result<Vec3, KinematicsError> {
    let axis = lengths(graph, joint.axis.xyz.0, &format!("axis of joint '{}'", joint.name))?;
    let mut norm2 = Rational::ZERO;
    for &c in &axis {
        let value = graph.as_const(c).cloned().unwrap_or(Rational::ZERO);
        norm2 = norm2.add(&value.mul(&value));
    }
    if norm2.is_zero() {
        return Err(KinematicsError::ZeroAxis { joint: joint.name.clone() });
    }
    if norm2.is_one() {
        return Ok(axis);
    }
    let n2 = graph.constant(norm2);
    let norm = graph.sqrt(n2);
    let mut unit = axis;
    for c in &mut unit {
        // The norm is not zero, so the division cannot fail; keep the component if it did.
        *c = graph.div(*c, norm).unwrap_or(*c);
    }
    Ok(unit)
}

fn non_finite(what: String, value: f64) -> KinematicsError {
    KinematicsError::NonFinite { what, value: value.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::testkit::{assert_close, jacobian, pose, Rng};
    use crate::kinematics::{Element, Task};

    const ARM7: &str = include_str!("../../../tests/data/arm7.urdf");

    fn arm7(g: &mut Graph) -> Chain {
        Chain::from_urdf_str(g, ARM7, Some("world"), Some("tool0")).unwrap()
    }

    /// A minimal document: links and joints given as (name, type, parent, child, extra XML).
    fn doc(links: &[&str], joints: &[(&str, &str, &str, &str, &str)]) -> String {
        let mut s = String::from("<robot name=\"t\">");
        for l in links {
            s += &format!("<link name=\"{l}\"/>");
        }
        for (name, kind, parent, child, extra) in joints {
            s += &format!(
                "<joint name=\"{name}\" type=\"{kind}\"><parent link=\"{parent}\"/>\
                 <child link=\"{child}\"/>{extra}</joint>"
            );
        }
        s + "</robot>"
    }

    fn error(text: &str, base: Option<&str>, tip: Option<&str>) -> String {
        let mut g = Graph::new();
        match Chain::from_urdf_str(&mut g, text, base, tip) {
            Ok(_) => "no error".into(),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn arm7_is_the_iiwa7_preset() {
        let mut g = Graph::new();
        let urdf = arm7(&mut g);
        let (preset, _) = Chain::preset(&mut g, "iiwa7").unwrap();
        let a = urdf.model(&mut g, Task::Pose).unwrap();
        let b = preset.model(&mut g, Task::Pose).unwrap();
        let mut rng = Rng::new(17);
        for _ in 0..100 {
            let q = rng.config(7);
            assert_close(&jacobian(&g, &a, &q, &[]), &jacobian(&g, &b, &q, &[]), 1e-12, "J");
            let ((pa, ra), (pb, rb)) = (pose(&g, &a, &q, &[]), pose(&g, &b, &q, &[]));
            let rows = |p: [f64; 3], r: [[f64; 3]; 3]| -> Vec<Vec<f64>> {
                r.iter().map(|row| row.to_vec()).chain([p.to_vec()]).collect()
            };
            assert_close(&rows(pa, ra), &rows(pb, rb), 1e-12, "pose");
        }
        crate::kinematics::testkit::check_jacobian(&g, &a, &[], 100);
    }

    #[test]
    fn fixed_joints_fold_and_limits_are_kept() {
        let mut g = Graph::new();
        let chain = arm7(&mut g);
        assert_eq!(chain.name(), "arm7");
        assert_eq!(chain.dof(), 7);
        let names: Vec<&str> = chain.joints().map(|j| j.name.as_str()).collect();
        assert_eq!(names, ["a1", "a2", "a3", "a4", "a5", "a6", "a7"]);
        // Between and around the joints there is at most one fixed transform: the base mount,
        // the two URDF joints to the flange and the tool joint fold into neighbours.
        let elements = chain.elements();
        assert!(elements.windows(2).all(|w| !matches!(w, [Element::Fixed(_), Element::Fixed(_)])));
        assert!(matches!(elements.last(), Some(Element::Fixed(_))));
        let limits: Vec<f64> = chain.joints().map(|j| j.limits.unwrap().1.to_degrees()).collect();
        for (l, e) in limits.iter().zip([170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0]) {
            assert!((l - e).abs() < 1e-6, "{limits:?}");
        }
        // rpy = ±π/2 snapped: the second joint's frame is an exact quarter turn about x.
        let model = chain.model(&mut g, Task::Pose).unwrap();
        let z2 = chain.joints().nth(1).unwrap().axis;
        assert_eq!(z2, crate::kinematics::transform::unit(&mut g, 2));
        assert_eq!(model.jacobian[5][1], g.int(0), "z of joint 2 is horizontal");
    }

    #[test]
    fn axes_are_normalised_and_limits_read() {
        let mut g = Graph::new();
        let text = doc(
            &["a", "b", "c"],
            &[
                ("j1", "revolute", "a", "b", "<axis xyz=\"0 0 2\"/><limit lower=\"-1\" upper=\"1.5\" effort=\"1\" velocity=\"1\"/>"),
                ("j2", "prismatic", "b", "c", "<axis xyz=\"1 1 0\"/><origin xyz=\"0.1 0 0\" rpy=\"0 0 0.3\"/>"),
            ],
        );
        let chain = Chain::from_urdf_str(&mut g, &text, None, None).unwrap();
        let joints: Vec<&Joint> = chain.joints().collect();
        assert_eq!(joints[0].axis, crate::kinematics::transform::unit(&mut g, 2));
        assert_eq!(joints[0].limits, Some((-1.0, 1.5)));
        assert_eq!(joints[1].limits, None, "a missing <limit> is no limit");
        assert_eq!(crate::print::unicode(&g, joints[1].axis[0]), "1/√2");
        for task in [Task::Position, Task::Pose] {
            let model = chain.model(&mut g, task).unwrap();
            crate::kinematics::testkit::check_jacobian(&g, &model, &[], 100);
        }
    }

    #[test]
    fn tree_errors() {
        let two = [("j1", "revolute", "a", "b", ""), ("j2", "revolute", "b", "c", "")];
        let chain_doc = doc(&["a", "b", "c"], &two);
        insta::assert_snapshot!(error(&chain_doc, Some("c"), Some("a")), @"link 'a' is not reachable from link 'c'");
        insta::assert_snapshot!(error(&chain_doc, Some("a"), Some("z")), @"unknown link 'z'");
        let dup = doc(&["a", "b", "c"], &[two[0], ("j1", "revolute", "b", "c", "")]);
        insta::assert_snapshot!(error(&dup, None, None), @"duplicate joint name 'j1'");
        let two_parents = doc(&["a", "b", "c"], &[two[0], ("j2", "revolute", "c", "b", "")]);
        insta::assert_snapshot!(error(&two_parents, None, None), @"link 'b' has two parent joints, 'j1' and 'j2'");
        let cycle = doc(
            &["a", "b", "c"],
            &[("j1", "revolute", "c", "b", ""), ("j2", "revolute", "b", "c", "")],
        );
        insta::assert_snapshot!(error(&cycle, Some("a"), Some("b")), @"the links form a cycle through link 'b'");
        let unknown = doc(&["a", "b"], &[("j1", "revolute", "a", "x", "")]);
        insta::assert_snapshot!(error(&unknown, None, None), @"unknown link 'x' (child of joint 'j1')");
        let floating = doc(&["a", "b"], &[("j1", "floating", "a", "b", "")]);
        insta::assert_snapshot!(error(&floating, None, None), @"joint 'j1' has unsupported type 'floating'");
        let planar = doc(&["a", "b"], &[("j1", "planar", "a", "b", "")]);
        insta::assert_snapshot!(error(&planar, None, None), @"joint 'j1' has unsupported type 'planar'");
        let zero = doc(&["a", "b"], &[("j1", "revolute", "a", "b", "<axis xyz=\"0 0 0\"/>")]);
        insta::assert_snapshot!(error(&zero, None, None), @"joint 'j1' has a zero axis");
        let fixed_only = doc(&["a", "b"], &[("j1", "fixed", "a", "b", "")]);
        insta::assert_snapshot!(error(&fixed_only, None, None), @"the chain has no revolute or prismatic joints");
        insta::assert_snapshot!(error(ARM7, None, None), @"several tip links below link 'world' (tool0, camera_link, fan_link); choose a tip link");
        insta::assert_snapshot!(error(ARM7, None, Some("tool0")), @"no error");
    }

    /// What urdf-rs rejects without a place (its serde errors) is located by the screen: the
    /// message names the element and its joint or link, the line and column are those of the
    /// element's `<` (found here by searching the one-line document).
    #[test]
    fn schema_errors_name_the_element_and_its_place() {
        let limit = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;
        let one = |extra: &str| doc(&["a", "b"], &[("j1", "revolute", "a", "b", extra)]);
        let head = r#"<robot name="t"><link name="a"/><link name="b"/>"#;
        // (document, the offending element's text and which occurrence, the message after
        // the place; `{first}` stands for the place of the first occurrence).
        let cases = [
            (one(&format!("{limit}{limit}")), "<limit", 1, "joint 'j1' has a second <limit> (the first at {first})"),
            (one(r#"<limit lower="-1" upper="1" effort="1"/>"#), "<limit", 0, "<limit> of joint 'j1' has no velocity attribute"),
            (one(r#"<limit lower="abc" upper="1" effort="1" velocity="1"/>"#), "<limit", 0, "<limit> of joint 'j1': lower = 'abc' is not a number"),
            (one(r#"<origin xyz="1 a 0"/>"#), "<origin", 0, "<origin> of joint 'j1': xyz = '1 a 0' is not 3 numbers (found 2)"),
            (one(r#"<mimic joint="j0" multiplier="2x"/>"#), "<mimic", 0, "<mimic> of joint 'j1': multiplier = '2x' is not a number"),
            (doc(&["a", "b"], &[("j1", "hinge", "a", "b", "")]), "<joint", 0, "joint 'j1': type = 'hinge' is not a joint type (revolute, continuous, prismatic, fixed, floating, planar, spherical)"),
            (format!(r#"{head}<joint name="j1" type="fixed"><child link="b"/></joint></robot>"#), "<joint", 0, "joint 'j1' has no <parent>"),
            (format!(r#"{head}<joint type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#), "<joint", 0, "<joint> has no name attribute"),
            (format!(r#"{head}<joint name="j1" type="fixed"><parent/><child link="b"/></joint></robot>"#), "<parent", 0, "<parent> of joint 'j1' has no link attribute"),
            (format!(r#"{head}<link name="c"><visual><origin/></visual></link></robot>"#), "<visual", 0, "<visual> of link 'c' has no <geometry>"),
            (format!(r#"{head}<link name="c"><inertial><mass value="1"/><mass value="2"/></inertial></link></robot>"#), "<mass", 1, "<inertial> of link 'c' has a second <mass> (the first at {first})"),
            // URDF 1.2: a NaN limit is urdf-rs's error (before, kinsym's own, with the joint).
            (one(r#"<limit lower="nan" upper="1"/>"#).replace(r#"name="t""#, r#"name="t" version="1.2""#), "<limit", 0, "<limit> of joint 'j1': lower = 'nan' is not a number"),
            (one(r#"<limit velocity="1" jerk="-2"/>"#).replace(r#"name="t""#, r#"name="t" version="1.2""#), "<limit", 0, "<limit> of joint 'j1': jerk = '-2' is negative"),
        ];
        for (text, marker, occurrence, message) in cases {
            let place = |n: usize| {
                let at = text.match_indices(marker).nth(n).map(|(i, _)| i).unwrap();
                format!("line 1, column {}", at + 1)
            };
            let expected = message.replace("{first}", &place(0));
            assert_eq!(
                error(&text, None, None),
                format!("invalid urdf: {}: {expected}", place(occurrence)),
                "{text}"
            );
        }
        // Over several lines, the line and the column within it.
        let text = format!("<robot name=\"t\">\n  <link name=\"a\"/><link name=\"b\"/>\n  <joint name=\"j1\" type=\"revolute\">\n    <parent link=\"a\"/><child link=\"b\"/>\n    {limit}\n    {limit}\n  </joint>\n</robot>");
        assert_eq!(
            error(&text, None, None),
            "invalid urdf: line 6, column 5: joint 'j1' has a second <limit> (the first at line 5, column 5)"
        );
    }

    /// The screen's table is no stricter than urdf-rs: documents that urdf-rs reads, with every
    /// element the table knows, give it nothing to report.
    #[test]
    fn the_screen_finds_nothing_in_what_urdf_rs_reads() {
        let link = r#"<link name="c"><inertial><origin xyz="0 0 1"/><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
            <visual name="v"><origin rpy="0 0 1"/><geometry><mesh filename="m.stl" scale="1 1 1"/></geometry><material name="red"><color rgba="1 0 0 1"/></material></visual>
            <visual><geometry><cylinder radius="1" length="2"/></geometry><material name="red"/></visual>
            <collision><geometry><sphere radius="1"/></geometry></collision><collision><geometry><box size="1 2 3"/></geometry></collision>
            <sensor><origin/><origin/></sensor></link>"#;
        let joint = r#"<joint name="j2" type="prismatic"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/><axis xyz="1 0 0"/>
            <calibration rising="0"/><dynamics damping="1" friction="0"/><safety_controller k_velocity="1" soft_lower_limit="-1"/>
            <limit upper="1" velocity="1"/><transmission><limit/><limit/></transmission></joint>"#;
        let robot = |version: &str, limit: &str| {
            format!(
                r#"<robot name="t"{version}><material name="red"><color rgba="1 0 0 1"/></material><link name="a"/><link name="b"/>{link}
                <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>{limit}</joint>{joint}<gazebo><joint/></gazebo></robot>"#
            )
        };
        let documents = [
            ARM7.to_owned(),
            robot("", r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#),
            // From URDF 1.2 on, a <limit> needs no velocity.
            robot(r#" version="1.2""#, r#"<limit lower="-1" upper="1" effort="0" jerk="1e3"/>"#),
        ];
        for text in &documents {
            assert!(urdf_rs::read_from_string(text).is_ok(), "urdf-rs reads {text}");
            assert!(screen::locate(text).is_none(), "{text}: {:?}", screen::locate(text));
        }
    }

    #[test]
    fn ambiguous_ends_and_malformed_xml() {
        let forked = doc(
            &["a", "b", "c"],
            &[("j1", "revolute", "a", "b", ""), ("j2", "revolute", "a", "c", "")],
        );
        insta::assert_snapshot!(error(&forked, None, None), @"several tip links below link 'a' (b, c); choose a tip link");
        insta::assert_snapshot!(error(&forked, None, Some("c")), @"no error");
        let two_roots = doc(&["a", "b", "c"], &[("j1", "revolute", "a", "b", "")]);
        insta::assert_snapshot!(error(&two_roots, None, Some("b")), @"several root links (a, c); choose a base link");
        insta::assert_snapshot!(error("<robot name=\"r\"><link name=\"a\"></robot>", None, None), @"invalid urdf: Elements not properly nested");
        insta::assert_snapshot!(error("not xml", None, None), @"invalid urdf: No elements found");
    }
}
