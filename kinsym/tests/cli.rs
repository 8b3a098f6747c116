//! The `kinsym` binary end to end: `derive` snapshots a reviewer reads, `eval` JSON checked for
//! its keys and shapes, and bad input giving one readable error line and a non-zero exit.

use std::process::Command;

use serde_json::Value;

/// Runs the binary; returns (success, stdout, stderr).
fn kinsym(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_kinsym"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the kinsym binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[track_caller]
fn derive_text(robot: &str, objective: &str) -> String {
    let (ok, out, err) = kinsym(&["derive", "--robot", robot, "--objective", objective]);
    assert!(ok, "derive failed: {err}");
    out
}

#[test]
fn derive_planar3r_sin_sq() {
    insta::assert_snapshot!("derive_planar3r_sin_sq_2_3", derive_text("planar3r", "sin_sq(2,3)"));
}

#[test]
fn derive_symbolic_lengths_sin_sq() {
    let text = derive_text("planar:r1,r2,r3", "sin_sq(2,3)");
    assert!(text.contains("∂G/∂q1 = 0"), "∂G/∂q1 must vanish:\n{text}");
    insta::assert_snapshot!("derive_planar_r1_r2_r3_sin_sq_2_3", text);
}

#[test]
fn derive_planar3r_manipulability2() {
    let text = derive_text("planar3r", "manipulability2");
    // g is the compact |n_J|² form: a sum of three squares.
    let g_line = text.lines().find(|l| l.trim_start().starts_with("g = ")).unwrap_or_default();
    assert_eq!(g_line.matches('²').count(), 3, "{g_line}");
    insta::assert_snapshot!("derive_planar3r_manipulability2", text);
}

#[test]
fn derive_formats_latex_and_json() {
    let (ok, latex, _) = kinsym(&[
        "derive",
        "--robot",
        "planar3r",
        "--objective",
        "sin_sq(2,3)",
        "--format",
        "latex",
    ]);
    assert!(ok && latex.contains("\\begin{align*}") && latex.contains("n_{J,1} &="));
    let (ok, json, _) = kinsym(&[
        "derive",
        "--robot",
        "planar3r",
        "--objective",
        "sin_sq(2,3)",
        "--format",
        "json",
    ]);
    assert!(ok);
    let v: Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["r"], 1);
    assert!(v["quantities"].as_array().unwrap().iter().any(|q| q["name"] == "G"));
}

/// The quantities of `kinsym derive --format json` by name, as plain expression text.
#[track_caller]
fn derive_json_quantities(args: &[&str]) -> (Value, Vec<(String, String)>) {
    let mut all = vec!["derive", "--format", "json"];
    all.extend(args);
    let (ok, out, err) = kinsym(&all);
    assert!(ok, "derive failed: {err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let quantities = v["quantities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|q| (q["name"].as_str().unwrap().to_owned(), q["expr"].as_str().unwrap().to_owned()))
        .collect();
    (v, quantities)
}

/// `kinsym derive` prints J's compact form J̃ for a spatial arm, and what it prints is right:
/// it is not J, and at two configurations the printed J̃ and the printed J, parsed back and evaluated, have
/// the same maximal minors (determinants by nalgebra's LU), and those are the printed n_J's
/// components up to the sign (−1)^(i+1) — all to 1e-12 of the minors' size.
#[test]
fn derive_prints_the_compact_jacobian_with_the_minors_of_j() {
    let (_, quantities) =
        derive_json_quantities(&["--robot", "iiwa7", "--objective", "joint_centering"]);
    let mut g = kinsym::Graph::new();
    let digits = ['₁', '₂', '₃', '₄', '₅', '₆', '₇'];
    let mut parsed = |name: String| -> kinsym::ExprId {
        let (_, text) = quantities
            .iter()
            .find(|(n, _)| *n == name)
            .unwrap_or_else(|| panic!("{name} is not printed"));
        kinsym::parse::parse(&mut g, text).unwrap()
    };
    let mut matrix = |prefix: &str| -> Vec<Vec<kinsym::ExprId>> {
        (0..6)
            .map(|i| {
                (0..7).map(|j| parsed(format!("{prefix}{}{}", digits[i], digits[j]))).collect()
            })
            .collect()
    };
    let (j, compact) = (matrix("J"), matrix("J̃"));
    // Not J printed twice: its expressions differ (each column involves fewer joints).
    assert_ne!(j, compact);
    let n_j: Vec<kinsym::ExprId> = (0..7).map(|i| parsed(format!("n_J{}", digits[i]))).collect();
    for q in [[0.3, 0.7, -0.4, 1.2, -0.8, 0.5, 0.1], [-1.1, 0.2, 2.0, -0.6, 0.9, -1.7, 0.4]] {
        let at: Vec<(String, f64)> = (1..=7).map(|i| (format!("q{i}"), q[i - 1])).collect();
        let at: Vec<(&str, f64)> = at.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        let value = |e: kinsym::ExprId| kinsym::tape::evaluate(&g, e, &at).unwrap();
        let numeric = |m: &[Vec<kinsym::ExprId>]| -> Vec<Vec<f64>> {
            m.iter().map(|row| row.iter().map(|&e| value(e)).collect()).collect()
        };
        let (j, compact) = (numeric(&j), numeric(&compact));
        for (i, &component) in n_j.iter().enumerate() {
            let minor = |m: &[Vec<f64>]| {
                let cols: Vec<usize> = (0..7).filter(|&c| c != i).collect();
                kinsym::nalgebra::DMatrix::from_fn(6, 6, |r, c| m[r][cols[c]]).determinant()
            };
            let (a, b) = (minor(&j), minor(&compact));
            let n = value(component) * if i % 2 == 0 { 1.0 } else { -1.0 };
            let size = a.abs().max(1e-3);
            assert!(
                (a - b).abs() <= 1e-12 * size && (a - n).abs() <= 1e-12 * size,
                "column {i} at {q:?}: J {a}, J̃ {b}, n_J {n}"
            );
        }
    }
}

