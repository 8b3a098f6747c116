//! Closed forms of a derivation for people and programs (`kinsym derive`).
//!
//! Every quantity is brought to display form (angle sums contracted, common factors out) within
//! a term budget; a quantity whose expansion exceeds the budget (or whose closed form would
//! print as more than a node budget, shared subexpressions written out) is shown as a listing
//! of its DAG instead, so a 7-joint derivation prints in bounded time and space. Text and LaTeX
//! are for reading and snapshots; JSON carries plain (parseable) strings for tools.
//!
//! [`derivation_with_params`] shows the same derivation with robot parameters replaced by exact
//! values (`kinsym derive --param r2=0.8`): every quantity is substituted, then brought to
//! display form, so the closed forms are those of the robot with those link lengths.

use serde_json::{json, Value};

use crate::derivation::{Derivation, NullSpace};
use crate::expr::{ExprId, Graph, SymbolId};
use crate::number::Rational;
use crate::print;
use crate::simplify;

/// Output formats of `kinsym derive`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Unicode text.
    Text,
    /// LaTeX (an `align*` block).
    Latex,
    /// JSON with plain-text expressions.
    Json,
}

/// Expansions larger than this many terms are shown as a listing instead of a closed form.
pub const DISPLAY_TERM_BUDGET: usize = 2_000;

/// One named quantity.
struct Row {
    name: String,
    latex_name: String,
    value: Shown,
}

enum Shown {
    Closed(ExprId),
    /// Too large to expand: the DAG's size.
    Large(usize),
}

/// Closed forms that would print as more nodes than this (shared subexpressions written out at
/// every use) are shown as a listing too: `tan(tan(…(q1)))` ten deep has a small expansion but
/// printed as 39 MB.
pub const DISPLAY_NODE_BUDGET: usize = 100_000;

fn shown(graph: &mut Graph, e: ExprId) -> Shown {
    match simplify::display_with_limit(graph, e, DISPLAY_TERM_BUDGET) {
        Ok(d) if tree_size(graph, d, DISPLAY_NODE_BUDGET) < DISPLAY_NODE_BUDGET => Shown::Closed(d),
        _ => Shown::Large(graph.dag_size(&[e])),
    }
}

/// The number of nodes of `e` written out as a tree, saturating at `cap`.
fn tree_size(graph: &Graph, e: ExprId, cap: usize) -> usize {
    let mut size = vec![0usize; e.index() + 1];
    for id in graph.reachable(&[e]) {
        let children = graph.node(id).children();
        let s = children.iter().fold(1usize, |acc, c| acc.saturating_add(size[c.index()]));
        size[id.index()] = s.min(cap);
    }
    size[e.index()]
}

/// A section: a heading (with the paper reference) and its rows.
struct Section {
    title: std::borrow::Cow<'static, str>,
    rows: Vec<Row>,
}

fn subscript(i: usize) -> String {
    i.to_string()
        .chars()
        .map(|c| char::from_u32(0x2080 + c.to_digit(10).unwrap_or(0)).unwrap_or(c))
        .collect()
}

/// `e` with the parameter symbols of `values` replaced by their values.
fn substituted(graph: &mut Graph, e: ExprId, values: &[(SymbolId, ExprId)]) -> ExprId {
    if values.is_empty() {
        e
    } else {
        graph.substitute(e, values)
    }
}

