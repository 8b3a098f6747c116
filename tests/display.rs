//! Snapshots of the display form (angle sums contracted, common factors out) as printed for a
//! reviewer, including the planar 3R null-space vector of the paper's §4 derived from the
//! forward kinematics by our own differentiation. Equality with the input is checked by the
//! property tests in `symbolic.rs`; these lock in readability.

use kinsym::expr::{ExprId, Graph};
use kinsym::{parse, print, simplify};

/// Display form of `text`, printed in Unicode.
#[track_caller]
fn show(text: &str) -> String {
    let mut g = Graph::new();
    let e = parse::parse(&mut g, text).unwrap();
    let d = simplify::display(&mut g, e).unwrap();
    print::unicode(&g, d)
}

#[test]
fn paper_objective_stays_compact() {
    insta::assert_snapshot!(show("sin(θ2)^2 + sin(θ3)^2"), @"sin²q2 + sin²q3");
}

#[test]
fn pythagoras_and_double_angles() {
    insta::assert_snapshot!(show("sin(q)^2 + cos(q)^2"), @"1");
    insta::assert_snapshot!(show("sin(2*q) - 2*sin(q)*cos(q)"), @"0");
    insta::assert_snapshot!(show("cos(q1)*cos(q2) + sin(q1)*sin(q2)"), @"cos(q1−q2)");
}

#[test]
fn forward_kinematics_contracts() {
    insta::assert_snapshot!(
        show("r1*cos(q1) + r2*(cos(q1)*cos(q2) - sin(q1)*sin(q2)) + r3*cos(q1+q2+q3)"),
        @"r1 cos q1 + r2 cos(q1+q2) + r3 cos(q1+q2+q3)"
    );
}

#[test]
fn quotients_and_roots() {
    insta::assert_snapshot!(show("1/(r1 + r2*cos(q2))"), @"1/(r1 + r2 cos q2)");
    insta::assert_snapshot!(show("sqrt(r1^2 + r2^2 + 2*r1*r2*cos(q2))"), @"√(2 r1 r2 cos q2 + r1² + r2²)");
    insta::assert_snapshot!(show("(q1 + q2)/3 - 0.75*r1"), @"(4 q1 + 4 q2 − 9 r1)/12");
}

/// n_J of the planar 3R with symbolic links: component i is (−1)^(i+1) times the minor of J
/// without column i (§4), with J differentiated from f.
fn planar3r_null_space(g: &mut Graph) -> [ExprId; 3] {
    let fx = parse::parse(g, "r1*cos(q1) + r2*cos(q1+q2) + r3*cos(q1+q2+q3)").unwrap();
    let fy = parse::parse(g, "r1*sin(q1) + r2*sin(q1+q2) + r3*sin(q1+q2+q3)").unwrap();
    let q: Vec<_> = ["q1", "q2", "q3"].iter().map(|n| g.symbol_id(n)).collect();
    let jx: Vec<ExprId> = q.iter().map(|&s| kinsym::diff(g, fx, s)).collect();
    let jy: Vec<ExprId> = q.iter().map(|&s| kinsym::diff(g, fy, s)).collect();
    let mut minor = |a: usize, b: usize| {
        let p = g.mul(&[jx[a], jy[b]]);
        let m = g.mul(&[jx[b], jy[a]]);
        g.sub(p, m)
    };
    let (n1, n2, n3) = (minor(1, 2), minor(0, 2), minor(0, 1));
    let n2 = g.neg(n2);
    [n1, n2, n3]
}

#[test]
fn planar3r_null_space_vector() {
    let mut g = Graph::new();
    let n = planar3r_null_space(&mut g);
    let text: Vec<String> = n
        .iter()
        .map(|&c| {
            let d = simplify::display(&mut g, c).unwrap();
            format!("{}    |    {}", print::unicode(&g, d), print::latex(&g, d))
        })
        .collect();
    insta::assert_snapshot!(text.join("\n"), @r"
    r2 r3 sin q3    |    r_{2} r_{3} \sin q_{3}
    −r3 (r1 sin(q2+q3) + r2 sin q3)    |    -r_{3} \left(r_{1} \sin\left(q_{2} + q_{3}\right) + r_{2} \sin q_{3}\right)
    r1 (r2 sin q2 + r3 sin(q2+q3))    |    r_{1} \left(r_{2} \sin q_{2} + r_{3} \sin\left(q_{2} + q_{3}\right)\right)
    ");
}

#[test]
fn planar3r_constraint_for_the_paper_objective() {
    // G = ∇g · n_J with g = sin²q2 + sin²q3 (Example 4.3), not halved.
    let mut g = Graph::new();
    let n = planar3r_null_space(&mut g);
    let obj = parse::parse(&mut g, "sin(q2)^2 + sin(q3)^2").unwrap();
    let terms: Vec<ExprId> = ["q1", "q2", "q3"]
        .iter()
        .zip(n)
        .map(|(name, nc)| {
            let s = g.symbol_id(name);
            let d = kinsym::diff(&mut g, obj, s);
            g.mul(&[d, nc])
        })
        .collect();
    let big_g = g.add(&terms);
    let d = simplify::display(&mut g, big_g).unwrap();
    insta::assert_snapshot!(print::unicode(&g, d), @"2 (r1 r2 sin q2 sin q3 cos q3 − r1 r3 sin²q2 cos(q2+q3) + r1 r3 sin²q3 cos(q2+q3) − r2 r3 sin q2 cos q2 sin q3)");
}
