//! Objective functions g(q): named built-ins and user expressions.
//!
//! An objective is given as text: `sin_sq(2,3)` (Σ sin² of the listed joints; the paper's
//! Example 4.3 is `sin_sq(2,3)`), `manipulability2` (det JJᵀ, built by Cauchy–Binet as the sum
//! of the squared maximal minors of J, which for r = 1 is |n_J|²), `manipulability` (its square
//! root, Yoshikawa's index), `joint_centering` (−Σ (qᵢ − midᵢ)², midpoints (lower + upper)/2
//! of the joint limits as exact expressions, so a spec's `"pi/2"` stays π/2; a joint without
//! limits has no range to centre in and gets midpoint 0, its zero position, which
//! [`Objective::uncentred_joints`] reports and the CLI states), or any expression of the
//! parser's syntax in the joint angles and the robot's parameters, where the built-in names
//! may appear as terms
//! (`manipulability2 - q1^2`). A `max:` or `min:` prefix states the sense; the derivation's
//! constraint G = 0 holds at both kinds of extrema, so the sense only documents intent and
//! chooses the sign of the gradient for the null-space law.

use crate::expr::{ExprId, Graph};
use crate::kinematics::{Line, TaskModel};
use crate::matrix::Minors;
use crate::number::Rational;
use crate::parse::{self, ParseError, Resolution};

/// Whether g is to be maximised or minimised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sense {
    /// Maximise g (the default).
    Maximize,
    /// Minimise g.
    Minimize,
}

#[derive(Clone, Debug, PartialEq)]
enum Kind {
    SinSq(Vec<usize>),
    Expression(String),
}

/// An objective as the user stated it, before it is built for a robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Objective {
    source: String,
    sense: Sense,
    kind: Kind,
}

/// Why an objective could not be read or built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ObjectiveError {
    /// The text is empty.
    #[error("empty objective")]
    Empty,
    /// `sin_sq(...)` has a malformed joint list.
    #[error("sin_sq expects a list of joint numbers such as sin_sq(2,3), got '{}'", Line(.0))]
    SinSqList(String),
    /// A joint number or joint name beyond the robot's joints.
    #[error("joint {} does not exist: the robot has {dof} joints (q1…q{dof})", Line(.joint))]
    NoSuchJoint {
        /// The joint as written.
        joint: String,
        /// The robot's number of joints.
        dof: usize,
    },
    /// A denominator simplifies to zero, so the objective is defined nowhere.
    #[error("the objective '{}' divides by zero: its denominator {denominator} simplifies to 0", Line(.objective))]
    DivisionByZero {
        /// The objective as written.
        objective: String,
        /// The denominator that vanishes identically, printed.
        denominator: String,
    },
    /// The expression does not parse, or names something unknown; `rendered` is the objective
    /// with a caret under the offending characters.
    #[error("{error}\n{rendered}")]
    Parse {
        /// The parse error.
        error: ParseError,
        /// The objective text with a caret line under the offending characters.
        rendered: String,
    },
}

/// The names the objective syntax reserves for built-ins.
pub const BUILTIN_NAMES: [&str; 3] = ["manipulability2", "manipulability", "joint_centering"];

impl Objective {
    /// Reads an objective (see the module documentation for the syntax).
    pub fn parse(text: &str) -> Result<Objective, ObjectiveError> {
        let trimmed = text.trim();
        let (sense, body) = if let Some(rest) = trimmed.strip_prefix("max:") {
            (Sense::Maximize, rest.trim())
        } else if let Some(rest) = trimmed.strip_prefix("min:") {
            (Sense::Minimize, rest.trim())
        } else {
            (Sense::Maximize, trimmed)
        };
        if body.is_empty() {
            return Err(ObjectiveError::Empty);
        }
        let kind = match body.strip_prefix("sin_sq") {
            Some(rest) => {
                let list = rest
                    .trim()
                    .strip_prefix('(')
                    .and_then(|r| r.strip_suffix(')'))
                    .ok_or_else(|| ObjectiveError::SinSqList(body.to_owned()))?;
                let joints = list
                    .split(',')
                    .map(|j| j.trim().parse::<usize>().ok().filter(|&j| j >= 1))
                    .collect::<Option<Vec<usize>>>()
                    .ok_or_else(|| ObjectiveError::SinSqList(body.to_owned()))?;
                Kind::SinSq(joints)
            }
            None => Kind::Expression(body.to_owned()),
        };
        Ok(Objective { source: trimmed.to_owned(), sense, kind })
    }

