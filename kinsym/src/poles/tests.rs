//! Unit tests of the passes, each against an independent computation: floating-point values
//! of the original expressions (the tape), hand-derived factors and known angles.

use crate::derivation::{Derivation, NullSpace};
use crate::expr::{ExprId, Graph};
use crate::half_angle::Form;
use crate::kinematics::Chain;
use crate::objective::Objective;
use crate::poly::Poly;
use crate::tape::{evaluate, Tape};

use super::analysis::{FactorPoly, Kind};
use super::{branches, crossings, eq54, half_angle, reduce, restrict, zeros, Options};

/// The paper's planar 3R (unit links) with g = sin²q2 + sin²q3.
fn planar3r(graph: &mut Graph) -> Derivation {
    let (chain, task) = Chain::preset(graph, "planar3r").expect("preset");
    let model = chain.model(graph, task).expect("model");
    Derivation::new(graph, model, Objective::parse("sin_sq(2,3)").expect("objective"))
        .expect("derivation")
}

fn n_j(d: &Derivation) -> Vec<ExprId> {
    match &d.null_space {
        NullSpace::Vector(v) => v.clone(),
        NullSpace::Basis { .. } => panic!("planar3r has r = 1"),
    }
}

/// Values of expressions at joint angles `q` (by joint name q1, q2, q3).
fn values(graph: &Graph, roots: &[ExprId], q: [f64; 3]) -> Vec<f64> {
    let bound = [("q1", q[0]), ("q2", q[1]), ("q3", q[2])];
    roots.iter().map(|&e| evaluate(graph, e, &bound).expect("finite")).collect()
}

#[test]
fn restrict_eliminates_the_related_joint() {
    let mut g = Graph::new();
    let d = planar3r(&mut g);
    let options = Options::default().with_relation("q3 = q2");
    let r = restrict::apply(&mut g, &d, &n_j(&d), &options).expect("restricts");
    let q3 = g.find_symbol("q3").expect("q3");
    let mut all: Vec<ExprId> = r.jac.iter().flatten().copied().collect();
    all.extend(&r.dg);
    all.extend(&r.n_j);
    all.extend([r.det_jjt, r.g]);
    assert!(!g.free_symbols(&all).contains(&q3), "q3 is substituted away");
    // G over the torus keeps q3; on the relation, G(q2, q2) equals G at q3 = q2.
    assert!(g.free_symbols(&[r.g_full]).contains(&q3));
    let on = values(&g, &[r.g], [0.1, 0.7, 0.0])[0];
    let full = values(&g, &[r.g_full], [0.1, 0.7, 0.7])[0];
    assert!((on - full).abs() < 1e-14, "{on} vs {full}");
    // Example 5.1's setting is recognised, and only on this relation.
    assert!(r.claim.is_some());
    let other =
        restrict::apply(&mut g, &d, &n_j(&d), &Options::default().with_relation("q3 = -q2"))
            .expect("restricts");
    assert!(other.claim.is_none());
}

#[test]
fn half_angle_forms_have_the_values_of_the_expressions() {
    let mut g = Graph::new();
    let d = planar3r(&mut g);
    let r = restrict::apply(&mut g, &d, &n_j(&d), &Options::default()).expect("restricts");
    let h = half_angle::convert(&mut g, &r, 60_000).expect("converts");
    let q = [0.4, -1.1, 2.3];
    let angles: Vec<f64> = h
        .vars
        .angles
        .iter()
        .map(|&s| q[g.symbol_name(s)[1..].parse::<usize>().expect("qk") - 1])
        .collect();
    let exact = values(&g, &[r.det_jjt, r.g_full, r.dg[1], r.n_j[2], r.jac[1][0]], q);
    let half =
        [&h.det_jjt, &h.g_full, &h.dg[1], &h.n_j[2], &h.jac[1][0]].map(|f| f.eval(&angles, &[]));
    for (a, b) in exact.iter().zip(half) {
        assert!((a - b).abs() < 1e-12 * (1.0 + a.abs()), "{a} vs {b}");
    }
}

