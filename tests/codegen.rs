//! The generated solvers against the interpreter: every output of every module of `generated/`
//! equals the evaluation of the same derivation by kinsym's tape at 10 000 random
//! configurations; the hot functions contain no branch, loop or panic; emission is
//! deterministic; and the planar solvers' sources are snapshotted for review.

use std::path::Path;

use kinsym::emit::{self, SolverSpec};
use kinsym::evaluator::Evaluator;
use kinsym::Graph;
use syn::visit::Visit;

/// A small deterministic generator (xorshift), so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

fn spec(name: &str) -> SolverSpec {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots");
    let text = std::fs::read_to_string(dir.join(format!("{name}.toml"))).unwrap();
    toml_spec(&text)
}

fn toml_spec(text: &str) -> SolverSpec {
    // The specs are TOML; kinsym's emitter reads them with serde.
    kinsym::emit::parse_spec(text).unwrap()
}

fn evaluator(name: &str) -> (Graph, Evaluator) {
    let mut g = Graph::new();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots");
    let d = emit::derive_spec(&mut g, &spec(name), &dir).unwrap();
    let ev = Evaluator::new(&g, &d, &[]).unwrap();
    (g, ev)
}

/// `|a − b| ≤ tol · scale`.
#[track_caller]
fn check(what: &str, a: f64, b: f64, scale: f64, tol: f64) {
    assert!((a - b).abs() <= tol * scale, "{what}: {a} vs {b} (scale {scale})");
}

/// Compares one generated module with the interpreter at 10 000 configurations.
macro_rules! equivalence {
    ($test:ident, $module:ident, $n:literal, $m:literal) => {
        #[test]
        fn $test() {
            use generated::$module as solver;
            let (_g, ev) = evaluator(stringify!($module));
            let mut rng = Rng(0x2545_f491_4f6c_dd1d);
            let mut compared = 0;
            for _ in 0..10_000 {
                let q: [f64; $n] = std::array::from_fn(|_| rng.range(-3.0, 3.0));
                let xdot: [f64; $m] = std::array::from_fn(|_| rng.range(-1.0, 1.0));
                let e = ev.at(&q, &xdot).unwrap();
                // Entries are sums of O(1) products: relative to the largest magnitude in the
                // quantity, rounding differences are ~1e-15; 1e-12 leaves a wide margin.
                let jac = solver::jacobian(&q);
                let js = e.jacobian.amax().max(1.0);
                for i in 0..$m {
                    for j in 0..$n {
                        check("J", jac[i][j], e.jacobian[(i, j)], js, 1e-12);
                    }
                }
                let je = solver::extended_jacobian(&q);
                let jes = e.extended_jacobian.amax().max(1.0);
                for i in 0..$n {
                    for j in 0..$n {
                        check("J_e", je[i][j], e.extended_jacobian[(i, j)], jes, 1e-12);
                    }
                }
                let gc = solver::constraint(&q);
                for (k, &v) in gc.iter().enumerate() {
                    check("G", v, e.constraint[k], e.constraint_grad.amax().max(1.0), 1e-12);
                }
                check("g", solver::objective(&q), e.g, e.g.abs().max(1.0), 1e-12);
                let (qd, det) = solver::qdot(&q, &xdot);
                // det J_e is a sum of n-fold products of entries: scale by Hadamard's bound.
                let (_, _, bound) = solver::qdot_with_bound(&q, &xdot);
                check("det J_e", det, e.det_je, bound, 1e-12);
                // q̇ only away from singularities, where both solves are well conditioned:
                // the error of either is then ≲ cond(J_e)·ε, and cond ≤ n/(relative det).
                let relative = det.abs() / bound;
                if relative < 1e-3 {
                    continue;
                }
                let reference = e.qdot["extended_jacobian"].as_ref().unwrap();
                let scale = reference.iter().fold(1.0f64, |a, x| a.max(x.abs()));
                for i in 0..$n {
                    check("q̇", qd[i], reference[i], scale, 1e-12 / relative);
                }
                compared += 1;
            }
            assert!(compared > 5_000, "only {compared} non-singular samples");
        }
    };
}

