//! The extended-Jacobian derivation against the paper: Table 4.1 with its misprints corrected
//! (compared by canonical form, not text), Example 4.1's w² = |n_J|², Prop. 4.2's
//! det J_e = ±∂G/∂q·n_J, and the numeric identities J·n_J = 0, J_e q̇ = [ẋ; 0] and
//! (4.3) = (5.2)–(5.3) for every preset.

use kinsym::derivation::{Derivation, NullSpace};
use kinsym::evaluator::Evaluator;
use kinsym::expr::{ExprId, Graph};
use kinsym::kinematics::Chain;
use kinsym::objective::Objective;
use kinsym::{parse, simplify};

fn derive(g: &mut Graph, robot: &str, objective: &str) -> Derivation {
    let (chain, task) = Chain::preset(g, robot).unwrap();
    let model = chain.model(g, task).unwrap();
    Derivation::new(g, model, Objective::parse(objective).unwrap()).unwrap()
}

#[track_caller]
fn same(g: &mut Graph, a: ExprId, text: &str) -> bool {
    let b = parse::parse(g, text).unwrap();
    simplify::equivalent(g, a, b).unwrap()
}

/// Table 4.1 as printed (θ written q), and as corrected: the table lists the gradient of G/2;
/// f23 is printed `f_3 cos(…)`; in G1 the last term's r1 r2 must be r1 r3; in G2 the 1st, 4th
/// and 5th terms' r1 r2 must be r1 r3 (DESIGN.md §1, re-derived by hand in the comments of
/// this file's history and by the test below).
const TABLE_4_1_CORRECTED: [(&str, &str); 8] = [
    ("f11", "-r1*sin(q1) - r2*sin(q1+q2) - r3*sin(q1+q2+q3)"),
    ("f12", "-r2*sin(q1+q2) - r3*sin(q1+q2+q3)"),
    ("f13", "-r3*sin(q1+q2+q3)"),
    ("f21", "r1*cos(q1) + r2*cos(q1+q2) + r3*cos(q1+q2+q3)"),
    ("f22", "r2*cos(q1+q2) + r3*cos(q1+q2+q3)"),
    ("f23", "r3*cos(q1+q2+q3)"),
    (
        "G1",
        "r1*r3*(sin(q2)^2 - cos(q2)^2)*sin(q2+q3) - r1*r3*sin(q2)*cos(q2)*cos(q2+q3) \
         + r2*r3*(sin(q2)^2 - cos(q2)^2)*sin(q3) + r1*r2*cos(q2)*sin(q3)*cos(q3) \
         + r1*r3*sin(q3)*cos(q3)*cos(q2+q3)",
    ),
    (
        "G2",
        "-r1*r3*sin(q2)*cos(q2)*cos(q2+q3) - r2*r3*sin(q2)*cos(q2)*cos(q3) \
         - r1*r2*sin(q2)*(sin(q3)^2 - cos(q3)^2) + r1*r3*sin(q3)*cos(q3)*cos(q2+q3) \
         - r1*r3*(sin(q3)^2 - cos(q3)^2)*sin(q2+q3)",
    ),
];

/// The entries as the paper prints them (only those that differ from the corrected ones).
const TABLE_4_1_PRINTED: [(&str, &str); 2] = [
    (
        "G1",
        "r1*r3*(sin(q2)^2 - cos(q2)^2)*sin(q2+q3) - r1*r3*sin(q2)*cos(q2)*cos(q2+q3) \
         + r2*r3*(sin(q2)^2 - cos(q2)^2)*sin(q3) + r1*r2*cos(q2)*sin(q3)*cos(q3) \
         + r1*r2*sin(q3)*cos(q3)*cos(q2+q3)",
    ),
    (
        "G2",
        "-r1*r2*sin(q2)*cos(q2)*cos(q2+q3) - r2*r3*sin(q2)*cos(q2)*cos(q3) \
         - r1*r2*sin(q2)*(sin(q3)^2 - cos(q3)^2) + r1*r2*sin(q3)*cos(q3)*cos(q2+q3) \
         - r1*r2*(sin(q3)^2 - cos(q3)^2)*sin(q2+q3)",
    ),
];

