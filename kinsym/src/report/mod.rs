//! `kinsym paper`: the paper reproduced end to end, as `report.md` and `report.html` with SVG
//! figures.
//!
//! Every number and formula in the report is computed here, by the same derivation, pole
//! analysis, solvers and code generator the rest of kinsym uses; the paper's printed
//! expressions appear only as the inputs of comparisons whose verdicts are computed (a misprint
//! is reported because the canonical forms differ, not because a list says so).

mod doc;
mod figures;
/// The planar 3R + `sin_sq(2,3)` solver exactly as the emitter writes it, checked in and
/// compiled into the binary so that the speed section times real generated code (the
/// `generated` crate cannot be linked here: it depends on kinsym). The test
/// `checked_in_kernel_is_current` keeps the file equal to the emitter's output.
#[rustfmt::skip]
#[allow(
    dead_code,
    clippy::all,
    clippy::pedantic,
    reason = "generated straight-line arithmetic, as in the `generated` crate"
)]
mod kernel;

use std::path::{Path, PathBuf};

pub use doc::{Block, Section};

use crate::derivation::{Derivation, NullSpace};
use crate::expr::{ExprId, Graph};
use crate::kinematics::Chain;
use crate::objective::Objective;
use crate::{matrix, parse, print, simplify};

/// Why the report could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// A step of the reproduction failed.
    #[error("{section}: {message}")]
    Step {
        /// The section.
        section: String,
        /// What failed.
        message: String,
    },
    /// The output directory or a file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The error.
        source: std::io::Error,
    },
}

fn step<E: std::fmt::Display>(section: &str) -> impl Fn(E) -> ReportError + '_ {
    move |e| ReportError::Step { section: section.to_owned(), message: e.to_string() }
}

/// What the report found, for the terminal summary and for tests.
#[derive(Clone, Debug, Default)]
pub struct Summary {
    /// The path of `report.md`.
    pub markdown: PathBuf,
    /// The path of `report.html`.
    pub html: PathBuf,
    /// The figures written.
    pub figures: Vec<PathBuf>,
    /// One line per finding.
    pub findings: Vec<String>,
}

/// The planar 3R derivation with symbolic or unit links and `sin_sq(2,3)`.
fn planar3r(graph: &mut Graph, robot: &str, objective: &str) -> Result<Derivation, ReportError> {
    let s = "derivation";
    let (chain, task) = Chain::preset(graph, robot).map_err(step(s))?;
    let model = chain.model(graph, task).map_err(step(s))?;
    let objective = Objective::parse(objective).map_err(step(s))?;
    Derivation::new(graph, model, objective).map_err(step(s))
}

fn show(graph: &mut Graph, e: ExprId) -> (String, String) {
    let d = simplify::display(graph, e).unwrap_or(e);
    (print::unicode(graph, d), print::latex(graph, d))
}

fn null_vector(d: &Derivation) -> Vec<ExprId> {
    match &d.null_space {
        NullSpace::Vector(v) => v.clone(),
        NullSpace::Basis(z) => z[0].clone(),
    }
}

/// §1: the planar 3R of Fig. 3.1, its f, J and n_J.
fn section_robot(graph: &mut Graph, findings: &mut Vec<String>) -> Result<Section, ReportError> {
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
    findings.push(format!("Example 4.3's n_J {verdict} with the derivation"));
    Ok(sec)
}

/// §2: Example 4.1, w² = det JJᵀ = |n_J|².
fn section_manipulability(
    graph: &mut Graph,
    findings: &mut Vec<String>,
) -> Result<Section, ReportError> {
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
    findings.push(format!("Example 4.1: det JJᵀ = |n_J|² {verdict}"));
    Ok(sec)
}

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
fn section_table(graph: &mut Graph, findings: &mut Vec<String>) -> Result<Section, ReportError> {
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
    findings.push(format!(
        "Table 4.1: {} misprinted entries ({})",
        misprints.len(),
        misprints.join("; ")
    ));
    Ok(sec)
}

