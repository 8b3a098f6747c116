//! Tests of the parser: precedence, names, numbers, errors with their spans.

use super::*;
use crate::tape::evaluate;
use proptest::prelude::*;

#[track_caller]
fn err(text: &str) -> ParseError {
    match parse(&mut Graph::new(), text) {
        Ok(id) => panic!("{text:?} parsed to {id:?}"),
        Err(e) => e,
    }
}

/// The kind and 1-based column of the error for `text`.
#[track_caller]
fn kind_at(text: &str) -> (ParseErrorKind, usize) {
    let e = err(text);
    assert_eq!(e.column(text), e.column, "stored and computed column of {text:?}");
    let column = e.column(text);
    (e.kind, column)
}

#[track_caller]
fn rendered(text: &str) -> String {
    err(text).render(text)
}

#[track_caller]
fn value(text: &str, values: &[(&str, f64)]) -> f64 {
    let mut g = Graph::new();
    let e = parse(&mut g, text).unwrap();
    evaluate(&g, e, values).unwrap()
}

/// Asserts that all texts parse to the same id of one graph.
#[track_caller]
fn same(texts: &[&str]) {
    let mut g = Graph::new();
    let ids: Vec<ExprId> = texts.iter().map(|t| parse(&mut g, t).unwrap()).collect();
    for (t, id) in texts.iter().zip(&ids) {
        assert_eq!(*id, ids[0], "{t:?} differs from {:?}", texts[0]);
    }
}

#[test]
fn joint_angle_spellings_are_one_symbol() {
    let mut g = Graph::new();
    let ids: Vec<ExprId> =
        ["θ2", "theta2", "q2"].iter().map(|t| parse(&mut g, t).unwrap()).collect();
    assert_eq!(ids, [ids[0]; 3]);
    assert_eq!(g.symbol_name(g.as_sym(ids[0]).unwrap()), "q2");
    assert_eq!(g.find_symbol("θ2"), None);
    let bare = parse(&mut g, "θ").unwrap();
    assert_eq!(g.symbol_name(g.as_sym(bare).unwrap()), "θ");
    same(&["2*θ10 - theta1", "2*q10 - q1"]);
}

#[test]
fn decimals_are_exact() {
    let mut g = Graph::new();
    for (text, num, den) in [("0.8", 4, 5), ("1e-3", 1, 1000), (".5", 1, 2), ("2.50E1", 25, 1)] {
        let id = parse(&mut g, text).unwrap();
        assert_eq!(g.as_const(id), Rational::new(num, den).as_ref(), "{text}");
    }
    same(&["0.8*q1", "4/5*q1", "q1*8/10"]);
}

#[test]
fn pi_and_unicode_operators() {
    let mut g = Graph::new();
    let pi = g.pi();
    assert_eq!(parse(&mut g, "pi").unwrap(), pi);
    assert_eq!(parse(&mut g, "π").unwrap(), pi);
    assert!((value("cos(π)", &[]) + 1.0).abs() < 1e-15);
    same(&["2·q1 − q2×3", "2*q1 - q2*3", "2\u{a0}*\u{2003}q1\t-\nq2 * 3"]);
}

#[test]
fn precedence_and_associativity() {
    assert_eq!(value("-x^2", &[("x", 3.0)]), -9.0);
    assert_eq!(value("(-x)^2", &[("x", 3.0)]), 9.0);
    assert_eq!(value("-2^2", &[]), -4.0);
    assert_eq!(value("2^3^2", &[]), 512.0);
    assert_eq!(value("2**3**2", &[]), 512.0);
    assert_eq!(value("2^-1", &[]), 0.5);
    assert_eq!(value("1 + 2*3", &[]), 7.0);
    assert_eq!(value("(1 + 2)*3", &[]), 9.0);
    assert_eq!(value("8/2/2", &[]), 2.0);
    assert_eq!(value("2 - 3 - 4", &[]), -5.0);
    assert_eq!(value("2*-3 + +4", &[]), -2.0);
    assert_eq!(value("x/y*z", &[("x", 6.0), ("y", 3.0), ("z", 5.0)]), 10.0);
    assert_eq!(value("2^(1+1)", &[]), 4.0);
}

#[test]
fn functions() {
    same(&["tan(q1)", "sin(q1)/cos(q1)", "sin(q1)*cos(q1)^-1"]);
    same(&["cot(q1)", "cos(q1)/sin(q1)"]);
    same(&["sec(q1) + csc(q2)", "1/cos(q1) + 1/sin(q2)"]);
    same(&["log(q1)", "ln(q1)"]);
    let tan = value("tan(x)", &[("x", 0.3)]);
    assert!((tan - 0.3f64.tan()).abs() < 1e-15);
    assert_eq!(value("abs(-2) + sign(-3) + exp(0) + sqrt(9/4)", &[]), 3.5);
}

#[test]
fn half_integer_exponents_are_square_roots() {
    same(&["q1^0.5", "sqrt(q1)", "q1^(1/2)", "q1**.5"]);
    same(&["q1^(3/2)", "sqrt(q1)^3", "sqrt(q1)^2 * sqrt(q1)"]);
    same(&["q1^-0.5", "1/sqrt(q1)"]);
    same(&["4^0.5", "2"]);
    let v = value("2^1.5", &[]);
    assert!((v - 2f64.powf(1.5)).abs() < 1e-15);
}

