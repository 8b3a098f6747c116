//! Build scripts: [`write_solvers`] turns a directory of solver specs into modules in
//! `OUT_DIR`, written whole and only where they changed, and tells cargo what it read.

use std::path::Path;

use crate::expr::Graph;

use super::module::module_source;
use super::target::Lang;
use super::{c, derive_spec, parse_spec, robot_file, EmitError, Kernels};

/// Reads every `*.toml` solver spec in `spec_dir` and writes `<name>.rs` for each into
/// `out_dir` (and `<name>.h`, the C header with functions `<name>_…`, for a spec with
/// `lang = ["rust", "c"]` or `["c"]`), only where the contents changed (so cargo does not
/// rebuild needlessly). Returns the solver names in file-name order. The build script of
/// `generated/` calls this; a `cc` or CMake step can include the headers from `OUT_DIR`.
///
/// For cargo, it prints `cargo:rerun-if-changed=` for every file it reads, as it reads it: the
/// spec directory (a spec added or removed), each spec, and each robot `.toml` / `.urdf` a spec
/// names; so editing a robot file rebuilds its solver. (Once a build script prints such a
/// line, cargo reruns it only for the files named: a build script that reads more files must
/// name them too.)
pub fn write_solvers(spec_dir: &Path, out_dir: &Path) -> Result<Vec<String>, EmitError> {
    write_solvers_tracked(spec_dir, out_dir, &mut |path| {
        println!("cargo:rerun-if-changed={}", path.display());
    })
}

/// [`write_solvers`] with `track` called on each file or directory before it is read.
fn write_solvers_tracked(
    spec_dir: &Path,
    out_dir: &Path,
    track: &mut dyn FnMut(&Path),
) -> Result<Vec<String>, EmitError> {
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |source| EmitError::Io { path, source }
    };
    track(spec_dir);
    let mut files: Vec<_> = std::fs::read_dir(spec_dir)
        .map_err(io(spec_dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut names = Vec::new();
    for file in files {
        track(&file);
        let text = std::fs::read_to_string(&file).map_err(io(&file))?;
        let shown = format!(
            "{}/{}",
            spec_dir.file_name().map(|f| f.to_string_lossy()).unwrap_or_default(),
            file.file_name().map(|f| f.to_string_lossy()).unwrap_or_default()
        );
        let spec = parse_spec(&text)
            .map_err(|message| EmitError::Spec { file: shown.clone(), message })?;
        if let Some(robot) = robot_file(&spec, spec_dir) {
            track(&robot);
        }
        let mut graph = Graph::new();
        let d = derive_spec(&mut graph, &spec, spec_dir)?;
        let kernels = Kernels::new(&mut graph, &d)?;
        for lang in &spec.lang {
            let (source, extension) = match lang {
                Lang::Rust => {
                    (module_source(&d, &kernels, &spec.name, &shown, spec.target())?, "rs")
                }
                Lang::C => (c::header_checked(&d, &kernels, &spec.name, spec.float)?, "h"),
            };
            let target = out_dir.join(format!("{}.{extension}", spec.name));
            let unchanged = std::fs::read_to_string(&target).is_ok_and(|old| old == source);
            if !unchanged {
                crate::atomic_write::write_whole(&target, source.as_bytes())
                    .map_err(io(&target))?;
            }
        }
        names.push(spec.name);
    }
    Ok(names)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A robot spec file named by a solver spec is reported to cargo with the spec directory
    /// and the spec itself, so that editing the robot rebuilds the solver; a preset names no
    /// file. The robot's extension is matched in any case, as `Chain::load` does.
    #[test]
    fn write_solvers_tracks_every_file_it_reads() {
        let dir = std::env::temp_dir().join(format!("kinsym-emit-track-{}", std::process::id()));
        let (specs, out) = (dir.join("specs"), dir.join("out"));
        std::fs::create_dir_all(&specs).unwrap();
        std::fs::create_dir_all(&out).unwrap();
        let arm = "convention = \"planar\"\n".to_owned() + &"[[joint]]\nlength = 1\n".repeat(3);
        std::fs::write(specs.join("ARM.TOML"), arm).unwrap();
        std::fs::write(
            specs.join("a.toml"),
            "name = \"a\"\nrobot = \"ARM.TOML\"\nobjective = \"sin_sq(2,3)\"\n",
        )
        .unwrap();
        std::fs::write(
            specs.join("b.toml"),
            "name = \"b\"\nrobot = \"planar3r\"\nobjective = \"sin_sq(2,3)\"\n",
        )
        .unwrap();
        let mut tracked = Vec::new();
        let names = write_solvers_tracked(&specs, &out, &mut |p| tracked.push(p.to_owned()));
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(names.unwrap(), ["a", "b"]);
        // The upper-case ARM.TOML is not a spec (extension `toml` only), but it is a robot file.
        assert_eq!(
            tracked,
            [specs.clone(), specs.join("a.toml"), specs.join("ARM.TOML"), specs.join("b.toml")]
        );
    }
}