#[test]
fn table_4_1_corrected_equals_the_derivation() {
    let mut g = Graph::new();
    let d = derive(&mut g, "planar:r1,r2,r3", "sin_sq(2,3)");
    let je = d.extension.extended_jacobian.clone();
    let half = kinsym::Rational::new(1, 2).unwrap();
    // ∂G/∂q1 = 0: the first entry of the last row of J_e.
    let s = simplify::simplify(&mut g, je[2][0]).unwrap();
    assert_eq!(s, g.int(0));
    for (name, text) in TABLE_4_1_CORRECTED {
        let derived = match name {
            "G1" => g.scale_by(half.clone(), je[2][1]),
            "G2" => g.scale_by(half.clone(), je[2][2]),
            _ => {
                let (i, j) = (name.as_bytes()[1] - b'1', name.as_bytes()[2] - b'1');
                je[i as usize][j as usize]
            }
        };
        assert!(same(&mut g, derived, text), "{name} differs from the corrected table");
    }
    // The printed G1 and G2 are wrong for general lengths…
    for (name, text) in TABLE_4_1_PRINTED {
        let derived = g.scale_by(half.clone(), if name == "G1" { je[2][1] } else { je[2][2] });
        assert!(!same(&mut g, derived, text), "{name} as printed should differ");
    }
}

#[test]
fn table_4_1_as_printed_holds_for_unit_links() {
    // …but right for r1 = r2 = r3 = 1, the lengths of Example 4.3.
    let mut g = Graph::new();
    let d = derive(&mut g, "planar3r", "sin_sq(2,3)");
    let half = kinsym::Rational::new(1, 2).unwrap();
    let je = d.extension.extended_jacobian.clone();
    for (name, text) in TABLE_4_1_PRINTED {
        let unit = text.replace("r1", "1").replace("r2", "1").replace("r3", "1");
        let derived = g.scale_by(half.clone(), if name == "G1" { je[2][1] } else { je[2][2] });
        assert!(same(&mut g, derived, &unit), "{name} with unit links");
    }
}

#[test]
fn manipulability_squared_is_the_norm_of_n_j_and_det_je_is_prop_4_2() {
    let mut g = Graph::new();
    let d = derive(&mut g, "planar:r1,r2,r3", "manipulability2");
    let NullSpace::Vector(n) = &d.null_space else { panic!("r = 1 has a vector") };
    let sq: Vec<ExprId> = n.iter().map(|&x| g.pow(x, 2).unwrap()).collect();
    let norm2 = g.add(&sq);
    assert!(simplify::equivalent(&mut g, d.g, norm2).unwrap());
    assert!(simplify::equivalent(&mut g, d.det_jjt, norm2).unwrap());
    // det J_e = (−1)^(n+1) ∂G/∂q · n_J with n = 3.
    let dg = d.extension.constraint_grad[0].clone();
    let dot = kinsym::matrix::dot(&mut g, &dg, n);
    assert!(simplify::equivalent(&mut g, d.extension.det, dot).unwrap());
    // And n_J as DESIGN.md states it.
    for (c, text) in n.iter().zip([
        "r2*r3*sin(q3)",
        "-r3*(r1*sin(q2+q3) + r2*sin(q3))",
        "r1*(r2*sin(q2) + r3*sin(q2+q3))",
    ]) {
        assert!(same(&mut g, *c, text));
    }
}

/// A small deterministic generator (xorshift) so the configurations are reproducible.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn angle(&mut self) -> f64 {
        (self.next() * 2.0 - 1.0) * 3.0
    }
}

/// `|a − b| ≤ tol · max(1, |a|, |b|)`.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * 1f64.max(a.abs()).max(b.abs())
}

