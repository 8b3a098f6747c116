//! `kinsym paper`: the paper reproduced end to end, as `report.md` and `report.html` with SVG
//! figures.
//!
//! Every number and formula in the report is computed here, by the same derivation, pole
//! analysis, solvers and code generator the rest of kinsym uses; the paper's printed
//! expressions appear only as the inputs of comparisons whose verdicts are computed (a misprint
//! is reported because the canonical forms differ, not because a list says so).

mod doc;
mod figures;
mod sections;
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
use crate::problem::ProblemSpec;
use crate::{print, simplify};

/// Why the report could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// A step of the reproduction failed.
    #[error("{section}: {source}")]
    Step {
        /// The section (or step) that failed.
        section: String,
        /// The error it met.
        source: Box<dyn std::error::Error + Send + Sync>,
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

/// Wraps an error of `section`, keeping it as the source.
fn step<E: Into<Box<dyn std::error::Error + Send + Sync>>>(
    section: &str,
) -> impl Fn(E) -> ReportError + '_ {
    move |e| ReportError::Step { section: section.to_owned(), source: e.into() }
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
    Ok(ProblemSpec::new(robot, objective).derive(graph).map_err(step(s))?.derivation)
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

/// Writes `report.md`, `report.html` and the figures into `out`; `on_section` is called with
/// the index and title of each section as it is finished (for a progress bar).
pub fn paper(out: &Path, on_section: &mut dyn FnMut(usize, &str)) -> Result<Summary, ReportError> {
    let io = |p: &Path| {
        let path = p.display().to_string();
        move |source| ReportError::Io { path, source }
    };
    let mut graph = Graph::new();
    type Builder = fn(&mut Graph) -> Result<Section, ReportError>;
    let builders: [Builder; 8] = [
        sections::robot::build,
        sections::manipulability::build,
        sections::table_4_1::build,
        sections::closed_path::build,
        sections::certify::build,
        sections::poles::build,
        sections::functional::build,
        sections::speed::build,
    ];
    let mut secs = Vec::new();
    for (i, b) in builders.iter().enumerate() {
        let s = b(&mut graph)?;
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
    crate::atomic_write::write_all_whole(&files).map_err(|(path, e)| io(&path)(e))?;
    summary.markdown = md;
    summary.html = html;
    summary.findings = secs.iter().flat_map(|s| s.findings.iter().cloned()).collect();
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
