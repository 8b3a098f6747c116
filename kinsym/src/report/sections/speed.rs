//! Speed: the compiled generated kernel against the numeric solvers, timed on the spot.

use std::hint::black_box;

use nalgebra::DVector;

use crate::expr::Graph;
use crate::solve::{Law, LawSettings, Laws, VelocitySolver};

use super::super::doc::Section;
use super::super::{kernel, planar3r, step, ReportError};

/// Each timing round makes up to this many calls, fewer for slow solvers so that a round lasts
/// about 20 ms.
const CALLS: usize = 20_000;

/// A sample point: q and ẋ as arrays for the kernel and as vectors for the laws.
type Point = ([f64; 3], [f64; 2], DVector<f64>, DVector<f64>);

/// §7: speed, measured on the spot with a short timing loop (indicative; the criterion benches
/// in BENCHMARKS.md are the reference). The generated kernel is the real compiled code: the
/// emitter's output for this robot, checked in as `kernel.rs`.
pub(in crate::report) fn build(graph: &mut Graph) -> Result<Section, ReportError> {
    let name = "speed";
    let d = planar3r(graph, "planar3r", "sin_sq(2,3)")?;
    let kernels = crate::emit::Kernels::new(graph, &d).map_err(step(name))?;
    let laws = Laws::new(graph, &d, &[]).map_err(step(name))?;
    let settings = LawSettings::default();
    let numeric = laws.build(Law::ExtendedJacobianNumeric, &settings).map_err(step(name))?;
    let tape = laws.build(Law::ExtendedJacobian, &settings).map_err(step(name))?;
    let (ring, gap_numeric, gap_tape) = sample_ring(&*numeric, &*tape);
    let t_kernel = best_time(ring.len(), &mut |k| {
        let (q, x, _, _) = &ring[k];
        kernel::qdot(black_box(q), black_box(x)).0[0]
    });
    let program = &kernels.qdot;
    let t_program = best_time(ring.len(), &mut |k| {
        let (_, _, q, x) = &ring[k];
        program.run(&[q.as_slice(), x.as_slice()])[0]
    });
    let mut times = vec![
        ("generated kernel, compiled (kinsym emit)".to_owned(), t_kernel),
        ("the same generated program, interpreted".to_owned(), t_program),
    ];
    for (label, law) in [
        ("extended Jacobian on the symbolic tape (interpreter)", Law::ExtendedJacobian),
        ("ExtendedJacobianNumeric (finite differences)", Law::ExtendedJacobianNumeric),
        ("PseudoInverse (SVD)", Law::PseudoInverse),
        ("DampedLeastSquares", Law::Dls),
    ] {
        let solver = laws.build(law, &settings).map_err(step(name))?;
        let t = best_time(ring.len(), &mut |k| {
            let (_, _, q, x) = &ring[k];
            solver.qdot(q, x).map_or(0.0, |v| v[0])
        });
        times.push((label.to_owned(), t));
    }
    let ratio = |prefix: &str| {
        times.iter().find(|(l, _)| l.starts_with(prefix)).map_or(f64::NAN, |t| t.1 / t_kernel)
    };
    let (vs_numeric, vs_svd) = (ratio("ExtendedJacobianNumeric"), ratio("PseudoInverse"));
    let mut sec = Section::new("Speed: generated against numeric solvers (indicative)");
    sec.para(format!(
        "A short timing loop run by this command: the best of five rounds of up to {CALLS} calls \
         (about 20 ms a round) on 64 random non-singular configurations, one core, so indicative only; the criterion benches \
         (`cargo bench --bench solvers`, BENCHMARKS.md) are the reference. The compiled kernel is \
         the emitter's output for this robot and objective ({}), built into the kinsym binary; on \
         the same inputs it agrees with the symbolic derivation evaluated on kinsym's tape to \
         {gap_tape:.1e} and with ExtendedJacobianNumeric to {gap_numeric:.1e} (relative to the \
         largest joint speed; the numeric law differentiates G by central differences).",
        kernels.qdot_op_count()
    ));
    sec.table(
        &["solver (planar 3R, sin_sq(2,3))", "time per q̇", "÷ generated"],
        time_rows(&times, t_kernel),
    );
    sec.para(format!(
        "Here the generated kernel was {vs_numeric:.0}× faster than the numeric extended Jacobian \
         and {vs_svd:.0}× faster than the SVD pseudoinverse (issue goals: 20× and 5×)."
    ));
    sec.findings.push(format!(
        "speed (indicative): compiled generated q̇ {:.1} ns, {vs_numeric:.0}× faster than the numeric extended Jacobian, {vs_svd:.0}× than the SVD pseudoinverse",
        t_kernel * 1e9,
    ));
    Ok(sec)
}

/// 64 pseudo-random configurations and task velocities (xorshift from a fixed seed) where the
/// numeric law succeeds, i.e. away from singularities; with the largest gaps there of the
/// compiled kernel to the numeric law and to the law on the symbolic tape, relative to the
/// largest joint speed.
fn sample_ring(numeric: &dyn VelocitySolver, tape: &dyn VelocitySolver) -> (Vec<Point>, f64, f64) {
    let mut ring = Vec::new();
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 5.0 - 2.5
    };
    let (mut gap_numeric, mut gap_tape): (f64, f64) = (0.0, 0.0);
    let gap = |fast: &[f64; 3], reference: &DVector<f64>| {
        let scale = reference.amax().max(1.0);
        fast.iter().zip(reference.iter()).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs() / scale))
    };
    while ring.len() < 64 {
        let q = [next(), next(), next()];
        let x = [next() / 5.0, next() / 5.0];
        let (qv, xv) = (DVector::from_row_slice(&q), DVector::from_row_slice(&x));
        if let (Ok(by_numeric), Ok(by_tape)) = (numeric.qdot(&qv, &xv), tape.qdot(&qv, &xv)) {
            let (fast, _) = kernel::qdot(&q, &x);
            gap_numeric = gap_numeric.max(gap(&fast, &by_numeric));
            gap_tape = gap_tape.max(gap(&fast, &by_tape));
            ring.push((q, x, qv, xv));
        }
    }
    (ring, gap_numeric, gap_tape)
}

/// The time per call of `f` over sample indices `0..len` (cycled): the best of five rounds,
/// the least disturbed by other work on the machine, each of up to [`CALLS`] calls, fewer for
/// slow solvers so that a round lasts about 20 ms.
fn best_time(len: usize, f: &mut dyn FnMut(usize) -> f64) -> f64 {
    let start = std::time::Instant::now();
    let mut sink = 0.0;
    for k in 0..64 {
        sink += f(black_box(k % len));
    }
    let per_call = start.elapsed().as_secs_f64() / 64.0;
    let calls = ((0.02 / per_call.max(1e-9)) as usize).clamp(256, CALLS);
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let start = std::time::Instant::now();
        for k in 0..calls {
            sink += f(black_box(k % len));
        }
        best = best.min(start.elapsed().as_secs_f64() / calls as f64);
    }
    black_box(sink);
    best
}

/// The table's rows: each solver's time per q̇ (ns below 1 µs) and its ratio to the kernel's.
fn time_rows(times: &[(String, f64)], t_kernel: f64) -> Vec<Vec<String>> {
    times
        .iter()
        .map(|(label, t)| {
            let shown = if *t < 1e-6 {
                format!("{:.1} ns", t * 1e9)
            } else {
                format!("{:.2} µs", t * 1e6)
            };
            vec![label.clone(), shown, format!("{:.1}×", t / t_kernel)]
        })
        .collect()
}