equivalence!(planar3r_sin_sq_matches_the_interpreter, planar3r_sin_sq, 3, 2);
equivalence!(planar3r_manipulability_matches_the_interpreter, planar3r_manipulability, 3, 2);
equivalence!(planar4r_sin_sq_matches_the_interpreter, planar4r_sin_sq, 4, 2);
equivalence!(wrist4_manipulability_matches_the_interpreter, wrist4_manipulability, 4, 3);
equivalence!(iiwa7_joint_centering_matches_the_interpreter, iiwa7_joint_centering, 7, 6);
// The scaling series of the benches: redundancy 3 to 6.
equivalence!(planar5r_sin_sq_matches_the_interpreter, planar5r_sin_sq, 5, 2);
equivalence!(planar6r_sin_sq_matches_the_interpreter, planar6r_sin_sq, 6, 2);
equivalence!(planar7r_sin_sq_matches_the_interpreter, planar7r_sin_sq, 7, 2);
equivalence!(planar8r_sin_sq_matches_the_interpreter, planar8r_sin_sq, 8, 2);

/// x mod 2π in (−π, π], computed with 60 digits (mpmath) and rounded, for the large-angle tests.
const REDUCED_BY_HAND: [(f64, f64); 3] =
    [(1e8, 1.9426951345040144), (1e12, -0.6576247591367864), (1e20, -0.7013521577153454)];

/// See: issue #14, defect 5. Generated code takes one `sin_cos` per joint of the joint value
/// itself and builds angle sums by the addition formulas, so a joint that has turned many times
/// loses nothing: with any one joint at 1e8, 1e12 or 1e20, every kernel gives what it gives with
/// that joint reduced by hand, to rounding (the two sines differ by an ulp; q̇ amplifies that
/// by cond(J_e), below 1e2 at this configuration).
macro_rules! large_angles {
    ($test:ident, $module:ident, $n:literal, $m:literal) => {
        #[test]
        fn $test() {
            use generated::$module as solver;
            let base: [f64; $n] =
                std::array::from_fn(|i| [0.3, 0.7, -0.4, 0.5, 1.1, -0.8, 0.2, 0.6][i]);
            let xdot: [f64; $m] = std::array::from_fn(|i| [0.1, -0.2, 0.3][i]);
            let max = |v: &[f64]| v.iter().fold(1.0f64, |a, x| a.max(x.abs()));
            for joint in 0..$n {
                for (big, reduced) in REDUCED_BY_HAND {
                    let (mut q, mut hand) = (base, base);
                    q[joint] = big;
                    hand[joint] = reduced;
                    let what = |name: &str| format!("{name}, q{} = {big:e}", joint + 1);
                    let (qd, det, bound) = solver::qdot_with_bound(&q, &xdot);
                    let (qd_hand, det_hand, _) = solver::qdot_with_bound(&hand, &xdot);
                    for i in 0..$n {
                        check(&what("q̇"), qd[i], qd_hand[i], max(&qd_hand), 1e-13);
                    }
                    check(&what("det J_e"), det, det_hand, bound, 1e-14);
                    let (je, je_hand) =
                        (solver::extended_jacobian(&q), solver::extended_jacobian(&hand));
                    let flat: Vec<f64> = je_hand.iter().flatten().copied().collect();
                    for (a, b) in je.iter().flatten().zip(&flat) {
                        check(&what("J_e"), *a, *b, max(&flat), 1e-14);
                    }
                    let (g, g_hand) = (solver::constraint(&q), solver::constraint(&hand));
                    for (a, b) in g.iter().zip(&g_hand) {
                        check(&what("G"), *a, *b, max(&flat), 1e-14);
                    }
                    check(&what("g"), solver::objective(&q), solver::objective(&hand), 1.0, 1e-14);
                }
            }
        }
    };
}

