//! Example 5.1 and the branches of G = 0, with the singularity map.

use crate::expr::Graph;

use super::super::doc::Section;
use super::super::{planar3r, step, ReportError};

/// §5: Example 5.1 and the branches of G = 0, by the exact singularity analysis, and the
/// singularity map.
pub(in crate::report) fn build(graph: &mut Graph) -> Result<Section, ReportError> {
    let name = "Example 5.1";
    let d = planar3r(graph, "planar3r", "sin_sq(2,3)")?;
    let options = crate::poles::Options { relation: Some("q3 = q2".into()), ..Default::default() };
    let analysis = crate::poles::analyse(graph, &d, "planar3r", &options).map_err(step(name))?;
    let mut sec =
        Section::new("Example 5.1: the poles of (5.4) in lowest terms, and the branches of G = 0");
    sec.para(
        "The singularities that matter are the poles of the row vector (5.4), (∂G/∂q · J⁺)/(∂G/∂q · n_J), written in lowest terms. kinsym substitutes tᵢ = tan(qᵢ/2), restricts to the branch q3 = q2 before reducing, cancels common factors by exact multivariate GCD, factors the denominator over Q, and isolates its real roots. The full output of `kinsym poles --robot planar3r --objective \"sin_sq(2,3)\" --on \"q3 = q2\"`:",
    );
    sec.code(analysis.to_text(graph));
    let branches: Vec<String> =
        analysis.g_factors.iter().map(|b| format!("`{}` (degree {})", b.name, b.degree)).collect();
    sec.para(format!(
        "G factors into {} branches: {}. The paper mentions only q2 = q3.",
        branches.len(),
        branches.join(", ")
    ));
    if let Some(c) = &analysis.example_5_1 {
        sec.para(format!("**Verdict on Example 5.1**: {}", c.verdict));
        sec.findings.push(format!(
            "Example 5.1: same zero set {}, same multiplicities {}, paper's denominator in lowest terms {}",
            c.same_zero_set, c.same_multiplicities, c.claim_in_lowest_terms
        ));
    }
    sec.findings.push(format!("G = 0 has {} branches: {}", branches.len(), branches.join(", ")));
    sec.para(
        "In the figure below, the right panel plots every branch of G = 0 in the (q2, q3) plane (G does not \
         depend on q1), with the curves where det J_e = 0 and the kinematic singularities; where \
         a branch crosses a det J_e = 0 curve, a trajectory on that branch is stopped. The left \
         panel counts the solutions of G = 0 on each fibre of the workspace: where two of them \
         merge, det J_e = 0.",
    );
    // A coarser grid than `kinsym map`'s default keeps the report fast (the map is a picture).
    let map_options = crate::map::MapOptions { resolution: 100, ..Default::default() };
    let torus =
        crate::poles::analyse(graph, &d, "planar3r", &crate::poles::Options::default()).ok();
    let title = "planar3r, g = sin_sq(2,3): singularities of the extended Jacobian";
    if let Ok(map) = crate::map::compute(graph, &d, torus.as_ref(), title, &map_options, &|| {}) {
        if let Ok(svg) = crate::map::render_svg(&map) {
            sec.figure(
                "fig_singularity_map.svg",
                "Solutions of G = 0 over the workspace with det J_e = 0 (algorithmic) and det JJᵀ = 0 (kinematic), and the branches in the (q2, q3) plane",
                svg,
            );
        }
    }
    Ok(sec)
}
