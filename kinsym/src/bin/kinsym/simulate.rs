//! `kinsym simulate`: run velocity laws along a closed task path for some cycles and report
//! whether the joints come back (the paper's Example 4.3 experiment, on any robot), or along
//! an open path once and report how far the tip ends from the path's end.
//!
//! The start is found by Newton on [f(q) ⊖ x(0); G(q)] = 0 from `--guess`, so it extremises g
//! on its fibre; every law then starts from it. Laws run in parallel (rayon), with a progress
//! bar when stderr is a terminal. Text or JSON goes to stdout, `--plot` writes an SVG (joint
//! angles over the cycles, and the arm at the start of each cycle, for each law). A law that
//! stops early (a singularity, a joint limit with `--limits error`) still reports what it
//! measured, and the command then exits non-zero with one line naming the law, the time, the
//! kind of singularity and its value.

use std::f64::consts::TAU;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};

use anyhow::{anyhow, bail, Context as _, Result};
use clap::{Args, ValueEnum};
use kinsym::derivation::Derivation;
use kinsym::expr::Graph;
use kinsym::kinematics::JointKind;
use kinsym::solve::{Law, LawSettings, Laws, Model, SymbolicModel, TapeFunction, TaskKind};
use kinsym::trajectory::{
    check_reach, initial_configuration, parse_laws, BoxedPath, Experiment, LimitPolicy, PathSpec,
    PathSpecError, Run, RunSpec, Start,
};
use nalgebra::{DVector, Matrix3, Vector3};
use serde_json::{json, Value};

use crate::problem::{parse_list, parse_params, parse_relations, Problem};

/// The arguments of `kinsym simulate`.
#[derive(Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    problem: Problem,
    /// The task path. Vector tasks (m coordinates): circle:C1,…,Cm,R · ellipse:C1,…,Cm,A,B ·
    /// line:A1,…,Am,B1,…,Bm (open, once) · polyline:X,Y;X,Y;… (open) · polygon:X,Y;… (closed) ·
    /// lissajous:C1,…,Cm,AX,AY,P,Q. Orientation: cone:ALPHA[,AX,AY,AZ]. Pose: the position
    /// paths with 3 coordinates at the tip orientation of --guess, or cone:… at its position.
    #[arg(long, allow_hyphen_values = true)]
    path: String,
    /// The number of cycles (1 for an open path; at most 1 000 000).
    #[arg(long, default_value_t = 1)]
    cycles: usize,
    /// extended_jacobian, generalized_inverse, pseudoinverse, null_space, dls, functional,
    /// extended_jacobian_numeric, a comma-separated list of them, or all.
    #[arg(long, default_value = "all")]
    law: String,
    /// The null-space gain k (climbs g for max:, descends it for min:).
    #[arg(long, allow_hyphen_values = true, default_value_t = 1.0)]
    gain: f64,
    /// Closed-loop correction gain K: ẋ + K(x − f(q)), and −K·G in the extra rows.
    #[arg(long, allow_hyphen_values = true)]
    clik: Option<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
    /// Write an SVG figure here.
    #[arg(long, value_name = "OUT.svg")]
    plot: Option<PathBuf>,
    /// The duration of one cycle.
    #[arg(long, allow_hyphen_values = true, default_value_t = TAU)]
    period: f64,
    /// The initial guess q1,…,qn for Newton (default 0.5 rad for every joint); for spatial
    /// paths also the reference pose.
    #[arg(long, value_name = "Q1,Q2,…", allow_hyphen_values = true)]
    guess: Option<String>,
    /// The integrator.
    #[arg(long, value_enum, default_value_t = IntegratorKind::Dopri)]
    integrator: IntegratorKind,
    /// Relative tolerance of the adaptive integrator (absolute: 1e-2 of it, in radians).
    #[arg(long, allow_hyphen_values = true, default_value_t = 1e-10)]
    tolerance: f64,
    /// RK4 step (default: the period / 400; at least 1e-9 of the period).
    #[arg(long, allow_hyphen_values = true)]
    step: Option<f64>,
    /// DLS damping λ.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.05)]
    damping: f64,
    /// Adaptive DLS: damp only below this smallest singular value.
    #[arg(long, allow_hyphen_values = true)]
    damping_threshold: Option<f64>,
    /// The functional constraint's relations h(q), separated by ';' (default: lock the last r
    /// joints); the paper's example is "q2+q3".
    #[arg(long, allow_hyphen_values = true)]
    constraint: Option<String>,
    /// What to do when a joint leaves its limits: warn (default), error, ignore.
    #[arg(long, value_enum, default_value_t = Limits::Warn)]
    limits: Limits,
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Text,
    Json,
}

