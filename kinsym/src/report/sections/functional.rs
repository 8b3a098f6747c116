//! The functional constraint q2 + q3 = C of the paper's §3 and its singularities.

use crate::expr::Graph;
use crate::kinematics::Chain;
use crate::{parse, simplify};

use super::super::doc::Section;
use super::super::{show, step, ReportError};

/// §6: §3's functional constraint q2 + q3 = C and its intrinsic singularities.
pub(in crate::report) fn build(graph: &mut Graph) -> Result<Section, ReportError> {
    let name = "functional constraint";
    let (chain, task) = Chain::preset(graph, "planar:r1,r2,r3").map_err(step(name))?;
    let model = chain.model(graph, task).map_err(step(name))?;
    let (q2, q3) = (graph.sym(model.joints[1]), graph.sym(model.joints[2]));
    let relation = graph.add(&[q2, q3]);
    // J extended by ∂h/∂q for h = q2 + q3, by the same code as the extended Jacobian.
    let ext = crate::derivation::Extension::functional(graph, &model, vec![relation])
        .map_err(step(name))?;
    // On the constraint, q3 = C − q2.
    let c = graph.symbol("C");
    let q3_on = graph.sub(c, q2);
    let det = graph.substitute(ext.det, &[(model.joints[2], q3_on)]);
    let (shown, latex) = show(graph, det);
    let paper = parse::parse(graph, "r1*sin(q2) + r3*sin(q2 - C)").map_err(step(name))?;
    let r2 = graph.symbol("r2");
    let scaled = graph.mul(&[r2, paper]);
    let agrees = simplify::equivalent(graph, det, scaled).map_err(step(name))?;
    let mut sec = Section::new("§3: the functional constraint q2 + q3 = C");
    sec.para(
        "Imposing q2 + q3 = C resolves the redundancy too: J is extended by the gradient of the relation instead of ∂G/∂q. Its determinant, on the constraint q3 = C − q2, locates the intrinsic singularities of the constrained mechanism:",
    );
    sec.code(format!("det [J; ∂(q2+q3)/∂q] at q3 = C − q2:  {shown}"));
    sec.math(format!("\\det J_h = {latex}"));
    let verdict = if agrees { "agrees" } else { "does NOT agree" };
    // The same pole machinery as Example 5.1: half-angle form, lowest terms, factors over Q.
    let mut angles = model.joints.clone();
    angles.push(graph.find_symbol("C").unwrap_or(model.joints[0]));
    let factors = crate::poles::factor_trig(graph, det, &angles, crate::poles::DEFAULT_TERM_LIMIT)
        .map_err(step(name))?;
    let rows: Vec<Vec<String>> = factors
        .factors
        .iter()
        .map(|(info, k)| {
            let zeros = if info.factor.is_parameter_only(&factors.vars) {
                "a link length: never zero for a real arm".to_owned()
            } else {
                "the intrinsic singularities".to_owned()
            };
            vec![format!("{}", info.trig), info.halfangle.clone(), k.to_string(), zeros]
        })
        .collect();
    let n_factors = rows.len();
    sec.para(format!(
        "The pole machinery of Example 5.1 (t = tan(θ/2) for θ2 and C, lowest terms, exact \
         factorisation over Q) splits det J_h into {n_factors} irreducible factors:"
    ));
    sec.table(&["factor", "half-angle form", "multiplicity", "zeros"], rows);
    sec.para(format!(
        "The paper says the constrained Jacobian loses rank where r1 sin θ2 + r3 sin(θ2 − C) = 0; \
         kinsym's determinant is r2 times that expression ({verdict}, canonical comparison), so \
         the singular set is the same, and it is met for every C (for instance θ2 = 0 when C = 0): \
         unavoidable singularities that the extended Jacobian does not introduce."
    ));
    sec.findings.push(format!("§3: det of the functional-constraint Jacobian {verdict} with r2·(r1 sin q2 + r3 sin(q2 − C)); {n_factors} irreducible factors"));
    Ok(sec)
}
