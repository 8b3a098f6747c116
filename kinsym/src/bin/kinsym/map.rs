//! `kinsym map`: the singularity map of an extended-Jacobian solver as an SVG file (see
//! `kinsym::map`), with a progress bar when stderr is a terminal.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use kinsym::map::{self, MapOptions};
use kinsym::poles::{self, Options};
use kinsym::Graph;

use crate::problem::{derive, parse_exact_params, parse_params, Problem};

/// Arguments of `kinsym map`.
#[derive(Args)]
pub struct MapArgs {
    #[command(flatten)]
    pub problem: Problem,
    /// The SVG file to write (its name must end in .svg).
    #[arg(long, value_name = "FILE.svg", default_value = "kinsym-map.svg")]
    pub out: PathBuf,
    /// Grid points per axis (10…2000).
    #[arg(long, value_name = "N", default_value_t = 200)]
    pub resolution: usize,
}

/// Runs `kinsym map`.
pub fn run(args: MapArgs, out: &mut dyn Write) -> Result<()> {
    let start = Instant::now();
    crate::output::check_figure(&args.out, "--out", &[args.problem.robot.as_ref()])?;
    let mut graph = Graph::new();
    let d = derive(&mut graph, &args.problem)?;
    let params = parse_params(&graph, &d, args.problem.param.as_deref())?;
    let exact = parse_exact_params(&graph, &d, args.problem.param.as_deref())?;
    // The branches of G and the factors of the determinants, when the symbolic analysis is
    // within reach; otherwise the map contours G and det J_e directly.
    let analysis = poles::analyse(
        &mut graph,
        &d,
        &args.problem.robot,
        &Options { params: exact, ..Options::default() },
    );
    let note = analysis
        .as_ref()
        .err()
        .map(|e| format!("note: no factorisation ({e}); contouring G and det J_e directly\n"));
    let options = MapOptions { resolution: args.resolution, params, ..MapOptions::default() };
    let bar = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(map::progress_units(&d, &options) as u64);
        if let Ok(style) =
            ProgressStyle::with_template("{spinner} map {bar:40} {pos}/{len} rows {elapsed}")
        {
            bar.set_style(style);
        }
        bar
    } else {
        ProgressBar::hidden()
    };
    let title = format!(
        "{}, g = {}: singularities of the extended Jacobian",
        args.problem.robot, args.problem.objective
    );
    let tick = || bar.inc(1);
    let m = map::compute(&graph, &d, analysis.as_ref().ok(), &title, &options, &tick)?;
    bar.finish_and_clear();
    let svg = map::render_svg(&m)?;
    crate::output::write_file(&args.out, svg.as_bytes())?;
    if let Some(note) = note {
        out.write_all(note.as_bytes())?;
    }
    let panels = match (&m.workspace, &m.slice) {
        (Some(_), Some(_)) => "workspace and joint-space panels",
        (Some(_), None) => "workspace panel",
        _ => "joint-space panel",
    };
    writeln!(
        out,
        "wrote {} ({}×{} grid, {panels}) in {:.2} s",
        args.out.display(),
        args.resolution,
        args.resolution,
        start.elapsed().as_secs_f64()
    )?;
    Ok(())
}
