//! `kinsym certify`: whether each velocity law is repeatable, decided symbolically where the
//! budget allows (numerically, and labelled so, where it does not), with the brackets at a
//! configuration and the predicted drift of a loop. The work is `kinsym::certify`'s; this file
//! reads the flags and prints.

use std::io::Write;

use anyhow::{bail, Context as _, Result};
use clap::{Args, ValueEnum};
use kinsym::certify::{self, LawReport, Options};
use kinsym::solve::TapeKinematics;
use kinsym::trajectory::parse_laws;
use kinsym::Graph;

use crate::problem::{derive, parse_exact_params, parse_list, parse_relations, Problem};

/// The arguments of `kinsym certify`.
#[derive(Args)]
pub struct CertifyArgs {
    #[command(flatten)]
    problem: Problem,
    /// extended_jacobian, generalized_inverse, pseudoinverse, functional, a comma-separated
    /// list of them, or all (which also lists the laws that are not analysed, and why).
    #[arg(long, default_value = "all")]
    law: String,
    /// A configuration q1,…,qn: the brackets there, and their distance from the distribution.
    #[arg(long, value_name = "Q1,Q2,…", allow_hyphen_values = true)]
    at: Option<String>,
    /// A small closed loop in simulate's path syntax (circle:C1,…,Cm,R, …), taken as moved to
    /// start at f(--at): its predicted first-cycle drift q(T) − q(0) (needs --at).
    #[arg(long = "loop", value_name = "PATH", allow_hyphen_values = true)]
    loop_path: Option<String>,
    /// The functional constraint's relations h(q), separated by ';' (default: lock the last r
    /// joints); the paper's example is "q2+q3".
    #[arg(long, allow_hyphen_values = true)]
    constraint: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Text,
    Json,
}

/// Runs `kinsym certify`.
pub fn run(args: &CertifyArgs, out: &mut dyn Write) -> Result<()> {
    // The flags that need no robot first.
    let laws = parse_laws(&args.law)?;
    if args.law.trim() != "all" {
        for &law in &laws {
            if let Some(reason) = certify::not_analysed_reason(law) {
                bail!("--law {}: not analysed: {reason}", law.name());
            }
        }
    }
    let q = match &args.at {
        Some(text) => Some(parse_list(text, "--at")?),
        None => None,
    };
    if args.loop_path.is_some() && q.is_none() {
        bail!("--loop needs --at: the configuration the loop starts from");
    }
    let mut graph = Graph::new();
    let d = derive(&mut graph, &args.problem)?;
    let params = parse_exact_params(&graph, &d, args.problem.param.as_deref())?;
    let relations = match &args.constraint {
        Some(text) => Some(parse_relations(&mut graph, text)?),
        None => None,
    };
    let options = Options { params, relations, ..Options::default() };
    let n = d.model.dof();
    if let Some(q) = &q {
        if q.len() != n {
            bail!("--at: the robot has {n} joints, got {} values", q.len());
        }
    }
    let at_text = args.at.as_deref().unwrap_or_default();
    let path = match (&args.loop_path, &q) {
        (Some(text), Some(q)) => {
            let f64_params: Vec<(String, f64)> =
                options.params.iter().map(|(k, v)| (k.clone(), v.to_f64())).collect();
            let f64_params: Vec<(&str, f64)> =
                f64_params.iter().map(|(k, v)| (k.as_str(), *v)).collect();
            let kinematics = TapeKinematics::new(&graph, &d.model, &f64_params)
                .context("the robot has symbolic parameters: give their values with --param")?;
            let reference =
                kinematics.pose(q).with_context(|| format!("the pose at --at {at_text}"))?;
            let kind = kinsym::solve::TaskKind::of(d.model.task);
            let period = std::f64::consts::TAU;
            Some(crate::simulate::parse_path(
                "--loop",
                text,
                kind,
                d.model.task_dim(),
                period,
                reference,
            )?)
        }
        _ => None,
    };
    let mut reports = Vec::new();
    for &law in &laws {
        let analysis =
            certify::analyse(&mut graph, &d, law, &options).with_context(|| law.name())?;
        let analysed = certify::not_analysed_reason(law).is_none();
        let (brackets, drift) = match (&q, analysed) {
            (Some(q), true) => {
                let brackets = analysis.at(q).with_context(|| format!("--at {at_text}"))?;
                let drift = match &path {
                    Some(p) => Some(analysis.predict_drift(q, p.as_ref()).with_context(|| {
                        format!("--loop {}", args.loop_path.as_deref().unwrap_or_default())
                    })?),
                    None => None,
                };
                (brackets, drift)
            }
            _ => (Vec::new(), None),
        };
        reports.push(LawReport {
            certificate: analysis.certificate().clone(),
            at: q.clone().filter(|_| analysed),
            brackets,
            predicted_drift: drift,
        });
    }
    match args.format {
        Format::Text => {
            let r = d.redundancy();
            writeln!(
                out,
                "robot {}, objective {}: n = {n} joints, m = {} task coordinates, r = {r}",
                args.problem.robot,
                args.problem.objective,
                d.model.task_dim()
            )?;
            out.write_all(certify::text(&reports).as_bytes())?;
        }
        Format::Json => {
            writeln!(out, "{}", serde_json::to_string_pretty(&certify::json(&reports))?)?;
        }
    }
    Ok(())
}
