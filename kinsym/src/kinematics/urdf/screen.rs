//! URDF text read with quick-xml beside urdf-rs, for what urdf-rs cannot do: [`check`] rejects,
//! before urdf-rs sees it, what would make it overflow its stack or panic, and [`locate`] finds
//! where a document that urdf-rs rejected goes wrong. urdf-rs reports its serde errors without
//! a place (`custom: duplicate field 'limit'`, `missing field 'velocity'`, `invalid float
//! literal`), because it deserialises a copy of the document that it wrote itself.
//!
//! [`locate`] walks the document against [`ROBOT`], a table of the elements urdf-rs 0.10 reads
//! (its `deserialize.rs`): their attributes (required or not, and how the value is parsed) and
//! their children (required, single or repeated). Elements outside the table (`<gazebo>`,
//! `<transmission>`) are skipped with their contents, as urdf-rs drops or ignores them. The
//! walk only runs once urdf-rs has failed, so a gap in the table costs a location, never a
//! valid document: without a finding the caller keeps urdf-rs's own message.

use quick_xml::events::{BytesStart, Event};

use super::super::error::line_column;
use super::super::KinematicsError;

/// The deepest element nesting accepted. A URDF nests a handful of levels (robot, link, visual,
/// geometry, mesh); urdf-rs recurses once per level and overflowed its stack at ~12,000.
const MAX_URDF_DEPTH: usize = 64;

/// Rejects documents nested deeper than [`MAX_URDF_DEPTH`], and element and attribute names
/// with an empty namespace prefix (`:name`), which XML namespaces forbid. urdf-rs's XML layer
/// (RustyXML 0.3) accepts such an attribute under a default namespace and then panics when it
/// writes the document back out for its own parser (a fuzzing find,
/// `tests/data/fuzz/urdf-empty-prefix.urdf`). Text the tokenizer cannot read is left to
/// urdf-rs, whose message says what is wrong.
pub(super) fn check(text: &str) -> Result<(), KinematicsError> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut depth = 0usize;
    loop {
        let at = position(&reader);
        let tag = match reader.read_event() {
            Ok(Event::Start(tag)) => {
                depth += 1;
                if depth > MAX_URDF_DEPTH {
                    return Err(KinematicsError::urdf_at(
                        text,
                        at,
                        format!("elements nested more than {MAX_URDF_DEPTH} deep"),
                    ));
                }
                tag
            }
            Ok(Event::Empty(tag)) => tag,
            Ok(Event::End(_)) => {
                depth = depth.saturating_sub(1);
                continue;
            }
            Ok(Event::Eof) | Err(_) => return Ok(()),
            Ok(_) => continue,
        };
        let element = String::from_utf8_lossy(tag.name().as_ref()).into_owned();
        let mut offending = element.starts_with(':').then(|| format!("element <{element}>"));
        for attribute in tag.attributes().with_checks(false).flatten() {
            let key = attribute.key.as_ref();
            if offending.is_none() && key.starts_with(b":") {
                let key = String::from_utf8_lossy(key);
                offending = Some(format!("attribute '{key}' of <{element}>"));
            }
        }
        if let Some(what) = offending {
            return Err(KinematicsError::urdf_at(
                text,
                at,
                format!("{what} has an empty namespace prefix"),
            ));
        }
    }
}

/// The byte offset the reader has reached: where the next event starts.
fn position(reader: &quick_xml::Reader<&[u8]>) -> usize {
    usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX)
}

/// How urdf-rs parses an attribute's value.
#[derive(Clone, Copy)]
enum Value {
    /// Any text.
    Text,
    /// One `f64` (Rust's syntax, surrounding blanks allowed).
    Float,
    /// One `f64` that is not NaN (URDF 1.2 limits).
    Number,
    /// One `f64` that is neither NaN nor negative (URDF 1.2 limits).
    NonNegative,
    /// Three `f64`s among blank-separated words (words that are not numbers are skipped).
    Vec3,
    /// Four `f64`s, the same way.
    Vec4,
    /// A joint type.
    JointType,
}

/// The joint types urdf-rs knows.
const JOINT_TYPES: [&str; 7] =
    ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical"];