large_angles!(planar3r_sin_sq_keeps_large_angles, planar3r_sin_sq, 3, 2);
large_angles!(planar3r_manipulability_keeps_large_angles, planar3r_manipulability, 3, 2);
large_angles!(planar4r_sin_sq_keeps_large_angles, planar4r_sin_sq, 4, 2);
large_angles!(wrist4_manipulability_keeps_large_angles, wrist4_manipulability, 4, 3);
large_angles!(planar8r_sin_sq_keeps_large_angles, planar8r_sin_sq, 8, 2);

#[test]
fn safe_wrapper_rejects_singularities_and_non_finite_input() {
    use generated::planar3r_sin_sq::{qdot, Solver};
    let solver = Solver::default();
    assert!(solver.solve(&[0.1, f64::NAN, 0.2], &[0.1, 0.0]).is_err());
    // Stretched out (q2 = q3 = 0): a kinematic singularity, det J_e = 0.
    let (_, det) = qdot(&[0.3, 0.0, 0.0], &[0.1, 0.2]);
    assert!(det.abs() < 1e-12);
    assert!(solver.solve(&[0.3, 0.0, 0.0], &[0.1, 0.2]).is_err());
    // An ordinary configuration on the q2 = q3 branch.
    let qd = solver.solve(&[0.3, 0.8, 0.8], &[0.1, 0.2]).unwrap();
    assert!(qd.iter().all(|x| x.is_finite()));
}

/// Finds anything in a function body that can branch, loop or panic.
#[derive(Default)]
struct Forbidden(Vec<String>);

impl<'ast> Visit<'ast> for Forbidden {
    fn visit_expr(&mut self, e: &'ast syn::Expr) {
        let bad = match e {
            syn::Expr::If(_) => Some("if"),
            syn::Expr::Match(_) => Some("match"),
            syn::Expr::Loop(_) => Some("loop"),
            syn::Expr::While(_) => Some("while"),
            syn::Expr::ForLoop(_) => Some("for"),
            syn::Expr::Try(_) => Some("?"),
            syn::Expr::Macro(_) => Some("macro"),
            syn::Expr::Index(_) => Some("indexing"),
            syn::Expr::Closure(_) => Some("closure"),
            syn::Expr::MethodCall(m)
                if ["unwrap", "expect"].contains(&m.method.to_string().as_str()) =>
            {
                Some("unwrap/expect")
            }
            _ => None,
        };
        if let Some(b) = bad {
            self.0.push(b.to_owned());
        }
        syn::visit::visit_expr(self, e);
    }
    fn visit_macro(&mut self, m: &'ast syn::Macro) {
        self.0.push(format!(
            "macro {}",
            m.path.segments.last().map(|s| s.ident.to_string()).unwrap_or_default()
        ));
    }
}

const HOT: [&str; 6] =
    ["qdot", "qdot_with_bound", "jacobian", "objective", "constraint", "extended_jacobian"];

fn emitted(name: &str) -> String {
    let mut g = Graph::new();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots");
    let s = spec(name);
    let d = emit::derive_spec(&mut g, &s, &dir).unwrap();
    emit::emit_rust(&mut g, &d, &s.name, &format!("robots/{name}.toml")).unwrap().0
}

const SOLVERS: [&str; 9] = [
    "planar3r_sin_sq",
    "planar3r_manipulability",
    "planar4r_sin_sq",
    "wrist4_manipulability",
    "iiwa7_joint_centering",
    "planar5r_sin_sq",
    "planar6r_sin_sq",
    "planar7r_sin_sq",
    "planar8r_sin_sq",
];

