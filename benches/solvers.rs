//! Criterion benches of the velocity laws: the generated q̇ of every solver in `generated/`
//! against, on the same inputs, the numeric baselines (`ExtendedJacobianNumeric`,
//! `PseudoInverse` by SVD, `DampedLeastSquares`), the interpreter evaluating the same derivation
//! (`ExtendedJacobian` on the symbolic tape), and for the planar 3R a hand-written q̇. Inputs
//! cycle through a precomputed ring of random non-singular configurations, so nothing is
//! hoisted out of the loop. Also a whole-trajectory throughput bench: 10 cycles of the
//! Example 4.3 circle with RK4 at 1 kHz.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_main, BenchmarkId, Criterion};
use kinsym::emit;
use kinsym::solve::{Law, LawSettings, Laws, VelocitySolver};
use kinsym::Graph;
use nalgebra::{DVector, SVector};

#[path = "hand_planar3r.rs"]
mod hand;

#[path = "rng.rs"]
mod rng;
use rng::Rng;

fn laws(name: &str) -> Laws {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots");
    let text = std::fs::read_to_string(dir.join(format!("{name}.toml"))).expect("spec");
    let spec = emit::parse_spec(&text).expect("spec parses");
    let mut g = Graph::new();
    let d = emit::derive_spec(&mut g, &spec, &dir).expect("derivation");
    Laws::new(&g, &d, &[]).expect("laws")
}

/// A generated `qdot` kernel: (q, ẋ) → (q̇, det J_e).
type Kernel<const N: usize, const M: usize> = fn(&[f64; N], &[f64; M]) -> ([f64; N], f64);

/// Benches one generated solver against the baselines on a ring of 64 inputs where every law
/// succeeds.
fn group<const N: usize, const M: usize>(
    c: &mut Criterion,
    name: &str,
    generated: Kernel<N, M>,
    safe: &dyn VelocitySolver<nalgebra::Const<N>, nalgebra::Const<M>>,
) {
    let laws = laws(name);
    let settings = LawSettings::default();
    let baselines: Vec<(&str, kinsym::solve::BoxedLaw)> = [
        ("extended_jacobian_numeric", Law::ExtendedJacobianNumeric),
        ("pseudoinverse_svd", Law::PseudoInverse),
        ("dls", Law::Dls),
        ("interpreter", Law::ExtendedJacobian),
    ]
    .into_iter()
    .map(|(label, law)| (label, laws.build(law, &settings).expect("law")))
    .collect();
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut ring: Vec<([f64; N], [f64; M])> = Vec::new();
    while ring.len() < 64 {
        let q: [f64; N] = std::array::from_fn(|_| rng.range(-2.5, 2.5));
        let x: [f64; M] = std::array::from_fn(|_| rng.range(-0.5, 0.5));
        let ok = safe.qdot(&SVector::from(q), &SVector::from(x)).is_ok()
            && baselines.iter().all(|(_, l)| {
                l.qdot(&DVector::from_row_slice(&q), &DVector::from_row_slice(&x)).is_ok()
            });
        if ok {
            ring.push((q, x));
        }
    }
    let dyn_ring: Vec<(DVector<f64>, DVector<f64>)> = ring
        .iter()
        .map(|(q, x)| (DVector::from_row_slice(q), DVector::from_row_slice(x)))
        .collect();
    let mut g = c.benchmark_group(format!("qdot/{name}"));
    let mut i = 0;
    g.bench_function("generated", |b| {
        b.iter(|| {
            i = (i + 1) % ring.len();
            let (q, x) = &ring[i];
            black_box(generated(black_box(q), black_box(x)))
        })
    });
    if name == "planar3r_sin_sq" {
        let mut i = 0;
        g.bench_function("hand_written", |b| {
            b.iter(|| {
                i = (i + 1) % ring.len();
                // The hand-written kernel has this exact signature for the planar 3R.
                let (q, x) = &ring[i];
                let q3: &[f64; 3] = q.as_slice().try_into().expect("3 joints");
                let x2: &[f64; 2] = x.as_slice().try_into().expect("2 coordinates");
                black_box(hand::qdot(black_box(q3), black_box(x2)))
            })
        });
    }
    for (label, law) in &baselines {
        let mut i = 0;
        g.bench_function(BenchmarkId::from_parameter(label), |b| {
            b.iter(|| {
                i = (i + 1) % dyn_ring.len();
                let (q, x) = &dyn_ring[i];
                black_box(law.qdot(black_box(q), black_box(x)))
            })
        });
    }
    g.finish();
}

