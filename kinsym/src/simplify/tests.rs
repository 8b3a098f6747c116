//! Unit tests of the normal form and the display form.

use super::*;
use crate::expr::{Context, Ex};
use crate::number::Rational;

fn canon(e: Ex<'_>, cx: &Context) -> ExprId {
    simplify(&mut cx.graph_mut(), e.id()).unwrap()
}

fn disp(e: Ex<'_>, cx: &Context) -> ExprId {
    display(&mut cx.graph_mut(), e.id()).unwrap()
}

#[test]
fn angle_sum_expands() {
    let cx = Context::new();
    let (q1, q2) = (cx.sym("q1"), cx.sym("q2"));
    let lhs = (q1 + q2).sin();
    let rhs = q1.sin() * q2.cos() + q1.cos() * q2.sin();
    assert_eq!(canon(lhs, &cx), canon(rhs, &cx));
    assert_ne!(canon(lhs, &cx), canon(q1.sin() * q2.cos(), &cx));
}

#[test]
fn pythagoras_reduces_to_one() {
    let cx = Context::new();
    let q = cx.sym("q");
    assert_eq!(canon(q.sin().pow(2) + q.cos().pow(2), &cx), cx.int(1).id());
    // Also inside larger expressions and for higher powers.
    let e = (q.sin().pow(2) + q.cos().pow(2)).pow(3) * q.cos().pow(4) - q.cos().pow(4);
    assert_eq!(canon(e, &cx), cx.int(0).id());
}

#[test]
fn double_angle_and_multiples() {
    let cx = Context::new();
    let q = cx.sym("q");
    assert_eq!(canon((2 * q).sin(), &cx), canon(2 * q.sin() * q.cos(), &cx));
    let triple = 3 * q.sin() - 4 * q.sin().pow(3);
    assert_eq!(canon((3 * q).sin(), &cx), canon(triple, &cx));
    assert_eq!(canon((-q).cos(), &cx), canon(q.cos(), &cx));
}

#[test]
fn half_angles_share_a_base() {
    let cx = Context::new();
    let q = cx.sym("q");
    let half = q / 2;
    let e = q.sin() - 2 * half.sin() * half.cos();
    let (a, b) = (q.sin().id(), (2 * half.sin() * half.cos()).id());
    assert!(equivalent(&mut cx.graph_mut(), a, b).unwrap());
    assert_eq!(canon(e, &cx), cx.int(0).id());
}

#[test]
fn multiples_of_half_pi_are_exact() {
    let cx = Context::new();
    let q = cx.sym("q");
    let pi = cx.wrap(cx.graph_mut().pi());
    assert_eq!(canon((q + pi / 2).sin(), &cx), canon(q.cos(), &cx));
    assert_eq!(canon((q - pi).cos(), &cx), canon(-q.cos(), &cx));
    assert_eq!(canon((pi * 3 / 2).sin(), &cx), cx.int(-1).id());
}

#[test]
fn roots_and_quotients() {
    let cx = Context::new();
    let (x, y) = (cx.sym("x"), cx.sym("y"));
    assert_eq!(canon((x + y).sqrt().pow(2), &cx), canon(x + y, &cx));
    assert_eq!(canon((x + y).sqrt().pow(3), &cx), canon((x + y) * (x + y).sqrt(), &cx));
    let q = (x + y) / (2 * x + 2 * y);
    let s = canon(q, &cx);
    assert_eq!(canon(cx.wrap(s), &cx), s, "idempotent on quotients");
    assert_eq!(canon(x / x, &cx), cx.int(1).id());
    assert_eq!(canon(1 / (1 / (x + y)), &cx), canon(x + y, &cx));
}

#[test]
fn zero_denominator_is_an_error() {
    let cx = Context::new();
    let q = cx.sym("q");
    let zero = q.sin().pow(2) + q.cos().pow(2) - 1;
    let e = q / zero;
    let err = simplify(&mut cx.graph_mut(), e.id()).unwrap_err();
    assert_eq!(err, SimplifyError::DivisionByZero { denominator: zero.id() });
}

#[test]
fn term_limit_stops_blowups() {
    let cx = Context::new();
    let syms: Vec<Ex<'_>> = (1..=8).map(|i| cx.sym(&format!("x{i}"))).collect();
    let sum = syms.iter().skip(1).fold(syms[0], |a, &b| a + b);
    let e = sum.pow(12);
    let err = simplify_with_limit(&mut cx.graph_mut(), e.id(), 1000).unwrap_err();
    assert!(matches!(err, SimplifyError::TooLarge { .. }));
}

/// The work budget stops a normal form the term limit allows, is charged for what was spent
/// (also on failure), leaves the answer unchanged when it suffices, and a memoised normal form
/// costs nothing.
#[test]
fn work_budget_stops_long_normal_forms_and_is_charged() {
    let cx = Context::new();
    let (a, b, c) = (cx.sym("a"), cx.sym("b"), cx.sym("c"));
    let square = a * a + b * b + c * c + a * b + a * b + b * c + b * c + a * c + a * c;
    let e = ((a + b + c).pow(6) - square.pow(3)).id();
    let mut small = Budget { terms: 1_000_000, work: 50 };
    let err = simplify_with_budget(&mut cx.graph_mut(), e, &mut small).unwrap_err();
    assert!(matches!(err, SimplifyError::TooLarge { .. }));
    assert_eq!(small.work, 0, "a failed normal form spends the whole budget it had");
    let mut ample = Budget { terms: 1_000_000, work: 1_000_000 };
    let zero = simplify_with_budget(&mut cx.graph_mut(), e, &mut ample).unwrap();
    assert_eq!(cx.graph().as_const(zero).map(|c| c.is_zero()), Some(true));
    assert!(ample.work < 1_000_000 && ample.work > 0, "{ample:?}");
    let left = ample.work;
    let again = simplify_with_budget(&mut cx.graph_mut(), e, &mut ample).unwrap();
    assert_eq!((again, ample.work), (zero, left), "memoised: free");
    assert_eq!(simplify(&mut cx.graph_mut(), e).unwrap(), zero);
}