    /// The objective as written.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Maximise or minimise.
    pub fn sense(&self) -> Sense {
        self.sense
    }

    /// The joints (0-based) that `joint_centering` centres on 0 because they have no limits:
    /// empty unless the objective uses `joint_centering`. A joint without limits has no range
    /// to centre in; its term (qᵢ − 0)² pulls it towards its zero position instead, which the
    /// CLI states as a note (`derive`) and a warning (every subcommand).
    pub fn uncentred_joints(&self, model: &TaskModel) -> Vec<usize> {
        let uses_centering = match &self.kind {
            Kind::SinSq(_) => false,
            Kind::Expression(text) => mentions(text, "joint_centering"),
        };
        if !uses_centering {
            return Vec::new();
        }
        (0..model.dof()).filter(|&i| model.limits.get(i).is_none_or(Option::is_none)).collect()
    }

    /// A sentence saying which joints [`Objective::uncentred_joints`] centres on 0, by name;
    /// `None` when there are none.
    pub fn uncentred_note(&self, model: &TaskModel) -> Option<String> {
        let joints = self.uncentred_joints(model);
        let names: Vec<&str> =
            joints.iter().map(|&i| model.joint_names.get(i).map_or("?", String::as_str)).collect();
        match names.as_slice() {
            [] => None,
            [one] => Some(format!(
                "joint_centering: joint {one} has no limits, so its midpoint is taken as 0 (the term pulls it towards its zero position)"
            )),
            many => Some(format!(
                "joint_centering: joints {} have no limits, so their midpoints are taken as 0 (their terms pull them towards their zero positions)",
                many.join(", ")
            )),
        }
    }

    /// Builds g for a robot: returns `(g, display)`, where `display` is an equal expression in
    /// the compact form a reader expects (`manipulability2` stays a sum of squared minors
    /// instead of being expanded). `minors` is the table of J's minors (on its compact form),
    /// shared with the derivation.
    pub fn build(
        &self,
        graph: &mut Graph,
        model: &TaskModel,
        minors: &mut Minors,
    ) -> Result<(ExprId, ExprId), ObjectiveError> {
        let dof = model.dof();
        match &self.kind {
            Kind::SinSq(joints) => {
                let mut terms = Vec::with_capacity(joints.len());
                for &j in joints {
                    if j > dof {
                        return Err(ObjectiveError::NoSuchJoint { joint: j.to_string(), dof });
                    }
                    let q = graph.sym(model.joints[j - 1]);
                    let s = graph.sin(q);
                    terms.push(graph.pow(s, 2).unwrap_or(s));
                }
                let g = graph.add(&terms);
                Ok((g, g))
            }
            Kind::Expression(text) => {
                let g = build_expression(graph, model, minors, text, false)?;
                if let Some(d) = zero_denominator(graph, g) {
                    return Err(ObjectiveError::DivisionByZero {
                        objective: self.source.clone(),
                        denominator: crate::print::unicode(graph, d),
                    });
                }
                let uses_builtin = BUILTIN_NAMES.iter().any(|b| text.contains(b));
                let display = if uses_builtin {
                    // The same expression with each minor in display form: Σ (n_J,i)², not
                    // the expansion of the whole sum.
                    build_expression(graph, model, minors, text, true)?
                } else {
                    display_or_self(graph, g)
                };
                Ok((g, display))
            }
        }
    }
}

