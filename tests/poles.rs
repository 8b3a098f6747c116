//! The pole analysis of (5.4) against numbers computed without the symbolic machinery.
//!
//! For the paper's planar 3R with unit links, J, n_J (DESIGN.md §1), G = ∇g·n_J and ∂G/∂q are
//! written out by hand below (∂G/∂q checked against central differences), and (5.4) is
//! evaluated with J⁺ = Jᵀ(JJᵀ)⁻¹ in floating point. Against those numbers:
//! - the order of each pole of (5.4) on q3 = q2 is measured as the log-log slope of |(5.4)|
//!   approaching the root, and equals the multiplicity `kinsym::poles` reports;
//! - the factors that cancel leave (5.4) bounded where det J_e vanishes;
//! - the entries in lowest terms have the values of (5.4);
//! - G vanishes on points sampled from each of its branches, and ∇G at the reported crossings.

use kinsym::derivation::Derivation;
use kinsym::kinematics::Chain;
use kinsym::objective::Objective;
use kinsym::poles::{analyse, parse_relation, Analysis, Kind, Options, PolesError};
use kinsym::Graph;

/// The planar 3R with unit links: J (2×3), n_J, G and ∂G/∂q for g = sin²q2 + sin²q3.
struct Planar3r;

impl Planar3r {
    fn jacobian(q: [f64; 3]) -> [[f64; 3]; 2] {
        let (a1, a12, a123) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
        [
            [-(a1.sin() + a12.sin() + a123.sin()), -(a12.sin() + a123.sin()), -a123.sin()],
            [a1.cos() + a12.cos() + a123.cos(), a12.cos() + a123.cos(), a123.cos()],
        ]
    }

    /// n_J = (sin q3, −(sin(q2+q3) + sin q3), sin q2 + sin(q2+q3)) for unit links.
    fn n_j(q: [f64; 3]) -> [f64; 3] {
        let (s2, s3, s23) = (q[1].sin(), q[2].sin(), (q[1] + q[2]).sin());
        [s3, -(s23 + s3), s2 + s23]
    }

    /// G = 2 sin q2 cos q2 · n_J[2] + 2 sin q3 cos q3 · n_J[3].
    fn g(q: [f64; 3]) -> f64 {
        let n = Self::n_j(q);
        (2.0 * q[1]).sin() * n[1] + (2.0 * q[2]).sin() * n[2]
    }

    /// ∂G/∂q by the product rule on the formulas above.
    fn dg(q: [f64; 3]) -> [f64; 3] {
        let n = Self::n_j(q);
        let (c2, c3, c23) = (q[1].cos(), q[2].cos(), (q[1] + q[2]).cos());
        let (s22, s33, c22, c33) =
            ((2.0 * q[1]).sin(), (2.0 * q[2]).sin(), (2.0 * q[1]).cos(), (2.0 * q[2]).cos());
        let d2 = 2.0 * c22 * n[1] + s22 * (-c23) + s33 * (c2 + c23);
        let d3 = s22 * (-(c23 + c3)) + 2.0 * c33 * n[2] + s33 * c23;
        [0.0, d2, d3]
    }

    /// (5.4): (∂G/∂q · J⁺)/(∂G/∂q · n_J), J⁺ = Jᵀ(JJᵀ)⁻¹.
    fn v(q: [f64; 3]) -> [f64; 2] {
        let j = Self::jacobian(q);
        let dg = Self::dg(q);
        let n = Self::n_j(q);
        let a = |r: usize, s: usize| (0..3).map(|k| j[r][k] * j[s][k]).sum::<f64>();
        let (a00, a01, a11) = (a(0, 0), a(0, 1), a(1, 1));
        let det = a00 * a11 - a01 * a01;
        let inv = [[a11 / det, -a01 / det], [-a01 / det, a00 / det]];
        let w: [f64; 2] = [0, 1].map(|r| (0..3).map(|k| dg[k] * j[r][k]).sum::<f64>());
        let dgn: f64 = (0..3).map(|k| dg[k] * n[k]).sum();
        [0, 1].map(|c| (w[0] * inv[0][c] + w[1] * inv[1][c]) / dgn)
    }
}

fn analysis(robot: &str, objective: &str, on: Option<&str>) -> (Graph, Analysis) {
    let mut g = Graph::new();
    let (chain, task) = Chain::load(&mut g, robot, None, None).unwrap();
    let model = chain.model(&mut g, task).unwrap();
    let d = Derivation::new(&mut g, model, Objective::parse(objective).unwrap()).unwrap();
    let options = Options { relation: on.map(str::to_owned), ..Options::default() };
    let a = analyse(&mut g, &d, robot, &options).unwrap();
    (g, a)
}

