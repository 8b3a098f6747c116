//! The first pass: parameter values and the `--on` relation substituted into J, ∂G/∂q, n_J, G
//! and det JJᵀ, and the angles that enter sines and cosines.

use crate::derivation::Derivation;
use crate::diagnostic;
use crate::expr::{ExprId, Graph, Node, SymbolId};
use crate::kinematics::TaskModel;
use crate::parse::{self, ParseError, Resolution};

use super::{example_5_1, Options, PolesError};

/// A relation `target = value` as given (`text`), parameter values already substituted.
#[derive(Clone, Debug)]
pub(super) struct RelationSubst {
    /// The relation as written.
    pub text: String,
    /// The eliminated joint.
    pub target: SymbolId,
    /// Its value in the other joints.
    pub value: ExprId,
}

/// The quantities of (5.4) and G with parameters (and the relation, where it applies)
/// substituted.
pub(super) struct Restricted {
    /// The relation, if any.
    pub relation: Option<RelationSubst>,
    /// The joints that occur inside sines and cosines, in joint order.
    pub angles: Vec<SymbolId>,
    /// J (m × n) on the relation.
    pub jac: Vec<Vec<ExprId>>,
    /// ∂G/∂q on the relation.
    pub dg: Vec<ExprId>,
    /// n_J on the relation.
    pub n_j: Vec<ExprId>,
    /// det JJᵀ on the relation.
    pub det_jjt: ExprId,
    /// G with parameters substituted but not the relation (its branches are those of the torus).
    pub g_full: ExprId,
    /// G on the relation.
    pub g: ExprId,
    /// Example 5.1's claimed denominator (sin q2 + sin 2q2)·|n_J|² on the relation, in that
    /// setting.
    pub claim: Option<ExprId>,
}

/// Substitutes the options' parameter values, then the relation.
pub(super) fn apply(
    graph: &mut Graph,
    d: &Derivation,
    n_j: &[ExprId],
    options: &Options,
) -> Result<Restricted, PolesError> {
    let model = &d.model;
    let jac = &model.jacobian;
    let dg = &d.extension.constraint_grad[0];
    let g = d.extension.constraint[0];
    let det_jjt = d.det_jjt;
    let mut subst: Vec<(SymbolId, ExprId)> = Vec::new();
    for (name, value) in &options.params {
        if let Some(s) = graph.find_symbol(name) {
            let c = graph.constant(value.clone());
            subst.push((s, c));
        }
    }
    let relation = match &options.relation {
        Some(text) => {
            let (target, value) = parse_relation(graph, model, text)?;
            let value = if subst.is_empty() { value } else { graph.substitute(value, &subst) };
            Some(RelationSubst { text: text.clone(), target, value })
        }
        None => None,
    };
    let mut all_roots: Vec<ExprId> = jac.iter().flatten().copied().collect();
    all_roots.extend(dg);
    all_roots.extend(n_j);
    all_roots.push(g);
    all_roots.push(det_jjt);
    let trig = trig_symbols(graph, &all_roots);
    let angles: Vec<SymbolId> = model.joints.iter().copied().filter(|s| trig.contains(s)).collect();
    let apply = |graph: &mut Graph, e: ExprId, with_relation: bool| {
        let mut e = if subst.is_empty() { e } else { graph.substitute(e, &subst) };
        if with_relation {
            if let Some(rel) = &relation {
                e = graph.substitute(e, &[(rel.target, rel.value)]);
            }
        }
        e
    };
    let jac_r: Vec<Vec<ExprId>> =
        jac.iter().map(|row| row.iter().map(|&e| apply(graph, e, true)).collect()).collect();
    let dg_r: Vec<ExprId> = dg.iter().map(|&e| apply(graph, e, true)).collect();
    let nj_r: Vec<ExprId> = n_j.iter().map(|&e| apply(graph, e, true)).collect();
    let det_r = apply(graph, det_jjt, true);
    let g_full = apply(graph, g, false);
    let g_r = apply(graph, g, true);
    let claim = match &relation {
        Some(rel) => example_5_1::claim(graph, d, rel, det_r),
        None => None,
    };
    Ok(Restricted {
        relation,
        angles,
        jac: jac_r,
        dg: dg_r,
        n_j: nj_r,
        det_jjt: det_r,
        g_full,
        g: g_r,
        claim,
    })
}

/// Parses `lhs = rhs` with one side a joint that does not occur on the other.
pub fn parse_relation(
    graph: &mut Graph,
    model: &TaskModel,
    text: &str,
) -> Result<(SymbolId, ExprId), PolesError> {
    let err = |message: String| PolesError::Relation { text: text.to_owned(), message };
    let parts: Vec<&str> = text.split('=').collect();
    if parts.len() != 2 {
        return Err(err(format!(
            "expected one '=' as in 'q3 = q2', found {}",
            parts.len().saturating_sub(1)
        )));
    }
    let dof = model.dof();
    let joint_names: Vec<String> =
        model.joints.iter().map(|&s| graph.symbol_name(s).to_owned()).collect();
    let mut sides = Vec::with_capacity(2);
    let mut offset = 0usize;
    for part in &parts {
        let mut resolve = |_: &mut Graph, name: &str| {
            if joint_names.iter().any(|n| n == name) {
                Resolution::Symbol
            } else if let Some(k) = name.strip_prefix('q').and_then(|r| r.parse::<usize>().ok()) {
                Resolution::Reject(format!(
                    "joint q{k} does not exist: the robot has {dof} joints (q1…q{dof})"
                ))
            } else {
                Resolution::Reject(format!(
                    "unknown name '{name}': a relation may use the joints q1…q{dof} and pi"
                ))
            }
        };
        match parse::parse_with(graph, part, &mut resolve) {
            Ok(e) => sides.push(e),
            Err(e) => return Err(err(render_at(&e, text, part, offset))),
        }
        offset += part.len() + 1;
    }
    let (lhs, rhs) = (sides[0], sides[1]);
    let joint_of = |g: &Graph, e: ExprId| g.as_sym(e).filter(|s| model.joints.contains(s));
    let occurs = |g: &Graph, e: ExprId, s: SymbolId| g.free_symbols(&[e]).contains(&s);
    if let Some(s) = joint_of(graph, lhs) {
        if !occurs(graph, rhs, s) {
            return Ok((s, rhs));
        }
    }
    if let Some(s) = joint_of(graph, rhs) {
        if !occurs(graph, lhs, s) {
            return Ok((s, lhs));
        }
    }
    Err(err("expected the form 'qi = expression in the other joints'".to_owned()))
}

/// A parse error of one side of the relation (`part`, at byte `offset` of `text`), with the
/// column in the whole text and a caret.
fn render_at(e: &ParseError, text: &str, part: &str, offset: usize) -> String {
    let span = offset + e.span.start.min(part.len())..offset + e.span.end.min(part.len());
    let (_, column) = diagnostic::line_column(text, span.start);
    format!("{} at column {column}\n{}", e.kind, diagnostic::caret(text, span))
}

/// Symbols that occur inside `sin`/`cos` arguments below `roots`.
fn trig_symbols(graph: &Graph, roots: &[ExprId]) -> Vec<SymbolId> {
    let mut out = Vec::new();
    for id in graph.reachable(roots) {
        if let Node::Func(crate::expr::Func::Sin | crate::expr::Func::Cos, arg) = graph.node(id) {
            out.extend(graph.free_symbols(&[*arg]));
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}
