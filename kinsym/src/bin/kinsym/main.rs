//! The `kinsym` command-line tool: derive, evaluate and (later) analyse, simulate and emit
//! extended-Jacobian solvers for redundant arms.
//!
//! Each subcommand loads a robot (a preset name, a `.toml` spec or a `.urdf` file), builds the
//! derivation for an objective and prints one view of it. Errors are one readable line (plus a
//! caret line for objective syntax) and a non-zero exit status; nothing here panics on input.

// No unwrap()/expect() outside tests: bad input comes back as an error value (the few
// invariants that cannot fail carry a local allow saying why).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

use std::io::Write;
use std::process::ExitCode;

use anyhow::{bail, Context as _, Result};
use clap::{Parser, Subcommand, ValueEnum};
use kinsym::derivation::show;
use kinsym::diagnostic;
use kinsym::evaluator::Evaluator;
use kinsym::Graph;

mod certify;
mod ik;
mod map;
mod output;
mod paper;
mod poles;
mod problem;
mod simulate;

use problem::{derive, parse_exact_params, parse_list, parse_params, Problem};

/// kinsym: extended-Jacobian inverse kinematics for redundant arms, derived symbolically.
#[derive(Parser)]
#[command(name = "kinsym", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print every quantity of the derivation (f, J, n_J or Z, g, ∇g, G, ∂G/∂q, det J_e) in
    /// closed form.
    Derive {
        #[command(flatten)]
        problem: Problem,
        /// Output format.
        #[arg(long, value_enum, default_value_t = DeriveFormat::Text)]
        format: DeriveFormat,
    },
    /// Evaluate every quantity at a configuration, and q̇ for each law.
    Eval {
        #[command(flatten)]
        problem: Problem,
        /// Joint values q1,q2,… (radians or metres).
        #[arg(long, value_name = "Q1,Q2,…", allow_hyphen_values = true)]
        at: String,
        /// Task velocity ẋ (for the pose task the twist vx,vy,vz,ωx,ωy,ωz); default zero.
        #[arg(long, value_name = "X1,X2,…", allow_hyphen_values = true)]
        xdot: Option<String>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = EvalFormat::Json)]
        format: EvalFormat,
    },
    /// Reproduce the paper end to end into DIR/report.md and DIR/report.html, with figures.
    Paper {
        /// The output directory.
        #[arg(long, default_value = "kinsym-paper")]
        out: std::path::PathBuf,
    },
    /// Run velocity laws along a task path: a closed one for some cycles (closure error per
    /// cycle), an open one once (end error); tracking error, min σ(J), min |det J_e|, max |G|
    /// (text or JSON, and an SVG figure).
    Simulate(simulate::SimulateArgs),
    /// Print the generated Rust solver module (or, with --stats, its operation counts).
    Emit {
        #[command(flatten)]
        problem: Problem,
        /// The solver's name in the generated header (Rust; default `solver`) or the prefix of
        /// every C function and macro (default `kinsym`).
        #[arg(long)]
        name: Option<String>,
        /// The language of the output: a Rust module, or one C99 header (also valid C++).
        #[arg(long, value_enum, default_value = "rust")]
        lang: Lang,
        /// The floating-point type of the arithmetic (f32: single precision, for FPUs without
        /// doubles; its accuracy is in the README).
        #[arg(long, value_enum, default_value = "f64")]
        float: FloatArg,
        /// Rust kernels that use only `core` and the `libm` crate (no `Solver`, no `ik`), for
        /// `#![no_std]` firmware. Rust only: a C header needs no such option.
        #[arg(long)]
        no_std: bool,
        /// Print the op counts of the generated functions instead of the source.
        #[arg(long)]
        stats: bool,
    },
    /// (5.4) in lowest terms: the factored common denominator (kinematic and algorithmic
    /// factors), its real roots, the branches of G = 0 and their crossings on a relation.
    Poles(poles::PolesArgs),
    /// Draw where the extended Jacobian has solutions and where det J_e and det JJᵀ vanish,
    /// over the workspace (planar arms) and a 2-D joint slice, as an SVG file.
    Map(map::MapArgs),
    /// Joint angles for a target pose (or position): Levenberg–Marquardt onto the target, then
    /// Newton with the extended Jacobian onto G = 0, on the interpreted derivation; one target
    /// or a batch from a JSON file with a summary (solve rate, mean/median/p99 time).
    Ik(ik::IkArgs),
    /// Decide whether each velocity law is repeatable (the Lie brackets of its columns in the
    /// distribution they span), symbolically within a budget and numerically beyond it, with
    /// an exact witness when it is not; the brackets at a configuration (--at) and the
    /// predicted first-cycle drift of a small loop (--loop).
    Certify(certify::CertifyArgs),
}