/// A denominator of `e` (the base of a negative power) that simplifies to zero, so that `e` is
/// defined nowhere, such as `sin²q1 + cos²q1 − 1`. The parser rejects literal zeros; this
/// catches the identities. Denominators too large to simplify are assumed nonzero.
fn zero_denominator(graph: &mut Graph, e: ExprId) -> Option<ExprId> {
    const DENOMINATOR_TERMS: usize = 5_000;
    let bases: Vec<ExprId> = graph
        .reachable(&[e])
        .into_iter()
        .filter_map(|id| match graph.node(id) {
            crate::expr::Node::Pow(base, k) if *k < 0 => Some(*base),
            _ => None,
        })
        .collect();
    bases.into_iter().find(|&b| {
        match crate::simplify::simplify_with_limit(graph, b, DENOMINATOR_TERMS) {
            Ok(s) => graph.as_const(s).is_some_and(|c| c.is_zero()),
            Err(crate::simplify::SimplifyError::DivisionByZero { .. }) => true,
            Err(_) => false,
        }
    })
}

/// The display form of `e`, or `e` itself when its expansion is too large to be readable.
fn display_or_self(graph: &mut Graph, e: ExprId) -> ExprId {
    const READABLE_TERMS: usize = 5_000;
    crate::simplify::display_with_limit(graph, e, READABLE_TERMS).unwrap_or(e)
}

/// Builds an expression objective; with `pretty`, the built-ins are built from display forms.
fn build_expression(
    graph: &mut Graph,
    model: &TaskModel,
    minors: &mut Minors,
    text: &str,
    pretty: bool,
) -> Result<ExprId, ObjectiveError> {
    let dof = model.dof();
    let params = model_parameters(graph, model);
    let mut resolve = |graph: &mut Graph, name: &str| -> Resolution {
        if let Some(id) = builtin(graph, model, minors, name, pretty) {
            return Resolution::Expr(id);
        }
        if let Some(index) = joint_index(name) {
            return if (1..=dof).contains(&index) {
                Resolution::Expr(graph.sym(model.joints[index - 1]))
            } else {
                Resolution::Reject(format!(
                    "joint {name} does not exist: the robot has {dof} joints (q1…q{dof})"
                ))
            };
        }
        if params.iter().any(|p| p == name) {
            return Resolution::Symbol;
        }
        let known = if params.is_empty() {
            String::new()
        } else {
            format!(", parameters {}", params.join(", "))
        };
        Resolution::Reject(format!(
            "unknown name '{name}': use joints q1…q{dof}{known}, or {}",
            BUILTIN_NAMES.join(", ")
        ))
    };
    parse::parse_with(graph, text, &mut resolve).map_err(|error| {
        // The input line and the caret under it; the message itself is `error`.
        let rendered = error.render(text).lines().skip(1).collect::<Vec<_>>().join("\n");
        ObjectiveError::Parse { error, rendered }
    })
}

/// Whether `text` has `name` as a whole identifier (not inside a longer one).
fn mentions(text: &str, name: &str) -> bool {
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    text.match_indices(name).any(|(at, _)| {
        let before = text[..at].chars().next_back();
        let after = text[at + name.len()..].chars().next();
        !before.is_some_and(is_ident) && !after.is_some_and(is_ident)
    })
}

/// `qN` → N.
fn joint_index(name: &str) -> Option<usize> {
    name.strip_prefix('q')?.parse().ok()
}

/// The names of the free parameters of a model (symbols other than the joints and π).
fn model_parameters(graph: &Graph, model: &TaskModel) -> Vec<String> {
    let roots: Vec<ExprId> = model.jacobian.iter().flatten().copied().collect();
    graph
        .free_symbols(&roots)
        .into_iter()
        .filter(|s| !model.joints.contains(s) && *s != crate::expr::SymbolId::PI)
        .map(|s| graph.symbol_name(s).to_owned())
        .collect()
}

