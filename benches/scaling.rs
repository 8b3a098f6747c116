//! The scaling series: planar chains with n = 3…8 unit links, position task (redundancy
//! r = n − 2), g = Σ sin²qᵢ over joints 2…n — the specs `planar{n}r_sin_sq` of `generated/`.
//!
//! Per n, criterion measures the derivation (`Derivation::new` from the spec), the whole code
//! generation (derivation, lowering, CSE and formatting by `emit_rust`), and the compiled
//! generated q̇ on a ring of 64 non-singular inputs. After the run this bench reads criterion's
//! estimates back, fits t ∝ nᵏ and t ∝ bⁿ by least squares on logarithms, prints a Markdown
//! table (the one in BENCHMARKS.md) and writes `docs/scaling.svg`.
//!
//! Run: `cargo bench --bench scaling` (about 3 minutes here).

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{BenchmarkId, Criterion};
use kinsym::emit;
use kinsym::Graph;

/// The joint counts of the series.
const SERIES: [usize; 6] = [3, 4, 5, 6, 7, 8];

fn spec_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots")
}

fn spec(n: usize) -> emit::SolverSpec {
    let path = spec_dir().join(format!("planar{n}r_sin_sq.toml"));
    let text = std::fs::read_to_string(&path).expect("scaling spec");
    emit::parse_spec(&text).expect("spec parses")
}

#[path = "rng.rs"]
mod rng;
use rng::Rng;

/// Measured (n, value) points.
type Points = Vec<(f64, f64)>;

/// A generated `qdot` kernel: (q, ẋ) → (q̇, det J_e).
type Kernel<const N: usize> = fn(&[f64; N], &[f64; 2]) -> ([f64; N], f64);
/// Its `qdot_with_bound`, for the relative determinant.
type Bounded<const N: usize> = fn(&[f64; N], &[f64; 2]) -> ([f64; N], f64, f64);

/// Benches one generated kernel on 64 inputs with |det J_e| ≥ 1e-3 of Hadamard's bound.
fn qdot<const N: usize>(c: &mut Criterion, kernel: Kernel<N>, bounded: Bounded<N>) {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut ring: Vec<([f64; N], [f64; 2])> = Vec::new();
    while ring.len() < 64 {
        let q: [f64; N] = std::array::from_fn(|_| rng.range(-2.5, 2.5));
        let x = [rng.range(-0.5, 0.5), rng.range(-0.5, 0.5)];
        let (_, det, bound) = bounded(&q, &x);
        if det.abs() >= 1e-3 * bound {
            ring.push((q, x));
        }
    }
    let mut group = c.benchmark_group("scaling");
    let mut k = 0;
    group.bench_function(BenchmarkId::new("qdot", N), |b| {
        b.iter(|| {
            let (q, x) = &ring[k % ring.len()];
            k += 1;
            black_box(kernel(black_box(q), black_box(x)))
        })
    });
    group.finish();
}

fn symbolic(c: &mut Criterion) {
    let dir = spec_dir();
    let mut group = c.benchmark_group("scaling");
    group.sample_size(10);
    for n in SERIES {
        let s = spec(n);
        group.bench_function(BenchmarkId::new("derivation", n), |b| {
            b.iter(|| {
                let mut g = Graph::new();
                black_box(emit::derive_spec(&mut g, &s, &dir).expect("derivation"))
            })
        });
        group.bench_function(BenchmarkId::new("codegen", n), |b| {
            b.iter(|| {
                let mut g = Graph::new();
                let d = emit::derive_spec(&mut g, &s, &dir).expect("derivation");
                black_box(emit::emit_rust(&mut g, &d, &s.name, "bench").expect("emit"))
            })
        });
    }
    group.finish();
}

fn kernels(c: &mut Criterion) {
    use generated::*;
    qdot::<3>(c, planar3r_sin_sq::qdot, planar3r_sin_sq::qdot_with_bound);
    qdot::<4>(c, planar4r_sin_sq::qdot, planar4r_sin_sq::qdot_with_bound);
    qdot::<5>(c, planar5r_sin_sq::qdot, planar5r_sin_sq::qdot_with_bound);
    qdot::<6>(c, planar6r_sin_sq::qdot, planar6r_sin_sq::qdot_with_bound);
    qdot::<7>(c, planar7r_sin_sq::qdot, planar7r_sin_sq::qdot_with_bound);
    qdot::<8>(c, planar8r_sin_sq::qdot, planar8r_sin_sq::qdot_with_bound);
}