fn sections(graph: &mut Graph, d: &Derivation, values: &[(SymbolId, ExprId)]) -> Vec<Section> {
    let model = &d.model;
    let mut out = Vec::new();
    let row = |graph: &mut Graph, name: String, latex_name: String, e: ExprId| {
        let e = substituted(graph, e, values);
        Row { name, latex_name, value: shown(graph, e) }
    };
    if let Some(f) = &model.f {
        let rows = f
            .iter()
            .enumerate()
            .map(|(i, &e)| {
                row(graph, format!("f{}", subscript(i + 1)), format!("f_{{{}}}", i + 1), e)
            })
            .collect();
        out.push(Section { title: "forward kinematics x = f(q)".into(), rows });
    }
    let mut rows = Vec::new();
    for (i, jrow) in model.jacobian.iter().enumerate() {
        for (j, &e) in jrow.iter().enumerate() {
            rows.push(row(
                graph,
                format!("J{}{}", subscript(i + 1), subscript(j + 1)),
                format!("J_{{{}{}}}", i + 1, j + 1),
                e,
            ));
        }
    }
    out.push(Section { title: "task Jacobian J (m×n)".into(), rows });
    match &d.null_space {
        NullSpace::Vector(v) => {
            let rows = v
                .iter()
                .enumerate()
                .map(|(i, &e)| {
                    row(graph, format!("n_J{}", subscript(i + 1)), format!("n_{{J,{}}}", i + 1), e)
                })
                .collect();
            out.push(Section {
                title: "null-space vector n_J = J₁ ∧ … ∧ J_m, component i = (−1)^(i+1) det(J without column i) (§4)".into(),
                rows,
            });
        }
        NullSpace::Basis(z) => {
            let mut rows = Vec::new();
            for (k, col) in z.iter().enumerate() {
                for (i, &e) in col.iter().enumerate() {
                    rows.push(row(
                        graph,
                        format!("Z{}{}", subscript(i + 1), subscript(k + 1)),
                        format!("Z_{{{}{}}}", i + 1, k + 1),
                        e,
                    ));
                }
            }
            let (m, n) = (d.model.task_dim(), d.model.dof());
            let title = if d.basis_columns.iter().copied().eq(0..m) {
                "null-space basis Z (n×r): column k = cross product of the columns 1…m, m+k of J"
                    .to_owned()
            } else {
                let one_based = |cs: &mut dyn Iterator<Item = usize>| {
                    cs.map(|c| (c + 1).to_string()).collect::<Vec<_>>().join(", ")
                };
                let basis = one_based(&mut d.basis_columns.iter().copied());
                let others = one_based(&mut (0..n).filter(|c| !d.basis_columns.contains(c)));
                format!("null-space basis Z (n×r): column k = cross product of the columns {basis} of J and the k-th of {others} (the minor of columns 1…{m} vanishes identically)")
            };
            out.push(Section { title: title.into(), rows });
        }
    }
    // g and det JJᵀ have display forms of their own (a sum of squared minors stays one).
    let g_display = substituted(graph, d.g_display, values);
    let g_row = Row { name: "g".into(), latex_name: "g".into(), value: Shown::Closed(g_display) };
    out.push(Section { title: "objective g".into(), rows: vec![g_row] });
    let rows = d
        .grad_g
        .iter()
        .enumerate()
        .map(|(i, &e)| {
            row(
                graph,
                format!("∂g/∂q{}", i + 1),
                format!("\\partial g/\\partial q_{{{}}}", i + 1),
                e,
            )
        })
        .collect();
    out.push(Section { title: "gradient ∇g".into(), rows });
    let r = d.extension.constraint.len();
    let name = |k: usize| if r == 1 { "G".to_string() } else { format!("G{}", subscript(k + 1)) };
    let latex = |k: usize| if r == 1 { "G".to_string() } else { format!("G_{{{}}}", k + 1) };
    let rows = d
        .extension
        .constraint
        .iter()
        .enumerate()
        .map(|(k, &e)| row(graph, name(k), latex(k), e))
        .collect();
    out.push(Section {
        title: "constraint G = ∇g · n_J (Prop. 4.1; not halved), G = Zᵀ∇g for r > 1".into(),
        rows,
    });
    let mut rows = Vec::new();
    for (k, grad) in d.extension.constraint_grad.iter().enumerate() {
        for (j, &e) in grad.iter().enumerate() {
            rows.push(row(
                graph,
                format!("∂{}/∂q{}", name(k), j + 1),
                format!("\\partial {}/\\partial q_{{{}}}", latex(k), j + 1),
                e,
            ));
        }
    }
    out.push(Section {
        title: "∂G/∂q: the last rows of the extended Jacobian J_e = [J; ∂G/∂q] (4.3)".into(),
        rows,
    });
    let det_title = if r == 1 {
        "det J_e = (−1)^(n+1) ∂G/∂q · n_J: zero at algorithmic and kinematic singularities (Prop. 4.2)"
    } else {
        "det J_e: zero at algorithmic and kinematic singularities"
    };
    let det_row = row(graph, "det J_e".into(), "\\det J_e".into(), d.extension.det);
    out.push(Section { title: det_title.into(), rows: vec![det_row] });
    let det_jjt_display = d.det_jjt_display(graph);
    let jjt_row = Row {
        name: "det JJᵀ".into(),
        latex_name: "\\det JJ^T".into(),
        value: Shown::Closed(substituted(graph, det_jjt_display, values)),
    };
    out.push(Section {
        title: "det JJᵀ = Σ (maximal minors of J)² (Cauchy–Binet; = |n_J|² for r = 1): zero at kinematic singularities".into(),
        rows: vec![jjt_row],
    });
    out
}

/// The derivation in the requested format.
pub fn derivation(graph: &mut Graph, d: &Derivation, robot: &str, format: Format) -> String {
    derivation_with_params(graph, d, robot, format, &[])
}