/// §5: the closed-path experiment of Example 4.3 for every law, and a path into the algorithmic
/// singularity at the workspace origin.
fn section_closed_path(
    graph: &mut Graph,
    findings: &mut Vec<String>,
) -> Result<Section, ReportError> {
    use crate::solve::{Law, LawSettings, Laws, TapeFunction};
    use crate::trajectory::{self, Ellipse, Integrator, Options, Path as _, Polyline};
    let name = "closed path";
    let (chain, task) = Chain::preset(graph, "planar3r").map_err(step(name))?;
    let model = chain.model(graph, task).map_err(step(name))?;
    let joints = model.joints.clone();
    let d = Derivation::new(graph, model, Objective::parse("sin_sq(2,3)").map_err(step(name))?)
        .map_err(step(name))?;
    let laws = Laws::new(graph, &d, &[]).map_err(step(name))?;
    let arm_exprs = trajectory::arm_points(graph, &chain, &joints);
    let arm = TapeFunction::new(graph, &joints, &arm_exprs, &[]).map_err(step(name))?;
    let circle = Ellipse::circle(&[1.5, 0.0], 0.5, std::f64::consts::TAU).map_err(step(name))?;
    let guess = nalgebra::DVector::from_row_slice(&[-1.0, 1.0, 1.0]);
    let start = trajectory::initial_configuration(laws.model(), &circle.sample(0.0).0, &guess)
        .map_err(step(name))?;
    let options = Options::default()
        .with_cycles(10)
        .with_integrator(Integrator::DormandPrince { rtol: 1e-12, atol: 1e-12 });
    let settings = LawSettings::default();
    let mut runs = Vec::new();
    for law in [
        Law::ExtendedJacobian,
        Law::GeneralizedInverse,
        Law::PseudoInverse,
        Law::NullSpace,
        Law::Dls,
        Law::Functional,
    ] {
        let solver = laws.build(law, &settings).map_err(step(name))?;
        let run = trajectory::simulate(solver.as_ref(), laws.model(), &circle, &start.q, &options)
            .map_err(|e| e.to_string());
        runs.push((law.name(), run));
    }
    let mut sec = Section::new("Example 4.3: closed paths, every law");
    sec.para(format!(
        "The wrist point of the unit-link planar 3R runs 10 times around the circle of centre (1.5, 0) and radius 0.5 (one cycle per 2π s), from q(0) = ({:.6}, {:.6}, {:.6}) found by Newton on [f(q) − x(0); G(q)] = 0, so that q(0) extremises g on its fibre (the branch q2 = q3). Dormand–Prince with rtol = atol = 1e-12, no drift correction. Closure error is ‖q(kT) − q(0)‖ after cycle k.",
        start.q[0], start.q[1], start.q[2]
    ));
    let mut rows = Vec::new();
    for (law, run) in &runs {
        match run {
            Ok(r) => {
                let m = &r.metrics;
                let at = |k: usize| {
                    m.closure_error.get(k).map_or("—".to_owned(), |v| format!("{v:.2e}"))
                };
                rows.push(vec![
                    format!("`{law}`"),
                    at(0),
                    at(4),
                    at(9),
                    format!("{:.1e}", m.tracking_error_max),
                    format!("{:.2e}", m.g_max),
                ]);
            }
            Err(e) => rows.push(vec![
                format!("`{law}`"),
                format!("failed: {e}"),
                String::new(),
                String::new(),
                String::new(),
                String::new(),
            ]),
        }
    }
    sec.table(
        &["law", "closure after 1 cycle", "after 5", "after 10", "max tracking error", "max abs G"],
        rows,
    );
    let closure = |law: &str| {
        runs.iter()
            .find(|(l, _)| *l == law)
            .and_then(|(_, r)| r.as_ref().ok())
            .and_then(|r| r.metrics.closure_error.last().copied())
            .unwrap_or(f64::NAN)
    };
    let (ej, pinv, ns) =
        (closure("extended_jacobian"), closure("pseudoinverse"), closure("null_space"));
    sec.para(format!(
        "The extended Jacobian returns to its start (closure {ej:.1e} rad after 10 cycles); the pseudoinverse (3.2) drifts by {pinv:.3} rad and the null-space law (3.3) by {ns:.3} rad, as §3 says: those laws are not integrable, the extended Jacobian is repeatable."
    ));
    findings.push(format!(
        "closed path, 10 cycles: extended Jacobian closure {ej:.1e} rad; pseudoinverse drift {pinv:.3} rad; null-space drift {ns:.3} rad"
    ));
    let refs: Vec<(&str, Result<&trajectory::Run, &str>)> =
        runs.iter().map(|(l, r)| (*l, r.as_ref().map_err(String::as_str))).collect();
    let svg = trajectory::figure(&refs[..3], &arm, true, &circle).map_err(step(name))?;
    sec.figure(
        "fig_closed_path.svg",
        "Joint angles over 10 cycles and the arm at the start of each cycle: extended Jacobian, generalised inverse, pseudoinverse",
        svg,
    );
    // A straight line through the origin of the workspace, where q2 = q3 = ±2π/3 (Example 5.1).
    let line = Polyline::segment(&[1.2, 0.3], &[-1.2, -0.3], 2.0).map_err(step(name))?;
    let start_line = trajectory::initial_configuration(laws.model(), &line.sample(0.0).0, &guess)
        .map_err(step(name))?;
    let solver = laws.build(Law::ExtendedJacobian, &settings).map_err(step(name))?;
    let run = trajectory::simulate(
        solver.as_ref(),
        laws.model(),
        &line,
        &start_line.q,
        &Options::default().with_cycles(1),
    )
    .map_err(step(name))?;
    let stop = match &run.stopped {
        Some(e) => format!("stops with a clear error: {e}"),
        None => "did NOT stop".to_owned(),
    };
    sec.para(format!(
        "A straight wrist path from (1.2, 0.3) to (−1.2, −0.3) passes through the workspace origin, where the branch q2 = q3 reaches ±2π/3 and J_e is singular (Example 5.1): the extended Jacobian {stop}."
    ));
    findings.push(format!("line through the origin: extended Jacobian {stop}"));
    Ok(sec)
}