#[test]
fn hot_functions_are_branch_free() {
    for name in SOLVERS {
        let file = syn::parse_file(&emitted(name)).unwrap();
        let mut found = 0;
        for item in &file.items {
            let syn::Item::Fn(f) = item else { continue };
            if !HOT.contains(&f.sig.ident.to_string().as_str()) {
                continue;
            }
            found += 1;
            let mut v = Forbidden::default();
            v.visit_block(&f.block);
            assert!(v.0.is_empty(), "{name}::{}: {:?}", f.sig.ident, v.0);
        }
        assert_eq!(found, HOT.len(), "{name}: hot functions missing");
    }
    // The checker itself finds what it must.
    let bad: syn::Block = syn::parse_quote!({
        let x = if a { 1.0 } else { v[0] };
        x.unwrap()
    });
    let mut v = Forbidden::default();
    v.visit_block(&bad);
    assert_eq!(v.0, ["if", "indexing", "unwrap/expect"]);
}

/// Emission is byte-deterministic in every language and form: two emissions from fresh graphs
/// give the same bytes (the Rust module in f64 and f32, with std and without; the C header in
/// double and float). `c_header.rs` checks, for every preset, that the header the build script
/// wrote in another process is the one emitted there.
#[test]
fn emission_is_deterministic() {
    use emit::{Float, Target};
    let every = |name: &str| -> Vec<String> {
        let mut g = Graph::new();
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots");
        let s = spec(name);
        let d = emit::derive_spec(&mut g, &s, &dir).unwrap();
        let mut out = Vec::new();
        for float in Float::ALL {
            for no_std in [false, true] {
                let target = Target { float, no_std };
                out.push(emit::emit_rust_for(&mut g, &d, &s.name, "robots", target).unwrap().0);
            }
            out.push(emit::c::emit_c(&mut g, &d, &s.name, float).unwrap());
        }
        out
    };
    for name in ["planar3r_sin_sq", "planar4r_sin_sq"] {
        let (a, b) = (every(name), every(name));
        assert_eq!(a.len(), 6);
        for (i, (a, b)) in a.iter().zip(&b).enumerate() {
            assert!(a == b, "{name}: form {i} differs between two emissions");
        }
        // The forms differ from each other (each option changes the output).
        for i in 0..a.len() {
            for j in i + 1..a.len() {
                assert_ne!(a[i], a[j], "{name}: forms {i} and {j}");
            }
        }
    }
}

#[test]
fn planar_sources_are_reviewable() {
    for name in ["planar3r_sin_sq", "planar3r_manipulability", "planar4r_sin_sq"] {
        insta::assert_snapshot!(format!("generated_{name}"), emitted(name));
    }
}

#[path = "../benches/hand_planar3r.rs"]
mod hand;

#[test]
fn hand_written_floor_agrees_with_the_generated_solver() {
    // The bench's hand-written q̇ must be the same function, or the comparison means nothing.
    let mut rng = Rng(0x5eed);
    for _ in 0..10_000 {
        let q: [f64; 3] = std::array::from_fn(|_| rng.range(-3.0, 3.0));
        let xdot: [f64; 2] = std::array::from_fn(|_| rng.range(-1.0, 1.0));
        let (a, da) = hand::qdot(&q, &xdot);
        let (b, db) = generated::planar3r_sin_sq::qdot(&q, &xdot);
        let (_, _, bound) = generated::planar3r_sin_sq::qdot_with_bound(&q, &xdot);
        check("det", da, db, bound, 1e-12);
        let relative = db.abs() / bound;
        if relative > 1e-3 {
            let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            for i in 0..3 {
                check("q̇", a[i], b[i], scale, 1e-12 / relative);
            }
        }
    }
}