fn trajectory(c: &mut Criterion) {
    use kinsym::trajectory::{
        initial_configuration, simulate, Ellipse, Integrator, Options, Path as _,
    };
    let laws = laws("planar3r_sin_sq");
    let path = Ellipse::circle(&[1.5, 0.0], 0.5, 1.0).expect("circle");
    let guess = DVector::from_row_slice(&[-1.0, 1.0, 1.0]);
    let q0 = initial_configuration(laws.model(), &path.sample(0.0).0, &guess).expect("start").q;
    // 10 cycles of 1 s at a 1 ms step: 10 000 RK4 steps, 40 000 evaluations of the law.
    let options =
        Options { cycles: 10, integrator: Integrator::Rk4 { step: 1e-3 }, ..Options::default() };
    let generated = kinsym::solve::Dynamic::new(
        generated::planar3r_sin_sq::Solver::default(),
        nalgebra::Const::<3>,
        nalgebra::Const::<2>,
    )
    .expect("adapter");
    let numeric = laws.build(Law::ExtendedJacobianNumeric, &LawSettings::default()).expect("law");
    let mut g = c.benchmark_group("trajectory/planar3r_circle_10_cycles_rk4_1khz");
    g.sample_size(10);
    g.bench_function("generated", |b| {
        b.iter(|| black_box(simulate(&generated, laws.model(), &path, &q0, &options).expect("run")))
    });
    g.bench_function("extended_jacobian_numeric", |b| {
        b.iter(|| {
            black_box(simulate(numeric.as_ref(), laws.model(), &path, &q0, &options).expect("run"))
        })
    });
    g.finish();
}

/// The guarded `Solver::solve` (q̇ with the singularity measures checked, issue 17) against the
/// bare `qdot` on one ring of 64 regular inputs: the price of the guard.
fn guard<const N: usize, const M: usize>(
    c: &mut Criterion,
    name: &str,
    qdot: Kernel<N, M>,
    solve: impl Fn(&[f64; N], &[f64; M]) -> Result<[f64; N], kinsym::solve::SolveError>,
) {
    let mut rng = Rng(0x6a09_e667_f3bc_c908);
    let mut ring: Vec<([f64; N], [f64; M])> = Vec::new();
    while ring.len() < 64 {
        let q: [f64; N] = std::array::from_fn(|_| rng.range(-2.5, 2.5));
        let x: [f64; M] = std::array::from_fn(|_| rng.range(-0.5, 0.5));
        if solve(&q, &x).is_ok() {
            ring.push((q, x));
        }
    }
    let mut g = c.benchmark_group(format!("guard/{name}"));
    let mut i = 0;
    g.bench_function("qdot", |b| {
        b.iter(|| {
            i = (i + 1) % ring.len();
            let (q, x) = &ring[i];
            black_box(qdot(black_box(q), black_box(x)))
        })
    });
    let mut i = 0;
    g.bench_function("solver_solve", |b| {
        b.iter(|| {
            i = (i + 1) % ring.len();
            let (q, x) = &ring[i];
            black_box(solve(black_box(q), black_box(x)))
        })
    });
    g.finish();
}

fn bench(c: &mut Criterion) {
    use generated::*;
    let planar3r = planar3r_sin_sq::Solver::default();
    guard::<3, 2>(c, "planar3r_sin_sq", planar3r_sin_sq::qdot, |q, x| planar3r.solve(q, x));
    let iiwa7 = iiwa7_joint_centering::Solver::default();
    guard::<7, 6>(c, "iiwa7_joint_centering", iiwa7_joint_centering::qdot, |q, x| {
        iiwa7.solve(q, x)
    });
    group::<3, 2>(c, "planar3r_sin_sq", planar3r_sin_sq::qdot, &planar3r_sin_sq::Solver::default());
    group::<3, 2>(
        c,
        "planar3r_manipulability",
        planar3r_manipulability::qdot,
        &planar3r_manipulability::Solver::default(),
    );
    group::<4, 3>(
        c,
        "wrist4_manipulability",
        wrist4_manipulability::qdot,
        &wrist4_manipulability::Solver::default(),
    );
    group::<7, 6>(
        c,
        "iiwa7_joint_centering",
        iiwa7_joint_centering::qdot,
        &iiwa7_joint_centering::Solver::default(),
    );
    group::<4, 2>(c, "planar4r_sin_sq", planar4r_sin_sq::qdot, &planar4r_sin_sq::Solver::default());
    trajectory(c);
}

#[allow(missing_docs, reason = "generated by criterion_group!")]
mod criterion_group {
    criterion::criterion_group!(benches, super::bench);
}
use criterion_group::benches;
criterion_main!(benches);
