//! A straight-line [`Program`] as C99 (issue 18, in progress): one `const double` per
//! instruction, no branches, `sin` and `cos` of the same angle on adjacent lines (so that gcc
//! and clang at -O2 fuse them into one `sincos` call), constants as the shortest decimal that
//! reads back to the same `double`.
//!
//! [`header`] writes the kernels of a solver as one self-contained header: include guard,
//! `#include <math.h>` only, `static inline` functions over caller-owned arrays.

use std::fmt::Write as _;

use crate::expr::Func;
use crate::lower::{Instr, Operand, Program};

use super::Kernels;

/// A `double` literal: shortest round-trip decimal, always with a `.` or an exponent so that C
/// reads it as a double; negative values parenthesised; `NAN`/`INFINITY` from `<math.h>`.
pub(crate) fn literal(value: f64) -> String {
    if value.is_nan() {
        return "NAN".into();
    }
    if value.is_infinite() {
        return if value > 0.0 { "INFINITY".into() } else { "(-INFINITY)".into() };
    }
    let mut text = format!("{:?}", value.abs());
    if !text.contains(['.', 'e', 'E']) {
        text.push_str(".0");
    }
    if value.is_sign_negative() {
        format!("(-{text})")
    } else {
        text
    }
}

/// The statements of a program's body and the C expression of each output. `inputs` names the
/// input arrays (`q`, `xdot`); every instruction defines `const double` named after the
/// program's name for the slot, or `tK`.
pub(crate) fn body(p: &Program, inputs: &[&str]) -> (String, Vec<String>) {
    let mut names: Vec<String> = Vec::with_capacity(p.instrs.len());
    let mut used = std::collections::HashSet::new();
    let mut temp = 0;
    let mut fresh = |wanted: Option<&String>| -> String {
        if let Some(w) = wanted {
            if used.insert(w.clone()) {
                return w.clone();
            }
        }
        loop {
            temp += 1;
            let candidate = format!("t{temp}");
            if used.insert(candidate.clone()) {
                return candidate;
            }
        }
    };
    let mut out = String::new();
    let operand = |o: &Operand, names: &[String]| match o {
        Operand::Slot(s) => names[*s as usize].clone(),
        Operand::Const(c) => literal(*c),
    };
    // Only the values something reads are written (an unused `const` is a warning in C): one
    // reverse pass, since an instruction reads only earlier slots; a `sin` is live with its
    // `cos`'s angle when only the cosine is read.
    let mut live = vec![false; p.instrs.len()];
    for o in &p.outputs {
        if let Operand::Slot(s) = o {
            live[*s as usize] = true;
        }
    }
    for i in (0..p.instrs.len()).rev() {
        let is_live =
            live[i] || (matches!(p.instrs[i], Instr::SinCos(_)) && live.get(i + 1) == Some(&true));
        if !is_live {
            continue;
        }
        match &p.instrs[i] {
            Instr::SinCos(a) | Instr::Neg(a) | Instr::Func(_, a) => {
                if let Operand::Slot(s) = a {
                    live[*s as usize] = true;
                }
            }
            Instr::Add(a, b) | Instr::Sub(a, b) | Instr::Mul(a, b) | Instr::Div(a, b) => {
                for o in [a, b] {
                    if let Operand::Slot(s) = o {
                        live[*s as usize] = true;
                    }
                }
            }
            Instr::Input { .. } | Instr::Cos => {}
        }
    }
    let mut pending_angle: Option<String> = None;
    for (i, instr) in p.instrs.iter().enumerate() {
        if !live[i] {
            if let Instr::SinCos(a) = instr {
                pending_angle = Some(operand(a, &names));
            }
            names.push(String::new());
            continue;
        }
        let name = fresh(p.names.get(i).and_then(Option::as_ref));
        let value = match instr {
            Instr::Input { array, index } => format!("{}[{index}]", inputs[*array]),
            Instr::SinCos(a) => {
                let a = operand(a, &names);
                pending_angle = Some(a.clone());
                format!("sin({a})")
            }
            Instr::Cos => format!("cos({})", pending_angle.take().unwrap_or_default()),
            Instr::Add(a, b) => format!("{} + {}", operand(a, &names), operand(b, &names)),
            Instr::Sub(a, b) => format!("{} - {}", operand(a, &names), operand(b, &names)),
            Instr::Mul(a, b) => format!("{} * {}", operand(a, &names), operand(b, &names)),
            Instr::Div(a, b) => format!("{} / {}", operand(a, &names), operand(b, &names)),
            Instr::Neg(a) => format!("-{}", operand(a, &names)),
            Instr::Func(f, a) => {
                let a = operand(a, &names);
                match f {
                    Func::Sin => format!("sin({a})"),
                    Func::Cos => format!("cos({a})"),
                    Func::Sqrt => format!("sqrt({a})"),
                    Func::Exp => format!("exp({a})"),
                    Func::Ln => format!("log({a})"),
                    Func::Abs => format!("fabs({a})"),
                    // sign(0) = 0; comparisons are ints in C: branch-free.
                    Func::Sign => format!("(double)(({a} > 0.0) - ({a} < 0.0))"),
                }
            }
        };
        let _ = writeln!(out, "    const double {name} = {value};");
        names.push(name);
    }
    let outputs = p.outputs.iter().map(|o| operand(o, &names)).collect();
    (out, outputs)
}

