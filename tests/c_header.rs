//! The C99 headers (issue 18), for every spec in `generated/robots/` (a test below fails when a
//! spec has no row here):
//!
//! - the header `generated/`'s build script wrote into `OUT_DIR` (the spec's `lang = ["rust",
//!   "c"]`) is byte for byte the one emitted here from a fresh derivation: emission is
//!   deterministic across processes and the two paths agree;
//! - it compiles without a warning as C99 (`-std=c99 -Wall -Wextra -Wpedantic -Werror`) and as
//!   C++17 (`-Wall -Wextra -Werror`);
//! - every kernel of it (q̇, det J_e, Hadamard's bound, the guard, J, J_e, g, G, f) agrees with
//!   the compiled Rust kernel in the same precision at 1 000 random configurations: exactly in
//!   double precision (both print one program, and the header's `kinsym_sin_cos` is
//!   `kinsym::angle::sin_cos` operation for operation; compiled without fused multiply-adds),
//!   in single precision within u·cond(J_e) (libm's `sinf` and `cosf` against Rust's);
//! - `PREFIX_solve` returns the status that matches the Rust `Solver`'s answer (and
//!   `PREFIX_INVALID_INPUT` for a NaN in q);
//! - for the double-precision specs, the `float` header's q̇ agrees with the double kernel
//!   within the single-precision bound of `tests/single_precision.rs` (`F32_BOUND`·u·cond(J_e)).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use kinsym::emit::{self, Float, Kernels};
use kinsym::Graph;

use crate::single_precision::{cond, relative_error, F32_BOUND, U32};

/// The derivation of a spec of `generated/robots/`, its kernels, and the spec.
fn kernels(spec_name: &str) -> (kinsym::derivation::Derivation, Kernels, emit::SolverSpec) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots");
    let text = std::fs::read_to_string(dir.join(format!("{spec_name}.toml"))).unwrap();
    let spec = emit::parse_spec(&text).unwrap();
    let mut g = Graph::new();
    let d = emit::derive_spec(&mut g, &spec, &dir).unwrap();
    let k = Kernels::new(&mut g, &d).unwrap();
    (d, k, spec)
}

/// The sizes of a solver's kernels' outputs: n, m, r and the number of values of f.
#[derive(Clone, Copy)]
struct Shape {
    n: usize,
    m: usize,
    forward: usize,
}

/// C that calls every kernel of the header with prefix `p` (type `ty`) on `q`, `x` (doubles)
/// and prints the values, in the order of `Row`.
fn calls(p: &str, ty: &str, s: Shape) -> String {
    let Shape { n, m, forward } = s;
    let r = n - m;
    let f_decl = if forward == 16 {
        format!("{ty} f[4][4];")
    } else if forward == 9 {
        format!("{ty} f[3][3];")
    } else {
        format!("{ty} f[{forward}];")
    };
    let f_print = if forward == 16 || forward == 9 {
        let k = if forward == 16 { 4 } else { 3 };
        format!("for (i = 0; i < {k}; i++) for (j = 0; j < {k}; j++) printf(\"%.17g \", (double)f[i][j]);")
    } else {
        format!("for (i = 0; i < {forward}; i++) printf(\"%.17g \", (double)f[i]);")
    };
    format!(
        r#"    {{
        {ty} qq[{n}], xx[{m}], qd[{n}], det, bound, guard[3], J[{m}][{n}], Je[{n}][{n}], G[{r}];
        {f_decl}
        for (i = 0; i < {n}; i++) qq[i] = ({ty})q[i];
        for (i = 0; i < {m}; i++) xx[i] = ({ty})x[i];
        {p}_qdot(qq, xx, qd, &det);
        for (i = 0; i < {n}; i++) printf("%.17g ", (double)qd[i]);
        printf("%.17g ", (double)det);
        {p}_qdot_with_bound(qq, xx, qd, &det, &bound);
        printf("%.17g ", (double)bound);
        {p}_qdot_guarded(qq, xx, qd, &det, guard);
        for (i = 0; i < 3; i++) printf("%.17g ", (double)guard[i]);
        {p}_jacobian(qq, J);
        for (i = 0; i < {m}; i++) for (j = 0; j < {n}; j++) printf("%.17g ", (double)J[i][j]);
        {p}_extended_jacobian(qq, Je);
        for (i = 0; i < {n}; i++) for (j = 0; j < {n}; j++) printf("%.17g ", (double)Je[i][j]);
        printf("%.17g ", (double){p}_objective(qq));
        {p}_constraint(qq, G);
        for (i = 0; i < {r}; i++) printf("%.17g ", (double)G[i]);
        {p}_forward(qq, f);
        {f_print}
        printf("%d ", {p}_solve(qq, xx, {upper}_DEFAULT_MIN_KINEMATIC, {upper}_DEFAULT_MIN_EXTENDED, qd));
    }}