#[derive(Clone, Copy, ValueEnum)]
enum IntegratorKind {
    Rk4,
    Dopri,
}

#[derive(Clone, Copy, ValueEnum)]
enum Limits {
    Warn,
    Error,
    Ignore,
}

/// The path given to `flag` (`--path`, or `certify --loop`) for a task of `kind` and dimension
/// `m`; errors name the flag.
pub fn parse_path(
    flag: &str,
    text: &str,
    kind: TaskKind,
    m: usize,
    period: f64,
    reference: (Vector3<f64>, Matrix3<f64>),
) -> Result<BoxedPath> {
    let built = text.parse::<PathSpec>().and_then(|spec| spec.build(kind, m, period, reference));
    built.map_err(|e| match e {
        PathSpecError::Syntax { kind: Some(k), message } => anyhow!("{flag} {k}: {message}"),
        PathSpecError::Syntax { kind: None, message } => anyhow!("{flag}: {message}"),
        other => anyhow!(other),
    })
}

/// One law's result, with the error it stopped on.
struct Outcome {
    law: Law,
    run: std::result::Result<Run, String>,
}

fn json_number(x: f64) -> Value {
    // serde_json writes non-finite numbers as null.
    json!(x)
}

/// One law's JSON object. A closed path reports the closure error of every cycle, an open one
/// the end error instead (`null` if the law stopped before the end).
fn run_json(outcome: &Outcome, closed: bool) -> Value {
    match &outcome.run {
        Ok(run) => {
            let m = &run.metrics;
            let mut v = json!({
                "law": outcome.law.name(),
                "tracking_error_max": json_number(m.tracking_error_max),
                "min_sigma_J": json_number(m.min_sigma_j),
                "min_abs_det_Je": json_number(m.min_abs_det_je),
                "min_mu_E": json_number(m.min_mu_e),
                "G_max": json_number(m.g_max),
                "max_qdot": json_number(m.max_qdot),
                "steps": run.steps,
                "q0": run.cycle_starts[0].as_slice(),
                "q_final": run.q_final().as_slice(),
                "stopped": run.stopped.as_ref().map(|e| e.to_string()),
                "warnings": run.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
            });
            if closed {
                v["closure_error"] = json!(m.closure_error);
            } else {
                v["end_error"] = m.end_error.map_or(Value::Null, json_number);
            }
            v
        }
        Err(e) => json!({ "law": outcome.law.name(), "error": e }),
    }
}

fn sci(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2e}")
    } else {
        "—".into()
    }
}

/// The table of every law: for a closed path the cycles completed and the closure error (last
/// and largest), for an open path the end error instead; then the metrics common to both.
fn text_table(outcomes: &[Outcome], closed: bool) -> String {
    let mut s = if closed {
        format!("{:<26} {:>6} {:>10} {:>10}", "law", "cycles", "closure", "max clos.")
    } else {
        format!("{:<26} {:>10}", "law", "end error")
    };
    s.push_str(&format!(
        " {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}  status\n",
        "tracking", "min σ(J)", "min|detJe|", "min μ_E", "max |G|", "max |q̇|"
    ));
    for o in outcomes {
        match &o.run {
            Ok(run) => {
                let m = &run.metrics;
                let status = match &run.stopped {
                    Some(e) => format!("stopped {e}"),
                    None => "ok".into(),
                };
                if closed {
                    let last = m.closure_error.last().copied().unwrap_or(f64::NAN);
                    let max = m.closure_error.iter().copied().fold(f64::NAN, f64::max);
                    s.push_str(&format!(
                        "{:<26} {:>6} {:>10} {:>10}",
                        o.law.name(),
                        m.closure_error.len(),
                        sci(last),
                        sci(max)
                    ));
                } else {
                    let end = m.end_error.unwrap_or(f64::NAN);
                    s.push_str(&format!("{:<26} {:>10}", o.law.name(), sci(end)));
                }
                s.push_str(&format!(
                    " {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}  {status}\n",
                    sci(m.tracking_error_max),
                    sci(m.min_sigma_j),
                    sci(m.min_abs_det_je),
                    sci(m.min_mu_e),
                    sci(m.g_max),
                    sci(m.max_qdot),
                ));
            }
            Err(e) => s.push_str(&format!("{:<26} failed to start: {e}\n", o.law.name())),
        }
    }
    s
}

