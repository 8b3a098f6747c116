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

/// Rows of one derivation, with the parameter values substituted into every quantity.
struct Rows<'a> {
    graph: &'a mut Graph,
    values: &'a [(SymbolId, ExprId)],
}

impl Rows<'_> {
    /// The row `name` (`latex_name` in LaTeX) showing `e` in display form.
    fn row(&mut self, name: String, latex_name: String, e: ExprId) -> Row {
        let e = substituted(self.graph, e, self.values);
        Row { name, latex_name, value: shown(self.graph, e) }
    }

    /// A row whose value is already in display form (only substituted).
    fn displayed(&mut self, name: &str, latex_name: &str, e: ExprId) -> Row {
        let e = substituted(self.graph, e, self.values);
        Row { name: name.into(), latex_name: latex_name.into(), value: Shown::Closed(e) }
    }

    /// One row per entry of `matrix` (row-major), named `{name}ᵢⱼ` / `{latex}_{ij}`.
    fn matrix(&mut self, name: &str, latex: &str, matrix: &[Vec<ExprId>]) -> Vec<Row> {
        let mut rows = Vec::new();
        for (i, entries) in matrix.iter().enumerate() {
            for (j, &e) in entries.iter().enumerate() {
                rows.push(self.row(
                    format!("{name}{}{}", subscript(i + 1), subscript(j + 1)),
                    format!("{latex}_{{{}{}}}", i + 1, j + 1),
                    e,
                ));
            }
        }
        rows
    }
}

/// Forward kinematics (when the task has a closed form) and the task Jacobian.
fn kinematics_sections(rows: &mut Rows, d: &Derivation, out: &mut Vec<Section>) {
    if let Some(f) = &d.model.f {
        let f_rows = f
            .iter()
            .enumerate()
            .map(|(i, &e)| {
                rows.row(format!("f{}", subscript(i + 1)), format!("f_{{{}}}", i + 1), e)
            })
            .collect();
        out.push(Section { title: "forward kinematics x = f(q)".into(), rows: f_rows });
    }
    let j_rows = rows.matrix("J", "J", &d.model.jacobian);
    out.push(Section { title: "task Jacobian J (m×n)".into(), rows: j_rows });
    if d.model.compact_jacobian != d.model.jacobian {
        let c_rows = rows.matrix("J̃", "\\tilde{J}", &d.model.compact_jacobian);
        out.push(Section {
            title: "J's compact form J̃ = T(q)·J, det T = 1: rows in a frame of the chain, linear rows about a point of it; the same maximal minors as J, on which n_J, det JJᵀ, G, ∂G/∂q and det J_e are built".into(),
            rows: c_rows,
        });
    }
}

/// The null-space vector n_J (r = 1) or the basis Z (r > 1), with how it is built.
fn null_space_section(rows: &mut Rows, d: &Derivation) -> Section {
    match &d.null_space {
        NullSpace::Vector(v) => {
            let n_rows = v
                .iter()
                .enumerate()
                .map(|(i, &e)| {
                    rows.row(format!("n_J{}", subscript(i + 1)), format!("n_{{J,{}}}", i + 1), e)
                })
                .collect();
            Section {
                title: "null-space vector n_J = J₁ ∧ … ∧ J_m, component i = (−1)^(i+1) det(J without column i) (§4)".into(),
                rows: n_rows,
            }
        }
        NullSpace::Basis(z) => {
            // Z is stored by columns; its rows are named Zᵢₖ (entry i of column k).
            let mut z_rows = Vec::new();
            for (k, col) in z.iter().enumerate() {
                for (i, &e) in col.iter().enumerate() {
                    z_rows.push(rows.row(
                        format!("Z{}{}", subscript(i + 1), subscript(k + 1)),
                        format!("Z_{{{}{}}}", i + 1, k + 1),
                        e,
                    ));
                }
            }
            Section { title: basis_title(d).into(), rows: z_rows }
        }
    }
}