/// The derivation in the requested format, with the robot parameters `params` (names of
/// symbols of the derivation, such as `r2`) replaced by their exact values in every quantity.
/// The header lists the values. Names are not checked here: a name the derivation does not
/// contain changes nothing (the CLI checks them against the robot first).
pub fn derivation_with_params(
    graph: &mut Graph,
    d: &Derivation,
    robot: &str,
    format: Format,
    params: &[(String, Rational)],
) -> String {
    let values: Vec<(SymbolId, ExprId)> = params
        .iter()
        .filter_map(|(name, value)| {
            let symbol = graph.find_symbol(name)?;
            Some((symbol, graph.constant(value.clone())))
        })
        .collect();
    let model = &d.model;
    let secs = sections(graph, d, &values);
    // Each parameter with its value as the plain printer writes it (`4/5`).
    let printed: Vec<(&str, String)> = params
        .iter()
        .map(|(name, value)| {
            let c = graph.constant(value.clone());
            (name.as_str(), print::plain(graph, c))
        })
        .collect();
    let assignments: Vec<String> =
        printed.iter().map(|(name, value)| format!("{name} = {value}")).collect();
    let note = d.objective.uncentred_note(model);
    let sense = match d.objective.sense() {
        crate::objective::Sense::Maximize => "maximise",
        crate::objective::Sense::Minimize => "minimise",
    };
    match format {
        Format::Text => {
            let mut s = format!(
                "robot {robot}: n = {} joints, task {} (m = {}), redundancy r = {}\nobjective {} ({sense})\n",
                model.dof(),
                model.task.name(),
                model.task_dim(),
                d.redundancy(),
                d.objective.source()
            );
            if !assignments.is_empty() {
                s.push_str(&format!("parameters {}\n", assignments.join(", ")));
            }
            if let Some(note) = &note {
                s.push_str(&format!("note: {note}\n"));
            }
            for sec in &secs {
                s.push_str(&format!("\n{}\n", sec.title));
                for row in &sec.rows {
                    let value = match row.value {
                        Shown::Closed(e) => print::unicode(graph, e),
                        Shown::Large(size) => {
                            format!("(expansion exceeds {DISPLAY_TERM_BUDGET} terms or prints as more than {DISPLAY_NODE_BUDGET} nodes; DAG of {size} nodes: `kinsym eval` evaluates it, `kinsym emit` lowers it to code)")
                        }
                    };
                    s.push_str(&format!("  {} = {}\n", row.name, value));
                }
            }
            s
        }
        Format::Latex => {
            let mut s = format!(
                "% robot {robot}, task {}, objective {} ({sense})\n",
                model.task.name(),
                d.objective.source()
            );
            if !assignments.is_empty() {
                s.push_str(&format!("% parameters {}\n", assignments.join(", ")));
            }
            if let Some(note) = &note {
                s.push_str(&format!("% note: {note}\n"));
            }
            s.push_str("\\begin{align*}\n");
            for sec in &secs {
                s.push_str(&format!("% {}\n", sec.title));
                for row in &sec.rows {
                    let value = match row.value {
                        Shown::Closed(e) => print::latex(graph, e),
                        Shown::Large(size) => format!("\\text{{(DAG of {size} nodes)}}"),
                    };
                    s.push_str(&format!("{} &= {} \\\\\n", row.latex_name, value));
                }
            }
            s.push_str("\\end{align*}\n");
            s
        }
        Format::Json => {
            let mut obj = serde_json::Map::new();
            obj.insert("robot".into(), json!(robot));
            obj.insert("task".into(), json!(model.task.name()));
            obj.insert("n".into(), json!(model.dof()));
            obj.insert("m".into(), json!(model.task_dim()));
            obj.insert("r".into(), json!(d.redundancy()));
            obj.insert("objective".into(), json!(d.objective.source()));
            obj.insert("sense".into(), json!(sense));
            if !printed.is_empty() {
                let values: serde_json::Map<String, Value> = printed
                    .iter()
                    .map(|(name, value)| ((*name).to_owned(), json!(value)))
                    .collect();
                obj.insert("params".into(), Value::Object(values));
            }
            if let Some(note) = &note {
                obj.insert("notes".into(), json!([note]));
            }
            let mut quantities = Vec::new();
            for sec in &secs {
                for row in &sec.rows {
                    // A large DAG printed as a tree could be exponentially long: give its size.
                    quantities.push(match row.value {
                        Shown::Closed(e) => json!({
                            "name": row.name,
                            "section": sec.title,
                            "expr": print::plain(graph, e),
                        }),
                        Shown::Large(size) => json!({
                            "name": row.name,
                            "section": sec.title,
                            "expr": Value::Null,
                            "dag_nodes": size,
                        }),
                    });
                }
            }
            obj.insert("quantities".into(), Value::Array(quantities));
            let mut text = serde_json::to_string_pretty(&Value::Object(obj)).unwrap_or_default();
            text.push('\n');
            text
        }
    }
}
