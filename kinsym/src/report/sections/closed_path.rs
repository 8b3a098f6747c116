//! Example 4.3's closed paths for every law, and the line into the algorithmic singularity.

use nalgebra::DVector;

use crate::expr::Graph;
use crate::problem::{Loaded, ProblemSpec};
use crate::solve::{Law, LawSettings, Laws, TapeFunction};
use crate::trajectory::{self, Ellipse, Experiment, Integrator, Options, Path as _, Polyline, Run};

use super::super::doc::Section;
use super::super::{step, ReportError};

/// The laws of the closed-path table: every law of the catalog ([`Law::ALL`], in its order)
/// but the numeric extended Jacobian, which is (4.3) again, by finite differences (the speed
/// section times it).
fn table_laws() -> Vec<Law> {
    Law::ALL.into_iter().filter(|&law| law != Law::ExtendedJacobianNumeric).collect()
}

/// The laws drawn in the figure, as its caption names them.
const FIGURE_LAWS: [Law; 3] = [Law::ExtendedJacobian, Law::GeneralizedInverse, Law::PseudoInverse];

/// One law's result: its run, or the error it stopped on.
type LawResult = (Law, Result<Run, String>);

/// §5: the closed-path experiment of Example 4.3 for every law, and a path into the algorithmic
/// singularity at the workspace origin.
pub(in crate::report) fn build(graph: &mut Graph) -> Result<Section, ReportError> {
    let name = "closed path";
    let Loaded { chain, derivation: d } =
        ProblemSpec::new("planar3r", "sin_sq(2,3)").derive(graph).map_err(step(name))?;
    let joints = d.model.joints.clone();
    let laws = Laws::new(graph, &d, &[]).map_err(step(name))?;
    let arm_exprs = trajectory::arm_points(graph, &chain, &joints);
    let arm = TapeFunction::new(graph, &joints, &arm_exprs, &[]).map_err(step(name))?;
    let circle = Ellipse::circle(&[1.5, 0.0], 0.5, std::f64::consts::TAU).map_err(step(name))?;
    let guess = DVector::from_row_slice(&[-1.0, 1.0, 1.0]);
    let start = trajectory::initial_configuration(laws.model(), &circle.sample(0.0).0, &guess)
        .map_err(step(name))?;
    let options = Options::default()
        .with_cycles(10)
        .with_integrator(Integrator::DormandPrince { rtol: 1e-12, atol: 1e-12 });
    let experiment = Experiment {
        laws: &laws,
        settings: LawSettings::default(),
        path: &circle,
        start: start.q.clone(),
        options,
    };
    let runs: Vec<LawResult> = experiment
        .run(&table_laws(), &|_, _| {})
        .map_err(step(name))?
        .into_iter()
        .map(|r| (r.law, r.run.map_err(|e| e.to_string())))
        .collect();
    let mut sec = Section::new("Example 4.3: closed paths, every law");
    sec.para(format!(
        "The wrist point of the unit-link planar 3R runs 10 times around the circle of centre (1.5, 0) and radius 0.5 (one cycle per 2π s), from q(0) = ({:.6}, {:.6}, {:.6}) found by Newton on [f(q) − x(0); G(q)] = 0, so that q(0) extremises g on its fibre (the branch q2 = q3). Dormand–Prince with rtol = atol = 1e-12, no drift correction. Closure error is ‖q(kT) − q(0)‖ after cycle k.",
        start.q[0], start.q[1], start.q[2]
    ));
    sec.table(
        &["law", "closure after 1 cycle", "after 5", "after 10", "max tracking error", "max abs G"],
        runs.iter().map(table_row).collect(),
    );
    closure_findings(&mut sec, &runs);
    let refs: Vec<(&str, Result<&Run, &str>)> = runs
        .iter()
        .filter(|(law, _)| FIGURE_LAWS.contains(law))
        .map(|(law, r)| (law.name(), r.as_ref().map_err(String::as_str)))
        .collect();
    let svg = trajectory::figure(&refs, &arm, true, &circle).map_err(step(name))?;
    sec.figure(
        "fig_closed_path.svg",
        "Joint angles over 10 cycles and the arm at the start of each cycle: extended Jacobian, generalised inverse, pseudoinverse",
        svg,
    );
    let stop = line_through_origin(&laws, &guess).map_err(step(name))?;
    sec.para(format!(
        "A straight wrist path from (1.2, 0.3) to (−1.2, −0.3) passes through the workspace origin, where the branch q2 = q3 reaches ±2π/3 and J_e is singular (Example 5.1): the extended Jacobian {stop}."
    ));
    sec.findings.push(format!("line through the origin: extended Jacobian {stop}"));
    Ok(sec)
}

/// A row of the closed-path table: the closure after 1, 5 and 10 cycles, the largest tracking
/// error and |G|; or why the law failed.
fn table_row((law, run): &LawResult) -> Vec<String> {
    let r = match run {
        Ok(r) => r,
        Err(e) => {
            let mut row = vec![format!("`{}`", law.name()), format!("failed: {e}")];
            row.resize(6, String::new());
            return row;
        }
    };
    let m = &r.metrics;
    let at = |k: usize| m.closure_error.get(k).map_or("—".to_owned(), |v| format!("{v:.2e}"));
    vec![
        format!("`{}`", law.name()),
        at(0),
        at(4),
        at(9),
        format!("{:.1e}", m.tracking_error_max),
        format!("{:.2e}", m.g_max),
    ]
}

/// The paragraph and the finding on the closure after 10 cycles: (4.3) returns, the laws of §3
/// drift.
fn closure_findings(sec: &mut Section, runs: &[LawResult]) {
    let closure = |law: Law| {
        runs.iter()
            .find(|(l, _)| *l == law)
            .and_then(|(_, r)| r.as_ref().ok())
            .and_then(|r| r.metrics.closure_error.last().copied())
            .unwrap_or(f64::NAN)
    };
    let (ej, pinv, ns) =
        (closure(Law::ExtendedJacobian), closure(Law::PseudoInverse), closure(Law::NullSpace));
    sec.para(format!(
        "The extended Jacobian returns to its start (closure {ej:.1e} rad after 10 cycles); the pseudoinverse (3.2) drifts by {pinv:.3} rad and the null-space law (3.3) by {ns:.3} rad, as §3 says: those laws are not integrable, the extended Jacobian is repeatable."
    ));
    sec.findings.push(format!(
        "closed path, 10 cycles: extended Jacobian closure {ej:.1e} rad; pseudoinverse drift {pinv:.3} rad; null-space drift {ns:.3} rad"
    ));
}

/// The extended Jacobian on a straight line through the workspace origin, where q2 = q3 =
/// ±2π/3 (Example 5.1): how it ends.
fn line_through_origin(
    laws: &Laws,
    guess: &DVector<f64>,
) -> Result<String, Box<dyn std::error::Error + Send + Sync>> {
    let line = Polyline::segment(&[1.2, 0.3], &[-1.2, -0.3], 2.0)?;
    let start = trajectory::initial_configuration(laws.model(), &line.sample(0.0).0, guess)?;
    let solver = laws.build(Law::ExtendedJacobian, &LawSettings::default())?;
    let options = Options::default().with_cycles(1);
    let run = trajectory::simulate(solver.as_ref(), laws.model(), &line, &start.q, &options)?;
    Ok(match &run.stopped {
        Some(e) => format!("stops with a clear error: {e}"),
        None => "did NOT stop".to_owned(),
    })
}