/// The points per cycle at which the path is checked to lie in the workspace.
const REACH_SAMPLES: usize = 64;

/// How close (in radians, per joint) a trajectory may pass to a branch crossing before it is
/// warned about: within this, one integration step can jump to the other branch.
const CROSSING_RADIUS: f64 = 0.05;

/// Warnings for runs that pass near a crossing of two branches of G = 0, where ∇G = 0 and J_e is
/// singular although the factor cancels from (5.4) (DESIGN.md §1): the extended Jacobian can
/// switch branch there. The crossings come from the exact analysis of `kinsym poles`, which is
/// attempted only for small arms (it is exact, and large arms exceed its budget).
fn crossing_warnings(
    graph: &mut Graph,
    d: &Derivation,
    robot: &str,
    outcomes: &[Outcome],
) -> Vec<String> {
    if d.redundancy() != 1 || d.model.dof() > 4 {
        return Vec::new();
    }
    let Ok(analysis) = kinsym::poles::analyse(graph, d, robot, &kinsym::poles::Options::default())
    else {
        return Vec::new();
    };
    let mut warnings = Vec::new();
    for o in outcomes {
        let Ok(run) = &o.run else { continue };
        for c in &analysis.crossings {
            let near = run.samples.iter().map(|s| c.distance(s.q.as_slice()));
            let closest = near.fold(f64::INFINITY, f64::min);
            if closest < CROSSING_RADIUS {
                let at: Vec<String> = c.q.iter().map(|(n, v)| format!("{n} = {v:.4}")).collect();
                warnings.push(format!(
                    "{}: the path passes within {closest:.3} rad of a crossing of the branches {} of G = 0 at ({}): J_e is singular there and the law may switch branch",
                    o.law.name(),
                    c.branches.join(" and "),
                    at.join(", ")
                ));
            }
        }
    }
    warnings
}

impl SimulateArgs {
    /// The numbers of the run, for the library to check ([`RunSpec::validate`]).
    fn spec(&self) -> RunSpec {
        RunSpec {
            cycles: self.cycles,
            period: self.period,
            integrator: match self.integrator {
                IntegratorKind::Rk4 => kinsym::trajectory::IntegratorKind::Rk4,
                IntegratorKind::Dopri => kinsym::trajectory::IntegratorKind::DormandPrince,
            },
            tolerance: self.tolerance,
            step: self.step,
            clik: self.clik,
            settings: LawSettings {
                gain: self.gain,
                damping: self.damping,
                damping_threshold: self.damping_threshold,
                ..LawSettings::default()
            },
        }
    }
}

/// The robot loaded for a run: its derivation, the laws (with `--constraint`'s relations) and
/// the arm's points for the figure.
struct Setup {
    chain: kinsym::kinematics::Chain,
    derivation: Derivation,
    laws: Laws,
    arm: TapeFunction,
}

/// Derives the problem and compiles the laws and the arm with the `--param` values.
fn load(graph: &mut Graph, args: &SimulateArgs) -> Result<Setup> {
    let p = &args.problem;
    let kinsym::problem::Loaded { chain, derivation: d } = crate::problem::derive_all(graph, p)?;
    let params = parse_params(graph, &d, p.param.as_deref())?;
    let params: Vec<(&str, f64)> = params.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let unbound = "the robot has symbolic parameters: give their values with --param";
    let mut laws = Laws::new(graph, &d, &params).context(unbound)?;
    if let Some(text) = &args.constraint {
        let relations = parse_relations(graph, text)?;
        laws = laws.with_relations(graph, &d, &relations, &params).context("--constraint")?;
    }
    let arm_exprs = kinsym::trajectory::arm_points(graph, &chain, &d.model.joints);
    let arm = TapeFunction::new(graph, &d.model.joints, &arm_exprs, &params).context(unbound)?;
    Ok(Setup { chain, derivation: d, laws, arm })
}

