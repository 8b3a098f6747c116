//! A straight-line [`Program`] as C99: one `const double` per instruction, no branches; in
//! double precision every sine and cosine from the header's `kinsym_sin_cos`, operation for
//! operation the Rust kernels' [`crate::angle::sin_cos`], in single precision `sinf` and `cosf`
//! of the same angle on adjacent lines (so that gcc and clang at -O2 fuse them into one
//! `sincosf` call); constants as the shortest decimal that reads back to the same value.
//!
//! [`header`] writes the kernels of a solver as one self-contained header: include guard,
//! `#include <math.h>` (and `<stdint.h>`, `<string.h>` for `kinsym_sin_cos`'s bits) only,
//! `static inline` functions over caller-owned arrays.

use std::fmt::Write as _;

use crate::expr::Func;
use crate::lower::{Instr, Operand, Program};

use crate::derivation::Derivation;
use crate::expr::Graph;
use crate::kinematics::error::Line;

use super::docs::Docs;
use super::target::{Float, Lang};
use super::{rust, EmitError, Kernels};

/// A literal of C type `fl` (the value rounded to it): the shortest decimal that reads back to
/// the same value, always with a `.` or an exponent so that C reads a floating constant, an `f`
/// suffix in single precision; negative values parenthesised; `NAN`/`INFINITY` from
/// `<math.h>`.
pub(crate) fn literal(value: f64, fl: Float) -> String {
    if value.is_nan() {
        return "NAN".into();
    }
    if value.is_infinite() {
        return if value > 0.0 { "INFINITY".into() } else { "(-INFINITY)".into() };
    }
    let value = fl.round(value);
    let mut text = match fl {
        Float::F64 => format!("{:?}", value.abs()),
        // Exact: rounded above; `{:?}` of an f32 is its own shortest round-trip decimal.
        #[allow(clippy::cast_possible_truncation)]
        Float::F32 => format!("{:?}", value.abs() as f32),
    };
    if !text.contains(['.', 'e', 'E']) {
        text.push_str(".0");
    }
    if fl == Float::F32 {
        text.push('f');
    }
    if value.is_sign_negative() {
        format!("(-{text})")
    } else {
        text
    }
}

/// The `<math.h>` function `name` for `fl` (`sin`, `sinf`).
fn math(name: &str, fl: Float) -> String {
    match fl {
        Float::F64 => name.to_owned(),
        Float::F32 => format!("{name}f"),
    }
}