impl Value {
    /// What is wrong with `value`, if anything.
    fn problem(self, value: &str) -> Option<String> {
        let numbers = |n: usize| {
            let found = value.split_whitespace().filter(|w| w.parse::<f64>().is_ok()).count();
            (found != n).then(|| format!("is not {n} numbers (found {found})"))
        };
        match self {
            Value::Text => None,
            Value::Float => value.trim().parse::<f64>().is_err().then(|| "is not a number".into()),
            Value::Number | Value::NonNegative => match value.trim().parse::<f64>() {
                Ok(v) if v.is_nan() => Some("is not a number".into()),
                Ok(v) if v < 0.0 && matches!(self, Value::NonNegative) => {
                    Some("is negative".into())
                }
                Ok(_) => None,
                Err(_) => Some("is not a number".into()),
            },
            Value::Vec3 => numbers(3),
            Value::Vec4 => numbers(4),
            Value::JointType => (!JOINT_TYPES.contains(&value))
                .then(|| format!("is not a joint type ({})", JOINT_TYPES.join(", "))),
        }
    }
}

/// An attribute urdf-rs reads.
struct Attr {
    name: &'static str,
    value: Value,
    required: bool,
}

/// How often a child element may appear.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Count {
    /// Exactly once.
    One,
    /// At most once.
    Optional,
    /// Any number of times.
    Many,
}

/// An element urdf-rs reads: its attributes and the children it reads.
struct Element {
    attrs: &'static [Attr],
    children: &'static [(&'static str, Count, &'static Element)],
    /// How urdf-rs reads the element in documents of URDF 1.2 or later, if differently.
    from_1_2: Option<&'static Element>,
}

const fn attr(name: &'static str, value: Value) -> Attr {
    Attr { name, value, required: true }
}

const fn optional(name: &'static str, value: Value) -> Attr {
    Attr { name, value, required: false }
}

const fn leaf(attrs: &'static [Attr]) -> Element {
    Element { attrs, children: &[], from_1_2: None }
}

const fn parent(
    attrs: &'static [Attr],
    children: &'static [(&'static str, Count, &'static Element)],
) -> Element {
    Element { attrs, children, from_1_2: None }
}

use Count::{Many, One, Optional};
use Value::{Float, JointType, NonNegative, Number, Text, Vec3, Vec4};

const POSE: Element = leaf(&[optional("xyz", Vec3), optional("rpy", Vec3)]);
const MASS: Element = leaf(&[attr("value", Float)]);
const INERTIA: Element = leaf(&[
    attr("ixx", Float),
    attr("ixy", Float),
    attr("ixz", Float),
    attr("iyy", Float),
    attr("iyz", Float),
    attr("izz", Float),
]);
const INERTIAL: Element =
    parent(&[], &[("origin", Optional, &POSE), ("mass", One, &MASS), ("inertia", One, &INERTIA)]);
const SOLID: Element = leaf(&[attr("radius", Float), attr("length", Float)]);
const BOX: Element = leaf(&[attr("size", Vec3)]);
const SPHERE: Element = leaf(&[attr("radius", Float)]);
const MESH: Element = leaf(&[attr("filename", Text), optional("scale", Vec3)]);
const GEOMETRY: Element = parent(
    &[],
    &[
        ("box", Optional, &BOX),
        ("cylinder", Optional, &SOLID),
        ("capsule", Optional, &SOLID),
        ("sphere", Optional, &SPHERE),
        ("mesh", Optional, &MESH),
    ],
);
const COLOR: Element = leaf(&[attr("rgba", Vec4)]);
const TEXTURE: Element = leaf(&[attr("filename", Text)]);
const MATERIAL: Element =
    parent(&[attr("name", Text)], &[("color", Optional, &COLOR), ("texture", Optional, &TEXTURE)]);
const VISUAL: Element = parent(
    &[optional("name", Text)],
    &[("origin", Optional, &POSE), ("geometry", One, &GEOMETRY), ("material", Optional, &MATERIAL)],
);
const COLLISION: Element =
    parent(&[optional("name", Text)], &[("origin", Optional, &POSE), ("geometry", One, &GEOMETRY)]);
