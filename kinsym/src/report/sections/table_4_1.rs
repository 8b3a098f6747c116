//! Example 4.3 and Table 4.1: the derived entries beside the printed ones, with errata.

use crate::derivation::Derivation;
use crate::expr::{ExprId, Graph};
use crate::{parse, simplify};

use super::super::doc::Section;
use super::super::{planar3r, show, step, ReportError};

/// One entry of Table 4.1: name, the paper's text (θ written q), and the misprint it has, if
/// the text was transcribed with a known OCR or typesetting error noted beside it.
struct TableEntry {
    name: &'static str,
    printed: &'static str,
    note: &'static str,
}

/// Table 4.1 as printed (θ as q, unit conventions kept); the verdicts are computed.
const TABLE_4_1: [TableEntry; 8] = [
    TableEntry { name: "f11", printed: "-r1*sin(q1) - r2*sin(q1+q2) - r3*sin(q1+q2+q3)", note: "" },
    TableEntry { name: "f12", printed: "-r2*sin(q1+q2) - r3*sin(q1+q2+q3)", note: "" },
    TableEntry { name: "f13", printed: "-r3*sin(q1+q2+q3)", note: "" },
    TableEntry { name: "f21", printed: "r1*cos(q1) + r2*cos(q1+q2) + r3*cos(q1+q2+q3)", note: "" },
    TableEntry { name: "f22", printed: "r2*cos(q1+q2) + r3*cos(q1+q2+q3)", note: "" },
    TableEntry {
        name: "f23",
        printed: "f3*cos(q1+q2+q3)",
        note: "printed `f_3`; the derivation gives r3",
    },
    TableEntry {
        name: "G1",
        printed: "r1*r3*(sin(q2)^2 - cos(q2)^2)*sin(q2+q3) - r1*r3*sin(q2)*cos(q2)*cos(q2+q3) \
                  + r2*r3*(sin(q2)^2 - cos(q2)^2)*sin(q3) + r1*r2*cos(q2)*sin(q3)*cos(q3) \
                  + r1*r2*sin(q3)*cos(q3)*cos(q2+q3)",
        note: "the last term's r1 r2 must be r1 r3",
    },
    TableEntry {
        name: "G2",
        printed: "-r1*r2*sin(q2)*cos(q2)*cos(q2+q3) - r2*r3*sin(q2)*cos(q2)*cos(q3) \
                  - r1*r2*sin(q2)*(sin(q3)^2 - cos(q3)^2) + r1*r2*sin(q3)*cos(q3)*cos(q2+q3) \
                  - r1*r2*(sin(q3)^2 - cos(q3)^2)*sin(q2+q3)",
        note: "the 1st, 4th and 5th terms' r1 r2 must be r1 r3",
    },
];

/// The derived entry for a Table 4.1 name: J's entries, and half the gradient of G (the table
/// lists G/2's gradient).
fn derived_entry(graph: &mut Graph, d: &Derivation, name: &str) -> ExprId {
    let je = &d.extension.extended_jacobian;
    let half = crate::number::Rational::new(1, 2).unwrap_or(crate::number::Rational::ONE);
    match name {
        "G1" => graph.scale_by(half, je[2][1]),
        "G2" => graph.scale_by(half, je[2][2]),
        _ => {
            let b = name.as_bytes();
            je[(b[1] - b'1') as usize][(b[2] - b'1') as usize]
        }
    }
}

/// §3: Example 4.3 and Table 4.1 with its errata.
pub(in crate::report) fn build(graph: &mut Graph) -> Result<Section, ReportError> {
    let sym = planar3r(graph, "planar:r1,r2,r3", "sin_sq(2,3)")?;
    let unit = planar3r(graph, "planar3r", "sin_sq(2,3)")?;
    let mut sec = Section::new("Example 4.3 and Table 4.1: the extended Jacobian, with errata");
    sec.para(
        "g = sin²θ2 + sin²θ3; G = ∇g·n_J (not halved); J_e = [J; ∂G/∂q] (4.3). The table below puts \
         the paper's printed entries beside kinsym's, for symbolic link lengths. Each verdict is a \
         canonical comparison of the printed entry with the derived one (Table 4.1 lists the \
         gradient of G/2), once for symbolic lengths and once for the unit links of Example 4.3.",
    );
    let (dg1, _) = show(graph, sym.extension.extended_jacobian[2][0]);
    sec.code(format!("∂G/∂q1 = {dg1}"));
    let mut rows = Vec::new();
    let mut misprints = Vec::new();
    for entry in &TABLE_4_1 {
        let printed = parse::parse(graph, entry.printed).map_err(step("Table 4.1"))?;
        let derived_sym = derived_entry(graph, &sym, entry.name);
        let derived_unit = derived_entry(graph, &unit, entry.name);
        let ok_sym = simplify::equivalent(graph, derived_sym, printed).unwrap_or(false);
        let unit_text = entry
            .printed
            .replace("r1", "1")
            .replace("r2", "1")
            .replace("r3", "1")
            .replace("f3", "1");
        let printed_unit = parse::parse(graph, &unit_text).map_err(step("Table 4.1"))?;
        let ok_unit = simplify::equivalent(graph, derived_unit, printed_unit).unwrap_or(false);
        let (u, _) = show(graph, derived_sym);
        let verdict = match (ok_sym, ok_unit) {
            (true, _) => "✓ correct".to_owned(),
            (false, true) => {
                misprints.push(format!("{}: {}", entry.name, entry.note));
                format!("✗ misprint ({}); right for unit links", entry.note)
            }
            (false, false) => {
                misprints.push(format!("{}: wrong even for unit links", entry.name));
                "✗ wrong even for unit links".to_owned()
            }
        };
        rows.push(vec![
            entry.name.to_owned(),
            format!("`{}`", entry.printed),
            format!("`{u}`"),
            verdict,
        ]);
    }
    sec.table(&["entry", "printed in the paper", "kinsym (display form)", "verdict"], rows);
    sec.para(format!(
        "Errata found: {}. Also: the row index of J is printed i = 1, …, m−n−1 and means i = 1, …, m \
         with m = n − 1.",
        if misprints.is_empty() { "none".to_owned() } else { misprints.join("; ") }
    ));
    sec.findings.push(format!(
        "Table 4.1: {} misprinted entries ({})",
        misprints.len(),
        misprints.join("; ")
    ));
    Ok(sec)
}