#[test]
fn hand_derivative_matches_central_differences() {
    let q = [0.3, 0.9, -0.4];
    let h = 1e-6;
    let dg = Planar3r::dg(q);
    for i in 0..3 {
        let (mut a, mut b) = (q, q);
        a[i] += h;
        b[i] -= h;
        let fd = (Planar3r::g(a) - Planar3r::g(b)) / (2.0 * h);
        // Central differences are accurate to O(h²) plus rounding O(ε/h) ≈ 1e-10.
        assert!((fd - dg[i]).abs() < 1e-8, "∂G/∂q{}: {fd} vs {}", i + 1, dg[i]);
    }
}

#[test]
fn example_5_1_denominator_factors_and_verdict() {
    let (_, a) = analysis("planar3r", "sin_sq(2,3)", Some("q3 = q2"));
    let got: Vec<(&str, u32, Kind)> = a
        .denominator
        .iter()
        .map(|f| (f.info.halfangle_plain.as_str(), f.multiplicity, f.kind))
        .collect();
    assert_eq!(
        got,
        vec![
            ("t2", 2, Kind::Kinematic),
            ("1/t2", 2, Kind::Kinematic),
            ("t2^2 - 3", 1, Kind::Algorithmic),
            ("3*t2^4 - 10*t2^2 + 19", 1, Kind::Kinematic),
        ]
    );
    assert!(a.denominator.iter().all(|f| f.info.proven_irreducible));
    assert_eq!(a.denominator[2].info.trig, "1 + 2 cos q2");
    // ±2π/3 among the roots, to 1e-12.
    let third = 2.0 * std::f64::consts::PI / 3.0;
    for target in [-third, third, 0.0, std::f64::consts::PI] {
        assert!(
            a.roots.iter().any(|r| (r.q - target).abs() < 1e-12),
            "root {target} missing: {:?}",
            a.roots
        );
    }
    let cmp = a.example_5_1.as_ref().expect("Example 5.1 comparison");
    assert!(cmp.same_zero_set && !cmp.same_multiplicities && !cmp.claim_in_lowest_terms);
    assert_eq!(cmp.extra.as_deref(), Some("sin q2"));
    assert_eq!(cmp.claimed_product, "sin³q2 · (1 + 2 cos q2) · (3 + 8 cos q2 + 8 cos²q2)");
    assert_eq!(cmp.computed_product, "sin²q2 · (1 + 2 cos q2) · (3 + 8 cos q2 + 8 cos²q2)");
    // The sextic of det J_e that cancels (the crossings with P).
    assert_eq!(a.cancelled.len(), 1);
    assert_eq!(a.cancelled[0].info.halfangle_plain, "t2^6 - 5*t2^4 + 9*t2^2 - 1");
}

/// |(5.4)| on q3 = q2 at q2 = root + ε.
fn v_norm_on_branch(q1: f64, q2: f64) -> f64 {
    let v = Planar3r::v([q1, q2, q2]);
    v[0].hypot(v[1])
}