/// The expression of a named built-in, or `None` if `name` is not one.
fn builtin(
    graph: &mut Graph,
    model: &TaskModel,
    minors: &mut Minors,
    name: &str,
    pretty: bool,
) -> Option<ExprId> {
    match name {
        "manipulability2" => Some(manipulability2(graph, model, minors, pretty)),
        "manipulability" => {
            let w2 = manipulability2(graph, model, minors, pretty);
            Some(graph.sqrt(w2))
        }
        "joint_centering" => {
            let terms: Vec<ExprId> = (0..model.dof())
                .map(|i| {
                    let q = graph.sym(model.joints[i]);
                    let mid = midpoint(graph, model, i);
                    let d = graph.sub(q, mid);
                    graph.pow(d, 2).unwrap_or(d)
                })
                .collect();
            let sum = graph.add(&terms);
            Some(graph.neg(sum))
        }
        _ => None,
    }
}

/// `joint_centering`'s midpoint of joint `i` (0-based): (lower + upper)/2 of its exact limits
/// (π/2 stays π/2), or of the exact decimals of its float limits when the model has no exact
/// ones, and 0, the joint's zero position, for a joint without limits
/// ([`Objective::uncentred_joints`] lists those).
fn midpoint(graph: &mut Graph, model: &TaskModel, i: usize) -> ExprId {
    let half = Rational::new(1, 2).unwrap_or(Rational::ZERO);
    if let Some(&Some((lower, upper))) = model.exact_limits.get(i) {
        let sum = graph.add(&[lower, upper]);
        return graph.scale_by(half, sum);
    }
    let mid = model.limits.get(i).copied().flatten().and_then(|(lo, hi)| {
        // Halves first: (lo + hi) overflows for limits near ±f64::MAX.
        Rational::from_f64_decimal(lo / 2.0 + hi / 2.0)
    });
    graph.constant(mid.unwrap_or(Rational::ZERO))
}

/// det JJᵀ by Cauchy–Binet: the sum of the squares of all maximal minors of J. For r = 1 the
/// minors are the components of n_J up to sign, so this is |n_J|² (Example 4.1). With `pretty`
/// each minor is in display form.
pub fn manipulability2(
    graph: &mut Graph,
    model: &TaskModel,
    minors: &mut Minors,
    pretty: bool,
) -> ExprId {
    let (n, m) = (model.dof(), model.task_dim());
    let terms: Vec<ExprId> = subsets(n, m)
        .into_iter()
        .map(|cols| {
            let raw = minors.minor(graph, &cols);
            let d = if pretty { display_or_self(graph, raw) } else { raw };
            graph.pow(d, 2).unwrap_or(d)
        })
        .collect();
    graph.add(&terms)
}

