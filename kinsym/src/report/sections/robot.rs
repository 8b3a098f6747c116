//! The planar 3R of Fig. 3.1: f, J and n_J.

use crate::expr::Graph;
use crate::{parse, simplify};

use super::super::doc::Section;
use super::super::{figures, null_vector, planar3r, show, step, ReportError};

/// §1: the planar 3R of Fig. 3.1, its f, J and n_J.
pub(in crate::report) fn build(graph: &mut Graph) -> Result<Section, ReportError> {
    let d = planar3r(graph, "planar:r1,r2,r3", "sin_sq(2,3)")?;
    let mut sec = Section::new("The planar 3R of Fig. 3.1: f, J and n_J");
    sec.para(
        "The redundant planar linkage of the paper's Fig. 3.1: three revolute joints, links r1, r2, \
         r3, and the task of positioning the wrist point (m = 2, n = 3, r = 1). kinsym builds the \
         forward kinematics, differentiates it, and forms the null-space vector n_J = J₁ ∧ J₂ \
         (component i = (−1)^(i+1) det J without column i, §4).",
    );
    let lengths = [1.0, 1.0, 1.0];
    let poses = vec![
        ("q = (0.3, 0.8, 0.8)".to_owned(), figures::planar_points(&lengths, &[0.3, 0.8, 0.8])),
        ("q = (1.2, −1.0, 2.0)".to_owned(), figures::planar_points(&lengths, &[1.2, -1.0, 2.0])),
    ];
    let svg = figures::planar_arm("Planar 3R, unit links (Fig. 3.1)", &poses, 3.0)
        .map_err(step("figure"))?;
    sec.figure("fig_planar3r.svg", "The planar 3R with unit links in two configurations", svg);
    let mut text = String::new();
    let mut latex = String::new();
    let f = d.model.f.clone().unwrap_or_default();
    for (i, &e) in f.iter().enumerate() {
        let (u, l) = show(graph, e);
        text.push_str(&format!("f{} = {u}\n", i + 1));
        latex.push_str(&format!("f_{{{}}} &= {l} \\\\\n", i + 1));
    }
    for (i, row) in d.model.jacobian.iter().enumerate() {
        for (j, &e) in row.iter().enumerate() {
            let (u, l) = show(graph, e);
            text.push_str(&format!("J{}{} = {u}\n", i + 1, j + 1));
            latex.push_str(&format!("J_{{{}{}}} &= {l} \\\\\n", i + 1, j + 1));
        }
    }
    for (i, &e) in null_vector(&d).iter().enumerate() {
        let (u, l) = show(graph, e);
        text.push_str(&format!("n_J{} = {u}\n", i + 1));
        latex.push_str(&format!("n_{{J,{}}} &= {l} \\\\\n", i + 1));
    }
    sec.code(text);
    sec.math(format!("\\begin{{aligned}}\n{latex}\\end{{aligned}}"));
    // The paper's n_J for unit links (Example 4.3), checked rather than copied.
    let unit = planar3r(graph, "planar3r", "sin_sq(2,3)")?;
    let printed = ["sin(q3)", "-sin(q3) - sin(q2+q3)", "sin(q2) + sin(q2+q3)"];
    let agree = null_vector(&unit).iter().zip(printed).all(|(&c, p)| {
        parse::parse(graph, p)
            .ok()
            .and_then(|e| simplify::equivalent(graph, c, e).ok())
            .unwrap_or(false)
    });
    let verdict = if agree { "agrees" } else { "does NOT agree" };
    sec.para(format!(
        "With unit links, Example 4.3 states n_J = (sin θ3, −sin θ3 − sin(θ2+θ3), sin θ2 + sin(θ2+θ3)); \
         kinsym's n_J {verdict} with it (canonical comparison)."
    ));
    sec.findings.push(format!("Example 4.3's n_J {verdict} with the derivation"));
    Ok(sec)
}
