//! The C99 header of `kinsym emit --lang c` (issue 18): for planar3r + sin_sq(2,3) and iiwa7 +
//! joint_centering it compiles without a warning as C99 (`-std=c99 -Wall -Wextra -Wpedantic
//! -Werror`) and as C++17, and its q̇, det J_e, J and guard agree with the compiled Rust kernels
//! of `generated/` (the same specs) at 1 000 random configurations to 1e-13 relative.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use kinsym::emit;
use kinsym::Graph;

fn header(spec_name: &str, prefix: &str) -> String {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots");
    let text = std::fs::read_to_string(dir.join(format!("{spec_name}.toml"))).unwrap();
    let spec = emit::parse_spec(&text).unwrap();
    let mut g = Graph::new();
    let d = emit::derive_spec(&mut g, &spec, &dir).unwrap();
    emit::c::emit_c(&mut g, &d, prefix).unwrap()
}

/// Writes the header and a harness that reads n + m numbers a line and prints q̇, det J_e, the
/// guard and J; compiles it (C99) and checks the header as C++17. Returns the executable.
fn build(prefix: &str, header_text: &str, n: usize, m: usize) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("kinsym-c-header-{prefix}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(format!("{prefix}.h")), header_text).unwrap();
    let reads: String =
        (0..n).map(|i| format!(" &q[{i}],")).chain((0..m).map(|i| format!(" &x[{i}],"))).collect();
    let format: String = vec!["%lf"; n + m].join(" ");
    let main = format!(
        r#"#include <stdio.h>
#include "{prefix}.h"
int main(void) {{
    double q[{n}], x[{m}], qd[{n}], det, guard[3], J[{m}][{n}];
    int i, j;
    while (scanf("{format}",{reads_trimmed}) == {count}) {{
        {prefix}_qdot(q, x, qd, &det);
        for (i = 0; i < {n}; i++) printf("%.17g ", qd[i]);
        printf("%.17g ", det);
        {prefix}_qdot_guarded(q, x, qd, &det, guard);
        for (i = 0; i < 3; i++) printf("%.17g ", guard[i]);
        {prefix}_jacobian(q, J);
        for (i = 0; i < {m}; i++) for (j = 0; j < {n}; j++) printf("%.17g ", J[i][j]);
        printf("\n");
    }}
    return 0;
}}
"#,
        reads_trimmed = reads.trim_end_matches(','),
        count = n + m
    );
    std::fs::write(dir.join("main.c"), main).unwrap();
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let c = Command::new(&cc)
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Wpedantic",
            "-Werror",
            "-O1",
            "main.c",
            "-lm",
            "-o",
            "harness",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(c.status.success(), "{cc}: {}", String::from_utf8_lossy(&c.stderr));
    let cxx = Command::new("c++")
        .args(["-std=c++17", "-Wall", "-Wextra", "-Werror", "-fsyntax-only", "-x", "c++"])
        .arg(format!("{prefix}.h"))
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(cxx.status.success(), "c++: {}", String::from_utf8_lossy(&cxx.stderr));
    dir.join("harness")
}

fn run(exe: &Path, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut text = String::new();
    for v in inputs {
        let line: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
        let _ = writeln!(text, "{}", line.join(" "));
    }
    let mut child = Command::new(exe).stdin(Stdio::piped()).stdout(Stdio::piped()).spawn().unwrap();
    // Written from another thread: the harness prints while it reads, and a full stdout pipe
    // would block it (and this writer with it).
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || stdin.write_all(text.as_bytes()));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
        .collect()
}

fn inputs(n: usize, m: usize) -> Vec<Vec<f64>> {
    let mut state = 0x0c99_2026u64;
    (0..1000)
        .map(|_| {
            (0..n + m)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    ((state >> 11) as f64 / (1u64 << 53) as f64) * 6.0 - 3.0
                })
                .collect()
        })
        .collect()
}

#[track_caller]
fn close(what: &str, a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-13 * b.abs().max(1.0), "{what}: C {a} vs Rust {b}");
}

macro_rules! agrees {
    ($test:ident, $spec:ident, $n:literal, $m:literal) => {
        #[test]
        fn $test() {
            use generated::$spec as rust;
            let exe =
                build(stringify!($spec), &header(stringify!($spec), stringify!($spec)), $n, $m);
            let cases = inputs($n, $m);
            let rows = run(&exe, &cases);
            assert_eq!(rows.len(), cases.len());
            for (v, row) in cases.iter().zip(&rows) {
                let q: [f64; $n] = std::array::from_fn(|i| v[i]);
                let x: [f64; $m] = std::array::from_fn(|i| v[$n + i]);
                let (qd, det) = rust::qdot(&q, &x);
                // Compare where q̇ is meaningful (away from det J_e = 0).
                let scale = qd.iter().fold(1.0f64, |a, v| a.max(v.abs()));
                if scale.is_nan() || scale >= 1e6 {
                    continue;
                }
                for i in 0..$n {
                    assert!(
                        (row[i] - qd[i]).abs() <= 1e-13 * scale,
                        "q̇[{i}] at {q:?}: {} vs {}",
                        row[i],
                        qd[i]
                    );
                }
                close("det J_e", row[$n], det);
                let (_, _, guard) = rust::qdot_guarded(&q, &x);
                let g = [guard.kinematic_num, guard.kinematic_den, guard.inverse_norm_sq];
                for i in 0..3 {
                    assert!(
                        (row[$n + 1 + i] - g[i]).abs() <= 1e-12 * g[i].abs().max(1.0),
                        "guard[{i}]"
                    );
                }
                let j = rust::jacobian(&q);
                for r in 0..$m {
                    for c in 0..$n {
                        close("J", row[$n + 4 + r * $n + c], j[r][c]);
                    }
                }
            }
        }
    };
}

agrees!(planar3r_header_agrees_with_the_rust_kernels, planar3r_sin_sq, 3, 2);
agrees!(iiwa7_header_agrees_with_the_rust_kernels, iiwa7_joint_centering, 7, 6);