#[test]
fn derive_applies_param_values() {
    // The symbolic robot with r1 = 2, r2 = 0.8 against the robot with those lengths written
    // in: the same closed forms (g and det JJᵀ keep their sum-of-squared-minors form, written
    // differently, so they are compared by value at a few configurations).
    let symbolic = ["--robot", "planar:r1,r2,1", "--objective", "manipulability2"];
    let mut with_values = symbolic.to_vec();
    with_values.extend(["--param", "r1=2,r2=0.8"]);
    let (header, substituted) = derive_json_quantities(&with_values);
    assert_eq!(header["params"], serde_json::json!({"r1": "2", "r2": "4/5"}));
    let (_, literal) =
        derive_json_quantities(&["--robot", "planar:2,0.8,1", "--objective", "manipulability2"]);
    assert_eq!(substituted.len(), literal.len());
    for ((name, s), (literal_name, l)) in substituted.iter().zip(&literal) {
        assert_eq!(name, literal_name);
        assert!(!s.contains("r1") && !s.contains("r2"), "{name} = {s}");
        if name == "g" || name == "det JJᵀ" {
            let mut g = kinsym::Graph::new();
            let (s, l) = (
                kinsym::parse::parse(&mut g, s).unwrap(),
                kinsym::parse::parse(&mut g, l).unwrap(),
            );
            for q in [[0.3, 0.7, -0.4], [1.1, -2.0, 0.25], [-0.6, 0.1, 2.9]] {
                let at = [("q1", q[0]), ("q2", q[1]), ("q3", q[2])];
                let (vs, vl) = (
                    kinsym::tape::evaluate(&g, s, &at).unwrap(),
                    kinsym::tape::evaluate(&g, l, &at).unwrap(),
                );
                // Sums of a few O(1) products: agreement to rounding.
                assert!(
                    (vs - vl).abs() <= 1e-12 * (1.0 + vl.abs()),
                    "{name} at {q:?}: {vs} vs {vl}"
                );
            }
        } else {
            assert_eq!(s, l, "{name}");
        }
    }
    let (ok, text, _) = kinsym(&[&["derive"], &with_values[..]].concat());
    assert!(ok && text.lines().nth(2) == Some("parameters r1 = 2, r2 = 4/5"), "{text}");
    // A name the robot does not have: the same message as eval's.
    let mut unknown = vec!["derive", "--robot", "planar3r", "--objective", "sin_sq(2,3)"];
    unknown.extend(["--param", "zz=2"]);
    check_error(&unknown, "--param zz: the robot has no parameter 'zz' (its parameters: none)");
    let (ok, _, eval_err) = kinsym(&[
        "eval",
        "--robot",
        "planar3r",
        "--objective",
        "sin_sq(2,3)",
        "--param",
        "zz=2",
        "--at",
        "0,0,0",
    ]);
    let (_, _, derive_err) = kinsym(&unknown);
    assert!(!ok && eval_err == derive_err, "{eval_err} vs {derive_err}");
}

#[test]
fn joint_centering_states_its_zero_midpoints_and_keeps_limits_exact() {
    // A spec whose first joint has limits −π/4…5π/4 (midpoint π/2) and whose last has none:
    // the midpoint stays π/2 (not 7853981633974483/5000000000000000), and the joint without
    // limits is named in a warning on stderr and a note in derive's output.
    let spec = std::env::temp_dir().join(format!("kinsym-centering-{}.toml", std::process::id()));
    std::fs::write(
        &spec,
        "convention = \"planar\"\n[[joint]]\nlength = 1\nlimits = [\"-pi/4\", \"5*pi/4\"]\n\
         [[joint]]\nlength = 1\nlimits = [-1, 0.2]\n[[joint]]\nname = \"wrist\"\nlength = 1\n",
    )
    .unwrap();
    let robot = spec.to_str().unwrap();
    let args = ["derive", "--robot", robot, "--objective", "joint_centering"];
    let (ok, text, err) = kinsym(&args);
    let warning = "joint_centering: joint wrist has no limits, so its midpoint is taken as 0";
    assert!(ok && err.starts_with(&format!("warning: {warning}")), "{err}");
    assert!(
        text.lines().nth(2).is_some_and(|l| l.starts_with(&format!("note: {warning}"))),
        "{text}"
    );
    let g = text.lines().find(|l| l.trim_start().starts_with("g = ")).unwrap_or_default();
    assert_eq!(g.trim(), "g = −(q3² + (2/5 + q2)² + (−π/2 + q1)²)");
    let (_, json, _) = kinsym(&[&args[..], &["--format", "json"]].concat());
    std::fs::remove_file(&spec).unwrap();
    let v: Value = serde_json::from_str(&json).unwrap();
    assert!(v["notes"][0].as_str().unwrap().starts_with(warning), "{json}");
    // Every subcommand that derives warns (puma7's turntable q1 has no limits); a robot whose
    // joints all have limits does not.
    let eval = |robot: &str, at: &str| {
        kinsym(&["eval", "--robot", robot, "--objective", "joint_centering", "--at", at])
    };
    let (ok, _, err) = eval("puma7", "0.1,0.2,0.3,0.1,0.2,0.3,0.4");
    assert!(ok && err.starts_with("warning: joint_centering: joint q1 has no limits"), "{err}");
    let (ok, _, err) = eval("planar3r", "0.1,0.2,0.3");
    assert!(ok && err.contains("joints q1, q2, q3 have no limits"), "{err}");
    let (ok, _, err) = eval("iiwa7", "0.1,0.2,0.3,0.1,0.2,0.3,0.4");
    assert!(ok && err.is_empty(), "{err}");
}

