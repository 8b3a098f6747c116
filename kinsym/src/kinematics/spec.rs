//! TOML robot specs: a human-writable description of a planar chain or a DH table.
//!
//! ```toml
//! name = "iiwa7"                   # optional; defaults to the file stem
//! task = "pose"                    # optional default task: planar-position, planar-pose,
//!                                  #   position, orientation or pose; defaults to
//!                                  #   planar-position (planar) or pose (dh)
//! convention = "dh"                # "planar", "dh" (standard) or "modified-dh" (Craig)
//!
//! [[joint]]                        # one table per joint, base first
//! name = "a1"                      # optional; defaults to qN
//! kind = "revolute"                # dh only: "revolute" (default) or "prismatic"
//! d = 0.36                         # dh only: link offset (default 0)
//! a = 0                            # dh only: link length (default 0)
//! alpha = "-pi/2"                  # dh only: link twist (default 0)
//! theta = 0                        # dh only, prismatic joints: the constant joint angle
//! offset = 0                       # dh only: the joint coordinate at q = 0 (θ₀ of a
//!                                  #   revolute joint, d₀ of a prismatic one; default 0)
//! limits = ["-17*pi/18", "17*pi/18"]  # optional [lower, upper], constants, lower < upper
//! ```
//!
//! A planar joint has only `name`, `length` (required) and `limits`: joint i turns about z and
//! link i then translates by `length` along the new x axis. In the modified convention `a` and
//! `alpha` are Craig's `a_{i−1}` and `α_{i−1}`.
//!
//! Every parameter is a number or a string holding an expression in parameter symbols and
//! `pi` (`"r1"`, `"-pi/2"`, `"0.4318 + l"`). Numbers are exact: they are read from their
//! source text, so `0.36` is exactly 9/25. A revolute joint's variable is θ and a prismatic
//! joint's is d, so those keys are rejected in favour of `offset`. Unknown keys are errors, and
//! every error names `file:line:column`.

use serde::Deserialize;
use toml::{Spanned, Value};

use super::chain::{ChainBuilder, Joint};
use super::dh::{DhConvention, DhRow};
use super::param::{self, exact_decimal};
use super::transform::{self, Transform};
use super::{Chain, JointKind, KinematicsError, Task};
use crate::expr::{ExprId, Graph};
use crate::number::Rational;

/// The first pass reads only the convention, which decides the shape of the rest.
#[derive(Deserialize)]
struct Header {
    convention: Spanned<String>,
}