#[test]
fn every_preset_satisfies_the_identities_numerically() {
    let cases = [
        ("planar3r", "sin_sq(2,3)"),
        ("planar3r", "manipulability2"),
        ("planar:1,0.8,0.5", "manipulability"),
        ("planar4r", "sin_sq(2,3,4)"),
        ("wrist4", "manipulability2"),
        ("puma7", "joint_centering"),
        ("iiwa7", "manipulability2"),
    ];
    for (robot, objective) in cases {
        let mut g = Graph::new();
        let d = derive(&mut g, robot, objective);
        let ev = Evaluator::new(&g, &d, &[]).unwrap();
        let (n, m) = (ev.dof(), ev.task_dim());
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut checked = 0;
        let mut attempts = 0;
        while checked < 100 && attempts < 1000 {
            attempts += 1;
            let q: Vec<f64> = (0..n).map(|_| rng.angle()).collect();
            let xdot: Vec<f64> = (0..m).map(|_| rng.angle()).collect();
            let e = ev.at(&q, &xdot).unwrap();
            // J·Z = 0, relative to |J|·|Z|.
            let jz = &e.jacobian * &e.null_space;
            let scale = e.jacobian.norm() * e.null_space.norm();
            assert!(jz.norm() <= 1e-12 * scale.max(1e-300), "{robot}: J·Z = {jz}");
            // ∇g from g and ∂G/∂q from G by central differences: with h = 1e-6 the truncation
            // error is O(h²·|f'''|) ≈ 1e-12 and the rounding error O(ε·|f|/h) ≈ 1e-10·|f|, so
            // 1e-6 relative to the size of the values leaves two orders of margin.
            let h = 1e-6;
            for i in 0..n {
                let (mut lo, mut hi) = (q.clone(), q.clone());
                lo[i] -= h;
                hi[i] += h;
                let (el, eh) = (ev.at(&lo, &xdot).unwrap(), ev.at(&hi, &xdot).unwrap());
                let fd = (eh.g - el.g) / (2.0 * h);
                let scale = 1.0 + e.g.abs() + e.grad_g.iter().map(|x| x.abs()).fold(0.0, f64::max);
                assert!((fd - e.grad_g[i]).abs() <= 1e-6 * scale, "{robot}: ∂g/∂q{}", i + 1);
                for k in 0..e.constraint.len() {
                    let fd = (eh.constraint[k] - el.constraint[k]) / (2.0 * h);
                    let scale = 1.0 + e.constraint[k].abs() + e.constraint_grad.row(k).amax();
                    assert!(
                        (fd - e.constraint_grad[(k, i)]).abs() <= 1e-6 * scale,
                        "{robot}: ∂G{k}/∂q{}",
                        i + 1
                    );
                }
            }
            // Skip configurations near kinematic or algorithmic singularities.
            let (Ok(a), Ok(b)) = (&e.qdot["extended_jacobian"], &e.qdot["generalized_inverse"])
            else {
                continue;
            };
            let a = nalgebra::DVector::from_column_slice(a);
            let b = nalgebra::DVector::from_column_slice(b);
            // J_e q̇ = [ẋ; 0].
            let r = &e.extended_jacobian * &a;
            for i in 0..n {
                let target = if i < m { xdot[i] } else { 0.0 };
                assert!(
                    close(r[i], target, 1e-9 * e.extended_jacobian.norm() * a.norm().max(1.0)),
                    "{robot}: row {i}"
                );
            }
            // (4.3) = (5.2)–(5.3); both solve the same well-conditioned system.
            assert!(
                (&a - &b).norm() <= 1e-10 * a.norm().max(1.0) * (1.0 + e.extended_jacobian.norm()),
                "{robot}: {a} vs {b}"
            );
            // det J_e from its symbolic expression equals the numeric determinant.
            let det = e.extended_jacobian.determinant();
            assert!(close(e.det_je, det, 1e-8), "{robot}: det {} vs {det}", e.det_je);
            checked += 1;
        }
        assert_eq!(checked, 100, "{robot}: too many singular samples");
    }
}

