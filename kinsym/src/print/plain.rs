//! The plain ASCII notation: the text that [`crate::parse`] reads back to the same id.
//!
//! Explicit `*`, every function with parentheses (`sin(q2)^2`), `^` with a positive integer,
//! and negative powers and rational coefficients written as divisions (`3*r1/2`,
//! `1/sin(q2)^2`). The graph constructors canonicalise each such division back to the node
//! that was printed, which the round-trip tests below check for every shared fixture.

use super::{Fraction, FuncForm, Style};
use crate::expr::Func;

/// The plain style table.
pub(super) const STYLE: Style = Style {
    minus: "-",
    times: "*",
    times_numbers: "*",
    open: "(",
    close: ")",
    fraction: Fraction::Slash,
    bare_args: false,
    space_after_mark: false,
    trig_power_on_name: false,
    compact_args: false,
    symbol: str::to_owned,
    exponent,
    func,
};

fn exponent(n: u32) -> String {
    format!("^{n}")
}

fn func(f: Func) -> FuncForm {
    FuncForm::Prefix(f.name())
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{self, render};
    use super::super::plain;

    #[test]
    fn squared_sines() {
        insta::assert_snapshot!(render(fixtures::squared_sines, plain), @"sin(q2)^2 + sin(q3)^2");
    }

    #[test]
    fn planar_3r_n_j() {
        insta::assert_snapshot!(render(fixtures::planar_3r_n_j, plain), @r"
        r2*r3*sin(q3)
        -r3*(r1*sin(q2 + q3) + r2*sin(q3))
        r1*(r2*sin(q2) + r3*sin(q2 + q3))
        ");
    }

    #[test]
    fn fractions() {
        insta::assert_snapshot!(render(fixtures::fractions, plain), @r"
        r1/(r2 + r3)
        1/sin(q2)
        sin(q2)/r1
        r1/sin(q2)
        1/x^2
        r1/(r2*sin(q2))
        sin(q2)^2/(r2 + r3)
        r1*sin(q2)/(r2 + r3)
        1/(r1*x)
        ");
    }

    #[test]
    fn coefficients() {
        insta::assert_snapshot!(render(fixtures::coefficients, plain), @r"
        3*r1/2
        x/2
        -x/2
        r1 - 3*x*y/4
        -5/3
        1/2 + x
        2*x/(3*y)
        ");
    }

    #[test]
    fn signs() {
        insta::assert_snapshot!(render(fixtures::signs, plain), @r"
        a - b
        -a + b
        -a - b + c
        -a
        a - 2*b
        -a^2
        ");
    }

    #[test]
    fn roots_and_pi() {
        insta::assert_snapshot!(render(fixtures::roots_and_pi, plain), @r"
        sqrt(r1^2 + r2^2)
        sqrt(2)
        sqrt(x)
        sqrt(x)^3
        sin(pi/2 + q1)
        2*pi*r1
        pi^2
        ");
    }

    #[test]
    fn functions() {
        insta::assert_snapshot!(render(fixtures::functions, plain), @r"
        sin(cos(q1))
        exp(sqrt(x))
        ln(abs(x))
        cos(q1 + q2)^3
        cos(q1 - 2*q2)
        sin(-q1)
        ln(x)^2
        abs(x)^2
        x*(r1 + r2)*sin(q1)*cos(q2)
        sign(q12)
        ");
    }
}

/// Parsing `plain(e)` rebuilds exactly `e`, in the same graph.
#[cfg(test)]
mod roundtrip {
    use super::super::fixtures;
    use super::super::plain;
    use crate::expr::{ExprId, Func, Graph};
    use crate::number::Rational;
    use crate::parse::parse;

    /// Whether some symbol-free subexpression of `e` evaluates to a non-finite value.
    fn has_undefined_constant(g: &Graph, e: ExprId) -> bool {
        use crate::expr::Node;
        if crate::tape::evaluate(g, e, &[]).is_ok_and(|v| !v.is_finite()) {
            return true;
        }
        match g.node(e) {
            Node::Add(children) | Node::Mul(children) => {
                children.iter().any(|&c| has_undefined_constant(g, c))
            }
            Node::Pow(b, _) | Node::Func(_, b) => has_undefined_constant(g, *b),
            Node::Const(_) | Node::Sym(_) => false,
        }
    }

    #[track_caller]
    fn check(g: &mut Graph, e: ExprId) {
        let text = plain(g, e);
        let back = match parse(g, &text) {
            Ok(back) => back,
            // The parser refuses a function of constants without a real value; the random
            // expression must then really hold one (some constant part evaluates non-finite).
            Err(err) if matches!(err.kind, crate::parse::ParseErrorKind::Undefined(_)) => {
                assert!(has_undefined_constant(g, e), "'{text}' was refused as undefined: {err}");
                return;
            }
            Err(err) => panic!("'{text}' does not parse: {err}"),
        };
        assert_eq!(back, e, "'{text}' parses to '{}'", plain(g, back));
    }

    #[test]
    fn every_fixture_parses_back() {
        for fixture in fixtures::ALL {
            let mut g = Graph::new();
            for e in fixture(&mut g) {
                check(&mut g, e);
            }
        }
    }

    /// Every node of a random expression, built with the constructors from small pieces.
    #[test]
    fn random_expressions_parse_back() {
        use proptest::prelude::*;
        use proptest::test_runner::{Config, TestRunner};

        #[derive(Clone, Debug)]
        enum Op {
            Add(usize, usize),
            Sub(usize, usize),
            Mul(usize, usize),
            Div(usize, usize),
            Pow(usize, i32),
            Func(usize, usize),
            Const(i64, i64),
        }
        let op = prop_oneof![
            (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Op::Add(a, b)),
            (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Op::Sub(a, b)),
            (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Op::Mul(a, b)),
            (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Op::Div(a, b)),
            (any::<usize>(), -3..4i32).prop_map(|(a, n)| Op::Pow(a, n)),
            (any::<usize>(), 0..Func::ALL.len()).prop_map(|(a, f)| Op::Func(a, f)),
            (-7..8i64, 1..5i64).prop_map(|(n, d)| Op::Const(n, d)),
        ];
        let mut runner = TestRunner::new(Config { cases: 256, ..Config::default() });
        runner
            .run(&proptest::collection::vec(op, 1..12), |ops| {
                let mut g = Graph::new();
                let mut pool: Vec<ExprId> =
                    ["q1", "q2", "r1", "pi"].iter().map(|n| g.symbol(n)).collect();
                for op in ops {
                    let pick = |i: usize| pool[i % pool.len()];
                    let e = match op {
                        Op::Add(a, b) => g.add(&[pick(a), pick(b)]),
                        Op::Sub(a, b) => g.sub(pick(a), pick(b)),
                        Op::Mul(a, b) => g.mul(&[pick(a), pick(b)]),
                        Op::Div(a, b) => match g.div(pick(a), pick(b)) {
                            Ok(e) => e,
                            Err(_) => continue,
                        },
                        // Powers of constants would grow without bound; the parser caps them.
                        Op::Pow(a, _) if g.as_const(pick(a)).is_some() => continue,
                        Op::Pow(a, n) => match g.pow(pick(a), n) {
                            Ok(e) => e,
                            Err(_) => continue,
                        },
                        Op::Func(a, f) => g.func(Func::ALL[f], pick(a)),
                        Op::Const(n, d) => g.constant(Rational::new(n, d).unwrap()),
                    };
                    pool.push(e);
                }
                for e in g.reachable(&pool) {
                    check(&mut g, e);
                }
                Ok(())
            })
            .unwrap();
    }
}