/// How a kernel writes output i (its C expression given) into its out-parameter.
type Assign<'a> = dyn Fn(usize, &str) -> String + 'a;

/// A kernel over q writing its outputs, in order, through `assign(i, value)` lines.
fn kernel(doc: &str, signature: &str, p: &Program, inputs: &[&str], assign: &Assign) -> String {
    let (statements, outputs) = body(p, inputs);
    let mut s = String::new();
    s.push_str("/*\n");
    for line in doc.lines() {
        let _ = writeln!(s, " * {line}");
    }
    s.push_str(" */\n");
    let _ = writeln!(s, "static inline {signature} {{");
    s.push_str(&statements);
    for (i, o) in outputs.iter().enumerate() {
        s.push_str(&assign(i, o));
    }
    s.push_str("}\n\n");
    s
}

/// The solver's kernels as one self-contained C99 header (also valid C++): `PREFIX_qdot`,
/// `PREFIX_qdot_with_bound`, `PREFIX_qdot_guarded`, `PREFIX_jacobian` (row-major `J[m][n]`),
/// `PREFIX_extended_jacobian` (`Je[n][n]`), `PREFIX_objective`, `PREFIX_constraint`,
/// `PREFIX_forward`, and `PREFIX_DOF`, `PREFIX_TASK_DIM`. `summary` opens the header comment.
pub fn header(k: &Kernels, prefix: &str, summary: &str, forward_shape: &[usize]) -> String {
    let (n, m) = (k.dof, k.task_dim);
    let r = n - m;
    let upper = prefix.to_uppercase();
    let guard = format!("{upper}_H");
    let mut s = String::new();
    let _ = writeln!(s, "/* @generated by kinsym {}. Do not edit.", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(s, " * {summary}");
    s.push_str(
        " * C99 (and C++): static inline functions over caller-owned arrays, no allocation,\n",
    );
    s.push_str(" * no global state, no branch in the kernels. */\n");
    let _ = writeln!(s, "#ifndef {guard}\n#define {guard}\n\n#include <math.h>\n");
    let _ = writeln!(s, "/* The number of joints n. */\n#define {upper}_DOF {n}");
    let _ = writeln!(s, "/* The task dimension m. */\n#define {upper}_TASK_DIM {m}\n");
    let qdot_sig = |extra: &str| {
        format!(
            "void {prefix}_{extra}(const double q[{n}], const double xdot[{m}], double qdot[{n}], double *det_je"
        )
    };
    let qd = |i: usize, o: &str| {
        if i < n {
            format!("    qdot[{i}] = {o};\n")
        } else if i == n {
            format!("    *det_je = {o};\n")
        } else {
            String::new()
        }
    };
    s.push_str(&kernel(
        "Joint velocity of the extended Jacobian (4.3), qdot = Je^-1 [xdot; 0], and det Je.\n\
         Branch-free: at a singularity det Je = 0 and qdot is not finite; check the\n\
         determinant, or use PREFIX_qdot_guarded. xdot is in the task coordinates of\n\
         PREFIX_jacobian.",
        &format!("{})", qdot_sig("qdot")),
        &k.qdot_core(),
        &["q", "xdot"],
        &qd,
    ));
    s.push_str(&kernel(
        "PREFIX_qdot plus Hadamard's bound prod ||row of Je|| >= |det Je|.",
        &format!("{}, double *bound)", qdot_sig("qdot_with_bound")),
        &k.qdot,
        &["q", "xdot"],
        &|i, o| if i == n + 1 { format!("    *bound = {o};\n") } else { qd(i, o) },
    ));
    s.push_str(&kernel(
        "PREFIX_qdot with the singularity guard of kinsym::solve::singularity: guard[0] =\n\
         m det JJ^T, guard[1] = tr JJ^T tr adj JJ^T (mu_K^2 = guard[0] / guard[1]), guard[2] =\n\
         ||Je^-1||_F^2 with unit rows (mu_E = 1 / sqrt(guard[2])). Kinematic singularity when\n\
         guard[0] < tK^2 guard[1], algorithmic when guard[2] tE^2 > 1 (defaults tK = tE = 1e-8).",
        &format!("{}, double guard[3])", qdot_sig("qdot_guarded")),
        &k.guarded,
        &["q", "xdot"],
        &|i, o| if i > n { format!("    guard[{}] = {o};\n", i - n - 1) } else { qd(i, o) },
    ));
    s.push_str(&kernel(
        "The task Jacobian J, row-major: J[i][j] = d(task coordinate i)/d(q[j]).",
        &format!("void {prefix}_jacobian(const double q[{n}], double J[{m}][{n}])"),
        &k.jacobian,
        &["q"],
        &|i, o| format!("    J[{}][{}] = {o};\n", i / n, i % n),
    ));
    s.push_str(&kernel(
        "The extended Jacobian Je = [J; dG/dq] (4.3), row-major.",
        &format!("void {prefix}_extended_jacobian(const double q[{n}], double Je[{n}][{n}])"),
        &k.extended_jacobian,
        &["q"],
        &|i, o| format!("    Je[{}][{}] = {o};\n", i / n, i % n),
    ));
    s.push_str(&kernel(
        "The objective g(q).",
        &format!("double {prefix}_objective(const double q[{n}])"),
        &k.objective,
        &["q"],
        &|_, o| format!("    return {o};\n"),
    ));
    s.push_str(&kernel(
        "The constraint G(q) (Prop. 4.1; r values), zero along the solver's trajectories.",
        &format!("void {prefix}_constraint(const double q[{n}], double G[{r}])"),
        &k.constraint,
        &["q"],
        &|i, o| format!("    G[{i}] = {o};\n"),
    ));
    let (forward_param, forward_assign): (String, Box<Assign<'static>>) = match forward_shape {
        [rows, cols] => {
            let cols = *cols;
            (
                format!("double f[{rows}][{cols}]"),
                Box::new(move |i, o| format!("    f[{}][{}] = {o};\n", i / cols, i % cols)),
            )
        }
        [len] => (format!("double f[{len}]"), Box::new(|i, o| format!("    f[{i}] = {o};\n"))),
        _ => ("double f[1]".into(), Box::new(|i, o| format!("    f[{i}] = {o};\n"))),
    };
    s.push_str(&kernel(
        "f(q), the tip's task value (a pose: the homogeneous transform, row-major).",
        &format!("void {prefix}_forward(const double q[{n}], {forward_param})"),
        &k.forward,
        &["q"],
        &*forward_assign,
    ));
    let _ = writeln!(s, "#endif /* {guard} */");
    s.replace("PREFIX_", &format!("{prefix}_"))
}

/// The C header for a derivation (`kinsym emit --lang c`).
pub fn emit_c(
    graph: &mut crate::expr::Graph,
    d: &crate::derivation::Derivation,
    prefix: &str,
) -> Result<String, super::EmitError> {
    let valid = !prefix.is_empty()
        && prefix.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !prefix.starts_with(|c: char| c.is_ascii_digit());
    if !valid {
        return Err(super::EmitError::Name(prefix.to_owned()));
    }
    let k = Kernels::new(graph, d)?;
    let (_, shape, _, _) = super::task_value(d.model.task);
    let summary = format!(
        "Extended-Jacobian solver {prefix}: {} joints, task {} (m = {}), objective {}.",
        k.dof,
        d.model.task.name(),
        k.task_dim,
        crate::kinematics::error::Line(d.objective.source())
    );
    Ok(header(&k, prefix, &summary, &shape))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::ProblemSpec;
    use crate::Graph;

    #[test]
    fn literals_read_back_and_bind() {
        assert_eq!(literal(2.0), "2.0");
        assert_eq!(literal(-0.5), "(-0.5)");
        assert_eq!(literal(1e-10), "1e-10");
        assert_eq!(literal(f64::INFINITY), "INFINITY");
        let x = 0.1 + 0.2;
        assert_eq!(literal(x).parse::<f64>().unwrap(), x);
    }

    /// The header compiles warning-free as C99 and as C++17, and its kernels agree with the
    /// programs they print (run by `Program::run`, the arithmetic of the Rust kernels) to 1e-13.
    #[test]
    fn the_planar3r_header_compiles_and_agrees_with_the_programs() {
        let spec = ProblemSpec {
            robot: "planar3r".into(),
            objective: "sin_sq(2,3)".into(),
            ..Default::default()
        };
        let mut graph = Graph::new();
        let loaded = spec.derive(&mut graph).unwrap();
        let k = Kernels::new(&mut graph, &loaded.derivation).unwrap();
        let dir = std::env::temp_dir().join(format!("kinsym-c-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("p3.h"), emit_c(&mut graph, &loaded.derivation, "p3").unwrap())
            .unwrap();
        let main = r#"#include <stdio.h>
#include "p3.h"
int main(void) {
    double q[3], x[2], qd[3], det, j[2][3];
    while (scanf("%lf %lf %lf %lf %lf", &q[0], &q[1], &q[2], &x[0], &x[1]) == 5) {
        p3_qdot(q, x, qd, &det);
        p3_jacobian(q, j);
        printf("%.17g %.17g %.17g %.17g %.17g %.17g\n", qd[0], qd[1], qd[2], det, j[0][0], j[1][2]);
    }
    return 0;
}
"#;
        std::fs::write(dir.join("main.c"), main).unwrap();
        let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
        let built = std::process::Command::new(&cc)
            .args([
                "-std=c99",
                "-Wall",
                "-Wextra",
                "-Wpedantic",
                "-Werror",
                "-O2",
                "main.c",
                "-lm",
                "-o",
                "p3",
            ])
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(built.status.success(), "{}", String::from_utf8_lossy(&built.stderr));
        let cxx = std::process::Command::new("c++")
            .args([
                "-std=c++17",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-x",
                "c++",
                "-fsyntax-only",
                "p3.h",
            ])
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(cxx.status.success(), "{}", String::from_utf8_lossy(&cxx.stderr));
        let mut input = String::new();
        let mut cases = Vec::new();
        let mut state = 12345u64;
        for _ in 0..1000 {
            let v: Vec<f64> = (0..5)
                .map(|_| {
                    state =
                        state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    ((state >> 11) as f64 / (1u64 << 53) as f64) * 6.0 - 3.0
                })
                .collect();
            let _ = writeln!(input, "{:?} {:?} {:?} {:?} {:?}", v[0], v[1], v[2], v[3], v[4]);
            cases.push(v);
        }
        use std::io::Write as _;
        let mut child = std::process::Command::new(dir.join("p3"))
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut stdin = child.stdin.take().unwrap();
        let writer = std::thread::spawn(move || stdin.write_all(input.as_bytes()));
        let output = child.wait_with_output().unwrap();
        writer.join().unwrap().unwrap();
        let text = String::from_utf8(output.stdout).unwrap();
        let core = k.qdot_core();
        for (line, v) in text.lines().zip(&cases) {
            let got: Vec<f64> = line.split(' ').map(|t| t.parse().unwrap()).collect();
            let mut want = core.run(&[&v[..3], &v[3..]]);
            let j = k.jacobian.run(&[&v[..3]]);
            want.extend([j[0], j[5]]);
            for (a, b) in got.iter().zip(&want) {
                assert!((a - b).abs() <= 1e-13 * b.abs().max(1.0), "{line} vs {want:?}");
            }
        }
        assert_eq!(text.lines().count(), 1000);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