/// The conventions, by their names in specs.
const CONVENTIONS: [(&str, Option<DhConvention>); 3] = [
    ("planar", None),
    ("dh", Some(DhConvention::Standard)),
    ("modified-dh", Some(DhConvention::Modified)),
];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Spec<J> {
    name: Option<String>,
    task: Option<Spanned<String>>,
    #[allow(dead_code, reason = "read by the first pass; listed so that it is a known key")]
    convention: String,
    joint: Spanned<Vec<Spanned<J>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanarJoint {
    name: Option<Spanned<String>>,
    length: Spanned<Value>,
    limits: Option<Spanned<Vec<Spanned<Value>>>>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum Kind {
    Revolute,
    Prismatic,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DhJoint {
    name: Option<Spanned<String>>,
    kind: Option<Kind>,
    d: Option<Spanned<Value>>,
    a: Option<Spanned<Value>>,
    alpha: Option<Spanned<Value>>,
    theta: Option<Spanned<Value>>,
    offset: Option<Spanned<Value>>,
    limits: Option<Spanned<Vec<Spanned<Value>>>>,
}

/// The text being read, for locating errors.
struct Source<'a> {
    file: &'a str,
    text: &'a str,
}

/// Joint limits read from a spec: their values, and the constant expressions as written.
type CheckedLimits = ((f64, f64), (ExprId, ExprId));

impl Source<'_> {
    fn error(&self, at: usize, message: impl Into<String>) -> KinematicsError {
        KinematicsError::spec(self.file, self.text, at, message)
    }

    /// Deserialises the whole text, turning a TOML or serde error into a located one.
    fn read<T: serde::de::DeserializeOwned>(&self) -> Result<T, KinematicsError> {
        toml::from_str(self.text).map_err(|e| {
            let at = e.span().map_or(0, |s| s.start);
            self.error(at, e.message().trim_end().replace('`', "'"))
        })
    }

    /// A parameter: an exact number read from its source text, or an expression string.
    fn param(
        &self,
        graph: &mut Graph,
        what: &str,
        value: &Spanned<Value>,
    ) -> Result<ExprId, KinematicsError> {
        let at = value.span().start;
        match value.get_ref() {
            Value::Integer(i) => Ok(graph.constant(self.number(value, Rational::int(*i)))),
            Value::Float(x) if !x.is_finite() => {
                Err(self.error(at, format!("{what} must be finite, found {x}")))
            }
            Value::Float(x) => {
                let fallback = exact_decimal(*x).unwrap_or(Rational::ZERO);
                Ok(graph.constant(self.number(value, fallback)))
            }
            Value::String(s) => param::parse_parameter(graph, s).map_err(|e| {
                // Point into the string when its source text is the plain quoted value.
                let raw = self.text.get(value.span()).unwrap_or("");
                let inner = if raw.len() == s.len() + 2 && raw.get(1..=s.len()) == Some(s) {
                    at + 1 + e.span.start
                } else {
                    at
                };
                self.error(inner, format!("invalid {what} '{s}': {}", e.kind))
            }),
            other => Err(self.error(
                at,
                format!(
                    "{what} must be a number or an expression string, found {}",
                    other.type_str()
                ),
            )),
        }
    }

    /// The exact value of a TOML number from its source text (`0.36`, `-1_000`, `+2.5e-3`);
    /// `fallback` for forms decimals cannot spell (`0x1f`).
    fn number(&self, value: &Spanned<Value>, fallback: Rational) -> Rational {
        let raw: String = self.text.get(value.span()).unwrap_or("").replace('_', "");
        let (negative, digits) = match raw.as_bytes().first() {
            Some(b'-') => (true, &raw[1..]),
            Some(b'+') => (false, &raw[1..]),
            _ => (false, raw.as_str()),
        };
        match Rational::parse_decimal(digits) {
            Ok(r) if negative => r.neg(),
            Ok(r) => r,
            Err(_) => fallback,
        }
    }

    /// `[lower, upper]` limits, constant expressions: their values, and the expressions
    /// themselves (kept exact for the symbolic objective).
    fn limits(
        &self,
        graph: &mut Graph,
        limits: &Option<Spanned<Vec<Spanned<Value>>>>,
    ) -> Result<Option<CheckedLimits>, KinematicsError> {
        let Some(limits) = limits else { return Ok(None) };
        let at = limits.span().start;
        let [lower, upper] = limits.get_ref().as_slice() else {
            let n = limits.get_ref().len();
            return Err(self.error(at, format!("limits must be [lower, upper], found {n} values")));
        };
        let (lo, hi) = (self.param(graph, "limit", lower)?, self.param(graph, "limit", upper)?);
        let values = param::limits(graph, lo, hi).map_err(|m| self.error(at, m))?;
        Ok(Some((values, (lo, hi))))
    }

    /// The joint's name, or `qN`; an error if it is blank or an earlier joint has it.
    fn name(
        &self,
        name: &Option<Spanned<String>>,
        index: usize,
        seen: &mut Vec<String>,
    ) -> Result<String, KinematicsError> {
        let (text, at) = match name {
            Some(n) => (n.get_ref().clone(), n.span().start),
            None => (format!("q{}", index + 1), 0),
        };
        if text.trim().is_empty() {
            return Err(
                self.error(at, "a joint name is empty: give it a name or leave it out (qN)")
            );
        }
        if seen.contains(&text) {
            return Err(self.error(at, format!("duplicate joint name '{text}'")));
        }
        seen.push(text.clone());
        Ok(text)
    }

    /// The default task, if given.
    fn task(&self, task: &Option<Spanned<String>>) -> Result<Option<Task>, KinematicsError> {
        let Some(task) = task else { return Ok(None) };
        Task::from_name(task.get_ref()).map(Some).ok_or_else(|| {
            let known: Vec<&str> = Task::ALL.iter().map(|t| t.name()).collect();
            self.error(
                task.span().start,
                format!("unknown task '{}'; expected one of {}", task.get_ref(), known.join(", ")),
            )
        })
    }

    /// The joint tables, or an error if there are none.
    fn joints<'s, J>(&self, spec: &'s Spec<J>) -> Result<&'s [Spanned<J>], KinematicsError> {
        let joints = spec.joint.get_ref();
        if joints.is_empty() {
            return Err(self.error(spec.joint.span().start, "the spec has no joints"));
        }
        Ok(joints)
    }

    fn planar(&self, graph: &mut Graph, name: &str) -> Result<Chain, KinematicsError> {
        let spec: Spec<PlanarJoint> = self.read()?;
        let z = transform::unit(graph, 2);
        let zero = graph.int(0);
        let mut builder = ChainBuilder::default();
        let mut seen = Vec::new();
        let joints = self.joints(&spec)?;
        let mut zero_length = None;
        for (i, joint) in joints.iter().enumerate() {
            let joint = joint.get_ref();
            let length = self.param(graph, "length", &joint.length)?;
            if zero_length.is_none() && graph.as_const(length).is_some_and(|c| c.is_zero()) {
                zero_length = Some((i, joint.length.span().start));
            }
            let (limits, exact_limits) = self.limits(graph, &joint.limits)?.unzip();
            builder.joint(Joint {
                name: self.name(&joint.name, i, &mut seen)?,
                kind: JointKind::Revolute,
                axis: z,
                offset: zero,
                limits,
                exact_limits,
            });
            let link = Transform::translation(graph, [length, zero, zero]);
            builder.fixed(graph, link);
        }
        if let Some((i, at)) = zero_length {
            // Named once every joint's name is known, so the message can name the next one.
            return Err(self.error(at, KinematicsError::zero_length(i, &seen).to_string()));
        }
        let name = spec.name.as_deref().unwrap_or(name);
        let task = self.task(&spec.task)?.unwrap_or(Task::PlanarPosition);
        builder.finish(name, Some(task))
    }

    fn dh(
        &self,
        graph: &mut Graph,
        name: &str,
        convention: DhConvention,
    ) -> Result<Chain, KinematicsError> {
        let spec: Spec<DhJoint> = self.read()?;
        let mut rows = Vec::new();
        let mut seen = Vec::new();
        for (i, joint) in self.joints(&spec)?.iter().enumerate() {
            let joint = joint.get_ref();
            let kind = match joint.kind.unwrap_or(Kind::Revolute) {
                Kind::Revolute => JointKind::Revolute,
                Kind::Prismatic => JointKind::Prismatic,
            };
            // The joint's own coordinate is q + offset; its DH key is not a constant.
            let (own, own_key) = match kind {
                JointKind::Revolute => (&joint.theta, "theta"),
                JointKind::Prismatic => (&joint.d, "d"),
            };
            if let Some(v) = own {
                return Err(self.error(
                    v.span().start,
                    format!("'{own_key}' is the variable of this joint; give its value at q = 0 as 'offset'"),
                ));
            }
            let mut get = |what: &str, v: &Option<Spanned<Value>>| match v {
                Some(v) => self.param(graph, what, v),
                None => Ok(graph.int(0)),
            };
            let offset = get("offset", &joint.offset)?;
            let (d, theta) = match kind {
                JointKind::Revolute => (get("d", &joint.d)?, offset),
                JointKind::Prismatic => (offset, get("theta", &joint.theta)?),
            };
            let (a, alpha) = (get("a", &joint.a)?, get("alpha", &joint.alpha)?);
            let name = Some(self.name(&joint.name, i, &mut seen)?);
            let (limits, exact_limits) = self.limits(graph, &joint.limits)?.unzip();
            rows.push(DhRow { kind, d, a, alpha, theta, name, limits, exact_limits });
        }
        let chain = Chain::dh(graph, &rows, convention)?;
        let name = spec.name.as_deref().unwrap_or(name);
        let task = self.task(&spec.task)?.unwrap_or(Task::Pose);
        Ok(chain.with_name(name).with_default_task(Some(task)))
    }
}

