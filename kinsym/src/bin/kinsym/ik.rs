//! `kinsym ik`: position-level IK for one target or a batch, on the interpreted derivation
//! (`kinsym::ik::DynamicIk`, the algorithm generated solvers run too).

use std::io::Write;
use std::time::Instant;

use anyhow::{bail, Context as _, Result};
use clap::{Args, ValueEnum};
use kinsym::ik::batch::{parse_targets, Summary};
use kinsym::ik::{DynamicIk, DynamicSolution, IkError, IkOptions, Method};
use kinsym::Graph;
use serde_json::{json, Value};

use crate::problem::{derive, parse_list, parse_params, Problem};

/// Arguments of `kinsym ik`.
#[derive(Args)]
pub struct IkArgs {
    #[command(flatten)]
    problem: Problem,
    /// The target: for a pose the 16 numbers of the homogeneous matrix row-major (or the first
    /// 12); a position x,y,z; a planar position x,y; an orientation the 9 of its matrix.
    #[arg(long, value_name = "NUMBERS", allow_hyphen_values = true, conflicts_with_all = ["target_q", "targets"])]
    target: Option<String>,
    /// Target the task value of this configuration instead.
    #[arg(long, value_name = "Q1,…", allow_hyphen_values = true, conflicts_with = "targets")]
    target_q: Option<String>,
    /// A JSON file of targets: an array of matrices or flat arrays, or of objects with a key
    /// "target"; one result per target and a summary.
    #[arg(long, value_name = "FILE.json")]
    targets: Option<std::path::PathBuf>,
    /// The seed (default: the midpoint of the joint limits, TRAC-IK's).
    #[arg(long, value_name = "Q1,…", allow_hyphen_values = true)]
    seed: Option<String>,
    /// The largest accepted error per component (metres, radians).
    #[arg(long, default_value_t = 1e-5)]
    tolerance: f64,
    /// The time budget per query, in milliseconds.
    #[arg(long, default_value_t = 5.0)]
    time_limit_ms: f64,
    /// The algorithm: the extended Jacobian's, or the KDL-style pseudoinverse Newton baseline.
    #[arg(long, value_enum, default_value_t = IkMethod::Extended)]
    method: IkMethod,
    /// Output format.
    #[arg(long, value_enum, default_value_t = IkFormat::Text)]
    format: IkFormat,
}