/// The statements of a program's body and the C expression of each output, in type `fl`.
/// `inputs` names the input arrays (`q`, `xdot`); every instruction something reads defines a
/// `const` value named after the program's name for the slot, or `tK` ([`rust::Names`], as
/// the Rust printer names them).
pub(crate) fn body(p: &Program, inputs: &[&str], fl: Float) -> (String, Vec<String>) {
    let mut names: Vec<String> = Vec::with_capacity(p.instrs.len());
    let mut taken = rust::Names::new(inputs.iter().map(|s| (*s).to_owned()));
    let mut out = String::new();
    let operand = |o: &Operand, names: &[String]| match o {
        Operand::Slot(s) => names[*s as usize].clone(),
        Operand::Const(c) => literal(*c, fl),
    };
    let ty = fl.c_type();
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
    // In double precision a sine and cosine come from the header's `kinsym_sin_cos`, as the
    // Rust kernels' from `kinsym::angle`: `pending` is its result's name, read by the `Cos`.
    let own = fl == Float::F64;
    let mut pending_angle: Option<String> = None;
    for (i, instr) in p.instrs.iter().enumerate() {
        match instr {
            // The pair, where its sine or cosine is read; `Cos` and `SinCos` below read it.
            Instr::SinCos(a) if own && (live[i] || live.get(i + 1) == Some(&true)) => {
                let a = operand(a, &names);
                // Program names and tK have no underscore: `q1_sc` is free.
                let pair = if a.chars().all(|c| c.is_ascii_alphanumeric()) {
                    format!("{a}_sc")
                } else {
                    taken.fresh(None)
                };
                let _ =
                    writeln!(out, "    const kinsym_sin_cos_pair {pair} = kinsym_sin_cos({a});");
                pending_angle = Some(pair);
            }
            // The angle of a sine nobody reads, for its `cos`.
            Instr::SinCos(a) if !own && !live[i] => pending_angle = Some(operand(a, &names)),
            _ => {}
        }
        if !live[i] {
            names.push(String::new());
            continue;
        }
        let name = taken.fresh(p.names.get(i).and_then(Option::as_ref));
        let value = match instr {
            Instr::Input { array, index } => format!("{}[{index}]", inputs[*array]),
            Instr::SinCos(_) if own => {
                format!("{}.s", pending_angle.clone().unwrap_or_default())
            }
            Instr::Cos if own => format!("{}.c", pending_angle.take().unwrap_or_default()),
            Instr::SinCos(a) => {
                let a = operand(a, &names);
                pending_angle = Some(a.clone());
                format!("{}({a})", math("sin", fl))
            }
            Instr::Cos => {
                format!("{}({})", math("cos", fl), pending_angle.take().unwrap_or_default())
            }
            Instr::Add(a, b) => format!("{} + {}", operand(a, &names), operand(b, &names)),
            Instr::Sub(a, b) => format!("{} - {}", operand(a, &names), operand(b, &names)),
            Instr::Mul(a, b) => format!("{} * {}", operand(a, &names), operand(b, &names)),
            Instr::Div(a, b) => format!("{} / {}", operand(a, &names), operand(b, &names)),
            Instr::Neg(a) => format!("-{}", operand(a, &names)),
            Instr::Func(f, a) => {
                let a = operand(a, &names);
                let zero = literal(0.0, fl);
                match f {
                    Func::Sin => format!("{}({a})", math("sin", fl)),
                    Func::Cos => format!("{}({a})", math("cos", fl)),
                    Func::Sqrt => format!("{}({a})", math("sqrt", fl)),
                    Func::Exp => format!("{}({a})", math("exp", fl)),
                    Func::Ln => format!("{}({a})", math("log", fl)),
                    Func::Abs => format!("{}({a})", math("fabs", fl)),
                    // sign(0) = 0; comparisons are ints in C: branch-free.
                    Func::Sign => format!("({ty})(({a} > {zero}) - ({a} < {zero}))"),
                }
            }
        };
        let _ = writeln!(out, "    const {ty} {name} = {value};");
        names.push(name);
    }
    let outputs = p.outputs.iter().map(|o| operand(o, &names)).collect();
    (out, outputs)
}