/// Checks the keys and shapes of `kinsym eval` output for an n-joint, m-task robot.
#[track_caller]
fn check_eval(args: &[&str], n: usize, m: usize, has_f: bool) -> Value {
    let (ok, out, err) = kinsym(args);
    assert!(ok, "eval failed: {err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let r = n - m;
    let shape = |key: &str, rows: usize, cols: usize| {
        let a = v[key].as_array().unwrap_or_else(|| panic!("{key} missing"));
        assert_eq!(a.len(), rows, "{key} rows");
        assert!(a.iter().all(|row| row.as_array().map(Vec::len) == Some(cols)), "{key} cols");
    };
    assert_eq!(v["q"].as_array().map(Vec::len), Some(n));
    assert_eq!(v["xdot"].as_array().map(Vec::len), Some(m));
    assert_eq!(v.get("f").is_some(), has_f);
    shape("J", m, n);
    shape("Je", n, n);
    if r == 1 {
        assert_eq!(v["nJ"].as_array().map(Vec::len), Some(n));
        assert!(v["G"].is_number());
        assert_eq!(v["dG"].as_array().map(Vec::len), Some(n));
    } else {
        shape("Z", n, r);
        assert_eq!(v["G"].as_array().map(Vec::len), Some(r));
        shape("dG", r, n);
    }
    assert!(v["g"].is_number() && v["det_Je"].is_number());
    assert_eq!(v["grad_g"].as_array().map(Vec::len), Some(n));
    let qdot = &v["qdot"]["extended_jacobian"];
    assert_eq!(qdot.as_array().map(Vec::len), Some(n), "qdot: {}", v["qdot"]);
    // (4.3) and (5.2)–(5.3) agree to 1e-10.
    let a: Vec<f64> = serde_json::from_value(qdot.clone()).unwrap();
    let b: Vec<f64> = serde_json::from_value(v["qdot"]["generalized_inverse"].clone()).unwrap();
    let scale = a.iter().map(|x| x.abs()).fold(1.0, f64::max);
    assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= 1e-10 * scale), "{a:?} vs {b:?}");
    v
}

#[test]
fn eval_planar3r() {
    let v = check_eval(
        &[
            "eval",
            "--robot",
            "planar3r",
            "--objective",
            "sin_sq(2,3)",
            "--at",
            "0.3,0.7,-0.4",
            "--xdot",
            "0.1,-0.2",
        ],
        3,
        2,
        true,
    );
    // f at the configuration, by hand: x = cos q1 + cos(q1+q2) + cos(q1+q2+q3).
    let x = 0.3f64.cos() + 1.0f64.cos() + 0.6f64.cos();
    assert!((v["f"][0].as_f64().unwrap() - x).abs() < 1e-14);
}

#[test]
fn eval_spatial_and_r2_presets() {
    check_eval(
        &[
            "eval",
            "--robot",
            "wrist4",
            "--objective",
            "manipulability2",
            "--at",
            "0.3,0.7,-0.4,0.2",
            "--xdot",
            "0.1,-0.2,0.3",
        ],
        4,
        3,
        false,
    );
    check_eval(
        &[
            "eval",
            "--robot",
            "iiwa7",
            "--objective",
            "joint_centering",
            "--at",
            "0.3,0.7,-0.4,1.1,0.2,-0.5,0.4",
            "--xdot",
            "0.1,-0.2,0.3,0.05,0.0,-0.1",
        ],
        7,
        6,
        false,
    );
    check_eval(
        &[
            "eval",
            "--robot",
            "planar4r",
            "--objective",
            "sin_sq(2,3,4)",
            "--at",
            "0.3,0.7,-0.4,0.9",
            "--xdot",
            "0.1,-0.2",
        ],
        4,
        2,
        true,
    );
}

/// One bad input: the run fails with one readable line naming the problem, and no panic.
#[track_caller]
fn check_error(args: &[&str], needle: &str) {
    let (ok, out, err) = kinsym(args);
    assert!(!ok, "should fail: {args:?}\n{out}");
    assert!(!err.contains("panicked"), "panic: {err}");
    let first = err.lines().next().unwrap_or_default();
    assert!(first.starts_with("error: ") && first.contains(needle), "{first:?} lacks {needle:?}");
}

#[test]
fn bad_input_gives_one_clear_error() {
    check_error(&["derive", "--robot", "nosuch", "--objective", "sin_sq(2,3)"], "nosuch");
    check_error(
        &["derive", "--robot", "planar3r", "--objective", "sin_sq(2,9)"],
        "joint 9 does not exist",
    );
    check_error(&["derive", "--robot", "planar3r", "--objective", "q9^2"], "q9");
    check_error(&["derive", "--robot", "planar3r", "--objective", "sin(q1"], "column");
    check_error(&["derive", "--robot", "planar3r", "--objective", "r1*q1"], "unknown name 'r1'");
    check_error(
        &["derive", "--robot", "planar3r", "--objective", "sin_sq(2,3)", "--task", "planar-pose"],
        "no redundancy",
    );
    check_error(
        &["derive", "--robot", "planar3r", "--objective", "5"],
        "does not depend on the joint angles",
    );
    check_error(
        &["eval", "--robot", "planar3r", "--objective", "sin_sq(2,3)", "--at", "1,2"],
        "3 joints",
    );
    check_error(
        &["eval", "--robot", "planar3r", "--objective", "sin_sq(2,3)", "--at", "1,2,x"],
        "'x' is not a number",
    );
    check_error(
        &["eval", "--robot", "planar:r1,r2,r3", "--objective", "sin_sq(2,3)", "--at", "1,2,3"],
        "--param",
    );
}