const LINK: Element = parent(
    &[attr("name", Text)],
    &[
        ("inertial", Optional, &INERTIAL),
        ("visual", Many, &VISUAL),
        ("collision", Many, &COLLISION),
    ],
);
const LINK_NAME: Element = leaf(&[attr("link", Text)]);
/// `<limit>` before URDF 1.2: `velocity` is required, and urdf-rs drops `acceleration`,
/// `deceleration` and `jerk` unread.
const LIMIT: Element = Element {
    attrs: &[
        optional("lower", Float),
        optional("upper", Float),
        optional("effort", Float),
        attr("velocity", Float),
    ],
    children: &[],
    from_1_2: Some(&LIMIT_1_2),
};
/// `<limit>` from URDF 1.2 on: every bound defaults to infinity, NaN is an error, and so is a
/// negative effort, velocity, acceleration, deceleration or jerk.
const LIMIT_1_2: Element = leaf(&[
    optional("lower", Number),
    optional("upper", Number),
    optional("effort", NonNegative),
    optional("velocity", NonNegative),
    optional("acceleration", NonNegative),
    optional("deceleration", NonNegative),
    optional("jerk", NonNegative),
]);
const MIMIC: Element =
    leaf(&[attr("joint", Text), optional("multiplier", Float), optional("offset", Float)]);
const SAFETY: Element = leaf(&[
    optional("soft_lower_limit", Float),
    optional("soft_upper_limit", Float),
    optional("k_position", Float),
    attr("k_velocity", Float),
]);
const AXIS: Element = leaf(&[attr("xyz", Vec3)]);
const CALIBRATION: Element = leaf(&[optional("rising", Float), optional("falling", Float)]);
const DYNAMICS: Element = leaf(&[optional("damping", Float), optional("friction", Float)]);
const JOINT: Element = parent(
    &[attr("name", Text), attr("type", JointType)],
    &[
        ("origin", Optional, &POSE),
        ("parent", One, &LINK_NAME),
        ("child", One, &LINK_NAME),
        ("axis", Optional, &AXIS),
        ("limit", Optional, &LIMIT),
        ("calibration", Optional, &CALIBRATION),
        ("dynamics", Optional, &DYNAMICS),
        ("mimic", Optional, &MIMIC),
        ("safety_controller", Optional, &SAFETY),
    ],
);
/// The document element (whatever its tag is called: urdf-rs does not check).
const ROBOT: Element = parent(
    &[optional("name", Text), optional("version", Text)],
    &[("link", Many, &LINK), ("joint", Many, &JOINT), ("material", Many, &MATERIAL)],
);

/// Whether a `version` attribute names URDF 1.2 or later (as urdf-rs reads it: `major.minor`,
/// anything else is 1.0).
fn at_least_1_2(version: &str) -> bool {
    let parsed = version
        .trim()
        .split_once('.')
        .and_then(|(major, minor)| Some((major.parse::<u32>().ok()?, minor.parse::<u32>().ok()?)));
    parsed.is_some_and(|v| v >= (1, 2))
}