/// §5: Example 5.1 and the branches of G = 0, by the exact singularity analysis, and the
/// singularity map.
fn section_poles(graph: &mut Graph, findings: &mut Vec<String>) -> Result<Section, ReportError> {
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
        findings.push(format!(
            "Example 5.1: same zero set {}, same multiplicities {}, paper's denominator in lowest terms {}",
            c.same_zero_set, c.same_multiplicities, c.claim_in_lowest_terms
        ));
    }
    findings.push(format!("G = 0 has {} branches: {}", branches.len(), branches.join(", ")));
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

/// §6: §3's functional constraint q2 + q3 = C and its intrinsic singularities.
fn section_functional(
    graph: &mut Graph,
    findings: &mut Vec<String>,
) -> Result<Section, ReportError> {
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
    findings.push(format!("§3: det of the functional-constraint Jacobian {verdict} with r2·(r1 sin q2 + r3 sin(q2 − C)); {n_factors} irreducible factors"));
    Ok(sec)
}

/// §7: speed, measured on the spot with a short timing loop (indicative; the criterion benches
/// in BENCHMARKS.md are the reference). The generated kernel is the real compiled code: the
/// emitter's output for this robot, checked in as `kernel.rs`.
fn section_speed(graph: &mut Graph, findings: &mut Vec<String>) -> Result<Section, ReportError> {
    use crate::solve::{Law, LawSettings, Laws};
    use std::hint::black_box;
    let name = "speed";
    let d = planar3r(graph, "planar3r", "sin_sq(2,3)")?;
    let kernels = crate::emit::Kernels::new(graph, &d).map_err(step(name))?;
    let laws = Laws::new(graph, &d, &[]).map_err(step(name))?;
    let settings = LawSettings::default();
    let mut ring = Vec::new();
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 5.0 - 2.5
    };
    let numeric = laws.build(Law::ExtendedJacobianNumeric, &settings).map_err(step(name))?;
    // Random configurations where the numeric law succeeds, i.e. away from singularities.
    let tape = laws.build(Law::ExtendedJacobian, &settings).map_err(step(name))?;
    let (mut gap_numeric, mut gap_tape): (f64, f64) = (0.0, 0.0);
    let gap = |fast: &[f64; 3], reference: &nalgebra::DVector<f64>| {
        let scale = reference.amax().max(1.0);
        fast.iter().zip(reference.iter()).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs() / scale))
    };
    while ring.len() < 64 {
        let q = [next(), next(), next()];
        let x = [next() / 5.0, next() / 5.0];
        let (qv, xv) =
            (nalgebra::DVector::from_row_slice(&q), nalgebra::DVector::from_row_slice(&x));
        if let (Ok(by_numeric), Ok(by_tape)) = (numeric.qdot(&qv, &xv), tape.qdot(&qv, &xv)) {
            let (fast, _) = kernel::qdot(&q, &x);
            gap_numeric = gap_numeric.max(gap(&fast, &by_numeric));
            gap_tape = gap_tape.max(gap(&fast, &by_tape));
            ring.push((q, x, qv, xv));
        }
    }
    // Best of five rounds, the least disturbed by other work on the machine; each round makes up
    // to CALLS calls, fewer for slow solvers so that a round lasts about 20 ms.
    const CALLS: usize = 20_000;
    let time = |f: &mut dyn FnMut(usize) -> f64| {
        let start = std::time::Instant::now();
        let mut sink = 0.0;
        for k in 0..64 {
            sink += f(black_box(k % ring.len()));
        }
        let per_call = start.elapsed().as_secs_f64() / 64.0;
        let calls = ((0.02 / per_call.max(1e-9)) as usize).clamp(256, CALLS);
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let start = std::time::Instant::now();
            for k in 0..calls {
                sink += f(black_box(k % ring.len()));
            }
            best = best.min(start.elapsed().as_secs_f64() / calls as f64);
        }
        black_box(sink);
        best
    };
    let t_kernel = time(&mut |k| {
        let (q, x, _, _) = &ring[k];
        kernel::qdot(black_box(q), black_box(x)).0[0]
    });
    let program = &kernels.qdot;
    let t_program = time(&mut |k| {
        let (_, _, q, x) = &ring[k];
        program.run(&[q.as_slice(), x.as_slice()])[0]
    });
    let mut times = vec![
        ("generated kernel, compiled (kinsym emit)".to_owned(), t_kernel),
        ("the same generated program, interpreted".to_owned(), t_program),
    ];
    for (label, law) in [
        ("extended Jacobian on the symbolic tape (interpreter)", Law::ExtendedJacobian),
        ("ExtendedJacobianNumeric (finite differences)", Law::ExtendedJacobianNumeric),
        ("PseudoInverse (SVD)", Law::PseudoInverse),
        ("DampedLeastSquares", Law::Dls),
    ] {
        let solver = laws.build(law, &settings).map_err(step(name))?;
        let t = time(&mut |k| {
            let (_, _, q, x) = &ring[k];
            solver.qdot(q, x).map_or(0.0, |v| v[0])
        });
        times.push((label.to_owned(), t));
    }
    let rows = times
        .iter()
        .map(|(label, t)| {
            let shown = if *t < 1e-6 {
                format!("{:.1} ns", t * 1e9)
            } else {
                format!("{:.2} µs", t * 1e6)
            };
            vec![label.clone(), shown, format!("{:.1}×", t / t_kernel)]
        })
        .collect();
    let ratio = |prefix: &str| {
        times.iter().find(|(l, _)| l.starts_with(prefix)).map_or(f64::NAN, |t| t.1 / t_kernel)
    };
    let (vs_numeric, vs_svd) = (ratio("ExtendedJacobianNumeric"), ratio("PseudoInverse"));
    let mut sec = Section::new("Speed: generated against numeric solvers (indicative)");
    sec.para(format!(
        "A short timing loop run by this command: the best of five rounds of up to {CALLS} calls \
         (about 20 ms a round) on 64 random non-singular configurations, one core, so indicative only; the criterion benches \
         (`cargo bench --bench solvers`, BENCHMARKS.md) are the reference. The compiled kernel is \
         the emitter's output for this robot and objective ({}), built into the kinsym binary; on \
         the same inputs it agrees with the symbolic derivation evaluated on kinsym's tape to \
         {gap_tape:.1e} and with ExtendedJacobianNumeric to {gap_numeric:.1e} (relative to the \
         largest joint speed; the numeric law differentiates G by central differences).",
        kernels.qdot_op_count()
    ));
    sec.table(&["solver (planar 3R, sin_sq(2,3))", "time per q̇", "÷ generated"], rows);
    sec.para(format!(
        "Here the generated kernel was {vs_numeric:.0}× faster than the numeric extended Jacobian \
         and {vs_svd:.0}× faster than the SVD pseudoinverse (issue goals: 20× and 5×)."
    ));
    findings.push(format!(
        "speed (indicative): compiled generated q̇ {:.1} ns, {vs_numeric:.0}× faster than the numeric extended Jacobian, {vs_svd:.0}× than the SVD pseudoinverse",
        t_kernel * 1e9,
    ));
    Ok(sec)
}