/// All k-element subsets of 0..n in lexicographic order.
pub fn subsets(n: usize, k: usize) -> Vec<Vec<usize>> {
    fn go(start: usize, n: usize, k: usize, cur: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if cur.len() == k {
            out.push(cur.clone());
            return;
        }
        for i in start..n {
            if n - i < k - cur.len() {
                break;
            }
            cur.push(i);
            go(i + 1, n, k, cur, out);
            cur.pop();
        }
    }
    let mut out = Vec::new();
    go(0, n, k, &mut Vec::with_capacity(k), &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_builtins_and_senses() {
        let o = Objective::parse("sin_sq(2, 3)").unwrap();
        assert_eq!(o.kind, Kind::SinSq(vec![2, 3]));
        assert_eq!(o.sense(), Sense::Maximize);
        let o = Objective::parse("min: q1^2").unwrap();
        assert_eq!(o.sense(), Sense::Minimize);
        assert_eq!(o.kind, Kind::Expression("q1^2".into()));
        assert_eq!(Objective::parse("  "), Err(ObjectiveError::Empty));
        assert!(matches!(Objective::parse("sin_sq(2,x)"), Err(ObjectiveError::SinSqList(_))));
        assert!(matches!(Objective::parse("sin_sq(0)"), Err(ObjectiveError::SinSqList(_))));
    }

    #[test]
    fn joint_centering_midpoints_survive_limits_near_f64_max() {
        use crate::kinematics::{Chain, Task};
        let mut g = Graph::new();
        let one = g.int(1);
        let chain = Chain::planar(&mut g, &[one, one]).unwrap();
        let mut model = chain.model(&mut g, Task::PlanarPosition).unwrap();
        // (lo + hi) / 2 overflows here; the midpoint is 1.35e308.
        model.limits = vec![Some((1.0e308, 1.7e308)), Some((-1.0, 3.0))];
        let mut minors = Minors::new(model.jacobian.clone());
        let (centering, _) = Objective::parse("joint_centering")
            .unwrap()
            .build(&mut g, &model, &mut minors)
            .unwrap();
        let at_mid = crate::tape::evaluate(&g, centering, &[("q1", 1.35e308), ("q2", 1.0)]);
        assert_eq!(at_mid, Ok(0.0));
        let off = crate::tape::evaluate(&g, centering, &[("q1", 1.35e308), ("q2", 3.0)]);
        assert_eq!(off, Ok(-4.0));
    }

    #[test]
    fn joint_centering_keeps_spec_limits_exact_and_lists_joints_without_limits() {
        use crate::kinematics::Chain;
        let mut g = Graph::new();
        let spec = "convention = \"planar\"\n[[joint]]\nlength = 1\nlimits = [\"pi/2\", \"pi\"]\n\
                    [[joint]]\nlength = 1\nlimits = [-1, 0.2]\n[[joint]]\nlength = 1\n";
        let chain = Chain::from_toml_str(&mut g, spec, "l.toml").unwrap();
        let model = chain.model(&mut g, crate::kinematics::Task::PlanarPosition).unwrap();
        let objective = Objective::parse("joint_centering").unwrap();
        let mut minors = Minors::new(model.jacobian.clone());
        let (centering, _) = objective.build(&mut g, &model, &mut minors).unwrap();
        // The midpoints 3π/4 and −2/5 exactly, and 0 for the joint without limits.
        let expected =
            crate::parse::parse(&mut g, "-((q1 - 3*pi/4)^2 + (q2 + 2/5)^2 + q3^2)").unwrap();
        let difference = g.sub(centering, expected);
        let zero = g.int(0);
        assert_eq!(crate::simplify::simplify(&mut g, difference).unwrap(), zero);
        let shown = crate::print::plain(&g, centering);
        assert!(shown.contains("3*pi/4") && !shown.contains("00000"), "{shown}");
        assert_eq!(objective.uncentred_joints(&model), vec![2]);
        let note = objective.uncentred_note(&model).unwrap();
        assert!(note.contains("joint q3 has no limits, so its midpoint is taken as 0"), "{note}");
        // Objectives without joint_centering assume nothing; a longer name is not a use.
        for other in ["sin_sq(2,3)", "manipulability2", "q1^2 + joint_centering2"] {
            assert_eq!(
                Objective::parse(other).unwrap().uncentred_joints(&model),
                Vec::<usize>::new()
            );
        }
        let mixed = Objective::parse("joint_centering + sin(q1)^2").unwrap();
        assert_eq!(mixed.uncentred_joints(&model), vec![2]);
    }

    #[test]
    fn subsets_are_complete_and_ordered() {
        let s = subsets(4, 2);
        assert_eq!(s, vec![vec![0, 1], vec![0, 2], vec![0, 3], vec![1, 2], vec![1, 3], vec![2, 3]]);
        assert_eq!(subsets(7, 6).len(), 7);
        assert_eq!(subsets(3, 0), vec![Vec::<usize>::new()]);
    }
}