#[test]
fn generated_qdot_equals_the_numeric_extended_jacobian() {
    use kinsym::solve::{Law, LawSettings, Laws};
    use nalgebra::DVector;
    // The baseline differentiates f and g numerically (finite differences of finite
    // differences for ∂G/∂q, good to ~1e-7 relative), and solving J_e amplifies that by up to
    // cond(J_e) ≲ n / (|det J_e| / Hadamard bound). So the tolerance is 1e-7 over the relative
    // determinant: an independent check of the whole symbolic pipeline, far above rounding yet
    // far below any real error (a wrong ∂G/∂q entry changes q̇ at order 1).
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/robots");
    let mut g = Graph::new();
    let d = emit::derive_spec(&mut g, &spec("planar3r_sin_sq"), &dir).unwrap();
    let laws = Laws::new(&g, &d, &[]).unwrap();
    let numeric = laws.build(Law::ExtendedJacobianNumeric, &LawSettings::default()).unwrap();
    let mut rng = Rng(0xfeed);
    let mut compared = 0;
    for _ in 0..500 {
        let q: [f64; 3] = std::array::from_fn(|_| rng.range(-3.0, 3.0));
        let xdot: [f64; 2] = std::array::from_fn(|_| rng.range(-1.0, 1.0));
        let (qd, det) = generated::planar3r_sin_sq::qdot(&q, &xdot);
        let (_, _, bound) = generated::planar3r_sin_sq::qdot_with_bound(&q, &xdot);
        let relative = det.abs() / bound;
        if relative < 1e-2 {
            continue;
        }
        let Ok(reference) =
            numeric.qdot(&DVector::from_row_slice(&q), &DVector::from_row_slice(&xdot))
        else {
            continue;
        };
        let scale = reference.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        for i in 0..3 {
            check("q̇ vs numeric", qd[i], reference[i], scale, 1e-7 / relative);
        }
        compared += 1;
    }
    assert!(compared > 300, "only {compared} comparisons");
}

/// The size estimate behind `emit::check_size` follows the tables Cramer's rule builds: the
/// nodes created for det and the cofactor numerators of a symbolic n×n matrix (m = 2 task rows)
/// are within a small factor of `cramer_products`, and grow from n to n + 1 as it does.
#[test]
fn cramer_size_estimate_tracks_the_built_tables() {
    let mut built = Vec::new();
    for n in [6usize, 7, 8] {
        let mut g = kinsym::Graph::new();
        let a: Vec<Vec<kinsym::ExprId>> =
            (0..n).map(|i| (0..n).map(|j| g.symbol(&format!("a{i}_{j}"))).collect()).collect();
        let xdot: Vec<kinsym::ExprId> = (0..2).map(|j| g.symbol(&format!("x{j}"))).collect();
        let before = g.len();
        let _ = kinsym::matrix::det(&mut g, &a);
        let _ = emit::cramer_numerators(&mut g, &a, &xdot);
        let nodes = (g.len() - before) as f64;
        let estimate = emit::cramer_products(n, 2) as f64;
        assert!(
            (0.5..3.0).contains(&(nodes / estimate)),
            "n = {n}: {nodes} nodes, estimate {estimate}"
        );
        built.push((nodes, estimate));
    }
    for w in built.windows(2) {
        let (grown, predicted) = (w[1].0 / w[0].0, w[1].1 / w[0].1);
        assert!((grown / predicted - 1.0).abs() < 0.2, "grew ×{grown}, estimate ×{predicted}");
    }
}

/// Solvers past the budget are refused with the numbers, before any work: a 12-joint arm with a
/// 3-dimensional task (r = 9) is emitted, a planar 13R is not; r = 1 needs no tables and is
/// never refused for its size.
#[test]
fn emit_refuses_cramer_tables_past_the_budget() {
    assert!(emit::check_size(12, 3).is_ok());
    let e = emit::check_size(13, 2).unwrap_err();
    assert!(
        matches!(e, emit::EmitError::TooLarge { dof: 13, redundancy: 11, products: 159_744 }),
        "{e}"
    );
    assert!(e.to_string().contains("use the interpreted laws"), "{e}");
    assert!(emit::check_size(20, 19).is_ok());
    assert!(emit::check_size(20, 6).is_err());
}