/// How the columns of Z are built: from J's columns 1…m (the usual case) or, when that minor
/// vanishes identically, from the columns the derivation chose.
fn basis_title(d: &Derivation) -> String {
    let (m, n) = (d.model.task_dim(), d.model.dof());
    if d.basis_columns.iter().copied().eq(0..m) {
        return "null-space basis Z (n×r): column k = cross product of the columns 1…m, m+k of J"
            .to_owned();
    }
    let one_based = |cs: &mut dyn Iterator<Item = usize>| {
        cs.map(|c| (c + 1).to_string()).collect::<Vec<_>>().join(", ")
    };
    let basis = one_based(&mut d.basis_columns.iter().copied());
    let others = one_based(&mut (0..n).filter(|c| !d.basis_columns.contains(c)));
    format!("null-space basis Z (n×r): column k = cross product of the columns {basis} of J and the k-th of {others} (the minor of columns 1…{m} vanishes identically)")
}

/// The objective g (in its own display form) and its gradient.
fn objective_sections(rows: &mut Rows, d: &Derivation, out: &mut Vec<Section>) {
    let g_row = rows.displayed("g", "g", d.g_display);
    out.push(Section { title: "objective g".into(), rows: vec![g_row] });
    let grad_rows = d
        .grad_g
        .iter()
        .enumerate()
        .map(|(i, &e)| {
            rows.row(format!("∂g/∂q{}", i + 1), format!("\\partial g/\\partial q_{{{}}}", i + 1), e)
        })
        .collect();
    out.push(Section { title: "gradient ∇g".into(), rows: grad_rows });
}

/// The constraint G and its gradient ∂G/∂q, the added rows of J_e.
fn constraint_sections(rows: &mut Rows, d: &Derivation, out: &mut Vec<Section>) {
    let r = d.extension.constraint.len();
    let name = |k: usize| if r == 1 { "G".to_string() } else { format!("G{}", subscript(k + 1)) };
    let latex = |k: usize| if r == 1 { "G".to_string() } else { format!("G_{{{}}}", k + 1) };
    let g_rows = d
        .extension
        .constraint
        .iter()
        .enumerate()
        .map(|(k, &e)| rows.row(name(k), latex(k), e))
        .collect();
    out.push(Section {
        title: "constraint G = ∇g · n_J (Prop. 4.1; not halved), G = Zᵀ∇g for r > 1".into(),
        rows: g_rows,
    });
    let mut grad_rows = Vec::new();
    for (k, grad) in d.extension.constraint_grad.iter().enumerate() {
        for (j, &e) in grad.iter().enumerate() {
            grad_rows.push(rows.row(
                format!("∂{}/∂q{}", name(k), j + 1),
                format!("\\partial {}/\\partial q_{{{}}}", latex(k), j + 1),
                e,
            ));
        }
    }
    out.push(Section {
        title: "∂G/∂q: the last rows of the extended Jacobian J_e = [J; ∂G/∂q] (4.3)".into(),
        rows: grad_rows,
    });
}

/// det J_e and det JJᵀ: where the solver and the arm are singular.
fn determinant_sections(rows: &mut Rows, d: &Derivation, out: &mut Vec<Section>) {
    let det_title = if d.extension.constraint.len() == 1 {
        "det J_e = (−1)^(n+1) ∂G/∂q · n_J: zero at algorithmic and kinematic singularities (Prop. 4.2)"
    } else {
        "det J_e: zero at algorithmic and kinematic singularities"
    };
    let det_row = rows.row("det J_e".into(), "\\det J_e".into(), d.extension.det);
    out.push(Section { title: det_title.into(), rows: vec![det_row] });
    let det_jjt_display = d.det_jjt_display(rows.graph);
    let jjt_row = rows.displayed("det JJᵀ", "\\det JJ^T", det_jjt_display);
    out.push(Section {
        title: "det JJᵀ = Σ (maximal minors of J)² (Cauchy–Binet; = |n_J|² for r = 1): zero at kinematic singularities".into(),
        rows: vec![jjt_row],
    });
}