/// The float types `kinsym emit` writes.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FloatArg {
    /// Double precision.
    F64,
    /// Single precision.
    F32,
}

/// The languages `kinsym emit` writes.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Lang {
    /// A Rust module (kernels, `Solver`, `ik`).
    Rust,
    /// A C99 header of the kernels.
    C,
}

#[derive(Clone, Copy, ValueEnum)]
enum DeriveFormat {
    Text,
    Latex,
    Json,
}

#[derive(Clone, Copy, ValueEnum)]
enum EvalFormat {
    Json,
    Text,
}

fn run(cli: Cli, out: &mut dyn Write) -> Result<()> {
    let mut graph = Graph::new();
    match cli.command {
        Command::Derive { problem, format } => {
            let d = derive(&mut graph, &problem)?;
            let params = parse_exact_params(&graph, &d, problem.param.as_deref())?;
            let format = match format {
                DeriveFormat::Text => show::Format::Text,
                DeriveFormat::Latex => show::Format::Latex,
                DeriveFormat::Json => show::Format::Json,
            };
            let text =
                show::derivation_with_params(&mut graph, &d, &problem.robot, format, &params);
            out.write_all(text.as_bytes())?;
        }
        Command::Eval { problem, at, xdot, format } => {
            let d = derive(&mut graph, &problem)?;
            let params = parse_params(&graph, &d, problem.param.as_deref())?;
            let params: Vec<(&str, f64)> = params.iter().map(|(n, v)| (n.as_str(), *v)).collect();
            let evaluator = Evaluator::new(&graph, &d, &params)
                .context("the robot has symbolic parameters: give their values with --param")?;
            let q = parse_list(&at, "--at")?;
            if q.len() != evaluator.dof() {
                bail!("--at: the robot has {} joints, got {} values", evaluator.dof(), q.len());
            }
            let xdot = match xdot {
                Some(text) => parse_list(&text, "--xdot")?,
                None => vec![0.0; evaluator.task_dim()],
            };
            if xdot.len() != evaluator.task_dim() {
                bail!(
                    "--xdot: the task has {} coordinates, got {} values",
                    evaluator.task_dim(),
                    xdot.len()
                );
            }
            let e = evaluator.at(&q, &xdot)?;
            let json = e.to_json();
            // q̇ may be missing at a singularity, with its reason under qdot_errors; every other
            // quantity must be a number, or the run fails naming it (JSON prints NaN as null).
            if let Some(object) = json.as_object() {
                if let Some((key, _)) =
                    object.iter().find(|(k, v)| !k.starts_with("qdot") && has_null(v))
                {
                    bail!("--at {at}: {key} is not finite there (NaN or ±inf: the objective or the kinematics leave their domain or overflow at this configuration)");
                }
            }
            let text = match format {
                EvalFormat::Json => serde_json::to_string_pretty(&json)?,
                EvalFormat::Text => json
                    .as_object()
                    .map(|o| {
                        o.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join("\n")
                    })
                    .unwrap_or_default(),
            };
            writeln!(out, "{text}")?;
        }
        Command::Paper { out: dir } => {
            output::check_directory(&dir, "--out")?;
            let summary = paper::run(&dir)?;
            writeln!(out, "{summary}")?;
        }
        Command::Simulate(args) => simulate::run(&args, out)?,
        Command::Emit { problem, name, lang, float, no_std, stats } => {
            if no_std && lang == Lang::C {
                bail!("emit: --no-std applies to Rust only (a C header needs only <math.h> and allocates nothing); drop --no-std, or use --lang rust");
            }
            let float = match float {
                FloatArg::F64 => kinsym::emit::Float::F64,
                FloatArg::F32 => kinsym::emit::Float::F32,
            };
            if problem.param.is_some() {
                // Code generation bakes the robot into the kernels; --param only binds values
                // for numeric evaluation (eval, poles, map, simulate).
                bail!("emit: --param is not applied to generated code; write the parameter values into the robot spec (or a planar:1,0.8,… preset) instead");
            }
            let d = derive(&mut graph, &problem)?;
            if stats {
                out.write_all(kinsym::emit::stats(&mut graph, &d)?.as_bytes())?;
            } else if lang == Lang::C {
                let prefix = name.as_deref().unwrap_or("kinsym");
                let header = kinsym::emit::c::emit_c(&mut graph, &d, prefix, float)?;
                out.write_all(header.as_bytes())?;
            } else {
                let source = format!(
                    "kinsym emit --robot {} --objective {}{}{}",
                    problem.robot,
                    problem.objective,
                    if float == kinsym::emit::Float::F32 { " --float f32" } else { "" },
                    if no_std { " --no-std" } else { "" }
                );
                let name = name.as_deref().unwrap_or("solver");
                let target = kinsym::emit::Target { float, no_std };
                let (text, _) = kinsym::emit::emit_rust_for(&mut graph, &d, name, &source, target)?;
                out.write_all(text.as_bytes())?;
            }
        }
        Command::Poles(args) => poles::run(args, out)?,
        Command::Map(args) => map::run(args, out)?,
        Command::Ik(args) => ik::run(&args, out)?,
        Command::Certify(args) => certify::run(&args, out)?,
    }
    Ok(())
}

