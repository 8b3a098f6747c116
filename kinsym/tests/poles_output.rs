//! Byte-for-byte snapshots of `kinsym poles`, text and JSON, for the cases a reviewer reads:
//! the paper's planar 3R with and without the relation of Example 5.1, symbolic link lengths and
//! the spatial wrist. They pin the output of the singularity analysis so that moving its code
//! (passes, renderers) cannot change what users see without showing up in review.

use std::process::Command;

/// Runs `kinsym poles` with `args`; returns stdout, failing the test on a non-zero exit.
fn poles(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_kinsym"))
        .arg("poles")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the kinsym binary runs");
    assert!(
        out.status.success(),
        "poles {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("poles prints UTF-8")
}

/// The text and JSON outputs of one case, snapshotted under `name`.
fn snapshot_both(name: &str, args: &[&str]) {
    let text = poles(args);
    insta::assert_snapshot!(format!("{name}_text"), text);
    let mut json_args = args.to_vec();
    json_args.extend(["--format", "json"]);
    let json = poles(&json_args);
    // The JSON must stay valid JSON, not only the same bytes.
    serde_json::from_str::<serde_json::Value>(&json).expect("poles --format json is JSON");
    insta::assert_snapshot!(format!("{name}_json"), json);
}

#[test]
fn planar3r_sin_sq() {
    snapshot_both("planar3r_sin_sq", &["--robot", "planar3r", "--objective", "sin_sq(2,3)"]);
}

#[test]
fn planar3r_sin_sq_on_q3_q2() {
    snapshot_both(
        "planar3r_sin_sq_on_q3_q2",
        &["--robot", "planar3r", "--objective", "sin_sq(2,3)", "--on", "q3 = q2"],
    );
}

#[test]
fn planar_symbolic_lengths_sin_sq() {
    snapshot_both(
        "planar_r1_r2_r3_sin_sq",
        &["--robot", "planar:r1,r2,r3", "--objective", "sin_sq(2,3)"],
    );
}

#[test]
fn wrist4_sin_sq() {
    snapshot_both("wrist4_sin_sq", &["--robot", "wrist4", "--objective", "sin_sq(2,3)"]);
}
