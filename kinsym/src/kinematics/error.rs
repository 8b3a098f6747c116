//! The one error type of the robot boundary: specs, URDF files, presets and task selection.
//!
//! Every message is one lowercase line without a trailing period that names the offending value:
//! a spec error starts with `file:line:column:` so that editors can jump to it, a URDF error
//! names the links or joints involved, and an unknown preset lists the known ones.

use std::fmt;

/// The line and column of a byte offset (`diagnostic::line_column`), for the URDF screen.
pub(crate) use crate::diagnostic::line_column;
/// The one-line display of quoted text that the messages of kinsym's errors use
/// (`diagnostic::OneLine`), by its older name.
pub(crate) use crate::diagnostic::OneLine as Line;

/// Why a robot could not be built or modelled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// A TOML spec is malformed; the location is 1-based, the column counted in characters.
    #[error("{}:{line}:{column}: {}", Line(.file), Line(.message))]
    Spec {
        /// The file name as given by the caller.
        file: String,
        /// The line of the offending text.
        line: usize,
        /// The column of the offending text.
        column: usize,
        /// What is wrong, e.g. `missing field 'length'`.
        message: String,
    },
    /// A file could not be read.
    #[error("{}: {}", Line(.path), Line(.message))]
    Io {
        /// The path as given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The URDF text is not well-formed XML or not a valid URDF document.
    #[error("invalid urdf: {}", Line(.0))]
    Urdf(String),
    /// The URDF document is invalid at a known place; the location is 1-based, the column
    /// counted in characters, and the message names the joint or link.
    #[error("invalid urdf: line {line}, column {column}: {}", Line(.message))]
    UrdfAt {
        /// The line of the offending element.
        line: usize,
        /// The column of the offending element's `<`.
        column: usize,
        /// What is wrong, e.g. `joint 'j1' has a second <limit> (the first at line 3, column 9)`.
        message: String,
    },
    /// A link name that the URDF does not define (as base, tip, or a joint's parent or child).
    #[error("unknown link '{}'{}", Line(.link), Context(.context))]
    UnknownLink {
        /// The link name.
        link: String,
        /// Where it was used, e.g. `parent of joint 'j2'`; empty for a base or tip argument.
        context: String,
    },
    /// The tip is not a descendant of the base.
    #[error("link '{}' is not reachable from link '{}'", Line(.tip), Line(.base))]
    Unreachable {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// A link is the child of two joints, so the links do not form a tree.
    #[error("link '{}' has two parent joints, '{}' and '{}'", Line(.link), Line(.first), Line(.second))]
    TwoParents {
        /// The link.
        link: String,
        /// The first joint naming it as child.
        first: String,
        /// The second joint naming it as child.
        second: String,
    },
    /// Following parent joints from a link comes back to it.
    #[error("the links form a cycle through link '{}'", Line(.link))]
    Cycle {
        /// A link on the cycle.
        link: String,
    },
    /// No base link was given and the URDF has several root links.
    #[error("several root links ({}); choose a base link", Line(.roots))]
    AmbiguousBase {
        /// The root links, comma-separated.
        roots: String,
    },
    /// No tip link was given and several leaf links hang below the base.
    #[error("several tip links below link '{}' ({}); choose a tip link", Line(.base), Line(.tips))]
    AmbiguousTip {
        /// The base link.
        base: String,
        /// The leaf links, comma-separated.
        tips: String,
    },
    /// A joint whose name is empty or only white space.
    #[error("a joint name is empty")]
    EmptyJointName,
    /// Two joints have the same name.
    #[error("duplicate joint name '{}'", Line(.0))]
    DuplicateJoint(String),
    /// A joint type that a serial chain of revolute and prismatic joints cannot hold.
    #[error("joint '{}' has unsupported type '{}'", Line(.joint), Line(.kind))]
    UnsupportedJoint {
        /// The joint name.
        joint: String,
        /// The type, as written in the source.
        kind: String,
    },
    /// A URDF joint on the chain that mimics another: its motion is tied to that joint's, and
    /// kinsym's chains have independent joints only.
    #[error("joint '{}' mimics joint '{}': coupled (mimic) joints are not supported; remove the <mimic> or make the joint fixed", Line(.joint), Line(.of))]
    Mimic {
        /// The mimicking joint.
        joint: String,
        /// The joint it follows.
        of: String,
    },
    /// URDF joint limits with the lower bound above the upper one.
    #[error("joint '{}': lower limit {lower} is above upper limit {upper}", Line(.joint))]
    BadLimits {
        /// The joint.
        joint: String,
        /// The lower bound.
        lower: f64,
        /// The upper bound.
        upper: f64,
    },
    /// A joint axis of zero length.
    #[error("joint '{}' has a zero axis", Line(.joint))]
    ZeroAxis {
        /// The joint name.
        joint: String,
    },
    /// A planar link of length exactly zero: two joints coincide, or the last one does not
    /// move the tip, so the chain is not the arm it describes.
    #[error("link {link} has zero length: {}", Line(.consequence))]
    ZeroLength {
        /// The link (1-based), the one after joint `link`.
        link: usize,
        /// What it would mean, e.g. `joints 'q2' and 'q3' would coincide`.
        consequence: String,
    },
    /// The chain has no revolute or prismatic joint.
    #[error("the chain has no revolute or prismatic joints")]
    NoJoints,
    /// The URDF document defines no `<link>`.
    #[error("the urdf defines no links")]
    NoLinks,
    /// No tip link was given and no joint hangs below the base, so there is no tip to choose.
    #[error("link '{}' is the parent of no joint, so no tip link hangs below it", Line(.base))]
    NoTip {
        /// The base link.
        base: String,
    },
    /// A number that must be finite is not.
    #[error("{} must be finite, found {value}", Line(.what))]
    NonFinite {
        /// What the number is, e.g. `origin xyz of joint 'j2'`.
        what: String,
        /// The value as text (`NaN`, `inf`).
        value: String,
    },
    /// A robot parameter that is not a valid expression, or a limit that is not a constant.
    #[error("invalid {} '{}': {}", Line(.what), Line(.text), Line(.message))]
    BadParameter {
        /// What the parameter is, e.g. `link length`.
        what: String,
        /// The text given.
        text: String,
        /// Why it was rejected.
        message: String,
    },
    /// A robot name that is neither a preset, a `.toml` nor a `.urdf` path.
    #[error("unknown robot '{}'; known presets: {known}", Line(.name))]
    UnknownPreset {
        /// The name given.
        name: String,
        /// The known presets, comma-separated.
        known: String,
    },
    /// Base or tip links were given for a robot that is not a URDF file.
    #[error("base and tip links apply only to urdf robots, not to '{}'", Line(.robot))]
    LinksWithoutUrdf {
        /// The robot given.
        robot: String,
    },
    /// The chain cannot perform the task.
    #[error("task '{task}' {}", Line(.reason))]
    UnsupportedTask {
        /// The task's name.
        task: &'static str,
        /// Why not, e.g. `needs every joint to be revolute about the base z axis; joint 'q2'
        /// is not`.
        reason: String,
    },
}

/// Formats a non-empty context as ` (context)`.
struct Context<'a>(&'a String);

