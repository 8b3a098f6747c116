//! Example 4.3's closed paths for every law, and the line into the algorithmic singularity.

use crate::expr::Graph;
use crate::problem::{Loaded, ProblemSpec};

use super::super::doc::Section;
use super::super::{step, ReportError};

/// §5: the closed-path experiment of Example 4.3 for every law, and a path into the algorithmic
/// singularity at the workspace origin.
pub(in crate::report) fn build(graph: &mut Graph) -> Result<Section, ReportError> {
    use crate::solve::{Law, LawSettings, Laws, TapeFunction};
    use crate::trajectory::{self, Ellipse, Experiment, Integrator, Options, Path as _, Polyline};
    let name = "closed path";
    let Loaded { chain, derivation: d } =
        ProblemSpec::new("planar3r", "sin_sq(2,3)").derive(graph).map_err(step(name))?;
    let joints = d.model.joints.clone();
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
    let experiment = Experiment {
        laws: &laws,
        settings: LawSettings::default(),
        path: &circle,
        start: start.q.clone(),
        options,
    };
    let which = [
        Law::ExtendedJacobian,
        Law::GeneralizedInverse,
        Law::PseudoInverse,
        Law::NullSpace,
        Law::Dls,
        Law::Functional,
    ];
    let runs: Vec<(&str, Result<trajectory::Run, String>)> = experiment
        .run(&which, &|_, _| {})
        .map_err(step(name))?
        .into_iter()
        .map(|r| (r.law.name(), r.run.map_err(|e| e.to_string())))
        .collect();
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
    sec.findings.push(format!(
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
    let solver = laws.build(Law::ExtendedJacobian, &LawSettings::default()).map_err(step(name))?;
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
    sec.findings.push(format!("line through the origin: extended Jacobian {stop}"));
    Ok(sec)
}