#[test]
fn eq54_pieces_give_the_row_vector_computed_numerically() {
    let mut g = Graph::new();
    let d = planar3r(&mut g);
    let nj = n_j(&d);
    let r = restrict::apply(&mut g, &d, &nj, &Options::default()).expect("restricts");
    let h = half_angle::convert(&mut g, &r, 60_000).expect("converts");
    let e = eq54::compute(&h, 60_000).expect("computes");
    let q = [0.3, 0.9, -0.4];
    // Independently: J⁺ = Jᵀ(JJᵀ)⁻¹ with numbers, then (∂G/∂q·J⁺)/(∂G/∂q·n_J).
    let mut roots: Vec<ExprId> = d.model.jacobian.iter().flatten().copied().collect();
    roots.extend(&d.extension.constraint_grad[0]);
    roots.extend(&nj);
    let v = Tape::new(&g, &roots);
    let bindings =
        ["q1", "q2", "q3"].iter().zip(q).fold(crate::tape::Bindings::new(&g), |b, (n, x)| {
            b.with(g.find_symbol(n).expect("joint"), x)
        });
    let x = v.eval(&bindings);
    let j = nalgebra::Matrix2x3::from_row_slice(&x[0..6]);
    let dg = nalgebra::RowVector3::from_row_slice(&x[6..9]);
    let n = nalgebra::Vector3::from_row_slice(&x[9..12]);
    let pinv = j.transpose() * (j * j.transpose()).try_inverse().expect("regular");
    let want = (dg * pinv) / (dg * n)[0];
    let angles = [q[0], q[1], q[2]];
    let den = e.det_jjt.eval(&angles, &[]) * e.dg_nj.eval(&angles, &[]);
    for b in 0..2 {
        let got = e.numerators[b].eval(&angles, &[]) / den;
        assert!((got - want[b]).abs() < 1e-12 * (1.0 + want[b].abs()), "{b}: {got} vs {}", want[b]);
    }
}

#[test]
fn reduce_on_example_5_1_keeps_sin_q2_squared_and_classifies_the_factors() {
    let mut g = Graph::new();
    let d = planar3r(&mut g);
    let options = Options::default().with_relation("q3 = q2");
    let r = restrict::apply(&mut g, &d, &n_j(&d), &options).expect("restricts");
    let h = half_angle::convert(&mut g, &r, 60_000).expect("converts");
    let e = eq54::compute(&h, 60_000).expect("computes");
    let reduced = reduce::lowest_terms(&e, h.vars.n_angles());
    let den = reduce::classify(&mut g, &h.vars, &reduced);
    // On q3 = q2 (angles q1, q2): the factor t2 = tan(q2/2) (sin(q2/2)) is kinematic with
    // multiplicity 2 in lowest terms; 1 + 2 cos q2 (t2² − 3) is algorithmic, simple.
    let t2 = Poly::var(1);
    let find = |p: &Poly| {
        den.factors.iter().find(|f| f.info.factor == FactorPoly::Poly(p.clone())).expect("factor")
    };
    let s = find(&t2);
    assert_eq!((s.kind, s.multiplicity), (Kind::Kinematic, 2));
    assert!(s.raw_multiplicity > s.multiplicity, "a power of sin q2 cancels");
    let three = crate::number::Rational::int(3);
    let c = find(&t2.mul(&t2).sub(&Poly::constant(three)));
    assert_eq!((c.kind, c.multiplicity), (Kind::Algorithmic, 1));
    // Every root listed belongs to a factor in one angle, and is a zero of it.
    for root in &den.roots {
        let f = &den.factors[root.factor];
        let form = f.info.factor.form(h.vars.n_angles());
        let mut q = vec![0.0; h.vars.n_angles()];
        q[1] = root.q;
        assert!(form.eval(&q, &[]).abs() < 1e-9, "{} at {}", f.info.trig, root.q);
    }
}

