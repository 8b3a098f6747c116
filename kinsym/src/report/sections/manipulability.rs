//! Example 4.1: the manipulability index, w² = det JJᵀ = |n_J|².

use crate::expr::{ExprId, Graph};
use crate::{matrix, parse, print, simplify};

use super::super::doc::Section;
use super::super::{null_vector, planar3r, show, step, ReportError};

/// §2: Example 4.1, w² = det JJᵀ = |n_J|².
pub(in crate::report) fn build(graph: &mut Graph) -> Result<Section, ReportError> {
    let d = planar3r(graph, "planar:r1,r2,r3", "manipulability2")?;
    let mut sec = Section::new("Example 4.1: the manipulability index");
    let jt = matrix::transpose(&d.model.jacobian);
    let jjt = matrix::mat_mul(graph, &d.model.jacobian, &jt);
    let det = matrix::det(graph, &jjt);
    let n = null_vector(&d);
    let squares: Vec<ExprId> = n.iter().map(|&x| graph.pow(x, 2).unwrap_or(x)).collect();
    let norm2 = graph.add(&squares);
    let proved = simplify::equivalent(graph, det, norm2).map_err(step("Example 4.1"))?;
    let (g_text, g_latex) = (print::unicode(graph, d.g_display), print::latex(graph, d.g_display));
    sec.para(
        "Yoshikawa's index is w = √det(JJᵀ). By Cauchy–Binet, det JJᵀ is the sum of the squared \
         maximal minors of J, which for r = 1 are the components of n_J: kinsym builds \
         manipulability2 that way, so the printed g is compact.",
    );
    sec.code(format!("w² = {g_text}"));
    sec.math(format!("w^2 = {g_latex}"));
    let verdict = if proved { "proved" } else { "NOT confirmed" };
    sec.para(format!(
        "Identity det(JJᵀ) = |n_J|², with det(JJᵀ) computed as the 2×2 determinant of JJᵀ and both \
         sides reduced to the trigonometric normal form: **{verdict}** (for symbolic r1, r2, r3)."
    ));
    // The paper's g1, g2, g3 against n_J (up to sign).
    let paper =
        ["r2*r3*sin(q3)", "r1*r3*sin(q2+q3) + r2*r3*sin(q3)", "r1*r2*sin(q2) + r1*r3*sin(q2+q3)"];
    let mut rows = Vec::new();
    for (i, (&c, p)) in n.iter().zip(paper).enumerate() {
        let e = parse::parse(graph, p).map_err(step("Example 4.1"))?;
        let same = simplify::equivalent(graph, c, e).unwrap_or(false);
        let neg = graph.neg(e);
        let opposite = simplify::equivalent(graph, c, neg).unwrap_or(false);
        let (u, _) = show(graph, c);
        let status = match (same, opposite) {
            (true, _) => "equal".to_owned(),
            (_, true) => "equal up to sign (the sign does not change w)".to_owned(),
            _ => "different".to_owned(),
        };
        rows.push(vec![format!("g{}", i + 1), format!("`{p}`"), format!("`{u}`"), status]);
    }
    sec.table(&["paper", "printed", "kinsym n_J component", "verdict"], rows);
    sec.para(
        "§4's sentence \"Notice that y=0 if and only if y=0 is another (perhaps simpler) criterion\" is \
         garbled in the source text; it reads: w = 0 if and only if w² = 0, so w² is a simpler \
         criterion to maximise than w.",
    );
    sec.findings.push(format!("Example 4.1: det JJᵀ = |n_J|² {verdict}"));
    Ok(sec)
}