/// An open element on the walk.
struct Open {
    /// The element's tag name.
    tag: String,
    /// Its `name` attribute.
    label: Option<String>,
    /// What urdf-rs reads of it; `None` outside the table.
    schema: Option<&'static Element>,
    /// Where its start tag begins.
    at: usize,
    /// Children read at most once, with where each first appeared.
    seen: Vec<(&'static str, usize)>,
    /// Required attributes absent from the start tag (a child element of the same name
    /// stands in for one, as urdf-rs reads both alike).
    missing: Vec<&'static str>,
}

/// The innermost open element for messages: `joint 'j1'`, `link 'a'`, `<limit> of joint 'j1'`,
/// `<joint>` (without a name).
fn describe(stack: &[Open]) -> String {
    let Some(this) = stack.last() else { return "the document".into() };
    let owner = stack.iter().rev().find(|o| o.tag == "joint" || o.tag == "link");
    match owner {
        Some(owner) if std::ptr::eq(owner, this) => match &owner.label {
            Some(label) => format!("{} '{label}'", owner.tag),
            None => format!("<{}>", owner.tag),
        },
        Some(owner) => match &owner.label {
            Some(label) => format!("<{}> of {} '{label}'", this.tag, owner.tag),
            None => format!("<{}> of an unnamed {}", this.tag, owner.tag),
        },
        None => format!("<{}>", this.tag),
    }
}

/// The first place where `text` departs from what urdf-rs reads: a duplicated child element,
/// a missing required element or attribute, a value that does not parse. `None` when the walk
/// finds nothing (or the text is not well-formed XML, which urdf-rs reports with its place).
pub(super) fn locate(text: &str) -> Option<KinematicsError> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut stack: Vec<Open> = Vec::new();
    let mut version_1_2 = false;
    let fail = |at: usize, message: String| Some(KinematicsError::urdf_at(text, at, message));
    loop {
        let at = position(&reader);
        let (tag, empty) = match reader.read_event() {
            Ok(Event::Start(tag)) => (tag, false),
            Ok(Event::Empty(tag)) => (tag, true),
            Ok(Event::End(_)) => {
                if let Some((at, message)) = missing(&stack) {
                    return fail(at, message);
                }
                stack.pop();
                continue;
            }
            Ok(Event::Eof) | Err(_) => return None,
            Ok(_) => continue,
        };
        let tag_name = String::from_utf8_lossy(tag.name().as_ref()).into_owned();
        let attributes = attributes(&tag);
        let value_of = |key: &str| attributes.iter().find(|(k, _)| k == key).map(|(_, v)| v);
        let schema = match stack.last_mut() {
            None => {
                version_1_2 = value_of("version").is_some_and(|v| at_least_1_2(v));
                Some(&ROBOT)
            }
            Some(parent) => match child_of(parent, &tag_name, at) {
                Ok(schema) => schema,
                Err(first) => {
                    let (line, column) = line_column(text, first);
                    let message = format!(
                        "{} has a second <{tag_name}> (the first at line {line}, column {column})",
                        describe(&stack)
                    );
                    return fail(at, message);
                }
            },
        };
        let schema = schema.map(|s| if version_1_2 { s.from_1_2.unwrap_or(s) } else { s });
        let label = value_of("name").cloned();
        stack.push(Open {
            tag: tag_name,
            label,
            schema,
            at,
            seen: Vec::new(),
            missing: Vec::new(),
        });
        for a in schema.map_or(&[][..], |s| s.attrs) {
            match value_of(a.name) {
                Some(value) => {
                    if let Some(problem) = a.value.problem(value) {
                        return fail(
                            at,
                            format!("{}: {} = '{value}' {problem}", describe(&stack), a.name),
                        );
                    }
                }
                None if a.required => {
                    if let Some(open) = stack.last_mut() {
                        open.missing.push(a.name);
                    }
                }
                None => {}
            }
        }
        if empty {
            if let Some((at, message)) = missing(&stack) {
                return fail(at, message);
            }
            stack.pop();
        }
    }
}

/// The schema of child `name` of `parent` (`None` outside the table), recording single
/// children; `Err` with where the first one began when a single child appears again.
fn child_of(parent: &mut Open, name: &str, at: usize) -> Result<Option<&'static Element>, usize> {
    let Some(schema) = parent.schema else { return Ok(None) };
    parent.missing.retain(|m| *m != name);
    let Some(&(child, count, element)) = schema.children.iter().find(|c| c.0 == name) else {
        return Ok(None);
    };
    if count != Many {
        if let Some(&(_, first)) = parent.seen.iter().find(|s| s.0 == child) {
            return Err(first);
        }
        parent.seen.push((child, at));
    }
    Ok(Some(element))
}

/// What the innermost open element lacks when it closes, and where it began: a required
/// attribute, else a required child.
fn missing(stack: &[Open]) -> Option<(usize, String)> {
    let top = stack.last()?;
    let schema = top.schema?;
    if let Some(attribute) = top.missing.first() {
        return Some((top.at, format!("{} has no {attribute} attribute", describe(stack))));
    }
    let absent = schema
        .children
        .iter()
        .find(|(name, count, _)| *count == One && !top.seen.iter().any(|s| s.0 == *name))?;
    Some((top.at, format!("{} has no <{}>", describe(stack), absent.0)))
}

/// The attributes of a start tag, names and unescaped values (those that do not unescape are
/// left out: RustyXML reports them).
fn attributes(tag: &BytesStart<'_>) -> Vec<(String, String)> {
    tag.attributes()
        .with_checks(false)
        .flatten()
        .filter_map(|a| {
            let value = a.unescape_value().ok()?.into_owned();
            Some((String::from_utf8_lossy(a.key.as_ref()).into_owned(), value))
        })
        .collect()
}
