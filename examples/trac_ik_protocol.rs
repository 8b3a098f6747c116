//! Position-level IK under TRAC-IK's benchmark protocol, on the KUKA LBR iiwa 14 R820 and the
//! Franka Emika Panda (URDFs in `tests/data/`):
//!
//! - 10 000 joint configurations drawn uniformly within the joint limits (fixed seed);
//! - target = their forward kinematics, full 6-D pose;
//! - solved when every component of the position error (m) and of the rotation-vector error
//!   (rad) is at most 1e-5, both in the target's frame;
//! - at most 5 ms per query, every query seeded at the midpoint of the limits;
//! - mean times include failures, which run to the budget.
//!
//! Three solvers: the generated `ik` (`generated::<arm>_<objective>::ik`), the same algorithm on
//! the interpreted derivation (`kinsym::ik::DynamicIk`), and a KDL-style pseudoinverse Newton
//! (`kinsym::ik::pinv_newton` on the generated kernels: `ChainIkSolverPos_NR_JL`'s method).
//! Every solved answer is checked by the interpreted forward kinematics (tapes of the symbolic
//! model, a second implementation) to be within tolerance and within the limits.
//!
//! Run: `cargo run --release --example trac_ik_protocol` (optionally a query count as argument);
//! it prints the table of BENCHMARKS.md.

use std::time::Instant;

use kinsym::ik::batch::Summary;
use kinsym::ik::{pinv_newton, DynamicIk, IkError, IkOptions, IkSolution, Kernels, Method, Pose};
use kinsym::problem::ProblemSpec;
use kinsym::Graph;

/// The benches' deterministic generator (xorshift), for the configurations.
#[path = "../benches/rng.rs"]
mod rng;
use rng::Rng;

/// One arm and objective: its URDF, ends, and generated module's kernels and `ik`.
struct Arm<K> {
    name: &'static str,
    urdf: &'static str,
    base: &'static str,
    tip: &'static str,
    objective: &'static str,
    kernels: K,
}

/// A row of the table.
struct Row {
    solver: String,
    summary: Summary,
}

fn interpreted(arm: &Arm<impl Sized>) -> DynamicIk {
    let mut graph = Graph::new();
    let spec = ProblemSpec {
        robot: arm.urdf.into(),
        base: Some(arm.base.into()),
        tip: Some(arm.tip.into()),
        objective: arm.objective.into(),
        ..Default::default()
    };
    let loaded = match spec.derive(&mut graph) {
        Ok(l) => l,
        Err(e) => panic!("{}: {e}", arm.urdf),
    };
    match DynamicIk::new(&graph, &loaded.derivation, &[]) {
        Ok(ik) => ik,
        Err(e) => panic!("{}: {e}", arm.urdf),
    }
}

/// Times `solve` on every target; checks each solved answer with `check`.
fn run<const N: usize>(
    solver: &str,
    targets: &[[[f64; 4]; 4]],
    solve: impl Fn(&[[f64; 4]; 4]) -> Result<IkSolution<N>, IkError>,
    check: &DynamicIk,
    limits: &[(f64, f64); N],
) -> Row {
    let mut times = Vec::with_capacity(targets.len());
    let mut outcomes = Vec::with_capacity(targets.len());
    for target in targets {
        let start = Instant::now();
        let result = solve(target);
        times.push(start.elapsed().as_secs_f64());
        let outcome = result.ok().map(|s| {
            verify(check, target, &s, limits);
            s.extremal
        });
        outcomes.push(outcome);
    }
    Row { solver: solver.to_owned(), summary: Summary::of(&times, &outcomes) }
}

/// The answer is within 1e-5 per component by the interpreted forward kinematics, and within
/// the limits.
fn verify<const N: usize>(
    check: &DynamicIk,
    target: &[[f64; 4]; 4],
    s: &IkSolution<N>,
    limits: &[(f64, f64); N],
) {
    let flat: Vec<f64> = target.iter().flatten().copied().collect();
    let once = IkOptions { max_iterations: 1, time_limit: f64::INFINITY, ..IkOptions::default() };
    // A pseudoinverse Newton started at the answer does no iteration when the answer is within
    // tolerance by the interpreted kinematics.
    match check.solve(Method::PinvNewton, &flat, &s.q, &once) {
        Ok(c) if c.iterations == 0 => {}
        other => {
            panic!("an answer counted as solved fails the independent check: {s:?}: {other:?}")
        }
    }
    assert!(s.q.iter().zip(limits).all(|(v, (lo, hi))| lo <= v && v <= hi), "{s:?}");
}