/// Writes `report.md`, `report.html` and the figures into `out`; `on_section` is called with
/// the index and title of each section as it is finished (for a progress bar).
pub fn paper(out: &Path, on_section: &mut dyn FnMut(usize, &str)) -> Result<Summary, ReportError> {
    let io = |p: &Path| {
        let path = p.display().to_string();
        move |source| ReportError::Io { path, source }
    };
    let mut graph = Graph::new();
    let mut findings = Vec::new();
    type Builder = fn(&mut Graph, &mut Vec<String>) -> Result<Section, ReportError>;
    let builders: [Builder; 7] = [
        section_robot,
        section_manipulability,
        section_table,
        section_closed_path,
        section_poles,
        section_functional,
        section_speed,
    ];
    let mut secs = Vec::new();
    for (i, b) in builders.iter().enumerate() {
        let s = b(&mut graph, &mut findings)?;
        on_section(i, &s.title);
        secs.push(s);
    }
    let title = "Kinematic programming alternatives for redundant manipulators (Baillieul, 1985), reproduced by kinsym";
    let intro =
        "Every formula and number below was computed by kinsym from the robot description: the \
                 paper's printed expressions appear only as the inputs of computed comparisons.";
    let mut summary = Summary::default();
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    for sec in &secs {
        for b in &sec.blocks {
            if let Block::Figure(file, _, svg) = b {
                let path = out.join(file);
                files.push((path.clone(), svg.clone().into_bytes()));
                summary.figures.push(path);
            }
        }
    }
    let md = out.join("report.md");
    files.push((md.clone(), doc::markdown(title, intro, &secs).into_bytes()));
    let html = out.join("report.html");
    files.push((html.clone(), doc::html(title, intro, &secs).into_bytes()));
    // Only now, with every section computed, is the directory touched; the files are written
    // as one set, so a failure leaves the previous report (or nothing) in place.
    std::fs::create_dir_all(out).map_err(io(out))?;
    crate::output::write_all_whole(&files).map_err(|(path, e)| io(&path)(e))?;
    summary.markdown = md;
    summary.html = html;
    summary.findings = findings;
    Ok(summary)
}

/// What `kernel.rs` claims to be generated from (its first line).
#[cfg(test)]
const KERNEL_SOURCE: &str = "robot planar3r, objective sin_sq(2,3) (kinsym paper's speed section)";

#[cfg(test)]
mod tests {
    use super::*;

    /// The checked-in kernel is what the emitter produces today; `KINSYM_BLESS=1 cargo test -p
    /// kinsym --lib checked_in_kernel` rewrites it after a deliberate change.
    #[test]
    fn checked_in_kernel_is_current() {
        let mut graph = Graph::new();
        let d = planar3r(&mut graph, "planar3r", "sin_sq(2,3)").unwrap();
        let (source, _) =
            crate::emit::emit_rust(&mut graph, &d, "planar3r_sin_sq", KERNEL_SOURCE).unwrap();
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/src/report/kernel.rs");
        if std::env::var_os("KINSYM_BLESS").is_some() {
            std::fs::write(path, &source).unwrap();
        }
        let checked_in = std::fs::read_to_string(path).unwrap();
        assert!(
            checked_in == source,
            "src/report/kernel.rs is stale: rerun with KINSYM_BLESS=1 to regenerate it"
        );
    }
}