#[derive(Clone, Copy, ValueEnum)]
enum IkMethod {
    Extended,
    Pinv,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum IkFormat {
    Text,
    Json,
}

/// Runs `kinsym ik`.
pub fn run(args: &IkArgs, out: &mut dyn Write) -> Result<()> {
    let mut graph = Graph::new();
    let d = derive(&mut graph, &args.problem)?;
    let params = parse_params(&graph, &d, args.problem.param.as_deref())?;
    let params: Vec<(&str, f64)> = params.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let ik = DynamicIk::new(&graph, &d, &params)
        .context("the robot has symbolic parameters: give their values with --param")?;
    let options = options(args)?;
    let method = match args.method {
        IkMethod::Extended => Method::Extended,
        IkMethod::Pinv => Method::PinvNewton,
    };
    let seed = match &args.seed {
        Some(text) => parse_list(text, "--seed")?,
        None => ik.midpoint(),
    };
    if let Some(file) = &args.targets {
        let text = std::fs::read_to_string(file)
            .with_context(|| format!("--targets {}: cannot read it", file.display()))?;
        let targets = parse_targets(&text)
            .map_err(|e| anyhow::anyhow!("--targets {}: {e}", file.display()))?;
        return batch(&ik, method, &targets, &seed, &options, args.format, out);
    }
    let target = match (&args.target, &args.target_q) {
        (Some(text), None) => parse_list(text, "--target")?,
        (None, Some(text)) => {
            let q = parse_list(text, "--target-q")?;
            ik.forward(&q).map_err(|e| anyhow::anyhow!("--target-q: {e}"))?
        }
        _ => bail!("give the target: --target NUMBERS, --target-q Q1,… or --targets FILE.json"),
    };
    let s = ik.solve(method, &target, &seed, &options).map_err(|e| anyhow::anyhow!("ik: {e}"))?;
    match args.format {
        IkFormat::Json => writeln!(out, "{}", serde_json::to_string_pretty(&solution_json(&s))?)?,
        IkFormat::Text => writeln!(out, "{}", solution_text(&s))?,
    }
    Ok(())
}

fn options(args: &IkArgs) -> Result<IkOptions> {
    if !(args.time_limit_ms.is_finite() && args.time_limit_ms > 0.0) {
        bail!("--time-limit-ms must be finite and positive, got {}", args.time_limit_ms);
    }
    if !(args.tolerance.is_finite() && args.tolerance > 0.0) {
        bail!("--tolerance must be finite and positive, got {}", args.tolerance);
    }
    Ok(IkOptions {
        tolerance: args.tolerance,
        time_limit: args.time_limit_ms * 1e-3,
        ..IkOptions::default()
    })
}

/// The JSON object of a solution (the keys the issue names).
fn solution_json(s: &DynamicSolution) -> Value {
    json!({
        "q": s.q,
        "position_error": s.position_error,
        "orientation_error": s.orientation_error,
        "iterations": s.iterations,
        "restarts": s.restarts,
        "extremal": s.extremal,
        "within_limits": s.within_limits,
        "det_Je": s.det_je,
        "g": s.g,
        "converged": true,
    })
}

fn solution_text(s: &DynamicSolution) -> String {
    let q: Vec<String> = s.q.iter().map(|v| format!("{v:.12}")).collect();
    format!(
        "q = {}\nposition error {:.3e} m, orientation error {:.3e} rad (largest components)\n\
         {} iterations, {} restarts; {}; det J_e = {:.6e}, g = {:.12}",
        q.join(", "),
        s.position_error,
        s.orientation_error,
        s.iterations,
        s.restarts,
        if s.extremal { "extremal (G = 0)" } else { "not extremal (G = 0 not reached)" },
        s.det_je,
        s.g,
    )
}

fn batch(
    ik: &DynamicIk,
    method: Method,
    targets: &[Vec<f64>],
    seed: &[f64],
    options: &IkOptions,
    format: IkFormat,
    out: &mut dyn Write,
) -> Result<()> {
    let mut times = Vec::with_capacity(targets.len());
    let mut outcomes = Vec::with_capacity(targets.len());
    let mut results = Vec::with_capacity(targets.len());
    for (i, target) in targets.iter().enumerate() {
        let start = Instant::now();
        let result = ik.solve(method, target, seed, options);
        times.push(start.elapsed().as_secs_f64());
        // Input errors are the file's fault: stop at the first, naming the target.
        if let Err(
            e @ (IkError::Length { .. } | IkError::NonFinite(_) | IkError::NotRigid { .. }),
        ) = &result
        {
            bail!("--targets: target {}: {e}", i + 1);
        }
        outcomes.push(result.as_ref().ok().map(|s| s.extremal));
        results.push(result);
    }
    let summary = Summary::of(&times, &outcomes);
    if format == IkFormat::Json {
        let items: Vec<Value> = results
            .iter()
            .map(|r| match r {
                Ok(s) => solution_json(s),
                Err(e) => json!({ "converged": false, "error": e.to_string() }),
            })
            .collect();
        let value = json!({ "results": items, "summary": summary_json(&summary) });
        writeln!(out, "{}", serde_json::to_string_pretty(&value)?)?;
        return Ok(());
    }
    for (i, r) in results.iter().enumerate() {
        match r {
            Ok(s) => {
                let q: Vec<String> = s.q.iter().map(|v| format!("{v:.9}")).collect();
                writeln!(
                    out,
                    "{}: q = {} ({:.1e} m, {:.1e} rad{})",
                    i + 1,
                    q.join(", "),
                    s.position_error,
                    s.orientation_error,
                    if s.extremal { ", extremal" } else { "" }
                )?;
            }
            Err(e) => writeln!(out, "{}: not solved: {e}", i + 1)?,
        }
    }
    writeln!(
        out,
        "solved {} of {} ({:.2} %), extremal {} of the solved; time mean {:.1} µs, median {:.1} µs, p99 {:.1} µs",
        summary.solved,
        summary.queries,
        100.0 * summary.rate(),
        summary.extremal,
        summary.mean * 1e6,
        summary.median * 1e6,
        summary.p99 * 1e6
    )?;
    Ok(())
}

fn summary_json(s: &Summary) -> Value {
    json!({
        "queries": s.queries,
        "solved": s.solved,
        "solve_rate": s.rate(),
        "extremal": s.extremal,
        "mean_s": s.mean,
        "median_s": s.median,
        "p99_s": s.p99,
    })
}