#[test]
fn error_kinds_and_columns() {
    use ParseErrorKind as K;
    let token = |found: &str, expected| K::UnexpectedToken { found: found.into(), expected };
    assert_eq!(kind_at(""), (K::Empty, 1));
    assert_eq!(kind_at(" \t\u{2003}"), (K::Empty, 1));
    assert_eq!(kind_at("q1 $ q2"), (K::UnexpectedChar('$'), 4));
    assert_eq!(kind_at("θ1 + @"), (K::UnexpectedChar('@'), 6));
    assert_eq!(kind_at("q1 + * q2"), (token("*", "an expression"), 6));
    assert_eq!(kind_at("q1 +  "), (token("", "an expression"), 5));
    assert_eq!(kind_at("(1 + )"), (token(")", "an expression"), 6));
    assert_eq!(kind_at("(q1 q2)"), (token("q2", "')'"), 5));
    assert_eq!(kind_at("sin(q1 q2)"), (token("q2", "',' or ')'"), 8));
    assert_eq!(kind_at("sin q1"), (token("q1", "'(' after a function name"), 5));
    assert_eq!(kind_at("(q1 + q2"), (K::UnbalancedParen, 1));
    assert_eq!(kind_at("2*(sin(q1)"), (K::UnbalancedParen, 3));
    assert_eq!(kind_at("cos(q1"), (K::UnbalancedParen, 4));
    assert_eq!(kind_at("q1 + q2)"), (K::UnbalancedParen, 8));
    assert_eq!(kind_at(")"), (K::UnbalancedParen, 1));
    assert_eq!(kind_at("q1 q2"), (K::TrailingInput, 4));
    assert_eq!(kind_at("sinh(q1)"), (K::UnknownFunction("sinh".into()), 1));
    assert_eq!(kind_at("q1 * pi(2)"), (K::UnknownFunction("pi".into()), 6));
    assert_eq!(kind_at("1.2.3"), (K::BadNumber("1.2.3".into()), 1));
    assert_eq!(kind_at("q1 + 2e"), (K::BadNumber("2e".into()), 6));
    assert_eq!(kind_at("3q1"), (K::BadNumber("3q1".into()), 1));
    assert_eq!(kind_at("."), (K::BadNumber(".".into()), 1));
    assert_eq!(kind_at("1e99999"), (K::BadNumber("1e99999".into()), 1));
    assert_eq!(kind_at("q1^q2"), (K::BadExponent, 4));
    assert_eq!(kind_at("q1^(1/3)"), (K::BadExponent, 4));
    assert_eq!(kind_at("q1^pi"), (K::BadExponent, 4));
    assert_eq!(kind_at("q1^3000000000"), (K::ExponentOverflow, 4));
    // Powers of non-constant bases: the column is the start of the offending power.
    assert_eq!(kind_at("(q1^65536)^65536"), (K::ExponentOverflow, 2));
    assert_eq!(kind_at("(q1^64)^65"), (K::ExponentOverflow, 1));
    assert_eq!(kind_at("q2^-2147483648"), (K::ExponentOverflow, 1));
    assert_eq!(kind_at("1 + sin(q2)^2147483647"), (K::ExponentOverflow, 5));
    assert_eq!(kind_at("q1^4096*q1"), (K::ExponentOverflow, 1));
    assert!(parse(&mut Graph::new(), "q1^4096 + q2^-4096").is_ok());
    // Functions of constants without a real value.
    assert_eq!(kind_at("q1*sqrt(-1)"), (K::Undefined("sqrt(-1)".into()), 4));
    assert_eq!(kind_at("ln(0) + q2"), (K::Undefined("ln(0)".into()), 1));
    assert_eq!(kind_at("q2*exp(1000)"), (K::Undefined("exp(1000)".into()), 4));
    assert!(parse(&mut Graph::new(), "sqrt(2)*q1 + ln(3) + sqrt(q1)").is_ok());
    assert_eq!(kind_at("1 + 10^999999999"), (K::ExponentOverflow, 8));
    assert_eq!(kind_at("q1/(q2 - q2)"), (K::DivisionByZero, 4));
    assert_eq!(kind_at("1 + 0^-1"), (K::DivisionByZero, 5));
    assert_eq!(kind_at("2*csc(0)"), (K::DivisionByZero, 3));
    let arity = |found| K::WrongArity { function: "sin".into(), expected: 1, found };
    assert_eq!(kind_at("sin(q1, q2)"), (arity(2), 1));
    assert_eq!(kind_at("1+sin()"), (arity(0), 3));
    assert_eq!(kind_at(&format!("{}x{}", "(".repeat(300), ")".repeat(300))), (K::TooDeep, 257));
    assert_eq!(kind_at(&"2^".repeat(300)).0, K::TooDeep);
}