#[test]
fn pole_orders_measured_numerically_equal_the_multiplicities() {
    let (_, a) = analysis("planar3r", "sin_sq(2,3)", Some("q3 = q2"));
    let q1 = 0.4;
    let mut checked = 0;
    for root in &a.roots {
        let k = f64::from(a.denominator[root.factor].multiplicity);
        for side in [1.0, -1.0] {
            // |v| ≈ C |ε|^(−k) (1 + O(ε)): the slope between ε = 1e-3 and 1e-4 is −k to
            // within a few times 1e-3 (the O(ε) term), far below the 0.05 tolerance.
            let (e1, e2) = (1e-3, 1e-4);
            let (v1, v2) = (
                v_norm_on_branch(q1, root.q + side * e1),
                v_norm_on_branch(q1, root.q + side * e2),
            );
            let slope = (v2 / v1).ln() / (e1 / e2).ln();
            assert!(
                (slope - k).abs() < 0.05,
                "pole at q2 = {}: order {slope}, expected {k}",
                root.q
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 2 * 4, "roots −2π/3, 0, 2π/3, π, from both sides");
    // Where det J_e vanishes but the factor cancels, (5.4) stays bounded: slope 0.
    for q2 in [-0.663_741_775_756, 0.663_741_775_756] {
        let (v1, v2) = (v_norm_on_branch(q1, q2 + 1e-3), v_norm_on_branch(q1, q2 + 1e-4));
        let slope = (v2 / v1).ln() / 10f64.ln();
        assert!(slope.abs() < 0.05, "removable at {q2}: slope {slope}");
        let dgn: f64 = {
            let q = [q1, q2, q2];
            let (dg, n) = (Planar3r::dg(q), Planar3r::n_j(q));
            (0..3).map(|k| dg[k] * n[k]).sum()
        };
        assert!(dgn.abs() < 1e-9, "∂G/∂q·n_J vanishes at the cancelled root: {dgn}");
    }
}

#[test]
fn entries_in_lowest_terms_have_the_values_of_5_4() {
    let (_, a) = analysis("planar3r", "sin_sq(2,3)", Some("q3 = q2"));
    for &(q1, q2) in &[(0.4, 0.7), (-1.2, 2.5), (2.9, -0.3)] {
        let expected = Planar3r::v([q1, q2, q2]);
        // The restricted entries are functions of (q1, q2); q3 is eliminated.
        let q = [q1, q2, 0.0];
        for (k, e) in a.entries.iter().enumerate() {
            let got = e.value.eval(&q, &[]);
            assert!(
                (got - expected[k]).abs() < 1e-9 * expected[k].abs().max(1.0),
                "{got} vs {}",
                expected[k]
            );
        }
    }
}

#[test]
fn printed_entries_evaluate_to_5_4() {
    let (mut graph, a) = analysis("planar3r", "sin_sq(2,3)", Some("q3 = q2"));
    for (k, e) in a.entries.iter().enumerate() {
        let text = format!("({})/({})", e.numerator_plain, e.denominator_plain);
        let expr =
            kinsym::parse::parse(&mut graph, &text).unwrap_or_else(|err| panic!("{text}: {err}"));
        for &(q1, q2) in &[(0.4, 0.7), (-1.2, 2.5)] {
            let got = kinsym::tape::evaluate(&graph, expr, &[("q1", q1), ("q2", q2)]).unwrap();
            let expected = Planar3r::v([q1, q2, q2])[k];
            assert!(
                (got - expected).abs() < 1e-9 * expected.abs().max(1.0),
                "{text}: {got} vs {expected}"
            );
        }
    }
}

/// Points (q2, q3) where a branch form vanishes: scan q3 for sign changes, then bisect.
fn sample_branch(form: &kinsym::half_angle::Form, q2_values: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let f = |q2: f64, q3: f64| form.eval(&[0.0, q2, q3], &[]);
    for &q2 in q2_values {
        let n = 720;
        let step = 2.0 * std::f64::consts::PI / n as f64;
        for i in 0..n {
            let (mut lo, mut hi) = (
                -std::f64::consts::PI + i as f64 * step,
                -std::f64::consts::PI + (i + 1) as f64 * step,
            );
            if f(q2, lo).signum() == f(q2, hi).signum() {
                continue;
            }
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if f(q2, mid).signum() == f(q2, lo).signum() {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            out.push((q2, 0.5 * (lo + hi)));
        }
    }
    out
}

#[test]
fn g_factors_into_three_named_branches_each_vanishing_numerically() {
    let (mut graph, a) = analysis("planar3r", "sin_sq(2,3)", None);
    let names: Vec<&str> = a.g_factors.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, vec!["q2 − q3", "q2 + q3", "P (degree 8)"]);
    assert!(a.g_factors.iter().all(|b| b.info.proven_irreducible && b.multiplicity == 1));
    let q2_values = [-2.5, -1.0, -0.2, 0.6, 1.7, 2.8];
    for (name, form) in a.branch_forms() {
        let points = sample_branch(&form, &q2_values);
        assert!(points.len() >= q2_values.len(), "{name}: only {} points", points.len());
        // The printed trigonometric form vanishes there too.
        let info = &a.g_factors.iter().find(|b| b.name == name).unwrap().info;
        let trig = kinsym::parse::parse(&mut graph, &info.trig_plain).unwrap();
        for (q2, q3) in points {
            let g = Planar3r::g([0.3, q2, q3]);
            // |G| ≤ 6 everywhere; a root located to 1e-15 leaves |G| ≲ 1e-13.
            assert!(g.abs() < 1e-10, "{name}: G({q2}, {q3}) = {g}");
            let t = kinsym::tape::evaluate(&graph, trig, &[("q2", q2), ("q3", q3)]).unwrap();
            assert!(t.abs() < 1e-10, "{name}: trig form {} = {t}", info.trig);
        }
    }
}

#[test]
fn crossings_on_the_branch_are_where_grad_g_vanishes() {
    let (_, a) = analysis("planar3r", "sin_sq(2,3)", Some("q3 = q2"));
    let rel = a.relation.as_ref().unwrap();
    assert!(rel.on_g_zero);
    assert_eq!(rel.branches, vec!["q2 − q3"]);
    let at: Vec<f64> = a.crossings.iter().map(|c| c.q[0].1).collect();
    let expected = [-0.663_741_775_756, 0.0, 0.663_741_775_756, std::f64::consts::PI];
    assert_eq!(at.len(), expected.len(), "{:?}", a.crossings);
    for (x, e) in at.iter().zip(expected) {
        assert!((x - e).abs() < 1e-11, "{x} vs {e}");
    }
    for c in &a.crossings {
        assert_eq!(c.q[0].0, "q2");
        assert_eq!(c.q[1].0, "q3");
        assert!((c.q[1].1 - c.q[0].1).abs() < 1e-12, "on q3 = q2: {:?}", c.q);
        assert!(c.branches.len() == 2 && c.branches[0] == "q2 − q3", "{:?}", c.branches);
        let q = [0.3, c.q[0].1, c.q[1].1];
        let dg = Planar3r::dg(q);
        let norm = dg.iter().map(|x| x * x).sum::<f64>().sqrt();
        // ∇G is O(1) elsewhere on the branch; at a crossing it vanishes to rounding.
        assert!(norm < 1e-9, "∇G at {q:?} = {dg:?}");
        // So the last row of J_e is zero: J_e is singular although (5.4) has no pole there.
        let j = Planar3r::jacobian(q);
        let det = j[0][0] * (j[1][1] * dg[2] - j[1][2] * dg[1])
            - j[0][1] * (j[1][0] * dg[2] - j[1][2] * dg[0])
            + j[0][2] * (j[1][0] * dg[1] - j[1][1] * dg[0]);
        assert!(det.abs() < 1e-8, "det J_e = {det}");
    }
    let away = Planar3r::dg([0.3, 1.2, 1.2]);
    assert!(away[1].hypot(away[2]) > 0.1, "∇G ≠ 0 away from the crossings");
}

#[test]
fn crossings_over_the_whole_torus_are_where_grad_g_vanishes() {
    let (_, a) = analysis("planar3r", "sin_sq(2,3)", None);
    assert!(a.relation.is_none());
    // q2 − q3 × q2 + q3 at (0, 0) and (π, π); q2 − q3 × P at ±(0.6637, 0.6637);
    // q2 + q3 × P at ±(−1.9979, 1.9979).
    assert_eq!(a.crossings.len(), 6, "{:?}", a.crossings);
    for c in &a.crossings {
        assert!(!c.exact && c.branches.len() == 2);
        let q = [0.3, c.q[0].1, c.q[1].1];
        let dg = Planar3r::dg(q);
        assert!(Planar3r::g(q).abs() < 1e-10, "G at {q:?}");
        // Newton converges to ~1e-15 in the angles; ∇G is O(1) away from crossings.
        assert!(dg.iter().map(|x| x.abs()).sum::<f64>() < 1e-8, "∇G at {q:?} = {dg:?}");
    }
    let with_p_and_sum = a
        .crossings
        .iter()
        .filter(|c| {
            c.branches.contains(&"q2 + q3".to_owned())
                && c.branches.contains(&"P (degree 8)".to_owned())
        })
        .count();
    assert_eq!(with_p_and_sum, 2);
}

#[test]
fn wrist4_completes_with_named_branches() {
    let (_, a) = analysis("wrist4", "sin_sq(2,3)", None);
    assert_eq!(a.g_factors.len(), 8);
    assert!(
        a.g_factors.iter().all(|b| !b.name.starts_with('P')),
        "all branches are angle relations"
    );
    assert!(a.denominator.iter().any(|f| f.kind == Kind::Algorithmic));
    assert!(a.denominator.iter().any(|f| f.kind == Kind::Kinematic));
}

#[test]
fn bad_relations_give_clear_errors() {
    let mut g = Graph::new();
    let (chain, task) = Chain::preset(&mut g, "planar3r").unwrap();
    let model = chain.model(&mut g, task).unwrap();
    for (text, needle) in [
        ("q3 = = q2", "expected one '='"),
        ("q3 = q2 +", "column 10"),
        ("q9 = q2", "joint q9 does not exist"),
        ("q3 = x", "unknown name 'x'"),
        ("q3 = q3 + 1", "expected the form"),
        ("q3 q2", "expected one '='"),
    ] {
        let err = parse_relation(&mut g, &model, text).unwrap_err();
        assert!(matches!(err, PolesError::Relation { .. }));
        assert!(err.to_string().contains(needle), "{text}: {err}");
    }
    assert!(parse_relation(&mut g, &model, "q2 = -q3 + pi").is_ok());
}
