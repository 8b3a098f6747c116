//! Criterion bench of the emitted C kernels against the Rust kernels (issue 18). For the planar
//! 3R with g = sin²q2 + sin²q3 and the iiwa7 with joint centering, one run times `qdot` (q̇ and
//! det J_e) and `qdot_with_bound` (and Hadamard's bound), each on the same ring of 64 random
//! non-singular inputs and with the same output layout in every entry:
//!
//! - `rust`: the generated Rust function, called directly, as user code calls it;
//! - `rust_indirect`: the same through an opaque `&dyn Fn`, one indirect call like the C
//!   entries';
//! - `c_O2` and `c_O3_march_native`: the header's `PREFIX_qdot` / `PREFIX_qdot_with_bound`,
//!   written by `kinsym::emit::c::emit_c` from the same spec, behind exported wrappers,
//!   compiled by the system C compiler (`$CC`, else `cc`) as C99 into a shared library with
//!   `-O2` and with `-O3 -march=native`, loaded at run time.
//!
//! The C `PREFIX_qdot` always prints the q̇ program without the bound; the Rust `qdot` does for
//! small kernels but forwards to `qdot_with_bound` for large ones (the iiwa7), so
//! `qdot_with_bound` is the pair that runs one program in both languages at every size.
//!
//! Before timing, the C results are checked against the Rust kernel on the whole ring, so the
//! bench never times wrong code. It prints the op counts of both programs and the compiler's
//! version. Without a C compiler it says so and times only the Rust entries. The headers,
//! wrappers and libraries stay in `target/tmp/c_kernels/` for inspection (`nm -D` shows
//! whether `sin`/`cos` became `sincos`).

// The C kernels are called through function pointers out of a loaded shared library, which
// needs unsafe code: the root package denies it (instead of the workspace's forbid) so that
// this one file can allow it. Every unsafe block says why it is sound.
#![allow(unsafe_code)]

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;

use criterion::measurement::WallTime;
use criterion::{criterion_main, BenchmarkGroup, Criterion};
use kinsym::emit;
use kinsym::Graph;
use libloading::{Library, Symbol};

#[path = "rng.rs"]
mod rng;
use rng::Rng;

/// The exported C wrapper of `PREFIX_qdot`: (q, ẋ, q̇ out, det J_e out).
type CQdot = unsafe extern "C" fn(*const f64, *const f64, *mut f64, *mut f64);

/// The exported C wrapper of `PREFIX_qdot_with_bound`: `CQdot` and Hadamard's bound out.
type CQdotBound = unsafe extern "C" fn(*const f64, *const f64, *mut f64, *mut f64, *mut f64);

/// An exported C function returning `PREFIX_DOF` or `PREFIX_TASK_DIM`.
type CDim = unsafe extern "C" fn() -> std::ffi::c_int;

/// The two C builds: entry name and the optimisation flags.
const BUILDS: [(&str, &[&str]); 2] =
    [("c_O2", &["-O2"]), ("c_O3_march_native", &["-O3", "-march=native"])];

/// The C compiler command (`$CC` split on whitespace, else `cc`) and its version line, or
/// `None`, with a message, when it does not run.
fn compiler() -> Option<(Vec<String>, String)> {
    let cc = std::env::var("CC").ok().filter(|s| !s.trim().is_empty()).unwrap_or("cc".into());
    let cc: Vec<String> = cc.split_whitespace().map(str::to_owned).collect();
    match Command::new(&cc[0]).args(&cc[1..]).arg("--version").output() {
        Ok(out) if out.status.success() => {
            let text = String::from_utf8_lossy(&out.stdout);
            Some((cc, text.lines().next().unwrap_or("").to_owned()))
        }
        Ok(out) => {
            eprintln!(
                "c_kernels: `{} --version` failed ({}); skipping the C entries",
                cc.join(" "),
                out.status
            );
            None
        }
        Err(e) => {
            eprintln!(
                "c_kernels: no C compiler (`{}`: {e}; set CC); skipping the C entries",
                cc.join(" ")
            );
            None
        }
    }
}