#[test]
fn messages() {
    let message = |text: &str| err(text).to_string();
    assert_eq!(message("(q1 q2)"), "expected ')', found 'q2' at column 5");
    assert_eq!(message("q1 +"), "expected an expression, found end of input at column 5");
    assert_eq!(
        message("q1^q2"),
        "exponent must be an integer or half-integer constant at column 4"
    );
    assert_eq!(message("sin(1, 2)"), "function 'sin' takes 1 argument, found 2 at column 1");
    assert_eq!(message("q1 / 0"), "division by zero at column 6");
    assert_eq!(err("q1 $").span, 3..4);
    assert_eq!(err("q1 q2 + q3  ").span, 3..10);
    assert_eq!(err("x + 2^0.5^2").span, 6..11);
}

#[test]
fn nesting_within_the_limit_and_long_sign_chains_parse() {
    let nested = |open: &str, n, close: &str| format!("{}q1{}", open.repeat(n), close.repeat(n));
    same(&[&nested("(", 255, ")"), "q1"]);
    let mut g = Graph::new();
    let deepest_calls = parse(&mut g, &nested("abs(", 255, ")")).unwrap();
    assert_eq!(g.dag_size(&[deepest_calls]), 256);
    assert_eq!(err(&nested("abs(", 256, ")")).kind, ParseErrorKind::TooDeep);
    assert!(parse(&mut g, &nested("sin(-(", 127, "))")).is_ok());
    assert_eq!(err(&nested("sin(-(", 128, "))")).kind, ParseErrorKind::TooDeep);
    same(&[&format!("{}1", "1^".repeat(255)), "1"]);
    assert_eq!(err(&format!("{}1", "1^".repeat(256))).kind, ParseErrorKind::TooDeep);
    same(&[&format!("{}q1", "-".repeat(10_001)), "-q1"]);
    let long_sum = vec!["q1"; 5000].join(" + ");
    same(&[&long_sum, "5000*q1"]);
}

#[test]
fn rendered_errors() {
    insta::assert_snapshot!(rendered("2 * sinh(q1)"), @r"
    error: unknown function 'sinh' at column 5
      2 * sinh(q1)
          ^^^^
    ");
    insta::assert_snapshot!(rendered("θ1 + (θ2 * 3"), @r"
    error: unbalanced parenthesis at column 6
      θ1 + (θ2 * 3
           ^
    ");
    insta::assert_snapshot!(rendered("sin(θ1)/(θ2 − θ2) + 1"), @r"
    error: division by zero at column 9
      sin(θ1)/(θ2 − θ2) + 1
              ^^^^^^^^^
    ");
    insta::assert_snapshot!(rendered("q1 +"), @r"
    error: expected an expression, found end of input at column 5
      q1 +
          ^
    ");
}

#[test]
fn resolver_rejects_at_the_identifier() {
    let mut g = Graph::new();
    let text = "sin(q1) + θ9";
    let mut seen = Vec::new();
    let e = parse_with(&mut g, text, &mut |_, name| {
        seen.push(name.to_owned());
        match name.strip_prefix('q').and_then(|n| n.parse::<usize>().ok()) {
            Some(1..=3) => Resolution::Symbol,
            _ => Resolution::Reject(format!("joint {name} does not exist; the robot has 3 joints")),
        }
    })
    .unwrap_err();
    assert_eq!(seen, ["q1", "q9"]);
    assert_eq!(e.span, 10..13);
    assert_eq!(e.column(text), 11);
    insta::assert_snapshot!(e.render(text), @r"
    error: joint q9 does not exist; the robot has 3 joints at column 11
      sin(q1) + θ9
                ^^
    ");
}

#[test]
fn resolver_substitutes_expressions() {
    let mut g = Graph::new();
    let q1 = g.symbol("q1");
    let q2 = g.symbol("q2");
    let s = g.sin(q2);
    let manipulability = g.mul(&[q1, s]);
    let mut seen = Vec::new();
    let mut resolve = |_: &mut Graph, name: &str| {
        seen.push(name.to_owned());
        match name {
            "manipulability" => Resolution::Expr(manipulability),
            _ => Resolution::Symbol,
        }
    };
    let e = parse_with(&mut g, "2*manipulability^2 + theta3 + pi", &mut resolve).unwrap();
    assert_eq!(seen, ["manipulability", "q3"]);
    let expected = parse(&mut g, "2*(q1*sin(q2))^2 + q3 + pi").unwrap();
    assert_eq!(e, expected);
}

fn check_total(text: &str) {
    let mut g = Graph::new();
    if let Err(e) = parse(&mut g, text) {
        let Range { start, end } = e.span.clone();
        assert!(start <= end && end <= text.len(), "span {start}..{end} of {text:?}");
        assert!(text.is_char_boundary(start) && text.is_char_boundary(end), "{text:?}");
        assert_eq!(e.column(text), e.column);
        assert!(e.render(text).starts_with("error: "));
    }
}

proptest! {
    #[test]
    fn never_panics_on_arbitrary_text(text in ".*") {
        check_total(&text);
    }

    #[test]
    fn never_panics_on_grammar_like_text(text in "[q0-9a-z+\\-*/^() .,θπ−·eE]{0,40}") {
        check_total(&text);
    }
}