/// The C of `kinsym_sin_cos`, operation for operation [`crate::angle::sin_cos`] (with its
/// constants as the shortest decimals that read back to them), so that the double-precision
/// header agrees with the Rust kernels bit for bit where the C compiler does not fuse
/// multiply-adds. Guarded, so that several headers can be included in one file.
fn sin_cos_function() -> String {
    use crate::angle::{COS_SERIES, P1, P2, P3, SHIFT, SIN_COS_LIMIT, SIN_SERIES};
    let l = |v: f64| literal(v, Float::F64);
    // s0 + z * (s1 + z * (… + z * sN)), as Rust's nesting writes it.
    let horner = |c: &[f64]| {
        let mut text = l(c[c.len() - 1]);
        for &v in c[..c.len() - 1].iter().rev() {
            text = format!("{} + z * ({text})", l(v));
        }
        text
    };
    format!(
        "#ifndef KINSYM_SIN_COS\n\
         #define KINSYM_SIN_COS\n\
         /* sin x and cos x (.s, .c), within an ulp of the exact values: operation for operation\n \
         * kinsym::angle::sin_cos, which the Rust kernels call, so that the two agree bit for bit\n \
         * when no multiply-add is fused (gcc's default with -std=c99; pass -ffp-contract=off to\n \
         * clang and g++). x = k pi/2 + r, |r| <= pi/4, with pi/2 in three parts (Cody and\n \
         * Waite); the Taylor series of sin and cos at r; k mod 4 picks the quadrant by selecting\n \
         * and flipping bits. Beyond |x| < {limit} rad (and for NaN and infinities) libm's sin\n \
         * and cos: the one test. */\n\
         typedef struct {{ double s; double c; }} kinsym_sin_cos_pair;\n\
         static inline kinsym_sin_cos_pair kinsym_sin_cos(double x) {{\n\
         \x20   kinsym_sin_cos_pair r;\n\
         \x20   if (!(fabs(x) < {limit})) {{\n\
         \x20       r.s = sin(x);\n\
         \x20       r.c = cos(x);\n\
         \x20       return r;\n\
         \x20   }}\n\
         \x20   const double shifted = x * {two_over_pi} + {shift};\n\
         \x20   const double k = shifted - {shift};\n\
         \x20   const double a = x - k * {p1};\n\
         \x20   const double b = k * {p2};\n\
         \x20   const double hi = a - b;\n\
         \x20   const double lo = ((a - hi) - b) - k * {p3};\n\
         \x20   const double z = hi * hi;\n\
         \x20   const double ps = {ps};\n\
         \x20   const double pc = {pc};\n\
         \x20   const double sn = hi + (hi * z * ps + lo * (1.0 - 0.5 * z));\n\
         \x20   const double h = 0.5 * z;\n\
         \x20   const double w = 1.0 - h;\n\
         \x20   const double cs = w + (((1.0 - w) - h) + (z * z * pc - lo * hi));\n\
         \x20   uint64_t bits, sb, cb;\n\
         \x20   memcpy(&bits, &shifted, sizeof bits);\n\
         \x20   memcpy(&sb, &sn, sizeof sb);\n\
         \x20   memcpy(&cb, &cs, sizeof cb);\n\
         \x20   const uint64_t swap = (uint64_t)0 - (bits & 1u);\n\
         \x20   const uint64_t sr = ((sb & ~swap) | (cb & swap)) ^ ((bits & 2u) << 62);\n\
         \x20   const uint64_t cr = ((cb & ~swap) | (sb & swap)) ^ (((bits + 1u) & 2u) << 62);\n\
         \x20   memcpy(&r.s, &sr, sizeof sr);\n\
         \x20   memcpy(&r.c, &cr, sizeof cr);\n\
         \x20   return r;\n\
         }}\n\
         #endif\n",
        limit = l(SIN_COS_LIMIT),
        two_over_pi = l(std::f64::consts::FRAC_2_PI),
        shift = l(SHIFT),
        p1 = l(P1),
        p2 = l(P2),
        p3 = l(P3),
        ps = horner(&SIN_SERIES),
        pc = horner(&COS_SERIES),
    )
}

/// How a kernel writes output i (its C expression given) into its out-parameter.
type Assign<'a> = dyn Fn(usize, &str) -> String + 'a;