/// Derives a spec of `generated/robots` and prints the op counts of its q̇ programs; returns
/// its C header (with `prefix`).
fn header(name: &str, prefix: &str) -> String {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots");
    let text = std::fs::read_to_string(dir.join(format!("{name}.toml"))).expect("spec");
    let spec = emit::parse_spec(&text).expect("spec parses");
    let mut g = Graph::new();
    let d = emit::derive_spec(&mut g, &spec, &dir).expect("derivation");
    let k = emit::Kernels::new(&mut g, &d).expect("kernels");
    println!("c_kernels: {name}: {prefix}_qdot (q̇, det J_e): {}", k.qdot_op_count());
    println!("c_kernels: {name}: {prefix}_qdot_with_bound (and the bound): {}", k.qdot.op_count());
    emit::c::emit_c(&mut g, &d, prefix, emit::Float::F64).expect("C header")
}

/// Writes the headers (`(prefix, text)`) and one C file of exported, non-inline wrappers into
/// `dir`, and compiles one shared library per build. Returns (entry name, library path).
fn compile(cc: &[String], dir: &Path, headers: &[(&str, String)]) -> Vec<(&'static str, PathBuf)> {
    std::fs::create_dir_all(dir).expect("temp dir");
    let mut wrappers = String::new();
    for (prefix, text) in headers {
        std::fs::write(dir.join(format!("{prefix}.h")), text).expect("write header");
        let upper = prefix.to_uppercase();
        wrappers.push_str(&format!(
            "#include \"{prefix}.h\"\n\
             void {prefix}_qdot_ffi(const double *q, const double *xdot, double *qdot,\n\
             \x20   double *det_je) {{ {prefix}_qdot(q, xdot, qdot, det_je); }}\n\
             void {prefix}_qdot_with_bound_ffi(const double *q, const double *xdot, double *qdot,\n\
             \x20   double *det_je, double *bound) {{\n\
             \x20   {prefix}_qdot_with_bound(q, xdot, qdot, det_je, bound);\n\
             }}\n\
             int {prefix}_dof_ffi(void) {{ return {upper}_DOF; }}\n\
             int {prefix}_task_dim_ffi(void) {{ return {upper}_TASK_DIM; }}\n\n"
        ));
    }
    std::fs::write(dir.join("kernels.c"), wrappers).expect("write wrappers");
    BUILDS
        .iter()
        .map(|&(label, flags)| {
            let lib = dir.join(format!(
                "{}kinsym_{label}{}",
                std::env::consts::DLL_PREFIX,
                std::env::consts::DLL_SUFFIX
            ));
            let out = Command::new(&cc[0])
                .args(&cc[1..])
                .arg("-std=c99")
                .args(flags)
                .args(["-shared", "-fPIC", "kernels.c", "-lm", "-o"])
                .arg(&lib)
                .current_dir(dir)
                .output()
                .expect("run the C compiler");
            assert!(
                out.status.success(),
                "{} {flags:?} failed on the emitted headers:\n{}",
                cc.join(" "),
                String::from_utf8_lossy(&out.stderr)
            );
            (label, lib)
        })
        .collect()
}

/// `PREFIX_qdot` and `PREFIX_qdot_with_bound` of an n-joint, m-task solver out of a loaded
/// library: the dimensions are checked against the header's when they are looked up, so
/// calling them on `[f64; N]` and `[f64; M]` is sound.
struct CKernels<'lib, const N: usize, const M: usize> {
    qdot: Symbol<'lib, CQdot>,
    qdot_with_bound: Symbol<'lib, CQdotBound>,
}