/// A generated 7-joint pose solver's `ik`.
type PoseIk = fn(&[[f64; 4]; 4], &[f64; 7], &IkOptions) -> Result<IkSolution<7>, IkError>;

fn arm_rows<K: Kernels<7, 6, Task = Pose>>(
    arm: &Arm<K>,
    ik: PoseIk,
    count: usize,
    baseline: bool,
) -> Vec<Row> {
    let limits = arm.kernels.limits();
    let mut rng = Rng(0x7ac1_0000 + arm.name.len() as u64);
    let targets: Vec<[[f64; 4]; 4]> = (0..count)
        .map(|_| arm.kernels.forward(&limits.map(|(lo, hi)| rng.range(lo, hi))))
        .collect();
    let seed = limits.map(|(lo, hi)| 0.5 * (lo + hi));
    let options = IkOptions::default();
    let check = interpreted(arm);
    let mut rows = vec![
        run("generated `ik`", &targets, |t| ik(t, &seed, &options), &check, &limits),
        run(
            "interpreted (same algorithm)",
            &targets,
            |t| {
                let flat: Vec<f64> = t.iter().flatten().copied().collect();
                check
                    .solve(Method::Extended, &flat, &seed, &options)
                    .map(|s| s.sized().unwrap_or_else(|| panic!("{} joints, not 7", s.q.len())))
            },
            &check,
            &limits,
        ),
    ];
    if baseline {
        rows.push(run(
            "pseudoinverse Newton (KDL's method)",
            &targets,
            |t| pinv_newton(&arm.kernels, t, &seed, &options),
            &check,
            &limits,
        ));
    }
    rows
}

fn main() {
    let count: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let mut table = Vec::new();
    macro_rules! arm {
        ($module:ident, $name:literal, $urdf:literal, $base:literal, $tip:literal, $objective:literal, $baseline:expr) => {{
            use generated::$module as m;
            let arm = Arm {
                name: $name,
                urdf: $urdf,
                base: $base,
                tip: $tip,
                objective: $objective,
                kernels: m::IkKernels,
            };
            eprintln!("{} with {}: {count} queries …", $name, $objective);
            for row in arm_rows(&arm, m::ik, count, $baseline) {
                table.push(($name, $objective, row));
            }
        }};
    }
    arm!(
        iiwa14_joint_centering,
        "KUKA LBR iiwa 14 R820",
        "tests/data/iiwa14_r820.urdf",
        "iiwa_link_0",
        "iiwa_link_ee",
        "joint_centering",
        true
    );
    arm!(
        iiwa14_manipulability2,
        "KUKA LBR iiwa 14 R820",
        "tests/data/iiwa14_r820.urdf",
        "iiwa_link_0",
        "iiwa_link_ee",
        "manipulability2",
        false
    );
    arm!(
        panda_joint_centering,
        "Franka Emika Panda",
        "tests/data/panda.urdf",
        "panda_link0",
        "panda_link8",
        "joint_centering",
        true
    );
    arm!(
        panda_manipulability2,
        "Franka Emika Panda",
        "tests/data/panda.urdf",
        "panda_link0",
        "panda_link8",
        "manipulability2",
        false
    );
    println!(
        "| arm | objective | solver | solved | mean | median | p99 | G = 0 reached (of solved) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (arm, objective, row) in &table {
        let s = &row.summary;
        // The baseline ignores g: its objective column says so.
        let objective = if row.solver.starts_with("pseudo") { "(none)" } else { objective };
        println!(
            "| {arm} | {objective} | {} | {:.2} % ({}/{}) | {:.1} µs | {:.1} µs | {:.1} µs | {} |",
            row.solver,
            100.0 * s.rate(),
            s.solved,
            s.queries,
            s.mean * 1e6,
            s.median * 1e6,
            s.p99 * 1e6,
            if row.solver.starts_with("pseudo") {
                "—".to_owned()
            } else {
                format!("{:.2} %", 100.0 * s.extremal as f64 / s.solved.max(1) as f64)
            },
        );
    }
}