"#,
        upper = p.to_uppercase()
    )
}

/// Writes the headers (prefix, type, text) and a harness that reads n + m numbers a line and
/// prints every kernel of each header; compiles it as C99 and each header as C++17. Returns the
/// executable.
fn build(name: &str, headers: &[(String, &str, String)], s: Shape) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("kinsym-c-header-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let Shape { n, m, .. } = s;
    let mut main = String::from("#include <stdio.h>\n");
    for (prefix, _, text) in headers {
        std::fs::write(dir.join(format!("{prefix}.h")), text).unwrap();
        let _ = writeln!(main, "#include \"{prefix}.h\"");
    }
    let reads: Vec<String> =
        (0..n).map(|i| format!("&q[{i}]")).chain((0..m).map(|i| format!("&x[{i}]"))).collect();
    let format = vec!["%lf"; n + m].join(" ");
    let _ = write!(
        main,
        "int main(void) {{\n    double q[{n}], x[{m}];\n    int i, j;\n    while (scanf(\"{format}\", {}) == {}) {{\n",
        reads.join(", "),
        n + m
    );
    for (prefix, ty, _) in headers {
        main.push_str(&calls(prefix, ty, s));
    }
    main.push_str("        printf(\"\\n\");\n    }\n    return 0;\n}\n");
    std::fs::write(dir.join("main.c"), main).unwrap();
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    // -O1: the large headers (a 7-joint pose solver has thousands of values per kernel) compile
    // in seconds; the arithmetic is IEEE at every level (no -ffast-math), and no multiply-add
    // is fused (-ffp-contract=off; gcc fuses by default where the target has FMA), so that the
    // double header computes what the Rust kernels do, operation for operation.
    let c = Command::new(&cc)
        .args(["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O1"])
        .args(["-ffp-contract=off", "main.c"])
        .args(["-lm", "-o", "harness"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(c.status.success(), "{cc}: {}", String::from_utf8_lossy(&c.stderr));
    for (prefix, _, _) in headers {
        let cxx = Command::new("c++")
            .args(["-std=c++17", "-Wall", "-Wextra", "-Werror", "-fsyntax-only", "-x", "c++"])
            .arg(format!("{prefix}.h"))
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(cxx.status.success(), "c++ {prefix}.h: {}", String::from_utf8_lossy(&cxx.stderr));
    }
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
    let _ = std::fs::remove_dir_all(exe.parent().unwrap());
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
        .collect()
}

/// 1 000 inputs: q uniform in [−3, 3]ⁿ (every preset's limits are wider or absent), ẋ in
/// [−3, 3]ᵐ, each a single-precision number, so that the double and the float kernels are
/// evaluated at the same point and their difference is the arithmetic's alone.
fn inputs(n: usize, m: usize) -> Vec<Vec<f64>> {
    let mut rng = crate::rng::Rng(0x0c99_2026);
    (0..1000)
        .map(|_| (0..n + m).map(|_| f64::from(rng.range(-3.0, 3.0) as f32)).collect())
        .collect()
}

/// The Rust kernels' values at (q, ẋ), in the order the harness prints them, as f64.
struct Row {
    values: Vec<f64>,
    /// J_e at q (for the condition number).
    je: Vec<Vec<f64>>,
}

macro_rules! rust_row {
    ($module:path, $float:ty, $n:literal, $m:literal, $v:expr) => {{
        use $module as rust;
        let v: &Vec<f64> = $v;
        let q: [$float; $n] = std::array::from_fn(|i| v[i] as $float);
        let x: [$float; $m] = std::array::from_fn(|i| v[$n + i] as $float);
        let mut values: Vec<f64> = Vec::new();
        let (qd, det) = rust::qdot(&q, &x);
        values.extend(qd.iter().map(|&v| f64::from(v)));
        values.push(f64::from(det));
        values.push(f64::from(rust::qdot_with_bound(&q, &x).2));
        let (_, _, guard) = rust::qdot_guarded(&q, &x);
        values.extend([guard.kinematic_num, guard.kinematic_den, guard.inverse_norm_sq]);
        values.extend(rust::jacobian(&q).iter().flatten().map(|&v| f64::from(v)));
        let je = rust::extended_jacobian(&q);
        values.extend(je.iter().flatten().map(|&v| f64::from(v)));
        values.push(f64::from(rust::objective(&q)));
        values.extend(rust::constraint(&q).iter().map(|&v| f64::from(v)));
        values.extend(flat(&rust::forward(&q)));
        // PREFIX_solve's status for what the Rust `Solver` says (the same test, the same
        // default thresholds).
        use kinsym::solve::SolveError;
        values.push(match rust::Solver::default().solve(&q, &x) {
            Ok(_) => 0.0,
            Err(SolveError::Kinematic { .. }) => 2.0,
            Err(SolveError::Algorithmic { .. }) => 3.0,
            Err(SolveError::NonFiniteResult(_)) => 4.0,
            Err(_) => 1.0,
        });
        let je = je.iter().map(|r| r.iter().map(|&v| f64::from(v)).collect()).collect();
        Row { values, je }
    }};
}

/// The values of `forward`'s output, row-major.
fn flat<T: Flatten + ?Sized>(t: &T) -> Vec<f64> {
    t.flatten_values()
}

trait Flatten {
    fn flatten_values(&self) -> Vec<f64>;
}
impl<const K: usize> Flatten for [f64; K] {
    fn flatten_values(&self) -> Vec<f64> {
        self.to_vec()
    }
}
impl<const K: usize> Flatten for [f32; K] {
    fn flatten_values(&self) -> Vec<f64> {
        self.iter().map(|&v| f64::from(v)).collect()
    }
}
impl<const K: usize, const L: usize> Flatten for [[f64; K]; L] {
    fn flatten_values(&self) -> Vec<f64> {
        self.iter().flatten().copied().collect()
    }
}
impl<const K: usize, const L: usize> Flatten for [[f32; K]; L] {
    fn flatten_values(&self) -> Vec<f64> {
        self.iter().flatten().map(|&v| f64::from(v)).collect()
    }
}

/// Checks one spec: the build script's header equals a fresh emission; the header compiles as
/// C99 and C++17; its kernels agree with the Rust ones; and (for a double spec) the float
/// header's q̇ is within the single-precision bound.
fn check(name: &str, built: &str, rows: impl Fn(&Vec<f64>) -> Row, s: Shape) {
    let (d, k, spec) = kernels(name);
    let fresh = emit::c::header(&d, &k, name, spec.float);
    assert!(built == fresh, "{name}: the build script's header differs from a fresh emission");
    let (ty, single) = match spec.float {
        Float::F64 => ("double", true),
        Float::F32 => ("float", false),
    };
    let mut headers = vec![(name.to_owned(), ty, fresh)];
    let single_prefix = format!("{name}_single");
    if single {
        headers.push((
            single_prefix.clone(),
            "float",
            emit::c::header(&d, &k, &single_prefix, Float::F32),
        ));
    }
    let exe = build(name, &headers, s);
    let mut cases = inputs(s.n, s.m);
    // A NaN in q: PREFIX_solve returns PREFIX_INVALID_INPUT (1), as the Solver errs.
    cases.push((0..s.n + s.m).map(|i| if i == 0 { f64::NAN } else { 0.5 }).collect());
    let out = run(&exe, &cases);
    assert_eq!(out.len(), cases.len(), "{name}: the harness printed too few lines");
    let per_header = out[0].len() / headers.len();
    let mut worst_single = 0.0f64;
    for (v, printed) in cases.iter().zip(&out) {
        if v[0].is_nan() {
            for h in 0..headers.len() {
                assert_eq!(printed[(h + 1) * per_header - 1], 1.0, "{name}: status at NaN");
            }
            continue;
        }
        let row = rows(v);
        assert_eq!(row.values.len(), per_header, "{name}: values per header");
        let kappa = cond(&row.je);
        // Where J_e is nearly singular, q̇ and the guard's ‖Ĵ_e⁻¹‖² are not worth comparing.
        let regular = kappa < 1e8;
        let c = &printed[..per_header];
        for (i, (a, b)) in c.iter().zip(&row.values).enumerate() {
            // q̇ and ‖Ĵ_e⁻¹‖_F² (the guard's third value) are as sensitive as J_e is ill
            // conditioned.
            let conditioned = i < s.n || i == s.n + 4;
            // In double precision the same program with the same sine and cosine (the header's
            // kinsym_sin_cos is kinsym::angle::sin_cos operation for operation), printed to 17
            // digits: the same value, however ill-conditioned J_e is.
            if spec.float == Float::F64 {
                assert!(
                    a == b || (a.is_nan() && b.is_nan()),
                    "{name}: value {i} at {v:?}: C {a:e} vs Rust {b:e} differ in double precision"
                );
                continue;
            }
            if conditioned && !regular {
                continue;
            }
            let scale = if i < s.n {
                row.values[..s.n].iter().fold(1.0f64, |m, v| m.max(v.abs()))
            } else {
                b.abs().max(1.0)
            };
            // In single precision only sinf and cosf (two libms) may differ, by an ulp, which the
            // conditioned values amplify by up to cond(J_e).
            let amplification = if conditioned { kappa.max(1.0) } else { 1.0 };
            let tolerance = F32_BOUND * U32 * amplification;
            assert!(
                (a - b).abs() <= tolerance * scale,
                "{name}: value {i} at {v:?}: C {a} vs Rust {b} (cond J_e = {kappa:.3e})"
            );
        }
        if single && regular {
            let qd32 = &printed[per_header..per_header + s.n];
            let e = relative_error(qd32, &row.values[..s.n]);
            worst_single = worst_single.max(e / (U32 * kappa));
            assert!(
                e <= F32_BOUND * U32 * kappa,
                "{name}: float q̇ at {v:?}: relative error {e:.3e}, cond(J_e) = {kappa:.3e}"
            );
        }
    }
    if single {
        println!("{name}: C float q̇, max relative error / (u·cond J_e) = {worst_single:.2}");
    }
}

macro_rules! presets {
    ($($test:ident: $spec:ident, $float:ty, $n:literal, $m:literal, $forward:literal;)*) => {
        $(
            #[test]
            fn $test() {
                check(
                    stringify!($spec),
                    generated::$spec::C_HEADER,
                    |v| rust_row!(generated::$spec, $float, $n, $m, v),
                    Shape { n: $n, m: $m, forward: $forward },
                );
            }
        )*

        /// Every spec of `generated/robots/` has a row in `presets!`.
        #[test]
        fn every_preset_spec_is_checked() {
            let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots");
            let mut specs: Vec<String> = std::fs::read_dir(dir)
                .unwrap()
                .filter_map(|e| {
                    let p = e.unwrap().path();
                    (p.extension()? == "toml").then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
                })
                .collect();
            specs.sort();
            let mut checked = vec![$(stringify!($spec).to_owned()),*];
            checked.sort();
            assert_eq!(specs, checked);
        }
    };
}

presets! {
    planar3r_sin_sq_header: planar3r_sin_sq, f64, 3, 2, 2;
    planar3r_manipulability_header: planar3r_manipulability, f64, 3, 2, 2;
    planar4r_sin_sq_header: planar4r_sin_sq, f64, 4, 2, 2;
    planar5r_sin_sq_header: planar5r_sin_sq, f64, 5, 2, 2;
    planar6r_sin_sq_header: planar6r_sin_sq, f64, 6, 2, 2;
    planar7r_sin_sq_header: planar7r_sin_sq, f64, 7, 2, 2;
    planar8r_sin_sq_header: planar8r_sin_sq, f64, 8, 2, 2;
    wrist4_manipulability_header: wrist4_manipulability, f64, 4, 3, 9;
    iiwa7_joint_centering_header: iiwa7_joint_centering, f64, 7, 6, 16;
    iiwa14_joint_centering_header: iiwa14_joint_centering, f64, 7, 6, 16;
    iiwa14_manipulability2_header: iiwa14_manipulability2, f64, 7, 6, 16;
    panda_joint_centering_header: panda_joint_centering, f64, 7, 6, 16;
    panda_manipulability2_header: panda_manipulability2, f64, 7, 6, 16;
    planar3r_sin_sq_f32_header: planar3r_sin_sq_f32, f32, 3, 2, 2;
    iiwa7_joint_centering_f32_header: iiwa7_joint_centering_f32, f32, 7, 6, 16;
}