impl Chain {
    /// Reads a TOML spec (format in this module's documentation). `file_name` is used in error
    /// messages (`file:line:column: …`) and, without a `name` key, for the chain's name.
    pub fn from_toml_str(
        graph: &mut Graph,
        text: &str,
        file_name: &str,
    ) -> Result<Chain, KinematicsError> {
        let source = Source { file: file_name, text };
        let blank = |line: &str| line.trim().is_empty() || line.trim_start().starts_with('#');
        if text.lines().all(blank) {
            return Err(
                source.error(0, "the spec is empty: it needs a 'convention' and [[joint]] tables")
            );
        }
        let header: Header = source.read()?;
        let stem = std::path::Path::new(file_name)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or(file_name);
        let convention = header.convention.get_ref();
        match CONVENTIONS.iter().find(|(name, _)| name == convention) {
            Some((_, None)) => source.planar(graph, stem),
            Some((_, Some(dh))) => source.dh(graph, stem, *dh),
            None => {
                let known: Vec<&str> = CONVENTIONS.iter().map(|(name, _)| *name).collect();
                Err(source.error(
                    header.convention.span().start,
                    format!(
                        "unknown convention '{convention}'; expected one of {}",
                        known.join(", ")
                    ),
                ))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::testkit::{jacobian, Rng};

    fn error(text: &str) -> String {
        let mut g = Graph::new();
        match Chain::from_toml_str(&mut g, text, "robots/bad.toml") {
            Ok(_) => "no error".to_owned(),
            Err(e) => e.to_string(),
        }
    }

    /// Each preset's spec file describes the same chain: equal elements (ids of one graph),
    /// equal names and tasks, and equal f and J at random configurations.
    #[test]
    fn robot_files_match_the_presets() {
        let files = [
            ("planar3r", include_str!("../../robots/planar3r.toml")),
            ("planar4r", include_str!("../../robots/planar4r.toml")),
            ("wrist4", include_str!("../../robots/wrist4.toml")),
            ("puma7", include_str!("../../robots/puma7.toml")),
            ("iiwa7", include_str!("../../robots/iiwa7.toml")),
        ];
        for (name, text) in files {
            let mut g = Graph::new();
            let (preset, task) = Chain::preset(&mut g, name).unwrap();
            let file = format!("robots/{name}.toml");
            let spec = Chain::from_toml_str(&mut g, text, &file).unwrap();
            assert_eq!(spec, preset, "{name}");
            assert_eq!(spec.default_task(), Some(task), "{name}");
            let (a, b) = (preset.model(&mut g, task).unwrap(), spec.model(&mut g, task).unwrap());
            let mut rng = Rng::new(11);
            for _ in 0..20 {
                let q = rng.config(a.dof());
                assert_eq!(jacobian(&g, &a, &q, &[]), jacobian(&g, &b, &q, &[]), "{name}");
            }
        }
    }

    #[test]
    fn numbers_are_the_decimals_written() {
        let mut g = Graph::new();
        let text = "convention = \"planar\"\n[[joint]]\nlength = 0.36\n[[joint]]\nlength = 1_0\n\
                    [[joint]]\nlength = -2.5e-1\n[[joint]]\nlength = \"r4/2\"\n";
        let chain = Chain::from_toml_str(&mut g, text, "x.toml").unwrap();
        assert_eq!(chain.name(), "x");
        let lengths: Vec<ExprId> = chain
            .elements()
            .iter()
            .filter_map(|e| match e {
                crate::kinematics::Element::Fixed(t) => Some(t.translation[0]),
                _ => None,
            })
            .collect();
        let expected =
            ["9/25", "10", "-1/4", "r4/2"].map(|s| crate::parse::parse(&mut g, s).unwrap());
        assert_eq!(lengths, expected);
    }

    #[test]
    fn errors_name_file_line_and_column() {
        insta::assert_snapshot!(
            error("convention = \"planar\"\n[[joint]]\nlength = 1\n\n[[joint]]\nlimits = [0, 1]\n"),
            @"robots/bad.toml:5:1: missing field 'length'"
        );
        insta::assert_snapshot!(
            error("convention = \"dh\"\n[[joint]]\nd = 0.36\nalpha = true\n"),
            @"robots/bad.toml:4:9: alpha must be a number or an expression string, found boolean"
        );
        insta::assert_snapshot!(
            error("convention = \"dh\"\n[[joint]]\nd = 0.36\nlength = 1\n"),
            @"robots/bad.toml:4:1: unknown field 'length', expected one of 'name', 'kind', 'd', 'a', 'alpha', 'theta', 'offset', 'limits'"
        );
        insta::assert_snapshot!(
            error("convention = \"planar\"\n[[joint]]\nlength = nan\n"),
            @"robots/bad.toml:3:10: length must be finite, found NaN"
        );
        insta::assert_snapshot!(
            error("convention = \"planar\"\n[[joint]]\nlength = -inf\n"),
            @"robots/bad.toml:3:10: length must be finite, found -inf"
        );
        insta::assert_snapshot!(
            error("convention = 3\n"),
            @"robots/bad.toml:1:14: invalid type: integer '3', expected a string"
        );
        insta::assert_snapshot!(
            error("convention = \"DH\"\n"),
            @"robots/bad.toml:1:14: unknown convention 'DH'; expected one of planar, dh, modified-dh"
        );
        insta::assert_snapshot!(
            error("convention = \"dh\"\n[[joint]]\nkind = \"spherical\"\n"),
            @"robots/bad.toml:3:8: unknown variant 'spherical', expected 'revolute' or 'prismatic'"
        );
    }

    #[test]
    fn semantic_errors_are_located_too() {
        insta::assert_snapshot!(
            error("convention = \"planar\"\njoint = []\n"),
            @"robots/bad.toml:2:9: the spec has no joints"
        );
        insta::assert_snapshot!(
            error("convention = \"planar\"\n[[joint]]\nlength = \"2*sinh(r1)\"\n"),
            @"robots/bad.toml:3:13: invalid length '2*sinh(r1)': unknown function 'sinh'"
        );
        insta::assert_snapshot!(
            error("convention = \"planar\"\n[[joint]]\nlength = \"q1\"\n"),
            @"robots/bad.toml:3:11: invalid length 'q1': joint angle 'q1' cannot appear in a robot parameter"
        );
        insta::assert_snapshot!(
            error("convention = \"dh\"\n[[joint]]\ntheta = 0.5\n"),
            @"robots/bad.toml:3:9: 'theta' is the variable of this joint; give its value at q = 0 as 'offset'"
        );
        insta::assert_snapshot!(
            error("convention = \"dh\"\n[[joint]]\nlimits = [1]\n"),
            @"robots/bad.toml:3:10: limits must be [lower, upper], found 1 values"
        );
        insta::assert_snapshot!(
            error("convention = \"dh\"\n[[joint]]\nlimits = [1, \"r\"]\n"),
            @"robots/bad.toml:3:10: limits must be constants, found symbol 'r'"
        );
        insta::assert_snapshot!(
            error("convention = \"dh\"\n[[joint]]\nlimits = [\"pi/2\", 1.5707963267948966]\n"),
            @"robots/bad.toml:3:10: limits [1.5707963267948966, 1.5707963267948966] leave the joint no range: leave 'limits' out for a joint without limits"
        );
        insta::assert_snapshot!(
            error("convention = \"dh\"\n[[joint]]\nname = \" \"\n"),
            @"robots/bad.toml:3:8: a joint name is empty: give it a name or leave it out (qN)"
        );
        insta::assert_snapshot!(
            error("convention = \"dh\"\ntask = \"fly\"\n[[joint]]\n"),
            @"robots/bad.toml:2:8: unknown task 'fly'; expected one of planar-position, planar-pose, position, orientation, pose"
        );
        insta::assert_snapshot!(
            error("convention = \"dh\"\n[[joint]]\nname = \"a\"\n[[joint]]\nname = \"a\"\n"),
            @"robots/bad.toml:5:8: duplicate joint name 'a'"
        );
        insta::assert_snapshot!(
            error("convention = \"planar\"\n[[joint\n"),
            @"robots/bad.toml:2:8: unclosed array table, expected ']]'"
        );
    }
}