/// The path of `--path` and the start on it: Newton from `--guess` (which also gives the
/// reference pose of spatial paths), then the path checked to stay in the workspace.
fn path_and_start(args: &SimulateArgs, model: &SymbolicModel) -> Result<(BoxedPath, Start)> {
    let (n, m) = (model.dof(), model.task_dim());
    let guess = match &args.guess {
        Some(text) => parse_list(text, "--guess")?,
        None => vec![0.5; n],
    };
    if guess.len() != n {
        bail!("--guess: the robot has {n} joints, got {} values", guess.len());
    }
    let guess = DVector::from_vec(guess);
    let reference = model.kinematics().pose(guess.as_slice()).context("the pose at --guess")?;
    let path = parse_path("--path", &args.path, model.kind(), m, args.period, reference)?;
    if !path.is_closed() && args.cycles > 1 {
        bail!("--cycles: the path '{}' is open and runs once", args.path);
    }
    let (x0, _) = path.sample(0.0);
    let start = initial_configuration(model, &x0, &guess)
        .with_context(|| format!("the initial configuration for the start of {}", args.path))?;
    // A path that leaves the workspace is reported before any law runs into it.
    check_reach(model, &*path, &start.q, REACH_SAMPLES)
        .with_context(|| format!("--path {}", args.path))?;
    Ok((path, start))
}

/// What the header says of q(0): Newton finds an extremum of g on the fibre, of either kind.
/// Warns when it is not the kind the objective asks for.
fn extremum(start: &Start, d: &Derivation) -> String {
    let wanted_max = matches!(d.objective.sense(), kinsym::objective::Sense::Maximize);
    if let Some(c) = start.curvature {
        if (c > 0.0 && wanted_max) || (c < 0.0 && !wanted_max) {
            let (found, asked) = if wanted_max { ("minimum", "max") } else { ("maximum", "min") };
            eprintln!(
                "warning: q(0) is a {found} of g on its fibre, the objective is to {asked}imise it: try another --guess"
            );
        }
    }
    match start.curvature {
        Some(c) if c < 0.0 => format!(", a maximum of g on its fibre (d²g/ds² = {c:.3e})"),
        Some(c) if c > 0.0 => format!(", a minimum of g on its fibre (d²g/ds² = {c:.3e})"),
        _ => String::new(),
    }
}