/// The planar 3R wrist-point Jacobian with symbolic link lengths, built by hand.
fn planar3r_jacobian(cx: &Context) -> [[Ex<'_>; 3]; 2] {
    let (q1, q2, q3) = (cx.sym("q1"), cx.sym("q2"), cx.sym("q3"));
    let (r1, r2, r3) = (cx.sym("r1"), cx.sym("r2"), cx.sym("r3"));
    let (a1, a12, a123) = (q1, q1 + q2, q1 + q2 + q3);
    let x = r1 * a1.cos() + r2 * a12.cos() + r3 * a123.cos();
    let y = r1 * a1.sin() + r2 * a12.sin() + r3 * a123.sin();
    let d = |e: Ex<'_>, wrt: &str| {
        let s = cx.graph_mut().symbol_id(wrt);
        let id = crate::diff(&mut cx.graph_mut(), e.id(), s);
        cx.wrap(id)
    };
    [[d(x, "q1"), d(x, "q2"), d(x, "q3")], [d(y, "q1"), d(y, "q2"), d(y, "q3")]]
}

#[test]
fn manipulability_is_the_norm_of_the_null_space_vector() {
    let cx = Context::new();
    let j = planar3r_jacobian(&cx);
    // n_J component i = (−1)^(i+1) det(J without column i).
    let minor = |a: usize, b: usize| j[0][a] * j[1][b] - j[0][b] * j[1][a];
    let n = [minor(1, 2), -minor(0, 2), minor(0, 1)];
    let jjt = |r: usize, s: usize| (0..3).fold(cx.int(0), |acc, k| acc + j[r][k] * j[s][k]);
    let det = jjt(0, 0) * jjt(1, 1) - jjt(0, 1) * jjt(1, 0);
    let norm2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    assert_eq!(canon(det, &cx), canon(norm2, &cx));
    // And a wrong identity is rejected.
    assert_ne!(canon(det, &cx), canon(norm2 + n[0], &cx));
}

#[test]
fn null_space_vector_displays_contracted_and_factored() {
    let cx = Context::new();
    let j = planar3r_jacobian(&cx);
    let minor = |a: usize, b: usize| j[0][a] * j[1][b] - j[0][b] * j[1][a];
    let (q2, q3) = (cx.sym("q2"), cx.sym("q3"));
    let (r1, r2, r3) = (cx.sym("r1"), cx.sym("r2"), cx.sym("r3"));
    let s23 = (q2 + q3).sin();
    // The forms DESIGN.md gives, built as they should print.
    let expected = [
        r2 * r3 * q3.sin(),
        cx.wrap({
            let inner = (r1 * s23 + r2 * q3.sin()).id();
            let k = (-r3).id();
            let id = cx.graph_mut().mul(&[k, inner]);
            id
        }),
        cx.wrap({
            let inner = (r2 * q2.sin() + r3 * s23).id();
            let id = cx.graph_mut().mul(&[r1.id(), inner]);
            id
        }),
    ];
    let got = [disp(minor(1, 2), &cx), disp(-minor(0, 2), &cx), disp(minor(0, 1), &cx)];
    for (g, e) in got.iter().zip(&expected) {
        assert_eq!(*g, e.id());
    }
}

#[test]
fn forward_kinematics_contracts_to_angle_sums() {
    let cx = Context::new();
    let (q1, q2, q3) = (cx.sym("q1"), cx.sym("q2"), cx.sym("q3"));
    let (r1, r2, r3) = (cx.sym("r1"), cx.sym("r2"), cx.sym("r3"));
    let x = r1 * q1.cos() + r2 * (q1 + q2).cos() + r3 * (q1 + q2 + q3).cos();
    let expanded = canon(x, &cx);
    assert_ne!(expanded, x.id(), "the normal form expands angle sums");
    assert_eq!(disp(x, &cx), x.id());
    let diffangle = (q1 - q2).sin() * r1;
    assert_eq!(disp(diffangle, &cx), diffangle.id());
}

#[test]
fn normal_form_is_idempotent_and_display_is_equal() {
    let cx = Context::new();
    let (q1, q2) = (cx.sym("q1"), cx.sym("q2"));
    let r = cx.sym("r");
    let cases = [
        (q1 + q2).cos().pow(3) * r - (q1 / 2).sin(),
        (q1 * q2).sin() + (q1 - 1).cos(),
        (q1.sin() + r).sqrt() / (q2.cos() + 2) + (q1 + q2).exp(),
        cx.constant(Rational::new(3, 4).unwrap()) * q1.cos().pow(2) - q2,
    ];
    for e in cases {
        let s = canon(e, &cx);
        assert_eq!(canon(cx.wrap(s), &cx), s);
        let d = disp(e, &cx);
        assert!(equivalent(&mut cx.graph_mut(), d, e.id()).unwrap());
    }
}