/// Every section of `kinsym derive`, in the paper's order.
fn sections(graph: &mut Graph, d: &Derivation, values: &[(SymbolId, ExprId)]) -> Vec<Section> {
    let mut rows = Rows { graph, values };
    let mut out = Vec::new();
    kinematics_sections(&mut rows, d, &mut out);
    out.push(null_space_section(&mut rows, d));
    objective_sections(&mut rows, d, &mut out);
    constraint_sections(&mut rows, d, &mut out);
    determinant_sections(&mut rows, d, &mut out);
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
    let secs = sections(graph, d, &values);
    // Each parameter with its value as the plain printer writes it (`4/5`).
    let params: Vec<(&str, String)> = params
        .iter()
        .map(|(name, value)| {
            let c = graph.constant(value.clone());
            (name.as_str(), print::plain(graph, c))
        })
        .collect();
    let header = Header {
        robot,
        params,
        note: d.objective.uncentred_note(&d.model),
        sense: match d.objective.sense() {
            crate::objective::Sense::Maximize => "maximise",
            crate::objective::Sense::Minimize => "minimise",
        },
    };
    match format {
        Format::Text => text(graph, d, &header, &secs),
        Format::Latex => latex(graph, d, &header, &secs),
        Format::Json => json(graph, d, &header, &secs),
    }
}

/// What every format says before the quantities.
struct Header<'a> {
    robot: &'a str,
    /// Each parameter with its printed value.
    params: Vec<(&'a str, String)>,
    /// The objective's note (an uncentred joint-limit term), if any.
    note: Option<String>,
    /// `maximise` or `minimise`.
    sense: &'static str,
}

impl Header<'_> {
    /// `r2 = 4/5, …`.
    fn assignments(&self) -> String {
        let assignments: Vec<String> =
            self.params.iter().map(|(name, value)| format!("{name} = {value}")).collect();
        assignments.join(", ")
    }
}

/// Unicode text: a header, then one block per section.
fn text(graph: &Graph, d: &Derivation, header: &Header, secs: &[Section]) -> String {
    let model = &d.model;
    let mut s = format!(
        "robot {}: n = {} joints, task {} (m = {}), redundancy r = {}\nobjective {} ({})\n",
        header.robot,
        model.dof(),
        model.task.name(),
        model.task_dim(),
        d.redundancy(),
        d.objective.source(),
        header.sense,
    );
    if !header.params.is_empty() {
        s.push_str(&format!("parameters {}\n", header.assignments()));
    }
    if let Some(note) = &header.note {
        s.push_str(&format!("note: {note}\n"));
    }
    for sec in secs {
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

/// One LaTeX `align*` block, the header and section titles as comments.
fn latex(graph: &Graph, d: &Derivation, header: &Header, secs: &[Section]) -> String {
    let mut s = format!(
        "% robot {}, task {}, objective {} ({})\n",
        header.robot,
        d.model.task.name(),
        d.objective.source(),
        header.sense,
    );
    if !header.params.is_empty() {
        s.push_str(&format!("% parameters {}\n", header.assignments()));
    }
    if let Some(note) = &header.note {
        s.push_str(&format!("% note: {note}\n"));
    }
    s.push_str("\\begin{align*}\n");
    for sec in secs {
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

/// A JSON object: the header's fields and one entry per quantity with its section.
fn json(graph: &Graph, d: &Derivation, header: &Header, secs: &[Section]) -> String {
    let model = &d.model;
    let mut obj = serde_json::Map::new();
    obj.insert("robot".into(), json!(header.robot));
    obj.insert("task".into(), json!(model.task.name()));
    obj.insert("n".into(), json!(model.dof()));
    obj.insert("m".into(), json!(model.task_dim()));
    obj.insert("r".into(), json!(d.redundancy()));
    obj.insert("objective".into(), json!(d.objective.source()));
    obj.insert("sense".into(), json!(header.sense));
    if !header.params.is_empty() {
        let values: serde_json::Map<String, Value> =
            header.params.iter().map(|(name, value)| ((*name).to_owned(), json!(value))).collect();
        obj.insert("params".into(), Value::Object(values));
    }
    if let Some(note) = &header.note {
        obj.insert("notes".into(), json!([note]));
    }
    let mut quantities = Vec::new();
    for sec in secs {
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
