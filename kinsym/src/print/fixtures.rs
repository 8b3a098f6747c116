//! Test inputs shared by the three notations, so that the snapshots of one case in
//! `unicode.rs`, `latex.rs` and `plain.rs` show the same expressions, and the plain round trip
//! covers every one of them. Each fixture builds its expressions with the graph constructors,
//! exactly in the shape the printers see.

use crate::expr::{ExprId, Func, Graph};
use crate::number::Rational;

/// A fixture: builds some expressions into a graph.
pub(super) type Fixture = fn(&mut Graph) -> Vec<ExprId>;

/// Every fixture, for tests that check a property of all of them.
pub(super) const ALL: [Fixture; 7] =
    [squared_sines, planar_3r_n_j, fractions, coefficients, signs, roots_and_pi, functions];

/// The expressions of a fixture printed one per line.
pub(super) fn render(fixture: Fixture, print: fn(&Graph, ExprId) -> String) -> String {
    let mut g = Graph::new();
    let exprs = fixture(&mut g);
    exprs.iter().map(|&e| print(&g, e)).collect::<Vec<_>>().join("\n")
}

fn syms<const N: usize>(g: &mut Graph, names: [&str; N]) -> [ExprId; N] {
    names.map(|n| g.symbol(n))
}

fn ratio(n: i64, d: i64) -> Rational {
    Rational::new(n, d).expect("nonzero denominator")
}

/// sin(q2)² + sin(q3)², built with the terms in reverse order.
pub(super) fn squared_sines(g: &mut Graph) -> Vec<ExprId> {
    let [q2, q3] = syms(g, ["q2", "q3"]);
    let (s2, s3) = (g.sin(q2), g.sin(q3));
    let (s2, s3) = (g.pow(s2, 2).unwrap(), g.pow(s3, 2).unwrap());
    vec![g.add(&[s3, s2])]
}

/// The three components of the null-space vector n_J of the planar 3R arm (§4), written
/// directly in the contracted form.
pub(super) fn planar_3r_n_j(g: &mut Graph) -> Vec<ExprId> {
    let [q2, q3, r1, r2, r3] = syms(g, ["q2", "q3", "r1", "r2", "r3"]);
    let q23 = g.add(&[q2, q3]);
    let (s2, s3, s23) = (g.sin(q2), g.sin(q3), g.sin(q23));
    let n1 = g.mul(&[r2, r3, s3]);
    let (a, b) = (g.mul(&[r1, s23]), g.mul(&[r2, s3]));
    let inner = g.add(&[a, b]);
    let product = g.mul(&[r3, inner]);
    let n2 = g.neg(product);
    let (c, d) = (g.mul(&[r2, s2]), g.mul(&[r3, s23]));
    let inner = g.add(&[c, d]);
    let n3 = g.mul(&[r1, inner]);
    vec![n1, n2, n3]
}

/// Negative powers, which print as fractions.
pub(super) fn fractions(g: &mut Graph) -> Vec<ExprId> {
    let [q2, r1, r2, r3, x] = syms(g, ["q2", "r1", "r2", "r3", "x"]);
    let s2 = g.sin(q2);
    let sum = g.add(&[r2, r3]);
    let r2_s2 = g.mul(&[r2, s2]);
    let s2_squared = g.pow(s2, 2).unwrap();
    let inv_sum = g.pow(sum, -1).unwrap();
    let r1_x = g.mul(&[r1, x]);
    vec![
        g.div(r1, sum).unwrap(),
        g.pow(s2, -1).unwrap(),
        g.div(s2, r1).unwrap(),
        g.div(r1, s2).unwrap(),
        g.pow(x, -2).unwrap(),
        g.div(r1, r2_s2).unwrap(),
        g.div(s2_squared, sum).unwrap(),
        g.mul(&[r1, inv_sum, s2]),
        g.pow(r1_x, -1).unwrap(),
    ]
}

/// Rational coefficients and constants.
pub(super) fn coefficients(g: &mut Graph) -> Vec<ExprId> {
    let [r1, x, y] = syms(g, ["r1", "x", "y"]);
    let xy = g.mul(&[x, y]);
    let three_quarters_xy = g.scale_by(ratio(-3, 4), xy);
    let half = g.constant(ratio(1, 2));
    let two_thirds = g.constant(ratio(2, 3));
    let inv_y = g.pow(y, -1).unwrap();
    vec![
        g.scale_by(ratio(3, 2), r1),
        g.scale_by(ratio(1, 2), x),
        g.scale_by(ratio(-1, 2), x),
        g.add(&[three_quarters_xy, r1]),
        g.constant(ratio(-5, 3)),
        g.add(&[x, half]),
        g.mul(&[two_thirds, x, inv_y]),
    ]
}

/// Negative terms and coefficients.
pub(super) fn signs(g: &mut Graph) -> Vec<ExprId> {
    let [a, b, c] = syms(g, ["a", "b", "c"]);
    let (na, nb) = (g.neg(a), g.neg(b));
    let two_b = g.scale_by(Rational::int(2), b);
    let x2 = g.pow(a, 2).unwrap();
    vec![g.sub(a, b), g.sub(b, a), g.add(&[na, nb, c]), na, g.sub(a, two_b), g.neg(x2)]
}

/// Square roots and π.
pub(super) fn roots_and_pi(g: &mut Graph) -> Vec<ExprId> {
    let [q1, r1, r2, x] = syms(g, ["q1", "r1", "r2", "x"]);
    let pi = g.pi();
    let (a, b) = (g.pow(r1, 2).unwrap(), g.pow(r2, 2).unwrap());
    let squares = g.add(&[a, b]);
    let two = g.int(2);
    let half_pi = g.scale_by(ratio(1, 2), pi);
    let angle = g.add(&[q1, half_pi]);
    let sqrt_x = g.sqrt(x);
    vec![
        g.sqrt(squares),
        g.sqrt(two),
        sqrt_x,
        g.pow(sqrt_x, 3).unwrap(),
        g.sin(angle),
        g.mul(&[two, pi, r1]),
        g.pow(pi, 2).unwrap(),
    ]
}

/// Nested functions, powers of functions and angle arguments.
pub(super) fn functions(g: &mut Graph) -> Vec<ExprId> {
    let [q1, q2, q12, r1, r2, x] = syms(g, ["q1", "q2", "q12", "r1", "r2", "x"]);
    let cos_q1 = g.cos(q1);
    let sqrt_x = g.sqrt(x);
    let abs_x = g.func(Func::Abs, x);
    let ln_x = g.func(Func::Ln, x);
    let q1_plus_q2 = g.add(&[q1, q2]);
    let cos_q1_q2 = g.cos(q1_plus_q2);
    let two_q2 = g.scale_by(Rational::int(2), q2);
    let q1_minus_2q2 = g.sub(q1, two_q2);
    let minus_q1 = g.neg(q1);
    let (sum, s1, c2) = (g.add(&[r1, r2]), g.sin(q1), g.cos(q2));
    vec![
        g.sin(cos_q1),
        g.func(Func::Exp, sqrt_x),
        g.func(Func::Ln, abs_x),
        g.pow(cos_q1_q2, 3).unwrap(),
        g.cos(q1_minus_2q2),
        g.sin(minus_q1),
        g.pow(ln_x, 2).unwrap(),
        g.pow(abs_x, 2).unwrap(),
        g.mul(&[c2, s1, sum, x]),
        g.func(Func::Sign, q12),
    ]
}
