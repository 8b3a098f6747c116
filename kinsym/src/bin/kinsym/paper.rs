//! `kinsym paper`: runs the report with a progress bar on a terminal and prints a summary.

use std::io::IsTerminal;
use std::path::Path;

use anyhow::{Context as _, Result};

/// Writes the report into `dir` and returns the summary text for the terminal.
pub fn run(dir: &Path) -> Result<String> {
    let bar = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(7);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(bar)
    } else {
        None
    };
    let mut on_section = |i: usize, title: &str| {
        if let Some(b) = &bar {
            b.set_position(i as u64 + 1);
            b.set_message(title.to_owned());
        }
    };
    let summary = kinsym::report::paper(dir, &mut on_section)
        .with_context(|| format!("writing the report into {}", dir.display()))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let mut text = String::from("kinsym paper: findings\n");
    for f in &summary.findings {
        text.push_str(&format!("  - {f}\n"));
    }
    text.push_str(&format!(
        "report: {} (and {}), {} figures",
        summary.markdown.display(),
        summary.html.display(),
        summary.figures.len()
    ));
    Ok(text)
}
