//! Writing output files whole or not at all: the bytes go to a temporary file beside the
//! target, which is then renamed over it, so that a failure (a full disk, a vanished
//! directory, an error half-way through a set of files) never leaves a truncated target or the
//! temporary file behind. Used by the CLI, the report and the build-time emitter.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// The directory a file path lives in (`.` for a bare file name).
pub fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A temporary name beside `path` (same directory, so the rename cannot cross file systems),
/// unique to this process and hidden from directory listings.
pub(crate) fn temporary_beside(path: &Path) -> PathBuf {
    let name = path.file_name().map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    parent_of(path).join(format!(".{name}.kinsym-{}.tmp", std::process::id()))
}

/// Fails unless `path` is absent or a regular file: a rename would replace a directory entry
/// that is a symbolic link, a device or a FIFO by a plain file (and fails on a directory), so
/// such targets are refused before anything is written.
pub fn check_replaceable(path: &Path) -> io::Result<()> {
    match fs::symlink_metadata(path) {
        // Absent, or under a path that is not a directory: nothing to replace (writing there
        // fails later with its own message).
        Err(e) if matches!(e.kind(), io::ErrorKind::NotFound | io::ErrorKind::NotADirectory) => {
            Ok(())
        }
        Err(e) => Err(e),
        Ok(meta) if meta.file_type().is_file() => Ok(()),
        Ok(meta) => {
            let kind = if meta.is_dir() {
                "a directory"
            } else if meta.file_type().is_symlink() {
                "a symbolic link"
            } else {
                "a special file (a device, FIFO or socket)"
            };
            Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("it exists and is {kind}; kinsym replaces only regular files"),
            ))
        }
    }
}

/// Writes `bytes` to `path` whole: into `temporary_beside(path)`, then renamed over
/// `path`. On error the temporary file is removed and `path` is as it was; a target that is
/// not a regular file is refused ([`check_replaceable`]).
pub fn write_whole(path: &Path, bytes: &[u8]) -> io::Result<()> {
    check_replaceable(path)?;
    let temporary = temporary_beside(path);
    let result = fs::write(&temporary, bytes).and_then(|()| fs::rename(&temporary, path));
    if result.is_err() {
        // Best effort: the temporary may not exist (the write itself failed).
        let _ = fs::remove_file(&temporary);
    }
    result
}

/// Writes a set of files as one step: every target is checked ([`check_replaceable`]), every
/// file goes to its temporary, and only when all of them are written are they renamed over
/// their targets. A refused target or a failed write leaves no target changed and no temporary
/// behind; the error names the path that failed.
pub fn write_all_whole<P: AsRef<Path>, B: AsRef<[u8]>>(
    files: &[(P, B)],
) -> Result<(), (PathBuf, io::Error)> {
    for (path, _) in files {
        check_replaceable(path.as_ref()).map_err(|e| (path.as_ref().to_path_buf(), e))?;
    }
    let mut written: Vec<PathBuf> = Vec::with_capacity(files.len());
    let clean = |written: &[PathBuf]| {
        for t in written {
            let _ = fs::remove_file(t);
        }
    };
    for (path, bytes) in files {
        let temporary = temporary_beside(path.as_ref());
        if let Err(e) = fs::write(&temporary, bytes) {
            let _ = fs::remove_file(&temporary);
            clean(&written);
            return Err((path.as_ref().to_path_buf(), e));
        }
        written.push(temporary);
    }
    for (i, ((path, _), temporary)) in files.iter().zip(&written).enumerate() {
        if let Err(e) = fs::rename(temporary, path.as_ref()) {
            clean(&written[i..]);
            return Err((path.as_ref().to_path_buf(), e));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh empty directory under the system temporary directory.
    fn scratch(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("kinsym-output-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn replaces_the_target_and_leaves_no_temporary() {
        let dir = scratch("ok");
        let target = dir.join("a.txt");
        fs::write(&target, "old").unwrap();
        write_whole(&target, b"new").unwrap();
        assert_eq!(fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(entries(&dir), ["a.txt"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn targets_that_are_not_regular_files_are_refused() {
        let dir = scratch("special");
        let target = dir.join("d");
        fs::create_dir(&target).unwrap();
        fs::write(target.join("inside"), "kept").unwrap();
        let err = write_whole(&target, b"new").unwrap_err();
        assert!(err.to_string().contains("is a directory"), "{err}");
        let link = dir.join("link.svg");
        std::os::unix::fs::symlink(target.join("inside"), &link).unwrap();
        let err = write_whole(&link, b"new").unwrap_err();
        assert!(err.to_string().contains("symbolic link"), "{err}");
        let err = write_whole(Path::new("/dev/null"), b"new").unwrap_err();
        assert!(err.to_string().contains("special file"), "{err}");
        assert_eq!(entries(&dir), ["d", "link.svg"]);
        assert_eq!(fs::read_to_string(target.join("inside")).unwrap(), "kept");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_set_with_a_directory_among_its_targets_changes_nothing() {
        // A directory where report.md should go: found before any rename, so the figures
        // written before it in the list are not left behind.
        let dir = scratch("setdir");
        fs::create_dir(dir.join("report.md")).unwrap();
        let files = [(dir.join("fig.svg"), "svg"), (dir.join("report.md"), "md")];
        let (failed, _) = write_all_whole(&files).unwrap_err();
        assert_eq!(failed, dir.join("report.md"));
        assert_eq!(entries(&dir), ["report.md"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_set_with_one_unwritable_file_changes_nothing() {
        let dir = scratch("set");
        let first = dir.join("a.md");
        fs::write(&first, "old").unwrap();
        // The second file's directory does not exist, so its temporary cannot be written.
        let files = [(first.clone(), "new"), (dir.join("missing/b.svg"), "svg")];
        let (failed, _) = write_all_whole(&files).unwrap_err();
        assert_eq!(failed, dir.join("missing/b.svg"));
        assert_eq!(fs::read_to_string(&first).unwrap(), "old");
        assert_eq!(entries(&dir), ["a.md"]);
        let files = [(first.clone(), "new"), (dir.join("b.svg"), "svg")];
        write_all_whole(&files).unwrap();
        assert_eq!(fs::read_to_string(&first).unwrap(), "new");
        assert_eq!(entries(&dir), ["a.md", "b.svg"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_bare_file_name_lives_in_the_current_directory() {
        assert_eq!(parent_of(Path::new("x.svg")), PathBuf::from("."));
        assert_eq!(parent_of(Path::new("a/b/x.svg")), PathBuf::from("a/b"));
        let t = temporary_beside(Path::new("a/x.svg"));
        assert_eq!(t.parent(), Some(Path::new("a")));
        assert!(t.file_name().unwrap().to_string_lossy().starts_with(".x.svg.kinsym-"));
    }
}