/// A progress bar over `total` milliseconds of path time, drawn only when stderr is a
/// terminal.
fn progress_bar(total: u64) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total.max(1));
    bar.set_style(
        indicatif::ProgressStyle::with_template("simulating {bar:30} {percent}% {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// Runs the laws of the experiment, in parallel, with a progress bar.
fn run_laws(experiment: &Experiment<'_>, which: &[Law]) -> Result<Vec<Outcome>> {
    let cycles = experiment.options.cycles as f64;
    let total = (which.len() as f64 * cycles * experiment.path.period() * 1000.0) as u64;
    let bar = progress_bar(total);
    // Milliseconds of path time done, per law: the bar advances by each law's increments.
    let done: Vec<AtomicU64> = which.iter().map(|_| AtomicU64::new(0)).collect();
    let progress = |law: usize, t: f64| {
        let now = (t * 1000.0) as u64;
        let before = done[law].swap(now, Ordering::Relaxed);
        bar.inc(now.saturating_sub(before));
    };
    let outcomes: Vec<Outcome> = experiment
        .run(which, &progress)
        .context("building the laws")?
        .into_iter()
        .map(|r| Outcome { law: r.law, run: r.run.map_err(|e| e.to_string()) })
        .collect();
    bar.finish_and_clear();
    Ok(outcomes)
}

/// The header and the table of the text output.
fn write_text(
    out: &mut dyn Write,
    args: &SimulateArgs,
    start: &Start,
    extremum: &str,
    outcomes: &[Outcome],
    closed: bool,
) -> Result<()> {
    let q0: Vec<String> = start.q.iter().map(|v| format!("{v:.6}")).collect();
    let (duration, measure) = if closed {
        (
            format!("{} cycle(s) of period {:.6}", args.cycles, args.period),
            "closure = ‖q(kT) − q(0)‖ in rad",
        )
    } else {
        (
            format!("open, run once in {:.6}", args.period),
            "end error = ‖x(T) ⊖ f(q(T))‖ at the end of the path, in task units",
        )
    };
    writeln!(
        out,
        "robot {}, objective {}, path {}, {duration}\nq(0) = ({}) on G = 0{extremum} (Newton: {} iterations, residual {:.1e})\n{measure}\n",
        args.problem.robot,
        args.problem.objective,
        args.path,
        q0.join(", "),
        start.iterations,
        start.residual
    )?;
    out.write_all(text_table(outcomes, closed).as_bytes())?;
    Ok(())
}

/// The `--plot` figure: joint angles and the arm at each cycle start, for each law.
fn write_plot(
    file: &std::path::Path,
    setup: &Setup,
    path: &BoxedPath,
    outcomes: &[Outcome],
) -> Result<()> {
    let planar = matches!(
        setup.derivation.model.task,
        kinsym::kinematics::Task::PlanarPosition | kinsym::kinematics::Task::PlanarPose
    );
    let runs: Vec<(&str, std::result::Result<&Run, &str>)> =
        outcomes.iter().map(|o| (o.law.name(), o.run.as_ref().map_err(String::as_str))).collect();
    let svg = kinsym::trajectory::figure(&runs, &setup.arm, planar, &**path)?;
    crate::output::write_file(file, svg.as_bytes())?;
    Ok(())
}

/// The error naming every law that stopped early or could not start, if any did.
fn stopped(outcomes: &[Outcome]) -> Result<()> {
    let stopped: Vec<String> = outcomes
        .iter()
        .filter_map(|o| match &o.run {
            Ok(run) => run.stopped.as_ref().map(|e| format!("{} stopped {e}", o.law.name())),
            Err(e) => Some(format!("{}: {e}", o.law.name())),
        })
        .collect();
    if !stopped.is_empty() {
        bail!("{}", stopped.join("; "));
    }
    Ok(())
}

/// Runs `kinsym simulate`.
pub fn run(args: &SimulateArgs, out: &mut dyn Write) -> Result<()> {
    let laws_wanted = parse_laws(&args.law)?;
    let spec = args.spec();
    spec.validate()?;
    if let Some(file) = &args.plot {
        crate::output::check_figure(file, "--plot", &[args.problem.robot.as_ref()])?;
    }
    let mut graph = Graph::new();
    let setup = load(&mut graph, args)?;
    let (d, laws) = (&setup.derivation, &setup.laws);
    let (path, start) = path_and_start(args, laws.model())?;
    let closed = path.is_closed();
    let extremum = extremum(&start, d);
    let policy = match args.limits {
        Limits::Warn => LimitPolicy::Warn,
        Limits::Error => LimitPolicy::Error,
        Limits::Ignore => LimitPolicy::Ignore,
    };
    let periodic = setup.chain.joints().map(|j| j.kind == JointKind::Revolute).collect();
    let options =
        spec.options().with_limits(d.model.limits.clone(), policy).with_periodic(periodic);
    let experiment = Experiment {
        laws,
        settings: spec.settings.clone(),
        path: &*path,
        start: start.q.clone(),
        options,
    };
    let outcomes = run_laws(&experiment, &laws_wanted)?;
    for o in &outcomes {
        if let Ok(run) = &o.run {
            for w in &run.warnings {
                eprintln!("warning: {}: {w}", o.law.name());
            }
        }
    }
    for w in crossing_warnings(&mut graph, d, &args.problem.robot, &outcomes) {
        eprintln!("warning: {w}");
    }
    match args.format {
        Format::Json => {
            let v = Value::Array(outcomes.iter().map(|o| run_json(o, closed)).collect());
            writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
        }
        Format::Text => write_text(out, args, &start, &extremum, &outcomes, closed)?,
    }
    if let Some(file) = &args.plot {
        write_plot(file, &setup, &path, &outcomes)?;
    }
    stopped(&outcomes)
}