/// Whether a JSON value is, or holds, a `null` (how serde_json writes NaN and ±inf).
fn has_null(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Null => true,
        serde_json::Value::Array(items) => items.iter().any(has_null),
        serde_json::Value::Object(map) => map.values().any(has_null),
        _ => false,
    }
}

/// A message with its control characters (line breaks quoted from the input) escaped, except
/// for the caret rendering of an objective's syntax error, whose last line underlines the
/// offending text and is meant to be read below it.
fn escaped(text: &str) -> String {
    if diagnostic::ends_with_caret(text) {
        text.to_owned()
    } else {
        diagnostic::OneLine(text).to_string()
    }
}

/// The error and its causes on one line, `context: cause: …`, leaving out a cause whose text
/// the line already holds (errors that quote their source in their own message).
fn one_line(err: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in err.chain() {
        let text = escaped(&cause.to_string());
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version: clap's own text on stdout.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // A usage error: clap's first line (`error: …`), then where to look, on one line
            // like every other error (clap adds the usage and a tip on further lines).
            let rendered = e.render().to_string();
            let first = rendered
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("error: invalid arguments");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            // An invalid value: the values that are valid, which clap lists on a later line.
            let possible = rendered
                .lines()
                .find_map(|l| l.trim().strip_prefix("[possible values: "))
                .and_then(|l| l.strip_suffix(']'))
                .map(|values| format!("; possible values: {values}"))
                .unwrap_or_default();
            eprintln!("error: {first}{possible} (see kinsym --help)");
            return ExitCode::from(2);
        }
    };
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    match run(cli, &mut lock) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            // A closed pipe (`kinsym derive … | head`) is not an error worth reporting.
            if err
                .downcast_ref::<std::io::Error>()
                .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
            {
                return ExitCode::SUCCESS;
            }
            eprintln!("error: {}", one_line(&err));
            ExitCode::FAILURE
        }
    }
}
