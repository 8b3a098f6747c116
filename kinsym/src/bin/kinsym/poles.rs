//! `kinsym poles`: (5.4) in lowest terms, its factored common denominator and real roots, the
//! branches of G = 0 and their crossings on a chosen relation (see `kinsym::poles`).

use std::io::Write;

use anyhow::Result;
use clap::{Args, ValueEnum};
use kinsym::poles::{self, Options};
use kinsym::Graph;

use crate::problem::{derive, parse_exact_params, Problem};

/// Arguments of `kinsym poles`.
#[derive(Args)]
pub struct PolesArgs {
    #[command(flatten)]
    pub problem: Problem,
    /// Restrict to a relation between joints before reducing, e.g. "q3 = q2".
    #[arg(long, value_name = "RELATION", allow_hyphen_values = true)]
    pub on: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = PolesFormat::Text)]
    pub format: PolesFormat,
}

/// Output formats of `kinsym poles`.
#[derive(Clone, Copy, ValueEnum)]
pub enum PolesFormat {
    /// A readable report.
    Text,
    /// JSON (keys `denominator_factors`, `roots`, `G_factors`, `crossings`, …).
    Json,
}

/// Runs `kinsym poles`.
pub fn run(args: PolesArgs, out: &mut dyn Write) -> Result<()> {
    let mut graph = Graph::new();
    let d = derive(&mut graph, &args.problem)?;
    let params = parse_exact_params(&graph, &d, args.problem.param.as_deref())?;
    let options = Options { relation: args.on.clone(), params, ..Options::default() };
    let analysis = poles::analyse(&mut graph, &d, &args.problem.robot, &options)?;
    let text = match args.format {
        PolesFormat::Text => analysis.to_text(&graph),
        PolesFormat::Json => serde_json::to_string_pretty(&analysis.to_json(&graph))? + "\n",
    };
    out.write_all(text.as_bytes())?;
    Ok(())
}