impl fmt::Display for Context<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            Ok(())
        } else {
            write!(f, " ({})", Line(self.0))
        }
    }
}

impl KinematicsError {
    /// The error for a planar link `index` (0-based) of exact length zero, between the joints
    /// named `names` (all of them, base first).
    pub(crate) fn zero_length(index: usize, names: &[String]) -> Self {
        let this = names.get(index).map_or("?", String::as_str);
        let consequence = match names.get(index + 1) {
            Some(next) => format!("joints '{this}' and '{next}' would coincide"),
            None => format!("joint '{this}' would not move the tip"),
        };
        KinematicsError::ZeroLength { link: index + 1, consequence }
    }

    /// A URDF error at byte offset `at` of `text`, located as line and column.
    pub(crate) fn urdf_at(text: &str, at: usize, message: impl Into<String>) -> Self {
        let (line, column) = line_column(text, at);
        KinematicsError::UrdfAt { line, column, message: message.into() }
    }

    /// A spec error at byte offset `at` of `text`, located as line and column.
    pub(crate) fn spec(file: &str, text: &str, at: usize, message: impl Into<String>) -> Self {
        let (line, column) = line_column(text, at);
        KinematicsError::Spec { file: file.to_owned(), line, column, message: message.into() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locations_count_lines_and_characters() {
        // `diagnostic::line_column` has the cases; here, that a spec error carries its result.
        let text = "a = 1\nθ = \"x\"\n";
        let e = KinematicsError::spec("r.toml", text, 10, "bad");
        assert_eq!(e.to_string(), "r.toml:2:4: bad");
        let e = KinematicsError::urdf_at(text, 999, "bad");
        assert_eq!(e.to_string(), "invalid urdf: line 3, column 1: bad");
    }

    #[test]
    fn messages_stay_on_one_line() {
        // Found by the urdf fuzz target: urdf-rs quotes the offending input, newlines included.
        let e = KinematicsError::Urdf("expected 3 found 2 for [0 1.5707></joint>\n  <joint".into());
        assert_eq!(
            e.to_string(),
            "invalid urdf: expected 3 found 2 for [0 1.5707></joint>\\n  <joint"
        );
        let e = KinematicsError::DuplicateJoint("a\r\tb\u{7}".into());
        assert_eq!(e.to_string(), "duplicate joint name 'a\\r\\tb\\u{7}'");
        assert!(!e.to_string().contains('\n'));
    }

    #[test]
    fn messages_name_the_offending_value() {
        let e = KinematicsError::UnknownLink { link: "l9".into(), context: String::new() };
        assert_eq!(e.to_string(), "unknown link 'l9'");
        let e = KinematicsError::UnknownLink {
            link: "l9".into(),
            context: "parent of joint 'j2'".into(),
        };
        assert_eq!(e.to_string(), "unknown link 'l9' (parent of joint 'j2')");
    }
}