/// The iiwa's first three axes meet at the shoulder, so under a position task the minor of J's
/// first three columns vanishes identically and the partitioned-adjugate basis on them has rank
/// one everywhere (and the flange's joint 7 moves no position: its cross product was zero).
/// The derivation builds Z on columns 1, 2, 4 instead: Z then has full rank r = 4 at random
/// configurations (its singular values, computed by nalgebra, not by kinsym), J·Z = 0, and the
/// extended Jacobian is regular and solved. (Found by a 60-digit SymPy cross-check, where J_e was
/// singular to 62 digits and kinsym had returned a q̇ made of rounding noise.)
#[test]
fn a_vanishing_leading_minor_moves_the_basis_to_other_columns() {
    let mut g = Graph::new();
    let (chain, _) = Chain::preset(&mut g, "iiwa7").unwrap();
    let model = chain.model(&mut g, kinsym::kinematics::Task::Position).unwrap();
    let first = {
        let mut minors = kinsym::matrix::Minors::new(model.jacobian.clone());
        minors.minor(&mut g, &[0, 1, 2])
    };
    let zero = g.int(0);
    assert_eq!(simplify::simplify(&mut g, first).unwrap(), zero, "the minor of columns 1–3");
    let d = Derivation::new(&mut g, model, Objective::parse("joint_centering").unwrap()).unwrap();
    assert_eq!(d.basis_columns, vec![0, 1, 3]);
    let ev = Evaluator::new(&g, &d, &[]).unwrap();
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut solved = 0;
    for _ in 0..20 {
        let q: Vec<f64> = (0..7).map(|_| rng.angle()).collect();
        let xdot: Vec<f64> = (0..3).map(|_| rng.angle()).collect();
        let e = ev.at(&q, &xdot).unwrap();
        let z = &e.null_space;
        assert_eq!(z.ncols(), 4);
        let jz = &e.jacobian * z;
        assert!(jz.norm() <= 1e-12 * e.jacobian.norm() * z.norm(), "J·Z = {jz}");
        let s = z.clone().singular_values();
        // Rank one before: σ₂/σ₁ at rounding level (5e-62 at 60 digits). Full rank now: all
        // four singular values far from it at random configurations.
        assert!(s.min() > 1e-6 * s.max(), "σ(Z) = {s}");
        if let Ok(qdot) = &e.qdot["extended_jacobian"] {
            let qdot = nalgebra::DVector::from_column_slice(qdot);
            let r = &e.extended_jacobian * &qdot;
            for i in 0..7 {
                let target = if i < 3 { xdot[i] } else { 0.0 };
                let tol = 1e-9 * e.extended_jacobian.norm() * qdot.norm().max(1.0);
                assert!(close(r[i], target, tol), "row {i}: {} vs {target}", r[i]);
            }
            solved += 1;
        }
    }
    assert!(solved >= 16, "only {solved} of 20 random configurations solved");
    // The finite-difference law builds its Z on the same columns: the same G, so the same q̇
    // up to its differencing error (~1e-7 relative, amplified by cond(J_e), here below 1e3).
    let laws = kinsym::solve::Laws::new(&g, &d, &[]).unwrap();
    let settings = kinsym::solve::LawSettings::default();
    let symbolic = laws.build(kinsym::solve::Law::ExtendedJacobian, &settings).unwrap();
    let numeric = laws.build(kinsym::solve::Law::ExtendedJacobianNumeric, &settings).unwrap();
    let mut agreed = 0;
    for _ in 0..10 {
        let q = nalgebra::DVector::from_fn(7, |_, _| rng.angle());
        let xdot = nalgebra::DVector::from_fn(3, |_, _| rng.angle());
        let (Ok(a), Ok(b)) = (symbolic.qdot(&q, &xdot), numeric.qdot(&q, &xdot)) else {
            continue;
        };
        assert!((&a - &b).norm() <= 1e-3 * a.norm().max(1.0), "{a} vs {b}");
        agreed += 1;
    }
    assert!(agreed >= 8, "the laws agreed at only {agreed} of 10 configurations");
}

/// Long arms: the constraint rows of a planar 12R's J_e are far from orthogonal, so its
/// Hadamard ratio falls below the 1e-10 threshold at well-conditioned configurations (1e-26 at
/// condition 1.4e3), where the laws used to report an algorithmic singularity. Wherever J_e
/// with unit rows is well conditioned (σ by nalgebra, independently of the laws), the symbolic
/// law now solves J_e q̇ = [ẋ; 0], and the sample does reach configurations of tiny Hadamard
/// ratio, so the test exercises the condition-number stage.
#[test]
fn long_arms_are_not_singular_where_their_extended_jacobian_is_well_conditioned() {
    let mut g = Graph::new();
    let (chain, task) = Chain::preset(&mut g, &format!("planar:{}", ["1"; 12].join(","))).unwrap();
    let model = chain.model(&mut g, task).unwrap();
    let d = Derivation::new(&mut g, model, Objective::parse("sin(q2)^2").unwrap()).unwrap();
    let ev = Evaluator::new(&g, &d, &[]).unwrap();
    let laws = kinsym::solve::Laws::new(&g, &d, &[]).unwrap();
    let settings = kinsym::solve::LawSettings::default();
    let symbolic = laws.build(kinsym::solve::Law::ExtendedJacobian, &settings).unwrap();
    let mut rng = Rng(0x6a09_e667_f3bc_c908);
    let (mut well, mut tiny_ratio) = (0, 0);
    for _ in 0..30 {
        let q: Vec<f64> = (0..12).map(|_| rng.angle() * 2.0 / 3.0).collect();
        let xdot = [0.3, -0.2];
        let e = ev.at(&q, &xdot).unwrap();
        let je = &e.extended_jacobian;
        let mut unit = je.clone();
        for mut row in unit.row_iter_mut() {
            let norm = row.norm();
            row /= norm;
        }
        let s = unit.singular_values();
        if s.min() / s.max() < 1e-6 {
            continue;
        }
        well += 1;
        if kinsym::solve::hadamard_ratio(je.determinant(), je) < 1e-10 {
            tiny_ratio += 1;
        }
        let qdot = e.qdot["extended_jacobian"].as_ref().expect("a well-conditioned J_e is solved");
        let qdot = nalgebra::DVector::from_column_slice(qdot);
        let r = je * &qdot;
        for i in 0..12 {
            let target = if i < 2 { xdot[i] } else { 0.0 };
            assert!(close(r[i], target, 1e-9 * je.norm() * qdot.norm().max(1.0)), "row {i}");
        }
        // The trajectory engine's law on the derivation's tape: the same test, the same q̇.
        let law = symbolic
            .qdot(
                &nalgebra::DVector::from_column_slice(&q),
                &nalgebra::DVector::from_column_slice(&xdot),
            )
            .expect("the symbolic law solves it too");
        assert!((&law - &qdot).norm() <= 1e-9 * qdot.norm().max(1.0), "{law} vs {qdot}");
    }
    assert!(well >= 20, "only {well} of 30 configurations well conditioned");
    assert!(tiny_ratio >= 1, "no configuration with a Hadamard ratio below 1e-10");
}

