//! Criterion benches of position-level IK under TRAC-IK's protocol (targets = poses of
//! configurations uniform within the limits, seed = the midpoint of the limits, 1e-5 per
//! component, 5 ms budget): the generated `ik` of the iiwa 14 R820 and the Panda with
//! `joint_centering` and `manipulability2`, and the KDL-style pseudoinverse Newton on the same
//! kernels. Each iteration solves the next target of a ring of 256, so the time per iteration
//! is the mean time per query (failures included). The solve rates and the tail are the
//! example's: `cargo run --release --example trac_ik_protocol` (BENCHMARKS.md).

use std::hint::black_box;

use criterion::{criterion_main, Criterion};
use kinsym::ik::{pinv_newton, IkOptions, Kernels, Pose};

#[path = "rng.rs"]
mod rng;
use rng::Rng;

/// A ring of 256 targets for `kernels` (fixed seed).
fn targets<K: Kernels<7, 6, Task = Pose>>(kernels: &K) -> Vec<[[f64; 4]; 4]> {
    let limits = kernels.limits();
    let mut rng = Rng(0x1c0f_fee5);
    (0..256).map(|_| kernels.forward(&limits.map(|(lo, hi)| rng.range(lo, hi)))).collect()
}

fn bench_ik(c: &mut Criterion) {
    let options = IkOptions::default();
    let mut group = c.benchmark_group("ik");
    macro_rules! arm {
        ($module:ident, $baseline:expr) => {{
            use generated::$module as m;
            let ring = targets(&m::IkKernels);
            let seed = m::LIMITS.map(|(lo, hi)| 0.5 * (lo + hi));
            let mut i = 0;
            group.bench_function(concat!("generated/", stringify!($module)), |b| {
                b.iter(|| {
                    i = (i + 1) % ring.len();
                    black_box(m::ik(black_box(&ring[i]), &seed, &options).ok())
                })
            });
            if $baseline {
                let mut i = 0;
                group.bench_function(concat!("pinv_newton/", stringify!($module)), |b| {
                    b.iter(|| {
                        i = (i + 1) % ring.len();
                        black_box(
                            pinv_newton(&m::IkKernels, black_box(&ring[i]), &seed, &options).ok(),
                        )
                    })
                });
            }
        }};
    }
    arm!(iiwa14_joint_centering, true);
    arm!(iiwa14_manipulability2, false);
    arm!(panda_joint_centering, true);
    arm!(panda_manipulability2, false);
    group.finish();
}

fn benches() {
    let mut c = Criterion::default().configure_from_args();
    bench_ik(&mut c);
}

criterion_main!(benches);