/// Where criterion writes its estimates: `$CRITERION_HOME`, else `$CARGO_TARGET_DIR/criterion`,
/// else `target/criterion` of the workspace.
fn criterion_home() -> PathBuf {
    if let Some(home) = std::env::var_os("CRITERION_HOME") {
        return home.into();
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target"), PathBuf::from);
    target.join("criterion")
}

/// The median of `scaling/<what>/<n>` in seconds, if criterion measured it.
fn median(what: &str, n: usize) -> Option<f64> {
    let path = criterion_home().join(format!("scaling/{what}/{n}/new/estimates.json"));
    let text = std::fs::read_to_string(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some(v["median"]["point_estimate"].as_f64()? * 1e-9)
}

/// Least-squares slope of (x, y).
fn slope(points: &[(f64, f64)]) -> f64 {
    let k = points.len() as f64;
    let (sx, sy) = points.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / k, sy / k);
    let num: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let den: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    num / den
}

/// `t ∝ nᵏ`: k; and `t ∝ bⁿ`: b.
fn fits(points: &[(f64, f64)]) -> (f64, f64) {
    let power: Vec<(f64, f64)> = points.iter().map(|&(n, t)| (n.ln(), t.ln())).collect();
    let exponential: Vec<(f64, f64)> = points.iter().map(|&(n, t)| (n, t.ln())).collect();
    (slope(&power), slope(&exponential).exp())
}

fn shown(t: f64) -> String {
    match t {
        t if t < 1e-6 => format!("{:.1} ns", t * 1e9),
        t if t < 1e-3 => format!("{:.2} µs", t * 1e6),
        t if t < 1.0 => format!("{:.2} ms", t * 1e3),
        t => format!("{t:.2} s"),
    }
}

/// The table, the fits and the figure from criterion's estimates.
fn report() {
    let ops: Vec<(usize, String, usize)> = SERIES
        .iter()
        .map(|&n| {
            let s = spec(n);
            let mut g = Graph::new();
            let d = emit::derive_spec(&mut g, &s, &spec_dir()).expect("derivation");
            let k = emit::Kernels::new(&mut g, &d).expect("kernels");
            let count = k.qdot_op_count();
            (n, format!("{count}"), count.arithmetic())
        })
        .collect();
    let mut series: Vec<(&str, &str, Points)> = vec![
        ("derivation", "derivation (Derivation::new)", Vec::new()),
        ("codegen", "code generation (derive + emit_rust)", Vec::new()),
        ("qdot", "generated q̇ (compiled)", Vec::new()),
    ];
    println!("\n| n | r | derivation | code generation | generated q̇ | q̇ ops |");
    println!("|---|---|---|---|---|---|");
    for (n, _, arithmetic) in &ops {
        let cells: Vec<String> = series
            .iter_mut()
            .map(|(what, _, points)| match median(what, *n) {
                Some(t) => {
                    points.push((*n as f64, t));
                    shown(t)
                }
                None => "—".to_owned(),
            })
            .collect();
        println!("| {n} | {} | {} | {arithmetic} |", n - 2, cells.join(" | "));
    }
    println!();
    for (n, count, _) in &ops {
        println!("n = {n}: q̇ = {count}");
    }
    let op_points: Points = ops.iter().map(|(n, _, a)| (*n as f64, *a as f64)).collect();
    let (k, b) = fits(&op_points);
    println!("\nfits over n = 3…8 (least squares on logarithms):");
    println!("  q̇ ops: t ∝ n^{k:.2}, or ∝ {b:.2}ⁿ");
    for (_, label, points) in &series {
        if points.len() >= 3 {
            let (k, b) = fits(points);
            println!("  {label}: t ∝ n^{k:.2}, or ∝ {b:.2}ⁿ");
        }
    }
    use kinsym::plot::{palette, Chart, Series, Style};
    let panel = |title: &str, y: &str, lines: &[(&str, &Points, usize)]| {
        lines.iter().fold(
            Chart::new(title, "joints n", y).with_log_y().with_legend_left(),
            |c, l| {
                c.with_series(
                    Series::line(l.0, l.1.clone())
                        .with_style(Style::LineWithMarkers)
                        .with_color(palette(l.2)),
                )
            },
        )
    };
    let charts = [
        panel(
            "planar nR (r = n − 2): derivation, code generation",
            "time (s)",
            &[(series[0].1, &series[0].2, 0), (series[1].1, &series[1].2, 1)],
        ),
        panel("generated q̇, per call", "time (s)", &[(series[2].1, &series[2].2, 2)]),
        panel(
            "generated q̇: arithmetic operations",
            "operations",
            &[("add/sub, mul, div, neg", &op_points, 3)],
        ),
    ];
    match kinsym::plot::render(&charts, 3, (460, 360)) {
        Ok(svg) => {
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scaling.svg");
            match std::fs::write(&path, svg) {
                Ok(()) => println!("\nwrote {}", path.display()),
                Err(e) => eprintln!("cannot write {}: {e}", path.display()),
            }
        }
        Err(e) => eprintln!("no figure: {e}"),
    }
}

#[allow(missing_docs, reason = "generated by criterion_group!")]
mod group {
    criterion::criterion_group!(benches, super::symbolic, super::kernels);
}

fn main() {
    group::benches();
    criterion::Criterion::default().configure_from_args().final_summary();
    // `cargo bench --no-run` never gets here; `cargo test --benches` runs each bench once in
    // test mode, where there are no estimates to report.
    if !std::env::args().any(|a| a == "--test" || a == "--list") {
        report();
    }
}