impl<'lib, const N: usize, const M: usize> CKernels<'lib, N, M> {
    /// Looks up the wrappers of `prefix` and checks the dimensions.
    fn new(lib: &'lib Library, prefix: &str) -> CKernels<'lib, N, M> {
        // SAFETY: the symbols are defined by the wrapper file `compile` wrote into this
        // library with exactly these signatures: `int PREFIX_dof_ffi(void)`, `int
        // PREFIX_task_dim_ffi(void)`, `void PREFIX_qdot_ffi(const double *, const double *,
        // double *, double *)` and `void PREFIX_qdot_with_bound_ffi(` the same `, double *)`
        // (the C ABI of `CDim`, `CQdot` and `CQdotBound`). The symbols borrow `lib`, and the
        // dimension functions take nothing and return a constant.
        let (dof, task_dim, qdot, qdot_with_bound) = unsafe {
            let dof: Symbol<CDim> =
                lib.get(format!("{prefix}_dof_ffi").as_bytes()).expect("dof symbol");
            let task_dim: Symbol<CDim> =
                lib.get(format!("{prefix}_task_dim_ffi").as_bytes()).expect("task_dim symbol");
            let qdot = lib.get(format!("{prefix}_qdot_ffi").as_bytes()).expect("qdot symbol");
            let bound = lib
                .get(format!("{prefix}_qdot_with_bound_ffi").as_bytes())
                .expect("qdot_with_bound symbol");
            (dof(), task_dim(), qdot, bound)
        };
        assert_eq!((dof as usize, task_dim as usize), (N, M), "{prefix}: dimensions");
        CKernels { qdot, qdot_with_bound }
    }

    /// q̇ and det J_e at (q, ẋ).
    #[inline]
    fn qdot(&self, q: &[f64; N], xdot: &[f64; M]) -> ([f64; N], f64) {
        let mut qd = [0.0; N];
        let mut det = 0.0;
        // SAFETY: `PREFIX_qdot` of an N-joint, M-task solver (checked in `new`) reads q[0..N]
        // and xdot[0..M] and writes qdot[0..N] and *det_je, nothing else (no global state);
        // the pointers come from live arrays of exactly those lengths and a local, and the
        // symbol keeps its library loaded.
        unsafe { (self.qdot)(q.as_ptr(), xdot.as_ptr(), qd.as_mut_ptr(), &mut det) };
        (qd, det)
    }

    /// q̇, det J_e and Hadamard's bound at (q, ẋ).
    #[inline]
    fn qdot_with_bound(&self, q: &[f64; N], xdot: &[f64; M]) -> ([f64; N], f64, f64) {
        let mut qd = [0.0; N];
        let (mut det, mut bound) = (0.0, 0.0);
        // SAFETY: as in `qdot`; `PREFIX_qdot_with_bound` writes *bound as well.
        unsafe {
            (self.qdot_with_bound)(q.as_ptr(), xdot.as_ptr(), qd.as_mut_ptr(), &mut det, &mut bound)
        };
        (qd, det, bound)
    }
}

/// A kernel's outputs as one list of values, to compare the languages.
trait Values {
    /// The outputs in order.
    fn values(&self) -> Vec<f64>;
}

impl<const N: usize> Values for ([f64; N], f64) {
    fn values(&self) -> Vec<f64> {
        self.0.iter().chain([&self.1]).copied().collect()
    }
}

impl<const N: usize> Values for ([f64; N], f64, f64) {
    fn values(&self) -> Vec<f64> {
        self.0.iter().chain([&self.1, &self.2]).copied().collect()
    }
}

/// Times one kernel in its languages on `ring`, after checking that every C entry agrees with
/// the Rust kernel on the whole ring to 1e-12 relative (per value, relative to max(|Rust|,
/// 1)). Rust is timed called directly (`rust`) and through an opaque `&dyn Fn`
/// (`rust_indirect`: one indirect call, as the C entries pay through the library's symbol).
fn kernel<'lib, const N: usize, const M: usize, R: Values>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    function: &str,
    ring: &[([f64; N], [f64; M])],
    rust: impl Fn(&[f64; N], &[f64; M]) -> R,
    c: &[(&str, CKernels<'lib, N, M>)],
    call_c: impl Fn(&CKernels<'lib, N, M>, &[f64; N], &[f64; M]) -> R,
) {
    for (label, k) in c {
        for (q, x) in ring {
            let (got, want) = (call_c(k, q, x).values(), rust(q, x).values());
            for (a, b) in got.iter().zip(&want) {
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                    "{function} {label} at q = {q:?}, ẋ = {x:?}: C {got:?}, Rust {want:?}"
                );
            }
        }
    }
    let mut i = 0;
    g.bench_function(format!("{function}/rust"), |b| {
        b.iter(|| {
            i = (i + 1) % ring.len();
            let (q, x) = &ring[i];
            black_box(rust(black_box(q), black_box(x)))
        })
    });
    let mut i = 0;
    let indirect: &dyn Fn(&[f64; N], &[f64; M]) -> R = &rust;
    g.bench_function(format!("{function}/rust_indirect"), |b| {
        b.iter(|| {
            i = (i + 1) % ring.len();
            let (q, x) = &ring[i];
            black_box(black_box(indirect)(black_box(q), black_box(x)))
        })
    });
    for (label, k) in c {
        let mut i = 0;
        g.bench_function(format!("{function}/{label}"), |b| {
            b.iter(|| {
                i = (i + 1) % ring.len();
                let (q, x) = &ring[i];
                black_box(call_c(k, black_box(q), black_box(x)))
            })
        });
    }
}

/// Benches one solver (`qdot`, then `qdot_with_bound`) in Rust and in each loaded C build, on
/// one ring of 64 random inputs where the guarded `Solver::solve` succeeds.
fn group<const N: usize, const M: usize>(
    c: &mut Criterion,
    (name, prefix): (&str, &str),
    qdot: impl Fn(&[f64; N], &[f64; M]) -> ([f64; N], f64),
    qdot_with_bound: impl Fn(&[f64; N], &[f64; M]) -> ([f64; N], f64, f64),
    solve: impl Fn(&[f64; N], &[f64; M]) -> bool,
    libs: &[(&'static str, Library)],
) {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut ring: Vec<([f64; N], [f64; M])> = Vec::new();
    while ring.len() < 64 {
        let q: [f64; N] = std::array::from_fn(|_| rng.range(-2.5, 2.5));
        let x: [f64; M] = std::array::from_fn(|_| rng.range(-0.5, 0.5));
        if solve(&q, &x) {
            ring.push((q, x));
        }
    }
    let kernels: Vec<(&str, CKernels<N, M>)> =
        libs.iter().map(|(label, lib)| (*label, CKernels::new(lib, prefix))).collect();
    let mut g = c.benchmark_group(format!("c_kernels/{name}"));
    kernel(&mut g, "qdot", &ring, qdot, &kernels, CKernels::qdot);
    kernel(&mut g, "qdot_with_bound", &ring, qdot_with_bound, &kernels, CKernels::qdot_with_bound);
    g.finish();
}

fn bench(c: &mut Criterion) {
    use generated::*;
    let headers = vec![
        ("p3", header("planar3r_sin_sq", "p3")),
        ("iiwa7", header("iiwa7_joint_centering", "iiwa7")),
    ];
    let mut libs: Vec<(&'static str, Library)> = Vec::new();
    if let Some((cc, version)) = compiler() {
        println!("c_kernels: C compiler `{}`: {version}", cc.join(" "));
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("c_kernels");
        for (label, path) in compile(&cc, &dir, &headers) {
            println!("c_kernels: {label}: {}", path.display());
            // SAFETY: the library was just compiled from the emitted headers and the wrapper
            // file, which define only functions: loading it runs no initialiser of ours.
            let lib = unsafe { Library::new(&path) }.expect("load the C kernels");
            libs.push((label, lib));
        }
    }
    let planar3r = planar3r_sin_sq::Solver::default();
    group::<3, 2>(
        c,
        ("planar3r_sin_sq", "p3"),
        planar3r_sin_sq::qdot,
        planar3r_sin_sq::qdot_with_bound,
        |q, x| planar3r.solve(q, x).is_ok(),
        &libs,
    );
    let iiwa7 = iiwa7_joint_centering::Solver::default();
    group::<7, 6>(
        c,
        ("iiwa7_joint_centering", "iiwa7"),
        iiwa7_joint_centering::qdot,
        iiwa7_joint_centering::qdot_with_bound,
        |q, x| iiwa7.solve(q, x).is_ok(),
        &libs,
    );
}

#[allow(missing_docs, reason = "generated by criterion_group!")]
mod criterion_group {
    criterion::criterion_group!(benches, super::bench);
}
use criterion_group::benches;
criterion_main!(benches);