/// The derivation builds n_J, Z, det JJᵀ and det J_e on J's compact form (rows in a middle
/// frame, linear rows about a point of the chain), which has J's maximal minors: the quantities
/// it derives are the same functions as when built on J itself. Checked at random
/// configurations against a second derivation whose compact form is J, for the Panda URDF
/// with `manipulability2` (r = 1, where g is det JJᵀ itself) and the iiwa7 preset under a
/// position task (r = 4, Z of several columns), to 1e-10 of each quantity's size.
#[test]
fn the_compact_jacobian_changes_no_derived_quantity() {
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/panda.urdf");
    let cases: [(&str, Option<kinsym::kinematics::Task>, &str); 2] = [
        (data, None, "manipulability2"),
        ("iiwa7", Some(kinsym::kinematics::Task::Position), "joint_centering"),
    ];
    for (robot, task, objective) in cases {
        let mut g = Graph::new();
        let (chain, default_task) = if robot.ends_with(".urdf") {
            Chain::load(&mut g, robot, Some("panda_link0"), Some("panda_link8")).unwrap()
        } else {
            Chain::preset(&mut g, robot).unwrap()
        };
        let model = chain.model(&mut g, task.unwrap_or(default_task)).unwrap();
        assert_ne!(model.compact_jacobian, model.jacobian, "{robot}");
        let mut plain = model.clone();
        plain.compact_jacobian = plain.jacobian.clone();
        let objective = Objective::parse(objective).unwrap();
        let d = Derivation::new(&mut g, model, objective.clone()).unwrap();
        let p = Derivation::new(&mut g, plain, objective).unwrap();
        let quantities = |d: &Derivation| -> Vec<Vec<ExprId>> {
            let mut q = vec![
                vec![d.g],
                d.extension.constraint.clone(),
                d.extension.constraint_grad.iter().flatten().copied().collect(),
                vec![d.det_jjt, d.extension.det],
            ];
            q.extend(d.null_space.columns());
            q
        };
        let (a, b) = (quantities(&d), quantities(&p));
        let mut rng = Rng(0x51ed_2701_9a3c_44b1);
        for _ in 0..20 {
            let q: Vec<f64> = (0..d.model.dof()).map(|_| rng.angle()).collect();
            let at = |roots: &[ExprId]| -> Vec<f64> {
                let mut bindings = kinsym::tape::Bindings::new(&g);
                for (&s, &v) in d.model.joints.iter().zip(&q) {
                    bindings.set(s, v);
                }
                kinsym::tape::Tape::new(&g, roots).eval(&bindings)
            };
            for (x, y) in a.iter().zip(&b) {
                let (x, y) = (at(x), at(y));
                let size = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let gap = x.iter().zip(&y).fold(0.0f64, |m, (u, v)| m.max((u - v).abs()));
                assert!(gap <= 1e-10 * size, "{robot} at {q:?}: {x:?} against {y:?}");
            }
        }
    }
}