/// A kernel over q writing its outputs, in order, through `assign(i, value)` lines.
fn kernel(
    doc: &str,
    signature: &str,
    p: &Program,
    inputs: &[&str],
    fl: Float,
    assign: &Assign,
) -> String {
    let (statements, outputs) = body(p, inputs, fl);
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

/// The solver's kernels as one self-contained C99 header (also valid C++), in type `fl`:
/// `PREFIX_qdot`, `PREFIX_qdot_with_bound`, `PREFIX_qdot_guarded`, `PREFIX_jacobian` (row-major
/// `J[m][n]`), `PREFIX_extended_jacobian` (`Je[n][n]`), `PREFIX_objective`,
/// `PREFIX_constraint`, `PREFIX_forward`, `PREFIX_solve` (q̇ or a status, with the guard's
/// thresholds), and `PREFIX_DOF`, `PREFIX_TASK_DIM`. `summary` opens the header comment.
pub fn header(d: &Derivation, k: &Kernels, prefix: &str, fl: Float) -> String {
    let (n, m) = (k.dof, k.task_dim);
    let (_, forward_shape, _, _) = super::task_value(d.model.task);
    let summary = format!(
        "Extended-Jacobian solver {prefix}: {n} joints, task {} (m = {m}), objective {}, redundancy r = {}.",
        d.model.task.name(),
        Line(d.objective.source()),
        n - m
    );
    let r = n - m;
    let ty = fl.c_type();
    let upper = prefix.to_uppercase();
    let guard = format!("{upper}_H");
    let mut s = String::new();
    let _ = writeln!(s, "/* @generated by kinsym {}. Do not edit.", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(s, " * {summary}");
    let trig = match fl {
        Float::F64 => "sin and cos come from kinsym_sin_cos below, the Rust kernels' own",
        Float::F32 => {
            "sin and cos of one angle are adjacent, so that gcc and clang at -O2 call\n \
             * sincosf once for both"
        }
    };
    let _ = writeln!(
        s,
        " * C99 (and C++), in {ty}: static inline functions over caller-owned arrays, no\n \
         * allocation, no global state, no branch in the kernels. {trig}. Compile with\n \
         * -fno-math-errno to keep sqrt a bare instruction (without, gcc adds a test and a\n \
         * never-taken call to set errno). */"
    );
    let _ = writeln!(s, "#ifndef {guard}\n#define {guard}\n\n#include <math.h>");
    if fl == Float::F64 {
        s.push_str("#include <stdint.h>\n#include <string.h>\n\n");
        s.push_str(&sin_cos_function());
    }
    s.push('\n');
    let _ = writeln!(s, "/* The number of joints n. */\n#define {upper}_DOF {n}");
    let _ = writeln!(s, "/* The task dimension m. */\n#define {upper}_TASK_DIM {m}\n");
    let qdot_sig = |extra: &str| {
        format!(
            "void {prefix}_{extra}(const {ty} q[{n}], const {ty} xdot[{m}], {ty} qdot[{n}], {ty} *det_je"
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
    let docs = Docs::new(d, k, Lang::C);
    s.push_str(&kernel(
        &docs.qdot,
        &format!("{})", qdot_sig("qdot")),
        &k.qdot_core(),
        &["q", "xdot"],
        fl,
        &qd,
    ));
    s.push_str(&kernel(
        &docs.qdot_with_bound,
        &format!("{}, {ty} *bound)", qdot_sig("qdot_with_bound")),
        &k.qdot,
        &["q", "xdot"],
        fl,
        &|i, o| if i == n + 1 { format!("    *bound = {o};\n") } else { qd(i, o) },
    ));
    s.push_str(&kernel(
        &format!(
            "{}\n\nguard[0] = m det JJ^T, guard[1] = tr JJ^T tr adj JJ^T (mu_K^2 = guard[0] /\n\
             guard[1]), guard[2] = ||Je^-1||_F^2 with unit rows (mu_E = 1 / sqrt(guard[2])).\n\
             PREFIX_solve applies the thresholds.",
            docs.guarded
        ),
        &format!("{}, {ty} guard[3])", qdot_sig("qdot_guarded")),
        &k.guarded,
        &["q", "xdot"],
        fl,
        &|i, o| if i > n { format!("    guard[{}] = {o};\n", i - n - 1) } else { qd(i, o) },
    ));
    s.push_str(&kernel(
        &docs.jacobian,
        &format!("void {prefix}_jacobian(const {ty} q[{n}], {ty} J[{m}][{n}])"),
        &k.jacobian,
        &["q"],
        fl,
        &|i, o| format!("    J[{}][{}] = {o};\n", i / n, i % n),
    ));
    s.push_str(&kernel(
        &docs.extended_jacobian,
        &format!("void {prefix}_extended_jacobian(const {ty} q[{n}], {ty} Je[{n}][{n}])"),
        &k.extended_jacobian,
        &["q"],
        fl,
        &|i, o| format!("    Je[{}][{}] = {o};\n", i / n, i % n),
    ));
    s.push_str(&kernel(
        &docs.objective,
        &format!("{ty} {prefix}_objective(const {ty} q[{n}])"),
        &k.objective,
        &["q"],
        fl,
        &|_, o| format!("    return {o};\n"),
    ));
    s.push_str(&kernel(
        &docs.constraint,
        &format!("void {prefix}_constraint(const {ty} q[{n}], {ty} G[{r}])"),
        &k.constraint,
        &["q"],
        fl,
        &|i, o| format!("    G[{i}] = {o};\n"),
    ));
    let (forward_param, forward_assign): (String, Box<Assign<'static>>) = match forward_shape[..] {
        [rows, cols] => (
            format!("{ty} f[{rows}][{cols}]"),
            Box::new(move |i, o| format!("    f[{}][{}] = {o};\n", i / cols, i % cols)),
        ),
        [len] => (format!("{ty} f[{len}]"), Box::new(|i, o| format!("    f[{i}] = {o};\n"))),
        _ => (format!("{ty} f[1]"), Box::new(|i, o| format!("    f[{i}] = {o};\n"))),
    };
    s.push_str(&kernel(
        &docs.forward,
        &format!("void {prefix}_forward(const {ty} q[{n}], {forward_param})"),
        &k.forward,
        &["q"],
        fl,
        &*forward_assign,
    ));
    s.push_str(&solve(prefix, n, m, fl));
    let _ = writeln!(s, "#endif /* {guard} */");
    s.replace("PREFIX_", &format!("{prefix}_"))
}

/// `PREFIX_solve`: `PREFIX_qdot_guarded` and the test of `kinsym::solve::singularity::Guard::check`
/// (products only, NaN fails), with status codes for C.
fn solve(prefix: &str, n: usize, m: usize, fl: Float) -> String {
    let ty = fl.c_type();
    let upper = prefix.to_uppercase();
    let (tk, te) = fl.default_thresholds();
    let (tk, te) = (literal(tk, fl), literal(te, fl));
    let one = literal(1.0, fl);
    let zero = literal(0.0, fl);
    format!(
        "/* What PREFIX_solve found. */
#define {upper}_OK 0
/* A threshold outside (0, 1) or a non-finite q or xdot. */
#define {upper}_INVALID_INPUT 1
/* mu_K below min_kinematic: J has nearly lost rank (a kinematic singularity). */
#define {upper}_KINEMATIC_SINGULARITY 2
/* mu_E below min_extended with J regular: an algorithmic singularity of Je. */
#define {upper}_ALGORITHMIC_SINGULARITY 3
/* qdot overflowed. */
#define {upper}_NON_FINITE_RESULT 4
/* The default thresholds of mu_K and mu_E for {ty} (kinsym's Solver uses the same). */
#define {upper}_DEFAULT_MIN_KINEMATIC {tk}
#define {upper}_DEFAULT_MIN_EXTENDED {te}

/*
 * The safe form of PREFIX_qdot: writes qdot and returns {upper}_OK, or returns why not
 * ({upper}_INVALID_INPUT, {upper}_KINEMATIC_SINGULARITY, {upper}_ALGORITHMIC_SINGULARITY,
 * {upper}_NON_FINITE_RESULT) and leaves qdot unspecified. The same tests as kinsym's Solver:
 * mu_K >= min_kinematic and mu_E >= min_extended, by products (no root, no division).
 */
static inline int PREFIX_solve(const {ty} q[{n}], const {ty} xdot[{m}], {ty} min_kinematic, {ty} min_extended, {ty} qdot[{n}]) {{
    {ty} det_je;
    {ty} guard[3];
    int i;
    /* Written so that NaN fails: a NaN threshold or input is invalid. */
    if (!(min_kinematic > {zero} && min_kinematic < {one} && min_extended > {zero} && min_extended < {one})) {{
        return {upper}_INVALID_INPUT;
    }}
    for (i = 0; i < {n}; ++i) {{
        if (!isfinite(q[i])) {{
            return {upper}_INVALID_INPUT;
        }}
    }}
    for (i = 0; i < {m}; ++i) {{
        if (!isfinite(xdot[i])) {{
            return {upper}_INVALID_INPUT;
        }}
    }}
    PREFIX_qdot_guarded(q, xdot, qdot, &det_je, guard);
    if (!(guard[0] >= min_kinematic * min_kinematic * guard[1])) {{
        return {upper}_KINEMATIC_SINGULARITY;
    }}
    if (!(guard[2] * (min_extended * min_extended) <= {one})) {{
        return {upper}_ALGORITHMIC_SINGULARITY;
    }}
    for (i = 0; i < {n}; ++i) {{
        if (!isfinite(qdot[i])) {{
            return {upper}_NON_FINITE_RESULT;
        }}
    }}
    return {upper}_OK;
}}

"
    )
}

/// The C header for a derivation (`kinsym emit --lang c`), in type `fl`, every name prefixed
/// with `prefix` (a C identifier).
pub fn emit_c(
    graph: &mut Graph,
    d: &Derivation,
    prefix: &str,
    fl: Float,
) -> Result<String, EmitError> {
    check_prefix(prefix)?;
    let k = Kernels::new(graph, d)?;
    Ok(header(d, &k, prefix, fl))
}

/// A C identifier (letters, digits, `_`, not starting with a digit), or the error naming it.
fn check_prefix(prefix: &str) -> Result<(), EmitError> {
    let valid = !prefix.is_empty()
        && prefix.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !prefix.starts_with(|c: char| c.is_ascii_digit());
    if valid {
        Ok(())
    } else {
        Err(EmitError::CName(prefix.to_owned()))
    }
}

/// [`header`] after checking the prefix, for kernels already lowered.
pub(crate) fn header_checked(
    d: &Derivation,
    k: &Kernels,
    prefix: &str,
    fl: Float,
) -> Result<String, EmitError> {
    check_prefix(prefix)?;
    Ok(header(d, k, prefix, fl))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::ProblemSpec;

    #[test]
    fn literals_read_back_and_bind() {
        assert_eq!(literal(2.0, Float::F64), "2.0");
        assert_eq!(literal(-0.5, Float::F64), "(-0.5)");
        assert_eq!(literal(1e-10, Float::F64), "1e-10");
        assert_eq!(literal(f64::INFINITY, Float::F64), "INFINITY");
        let x = 0.1 + 0.2;
        assert_eq!(literal(x, Float::F64).parse::<f64>().unwrap(), x);
        // Single precision: the value rounded to f32, its shortest decimal, an `f` suffix.
        assert_eq!(literal(0.1, Float::F32), "0.1f");
        assert_eq!(literal(-2.0, Float::F32), "(-2.0f)");
        let pi = literal(std::f64::consts::PI, Float::F32);
        let read: f32 = pi.trim_end_matches('f').parse().unwrap();
        assert_eq!(read, std::f32::consts::PI, "{pi}");
    }

    /// Only values something reads are written (C warns of an unused `const`); in double
    /// precision each angle's sine and cosine come from one `kinsym_sin_cos`, in single
    /// precision they sit on adjacent lines, for the compiler to fuse into `sincosf`. (The
    /// headers are compiled and run against the Rust kernels in the root package's
    /// `tests/c_header.rs`.)
    #[test]
    fn bodies_write_live_values_with_adjacent_sin_and_cos() {
        let spec = ProblemSpec {
            robot: "planar3r".into(),
            objective: "sin_sq(2,3)".into(),
            ..Default::default()
        };
        let mut graph = Graph::new();
        let loaded = spec.derive(&mut graph).unwrap();
        let k = Kernels::new(&mut graph, &loaded.derivation).unwrap();
        for (fl, program) in [
            (Float::F64, &k.objective),
            (Float::F64, &k.jacobian),
            (Float::F32, &k.objective),
            (Float::F32, &k.jacobian),
        ] {
            let (text, outputs) = body(program, &["q"], fl);
            assert_eq!(outputs.len(), program.outputs.len());
            let lines: Vec<&str> = text.lines().collect();
            let mut pairs = 0;
            for (i, line) in lines.iter().enumerate() {
                let name = line.split_whitespace().nth(2).unwrap();
                let read = lines[i + 1..].iter().any(|l| l.contains(name))
                    || outputs.iter().any(|o| o.contains(name));
                assert!(read, "{line}: never read");
                // In double precision, one `kinsym_sin_cos` per angle, its halves read from it;
                // in single precision, a cosine of the same angle, where one is needed, is on
                // the next line.
                if line.contains("= kinsym_sin_cos(") {
                    assert_eq!(fl, Float::F64, "{line}");
                    let halves = lines[i + 1..]
                        .iter()
                        .take(2)
                        .filter(|l| {
                            l.ends_with(&format!("{name}.s;")) || l.ends_with(&format!("{name}.c;"))
                        })
                        .count();
                    assert!(halves >= 1, "{line}: its sine and cosine do not follow");
                    pairs += usize::from(halves == 2);
                }
                if let Some(arg) = line.split("= sin").nth(1) {
                    assert_eq!(fl, Float::F32, "{line}");
                    let cos = format!("cos{arg}");
                    if let Some(j) = lines.iter().position(|l| l.ends_with(&cos)) {
                        assert_eq!(j, i + 1, "{line} / {}", lines[j]);
                        pairs += 1;
                    }
                }
            }
            // J of the planar 3R needs both sin and cos of q1, q1+q2, q1+q2+q3.
            assert!(program.outputs.len() == 1 || pairs >= 3, "{pairs} sin/cos pairs");
            assert!(text.contains(&format!("const {} ", fl.c_type())));
        }
    }
}
