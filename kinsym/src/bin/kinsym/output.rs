//! Output files: checked before the work that fills them, and written whole or not at all, so
//! that a failed run leaves no partial file behind.

use std::fs;
use std::path::Path;

use kinsym::atomic_write::{check_replaceable, parent_of, write_whole};

use anyhow::{bail, Context as _, Result};

/// Fails unless a new file can be created in `dir` (an existing directory): creates a
/// temporary file there and removes it.
fn probe_directory(dir: &Path, flag: &str, path: &Path) -> Result<()> {
    if !dir.is_dir() {
        if dir.exists() {
            bail!("{flag} {}: {} is not a directory", path.display(), dir.display());
        }
        bail!("{flag} {}: the directory {} does not exist", path.display(), dir.display());
    }
    let probe = dir.join(format!(".kinsym-probe-{}.tmp", std::process::id()));
    fs::write(&probe, b"").with_context(|| {
        format!("{flag} {}: cannot write into {}", path.display(), dir.display())
    })?;
    // The probe is ours and empty; failing to remove it changes nothing for the run.
    let _ = fs::remove_file(&probe);
    Ok(())
}

/// Fails unless `path` can be written as a file: it is not a directory, and its directory
/// exists and accepts new files. `flag` names the option in the message (`--out`).
/// `inputs` are the files the run reads (the robot spec): writing over one of them is refused.
pub fn check_file(path: &Path, flag: &str, inputs: &[&Path]) -> Result<()> {
    if path.as_os_str() == "-" {
        bail!("{flag} -: output goes to a named file, not to standard output; give a file name");
    }
    if path.is_dir() {
        bail!("{flag} {}: is a directory, expected a file name", path.display());
    }
    check_replaceable(path).with_context(|| format!("{flag} {}", path.display()))?;
    if let Ok(target) = fs::canonicalize(path) {
        for input in inputs {
            if fs::canonicalize(input).is_ok_and(|i| i == target) {
                bail!(
                    "{flag} {}: is the input {}; choose another file",
                    path.display(),
                    input.display()
                );
            }
        }
    }
    probe_directory(&parent_of(path), flag, path)
}

/// [`check_file`] for a figure, which kinsym draws as SVG: the name must end in `.svg` (in any
/// case), so that a `--out map.png` is refused rather than filled with SVG text. Rendering
/// bitmaps would need a font rasteriser and a font shipped with kinsym (plotters' bitmap
/// backend cannot draw text without one); any SVG viewer or converter makes a PNG.
pub fn check_figure(path: &Path, flag: &str, inputs: &[&Path]) -> Result<()> {
    check_file(path, flag, inputs)?;
    let extension = path.extension().map(|e| e.to_string_lossy().into_owned());
    if extension.as_deref().is_some_and(|e| e.eq_ignore_ascii_case("svg")) {
        return Ok(());
    }
    let found = match &extension {
        Some(e) => format!("'.{e}'"),
        None => "no extension".to_owned(),
    };
    let suggestion = path.with_extension("svg");
    bail!(
        "{flag} {}: kinsym draws figures as SVG only, so the file name must end in .svg (it has {found}); write {} and convert it if you need a bitmap",
        path.display(),
        suggestion.display()
    );
}

/// Fails unless `dir` is, or can be created as, a directory that accepts new files: it exists
/// as a writable directory, or its nearest existing ancestor is one.
pub fn check_directory(dir: &Path, flag: &str) -> Result<()> {
    let mut existing = dir.to_path_buf();
    while !existing.exists() {
        let parent = parent_of(&existing);
        if parent == existing {
            break;
        }
        existing = parent;
    }
    probe_directory(&existing, flag, dir)
}

/// Writes `bytes` to `path` whole (see [`kinsym::atomic_write::write_whole`]): a failure leaves
/// neither a partial `path` nor a temporary file.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    write_whole(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}