#[test]
fn zeros_of_one_plus_two_cos_are_plus_minus_two_thirds_pi() {
    // 1 + 2 cos q = (3 − t²)/(1 + t²) ⇒ the form t² − 3 in one variable.
    let p = Poly::var(0).mul(&Poly::var(0)).sub(&Poly::constant(crate::number::Rational::int(3)));
    let roots = zeros::form_roots(&Form::of(p, 1), 0);
    let want = 2.0 * std::f64::consts::PI / 3.0;
    assert_eq!(roots.len(), 2);
    assert!((roots[0] + want).abs() < 1e-14 && (roots[1] - want).abs() < 1e-14, "{roots:?}");
    // cos(q/2) vanishes only at q = π.
    let at_pi = Form { poly: Poly::one(), degrees: vec![1] };
    assert_eq!(zeros::form_roots(&at_pi, 0), vec![std::f64::consts::PI]);
}

#[test]
fn branches_and_torus_crossings_of_planar3r() {
    let mut g = Graph::new();
    let d = planar3r(&mut g);
    let r = restrict::apply(&mut g, &d, &n_j(&d), &Options::default()).expect("restricts");
    let h = half_angle::convert(&mut g, &r, 60_000).expect("converts");
    let mut notes = Vec::new();
    let gf = branches::of_g(&mut g, &h.vars, &h.g_full, &mut notes);
    let names: Vec<&str> = gf.branches.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["q2 − q3", "q2 + q3", "P (degree 8)"]);
    assert!(notes.is_empty(), "{notes:?}");
    let (on, found) =
        crossings::find(&g, &h.vars, &d.model.joints, &h.g, &gf.branches, None, &mut notes);
    assert!(on.is_none());
    assert!(!found.is_empty());
    for c in &found {
        // At a crossing both branches vanish, so ∇G = 0: check G's gradient by differences.
        let q2 = c.q.iter().find(|(n, _)| n == "q2").expect("q2").1;
        let q3 = c.q.iter().find(|(n, _)| n == "q3").expect("q3").1;
        let gq = |a: f64, b: f64| values(&g, &[d.extension.constraint[0]], [0.0, a, b])[0];
        let step = 1e-6;
        let d2 = (gq(q2 + step, q3) - gq(q2 - step, q3)) / (2.0 * step);
        let d3 = (gq(q2, q3 + step) - gq(q2, q3 - step)) / (2.0 * step);
        assert!(d2.abs() < 1e-6 && d3.abs() < 1e-6, "∇G at {:?} = ({d2}, {d3})", c.q);
        // The crossing's joints are q2 and q3 (indices 1 and 2); its distance from a
        // configuration is the largest angular distance over them, modulo 2π.
        assert_eq!(c.joints, [1, 2]);
        assert_eq!(c.distance(&[5.0, q2, q3]), 0.0);
        let moved = [0.0, q2 + 0.1, q3 - 0.3 + std::f64::consts::TAU];
        assert!((c.distance(&moved) - 0.3).abs() < 1e-12, "{}", c.distance(&moved));
    }
}

#[test]
fn notation_names_exact_multiples_of_pi_only() {
    use super::render::notation::pi_fraction;
    let pi = std::f64::consts::PI;
    assert_eq!(pi_fraction(2.0 * pi / 3.0).as_deref(), Some("2π/3"));
    assert_eq!(pi_fraction(-pi / 2.0).as_deref(), Some("−π/2"));
    assert_eq!(pi_fraction(pi).as_deref(), Some("π"));
    assert_eq!(pi_fraction(0.0).as_deref(), Some("0"));
    assert_eq!(pi_fraction(1.0), None);
    assert_eq!(pi_fraction(2.0 * pi / 3.0 + 1e-9), None);
}