#[test]
fn eval_urdf_arm() {
    // The 7-joint arm of the tests' own data (the iiwa geometry written as URDF joints).
    let v = check_eval(
        &[
            "eval",
            "--robot",
            "../tests/data/arm7.urdf",
            "--base",
            "world",
            "--tip",
            "tool0",
            "--objective",
            "manipulability2",
            "--at",
            "0.3,0.7,-0.4,1.1,0.2,-0.5,0.4",
            "--xdot",
            "0.1,-0.2,0.3,0.05,0.0,-0.1",
        ],
        7,
        6,
        false,
    );
    assert!(v["g"].as_f64().unwrap() > 0.0, "manipulability² is positive off singularities");
}

/// A spec file written for one test, removed when dropped.
struct TempFile(std::path::PathBuf);

impl TempFile {
    fn new(name: &str, text: &str) -> TempFile {
        let dir = std::env::temp_dir().join(format!("kinsym-cli-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        TempFile(path)
    }
    fn path(&self) -> &str {
        self.0.to_str().unwrap()
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

#[test]
fn bad_specs_name_file_line_and_column() {
    let missing =
        TempFile::new("missing.toml", "convention = \"planar\"\n\n[[joint]]\nname = \"a\"\n");
    check_error(&["derive", "--robot", missing.path(), "--objective", "q1^2"], "missing.toml:3:1");
    let wrong = TempFile::new("wrong.toml", "convention = \"planar\"\n[[joint]]\nlength = true\n");
    check_error(&["derive", "--robot", wrong.path(), "--objective", "q1^2"], "wrong.toml:3:10");
    check_error(
        &[
            "derive",
            "--robot",
            "../tests/data/arm7.urdf",
            "--base",
            "link5",
            "--tip",
            "link2",
            "--objective",
            "q1^2",
        ],
        "link2",
    );
    check_error(
        &["derive", "--robot", "no/such/file.toml", "--objective", "q1^2"],
        "no/such/file.toml",
    );
}

#[test]
fn paper_writes_a_valid_report_and_overwrites_it() {
    let dir = std::env::temp_dir().join(format!("kinsym-paper-{}", std::process::id()));
    let out = dir.to_str().unwrap();
    for _ in 0..2 {
        // Twice: the second run overwrites the first cleanly.
        let (ok, stdout, err) = kinsym(&["paper", "--out", out]);
        assert!(ok, "paper failed: {err}");
        assert!(stdout.contains("report.md"), "{stdout}");
    }
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    // Key findings of the sections, computed by the run.
    assert!(md.contains("**proved**"), "Example 4.1's identity");
    for needle in [
        "f23",
        "the last term's r1 r2 must be r1 r3",
        "the 1st, 4th and 5th terms' r1 r2 must be r1 r3",
    ] {
        assert!(md.contains(needle), "errata list lacks {needle}");
    }
    assert!(md.contains("✓ correct") && md.contains("✗ misprint"));
    // The closed-path experiment: the extended Jacobian returns (≤ 1e-8 rad after 10 cycles,
    // the solvers issue's threshold), the pseudoinverse drifts (≥ 1e-3 rad).
    let row = |law: &str| -> Vec<f64> {
        let line = md
            .lines()
            .find(|l| l.starts_with(&format!("| `{law}` |")))
            .unwrap_or_else(|| panic!("no row for {law}"));
        line.split('|').filter_map(|c| c.trim().parse::<f64>().ok()).collect()
    };
    assert!(row("extended_jacobian")[2] <= 1e-8, "{:?}", row("extended_jacobian"));
    assert!(row("pseudoinverse")[2] >= 1e-3, "{:?}", row("pseudoinverse"));
    assert!(md.contains("stops with a clear error") && md.contains("algorithmic singularity"));
    // The certificates: (4.3), (5.2)–(5.3) and §3 proved repeatable, the pseudoinverse proved
    // not, with its exact witness; its predicted drift within 5 % of simulate at R = 0.01, the
    // error halving with the radius.
    assert!(md.contains("Repeatability certified: the Lie brackets of each law"));
    for law in ["extended_jacobian", "generalized_inverse", "functional"] {
        assert!(md.contains(&format!("| `{law}` | repeatable | proved (symbolic) |")), "{law}");
    }
    assert!(md.contains(
        "| `pseudoinverse` | not repeatable | proved (symbolic) | witness q = (0, 0, π/2)"
    ));
    let drift = |radius: &str| -> f64 {
        let line = md
            .lines()
            .find(|l| l.starts_with(&format!("| {radius} | ")))
            .unwrap_or_else(|| panic!("no drift row for {radius}"));
        let cell = line.split('|').nth(4).unwrap().trim().trim_end_matches(" %");
        cell.parse::<f64>().unwrap() / 100.0
    };
    assert!(drift("0.01") < 0.05, "{}", drift("0.01"));
    assert!(drift("0.005") < drift("0.01") && drift("0.01") < drift("0.02"));
    // Example 5.1: the algorithmic poles at ±2π/3 to 1e-12, and the verdict on the paper.
    assert!(
        md.contains("q2 = 2.094395102393") && md.contains("q2 = -2.094395102393"),
        "±2π/3 roots"
    );
    assert!(md.contains("**Verdict on Example 5.1**") && md.contains("P (degree 8)"));
    // §3: the functional constraint's singular set, checked against the paper's expression.
    assert!(md.contains("(agrees, canonical comparison)"), "§3 functional constraint");
    // …and its factors by the pole machinery: the link length r2 and one intrinsic factor.
    assert!(md.contains("splits det J_h into 2 irreducible factors"), "§3 factors");
    assert!(md.contains("| r2 | r2 | 1 |"), "§3: r2 is a factor");
    // Speed: the compiled generated kernel agrees with the tape (rounding) and the numeric law
    // (central differences, h² ≈ 1e-6 relative), and beats the issue's ratios.
    assert!(md.contains("Speed: generated against numeric solvers (indicative)"));
    let number_after = |key: &str| -> f64 {
        let at = md.find(key).unwrap_or_else(|| panic!("no {key:?}")) + key.len();
        let text: String = md[at..]
            .chars()
            .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | '-'))
            .collect();
        text.trim_end_matches('.').parse().unwrap_or_else(|_| panic!("{key:?} → {text:?}"))
    };
    // Fixed seed: 1.5e-13 here; cond(J_e)·ε on these configurations leaves room for other libms.
    assert!(number_after("evaluated on kinsym's tape to ") < 1e-10);
    assert!(number_after("and with ExtendedJacobianNumeric to ") < 1e-4);
    assert!(number_after("Here the generated kernel was ") >= 20.0);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.contains("<svg"));
    // Every figure is well-formed XML with an <svg> root.
    let mut figures = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "svg") {
            let text = std::fs::read_to_string(&path).unwrap();
            let doc = roxmltree::Document::parse(&text)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(doc.root_element().tag_name().name(), "svg");
            figures += 1;
        }
    }
    assert!(figures >= 1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn paper_reports_an_unwritable_directory() {
    check_error(&["paper", "--out", "/proc/kinsym-cannot-write-here"], "cannot write");
}

/// `kinsym simulate` on Example 4.3, as JSON.
fn simulate_json(args: &[&str]) -> Vec<Value> {
    let mut all = vec!["simulate", "--format", "json"];
    all.extend_from_slice(args);
    let (ok, out, err) = kinsym(&all);
    assert!(ok, "simulate failed: {err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    v.as_array().expect("an array of runs").clone()
}

#[test]
fn simulate_reports_every_law_as_json() {
    let runs = simulate_json(&[
        "--robot",
        "planar3r",
        "--objective",
        "sin_sq(2,3)",
        "--path",
        "circle:1.5,0,0.5",
        "--cycles",
        "3",
        "--law",
        "all",
    ]);
    let laws: Vec<&str> = runs.iter().map(|r| r["law"].as_str().unwrap()).collect();
    assert_eq!(
        laws,
        [
            "extended_jacobian",
            "generalized_inverse",
            "pseudoinverse",
            "null_space",
            "dls",
            "functional",
            "extended_jacobian_numeric"
        ]
    );
    for run in &runs {
        assert_eq!(run["closure_error"].as_array().unwrap().len(), 3, "{run}");
        for key in ["tracking_error_max", "min_sigma_J", "min_abs_det_Je", "G_max"] {
            assert!(run[key].is_number(), "{key} in {run}");
        }
        assert!(run["stopped"].is_null());
    }
    let closure = |i: usize| runs[i]["closure_error"][2].as_f64().unwrap();
    // Default tolerance 1e-10: ~3e-11 per cycle for (4.3) and (5.2)–(5.3); the generalised
    // inverses of §3 drift by tenths of a radian (0.29 and 0.08 after 3 cycles).
    assert!(closure(0) < 1e-8 && closure(1) < 1e-8);
    assert!(closure(2) > 1e-3 && closure(3) > 1e-3);
    assert!(runs[0]["G_max"].as_f64().unwrap() < 1e-9);
}

/// `kinsym certify` on the paper's arm: one object per law with the issue's keys, the verdicts,
/// an exact witness for the pseudoinverse, the brackets at --at and the predicted drift of
/// --loop, which for a circle of radius R is πR² times the bracket (a vector task).
#[test]
fn certify_reports_every_law_as_json() {
    let (ok, out, err) = kinsym(&[
        "certify",
        "--robot",
        "planar3r",
        "--objective",
        "sin_sq(2,3)",
        "--at",
        "0,1,1",
        "--loop",
        "circle:5,5,0.01",
        "--format",
        "json",
    ]);
    assert!(ok, "certify failed: {err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let laws = v.as_array().expect("an array of laws");
    let verdict = |name: &str| {
        let law = laws.iter().find(|l| l["law"] == name).unwrap_or_else(|| panic!("{name}"));
        (law["verdict"].as_str().unwrap().to_owned(), law["proved"].as_bool().unwrap())
    };
    assert_eq!(laws.len(), 7);
    for name in ["extended_jacobian", "generalized_inverse", "functional"] {
        assert_eq!(verdict(name), ("repeatable".to_owned(), true), "{name}");
    }
    assert_eq!(verdict("pseudoinverse"), ("not_repeatable".to_owned(), true));
    for name in ["null_space", "dls", "extended_jacobian_numeric"] {
        assert_eq!(verdict(name).0, "not_analysed", "{name}");
    }
    let pinv = laws.iter().find(|l| l["law"] == "pseudoinverse").unwrap();
    for key in ["proof", "domain", "method"] {
        assert!(pinv[key].is_string(), "{key} in {pinv}");
    }
    let witness = &pinv["witness"];
    assert_eq!(witness["exact"], true);
    assert_eq!(witness["q"].as_array().unwrap().len(), 3);
    assert_eq!(witness["bracket"].as_array().unwrap().len(), 3);
    assert!(witness["off_distribution"].as_f64().unwrap() > 0.0);
    let brackets = pinv["brackets"].as_array().unwrap();
    assert_eq!(brackets.len(), 1);
    let b = &brackets[0];
    assert_eq!((b["i"].as_u64(), b["j"].as_u64()), (Some(1), Some(2)));
    assert!(b["norm"].as_f64().unwrap() >= b["off_distribution"].as_f64().unwrap());
    let value: Vec<f64> =
        b["value"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let drift: Vec<f64> =
        pinv["predicted_drift"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let area = std::f64::consts::PI * 1e-4;
    for (d, b) in drift.iter().zip(&value) {
        assert!((d - area * b).abs() < 1e-10 * area * b.abs().max(1.0), "{drift:?} {value:?}");
    }
    // The repeatable laws' brackets lie in D.
    let ej = laws.iter().find(|l| l["law"] == "extended_jacobian").unwrap();
    assert!(ej["brackets"][0]["off_distribution"].as_f64().unwrap() < 1e-12);
    assert!(ej["witness"].is_null());
    // The text says the same.
    let (ok, text, err) = kinsym(&["certify", "--robot", "planar3r", "--objective", "sin_sq(2,3)"]);
    assert!(ok, "{err}");
    assert!(text.contains("pseudoinverse: not repeatable (proved, symbolic)"), "{text}");
    assert!(text.contains("extended_jacobian: repeatable (proved, symbolic)"), "{text}");
    assert!(text.contains("null_space: not analysed"), "{text}");
}

#[test]
fn simulate_prints_a_table_and_draws_a_figure() {
    let svg = std::env::temp_dir().join(format!("kinsym-simulate-{}.svg", std::process::id()));
    let svg_arg = svg.to_string_lossy().into_owned();
    let (ok, out, err) = kinsym(&[
        "simulate",
        "--robot",
        "planar3r",
        "--objective",
        "sin_sq(2,3)",
        "--path",
        "ellipse:1.4,0.2,0.4,0.3",
        "--cycles",
        "2",
        "--law",
        "extended_jacobian,null_space",
        "--gain",
        "2",
        "--clik",
        "1",
        "--plot",
        &svg_arg,
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("on G = 0") && out.contains("closure"), "{out}");
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with("extended_jacobian ") || l.starts_with("null_space "))
        .collect();
    assert_eq!(rows.len(), 2, "{out}");
    assert!(rows.iter().all(|r| r.ends_with("ok")));
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    assert!(
        text.contains("extended_jacobian: joint angles")
            && text.contains("arm at each cycle start")
    );
    let _ = std::fs::remove_file(&svg);
}

#[test]
fn simulate_spatial_presets() {
    let runs = simulate_json(&[
        "--robot",
        "wrist4",
        "--objective",
        "manipulability2",
        "--path",
        "cone:0.3",
        "--guess",
        "0.3,0.8,0.5,0.9",
        "--cycles",
        "2",
        "--law",
        "extended_jacobian,pseudoinverse",
    ]);
    assert!(runs[0]["closure_error"][1].as_f64().unwrap() < 1e-7);
    assert!(runs[1]["closure_error"][1].as_f64().unwrap() > 1e-3);
}

#[test]
fn simulate_stops_at_the_algorithmic_singularity() {
    // A line through the workspace origin: (4.3) stops where q2 = q3 = 2π/3, at half the
    // duration (π for the default period 2π); DLS goes through. The results are still printed.
    let (ok, out, err) = kinsym(&[
        "simulate",
        "--robot",
        "planar3r",
        "--objective",
        "sin_sq(2,3)",
        "--path",
        "line:1.2,0.3,-1.2,-0.3",
        "--guess",
        "0.3,1.4,1.4",
        "--law",
        "extended_jacobian,dls",
    ]);
    assert!(!ok);
    assert!(!err.contains("panicked"), "{err}");
    let first = err.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("error: extended_jacobian stopped at t = 3.14159")
            && first.contains("algorithmic singularity: J is regular but J_e is not: μ_E = ")
            && first.contains(", det J_e = "),
        "{first}"
    );
    assert!(out.lines().any(|l| l.starts_with("dls ") && l.ends_with("ok")), "{out}");
}

#[test]
fn simulate_reports_the_end_error_of_open_paths() {
    // The line through the origin of Example 5.1: open, so no closure and no cycles, but the
    // distance from the tip to the end of the line; (4.3) stops half way and has none.
    let args = [
        "simulate",
        "--robot",
        "planar3r",
        "--objective",
        "sin_sq(2,3)",
        "--path",
        "line:1.2,0.3,-1.2,-0.3",
        "--guess",
        "0.3,1.4,1.4",
        "--law",
        "extended_jacobian,dls",
    ];
    let (ok, text, _) = kinsym(&args);
    assert!(!ok);
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default();
    assert!(
        header.ends_with("path line:1.2,0.3,-1.2,-0.3, open, run once in 6.283185"),
        "{header}"
    );
    assert!(!text.contains("closure") && !text.contains("cycle"), "{text}");
    assert!(text.contains("end error = ‖x(T) ⊖ f(q(T))‖ at the end of the path"), "{text}");
    let table = text.lines().find(|l| l.starts_with("law ")).unwrap_or_default();
    assert!(table.split_whitespace().take(3).eq(["law", "end", "error"]), "{table}");
    let (_, json, _) = kinsym(&[&args[..], &["--format", "json"]].concat());
    let runs: Vec<Value> = serde_json::from_str(&json).unwrap();
    let (ej, dls) = (&runs[0], &runs[1]);
    assert!(ej.get("closure_error").is_none() && dls.get("closure_error").is_none(), "{json}");
    assert!(ej["end_error"].is_null(), "{ej}");
    // DLS's end error against the forward kinematics of its final q, by hand.
    let q: Vec<f64> =
        dls["q_final"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let (a, b, c) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
    let (x, y) = (a.cos() + b.cos() + c.cos(), a.sin() + b.sin() + c.sin());
    let by_hand = (x + 1.2).hypot(y + 0.3);
    let end = dls["end_error"].as_f64().unwrap();
    assert!(by_hand > 1e-4 && (end - by_hand).abs() <= 1e-12, "{end} vs {by_hand}");
    // min |det J_e| includes the point (4.3) stopped on: the value its stop reason gives.
    let stopped = ej["stopped"].as_str().unwrap();
    let det: f64 = stopped.rsplit("det J_e = ").next().unwrap().parse().unwrap();
    let min = ej["min_abs_det_Je"].as_f64().unwrap();
    assert!(det.abs() < 1e-8 && (min - det.abs()).abs() <= 1e-6 * det.abs(), "{min} vs {stopped}");
}

#[test]
fn readme_wrist4_cone_example_starts_at_a_maximum() {
    // README's wrist4 example, as written there: q(0) must maximise manipulability2 on its
    // fibre (no warning), and (4.3) close where the pseudoinverse drifts.
    let readme = include_str!("../../README.md");
    let command = readme
        .lines()
        .find(|l| l.contains("simulate --robot wrist4"))
        .expect("README has the wrist4 example");
    let args: Vec<&str> = command
        .split(" -- ")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .map(|a| a.trim_matches('"'))
        .collect();
    let (ok, text, err) = kinsym(&args);
    assert!(ok && err.is_empty(), "{command}: {err}");
    assert!(text.contains("a maximum of g on its fibre"), "{text}");
    let closure = |law: &str| -> f64 {
        let row = text.lines().find(|l| l.starts_with(law)).unwrap_or_default();
        row.split_whitespace().nth(2).unwrap().parse().unwrap()
    };
    assert!(closure("extended_jacobian") < 1e-8 && closure("pseudoinverse") > 0.1, "{text}");
}

#[test]
fn simulate_bad_input_gives_one_clear_error() {
    let base = ["simulate", "--robot", "planar3r", "--objective", "sin_sq(2,3)"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        base.iter().copied().chain(extra.iter().copied()).collect()
    };
    check_error(&with(&["--path", "square:1"]), "unknown path 'square'");
    check_error(&with(&["--path", "circle:1.5,nan,0.5"]), "'nan' is not finite");
    check_error(&with(&["--path", "circle:1.5,inf,0.5"]), "'inf' is not finite");
    check_error(&with(&["--path", "circle:1.5,0"]), "expected 2 centre coordinates and a radius");
    check_error(&with(&["--path", "circle:4,0,0.5"]), "the start of the path is not reached");
    check_error(&with(&["--path", "line:1,0,2,0", "--cycles", "2"]), "is open and runs once");
    check_error(&with(&["--path", "circle:1.5,0,0.5", "--law", "nosuch"]), "unknown law 'nosuch'");
    check_error(&with(&["--path", "circle:1.5,0,0.5", "--guess", "1,2"]), "3 joints, got 2");
    check_error(&with(&["--path", "circle:1.5,0,0.5", "--period", "-1"]), "--period");
    check_error(&with(&["--path", "circle:1.5,0,0.5", "--cycles", "0"]), "--cycles");
    check_error(&with(&["--path", "circle:1.5,0,0.5", "--constraint", "q2+"]), "column 4");
    check_error(&with(&["--path", "circle:1.5,0,0.5", "--damping", "-1"]), "lambda");
    check_error(
        &[
            "simulate",
            "--robot",
            "wrist4",
            "--objective",
            "manipulability2",
            "--path",
            "circle:1,0,0.5",
        ],
        "the orientation task takes cone",
    );
    // A start outside the joint limits: a warning by default, an error with --limits error.
    let iiwa = [
        "simulate",
        "--robot",
        "iiwa7",
        "--objective",
        "joint_centering",
        "--path",
        "cone:0.2",
        "--guess",
        "3.3,0.6,0.1,-1.2,0.1,0.9,0.2",
        "--law",
        "pseudoinverse",
    ];
    let (ok, _, err) = kinsym(&iiwa);
    assert!(ok && err.starts_with("warning: pseudoinverse: at t = 0.000000: joint q1"), "{err}");
    let mut strict = iiwa.to_vec();
    strict.extend(["--limits", "error"]);
    check_error(&strict, "outside its limits");
}

#[test]
fn poles_reproduces_example_5_1_with_a_verdict() {
    let (ok, text, err) =
        kinsym(&["poles", "--robot", "planar3r", "--objective", "sin_sq(2,3)", "--on", "q3 = q2"]);
    assert!(ok, "poles failed: {err}");
    for needle in [
        "computed (lowest): sin²q2 · (1 + 2 cos q2) · (3 + 8 cos q2 + 8 cos²q2)",
        "claimed:           sin³q2 · (1 + 2 cos q2) · (3 + 8 cos q2 + 8 cos²q2)",
        "same zero set: yes; same multiplicities: no; claim in lowest terms: no",
        "its extra factor sin q2 cancels against every numerator of (5.4)",
        "q2 = 2.094395102393 (2π/3)",
        "q3 = q2 lies on the branch q2 − q3",
    ] {
        assert!(text.contains(needle), "output lacks {needle:?}:\n{text}");
    }
    insta::assert_snapshot!("poles_planar3r_sin_sq_2_3_on_q3_q2", text);
}

#[test]
fn poles_json_has_factors_roots_branches_and_crossings() {
    let (ok, out, err) = kinsym(&[
        "poles",
        "--robot",
        "planar3r",
        "--objective",
        "sin_sq(2,3)",
        "--on",
        "q3 = q2",
        "--format",
        "json",
    ]);
    assert!(ok, "poles failed: {err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let factors = v["denominator_factors"].as_array().unwrap();
    assert_eq!(factors.len(), 4);
    for f in factors {
        assert!(f["trig"].is_string() && f["halfangle"].is_string());
        assert!(f["multiplicity"].as_u64().is_some_and(|k| k >= 1));
        assert!(f["kind"] == "kinematic" || f["kind"] == "algorithmic");
    }
    let algorithmic: Vec<&Value> = factors.iter().filter(|f| f["kind"] == "algorithmic").collect();
    assert_eq!(algorithmic.len(), 1);
    assert_eq!(algorithmic[0]["halfangle"], "t2^2 - 3");
    let roots = v["roots"].as_array().unwrap();
    let third = 2.0 * std::f64::consts::PI / 3.0;
    for target in [third, -third] {
        assert!(roots.iter().any(|r| {
            let i = r["factor"].as_u64().unwrap() as usize;
            factors[i]["kind"] == "algorithmic" && (r["q"].as_f64().unwrap() - target).abs() < 1e-12
        }));
    }
    let names: Vec<&str> =
        v["G_factors"].as_array().unwrap().iter().map(|b| b["name"].as_str().unwrap()).collect();
    assert_eq!(names, vec!["q2 − q3", "q2 + q3", "P (degree 8)"]);
    let crossings = v["crossings"].as_array().unwrap();
    assert_eq!(crossings.len(), 4);
    let with_p: Vec<&Value> = crossings
        .iter()
        .filter(|c| c["branches"].as_array().unwrap().iter().any(|b| b == "P (degree 8)"))
        .collect();
    assert_eq!(with_p.len(), 2);
    for c in with_p {
        let q2 = c["q"]["q2"].as_f64().unwrap();
        let q3 = c["q"]["q3"].as_f64().unwrap();
        assert!((q2.abs() - 0.663_741_775_756).abs() < 1e-11 && (q3 - q2).abs() < 1e-12, "{c}");
    }
}

#[test]
fn poles_bad_relations_give_one_clear_error() {
    let base = ["poles", "--robot", "planar3r", "--objective", "sin_sq(2,3)", "--on"];
    for (relation, needle) in [
        ("q3 = = q2", "expected one '='"),
        ("q9 = q2", "joint q9 does not exist"),
        ("q3 = q2 +", "at column 10"),
        ("q3 = sin(q2", "q3 = sin(q2"),
        ("q3 = q3", "expected the form 'qi = expression"),
    ] {
        let mut args = base.to_vec();
        args.push(relation);
        check_error(&args, needle);
    }
    check_error(&["poles", "--robot", "planar4r", "--objective", "sin_sq(2,3)"], "needs r = 1");
}

#[test]
fn map_writes_a_valid_svg_with_a_legend() {
    let path = std::env::temp_dir().join(format!("kinsym-map-{}.svg", std::process::id()));
    let out = path.to_str().unwrap();
    let (ok, stdout, err) = kinsym(&[
        "map",
        "--robot",
        "planar3r",
        "--objective",
        "sin_sq(2,3)",
        "--out",
        out,
        "--resolution",
        "40",
    ]);
    assert!(ok, "map failed: {err}");
    assert!(stdout.contains("workspace and joint-space panels"), "{stdout}");
    let text = std::fs::read_to_string(&path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("invalid SVG: {e}"));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert!(root.attribute("width").is_some() && root.attribute("height").is_some());
    let texts: Vec<String> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or_default().trim().to_owned())
        .collect();
    for needle in [
        "det J_e = 0: algorithmic",
        "det JJᵀ = 0: kinematic",
        "G = 0: branch q2 − q3",
        "solutions of G = 0",
    ] {
        assert!(texts.iter().any(|t| t.contains(needle)), "legend lacks {needle:?}: {texts:?}");
    }
    assert!(doc.descendants().filter(|n| n.has_tag_name("rect")).count() > 10, "filled pixels");
    assert!(doc.descendants().filter(|n| n.has_tag_name("polyline")).count() > 10, "curves");
    let _ = std::fs::remove_file(&path);
    check_error(
        &["map", "--robot", "planar3r", "--objective", "sin_sq(2,3)", "--resolution", "3"],
        "--resolution must be between 10 and 2000",
    );
}

#[test]
fn simulate_warns_near_a_branch_crossing() {
    // On q2 = q3 the branch meets the degree-8 branch P at q2 = q3 ≈ 0.6637, wrist distance
    // ρ = 1 + 2 cos(0.6637) ≈ 2.575; this circle reaches ρ = 2.55 and passes close by.
    let args = |radius: &str| {
        kinsym(&[
            "simulate",
            "--robot",
            "planar3r",
            "--objective",
            "sin_sq(2,3)",
            "--path",
            &format!("circle:1.5,0,{radius}"),
            "--cycles",
            "1",
            "--law",
            "extended_jacobian",
            "--guess",
            "-0.6,0.66,0.66",
        ])
    };
    let (ok, _, err) = args("1.05");
    assert!(ok, "{err}");
    assert!(err.contains("crossing of the branches q2 − q3 and P"), "{err}");
    // Example 4.3's circle (ρ ≤ 2) stays far from every crossing.
    let (ok, _, err) = args("0.5");
    assert!(ok && !err.contains("crossing"), "{err}");
}
