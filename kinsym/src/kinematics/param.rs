//! Robot parameters: exact numbers from floats and decimal text, and constant expressions.
//!
//! Spec files and URDF documents give link lengths and angles as decimals. They must enter the
//! graph as the exact rationals the author wrote (`0.36` is 9/25, not the nearest binary
//! fraction), so floats are converted through their shortest round-trip decimal text, which is
//! the text the author wrote whenever it had at most 17 significant digits. URDF values that
//! are within 1e-12 of 0, ±1 or (for angles) a whole number of quarter turns are snapped to
//! those exact values, so that `cos(π/2)` entries fold to exact zeros. Parameters given as text
//! (`"r1"`, `"-pi/2"`) go through the expression parser, with the joint angles `q1 …` reserved.

use crate::expr::{ExprId, Graph, SymbolId};
use crate::number::Rational;
use crate::parse::{self, ParseError, ParseErrorKind, Resolution};
use crate::tape;

/// How close a URDF value must be to 0, ±1 or a multiple of π/2 to be snapped to it.
const SNAP_TOLERANCE: f64 = 1e-12;

/// The exact decimal a finite float stands for: its shortest round-trip representation
/// (`0.36` → 9/25). `None` for NaN and infinities.
pub(crate) fn exact_decimal(x: f64) -> Option<Rational> {
    if !x.is_finite() {
        return None;
    }
    // `{}` prints the shortest text that reads back to the same float, never in exponent form.
    let text = format!("{}", x.abs());
    let magnitude = Rational::parse_decimal(&text).ok().or_else(|| Rational::from_f64(x.abs()))?;
    Some(if x < 0.0 { magnitude.neg() } else { magnitude })
}

/// A URDF length or axis component: snapped to 0 or ±1 when within [`SNAP_TOLERANCE`],
/// otherwise its exact decimal. `None` for NaN and infinities.
pub(crate) fn snapped(x: f64) -> Option<Rational> {
    for exact in [-1, 0, 1] {
        if (x - exact as f64).abs() <= SNAP_TOLERANCE {
            return Some(Rational::int(exact));
        }
    }
    exact_decimal(x)
}

/// A URDF angle: `k·π/2` exactly when within [`SNAP_TOLERANCE`] of it, otherwise its exact
/// decimal. `None` for NaN and infinities.
pub(crate) fn snapped_angle(graph: &mut Graph, x: f64) -> Option<ExprId> {
    if !x.is_finite() {
        return None;
    }
    let quarter_turns = (x / std::f64::consts::FRAC_PI_2).round();
    if (x - quarter_turns * std::f64::consts::FRAC_PI_2).abs() <= SNAP_TOLERANCE
        && quarter_turns.abs() < 1e6
    {
        let k = Rational::new(quarter_turns as i64, 2)?;
        let pi = graph.pi();
        return Some(graph.scale_by(k, pi));
    }
    let value = exact_decimal(x)?;
    Some(graph.constant(value))
}

/// Whether `name` is a joint angle `qN`, which robot parameters may not mention.
fn is_joint_angle(name: &str) -> bool {
    name.strip_prefix('q').is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
}

/// Parses a robot parameter: a number or an expression in parameter symbols (`r1`, `l2`) and
/// `pi`, but not in the joint angles `q1 …` (nor their spellings `θ1`, `theta1`).
/// A constant parameter must also be a finite, and (unless exactly zero) nonzero, `f64`: the
/// emitter writes it as one, so `1e400` would become `inf` and `1e-400` a zero-length link.
pub(crate) fn parse_parameter(graph: &mut Graph, text: &str) -> Result<ExprId, ParseError> {
    let e = parse_symbolic_parameter(graph, text)?;
    if let Ok(value) = constant_value(graph, e) {
        let exact_zero = graph.as_const(e).is_some_and(|c| c.is_zero());
        let problem = if !value.is_finite() {
            Some(format!("{text} is not finite as a 64-bit float ({value})"))
        } else if value == 0.0 && !exact_zero {
            Some(format!("{text} underflows to 0 as a 64-bit float"))
        } else {
            None
        };
        if let Some(message) = problem {
            return Err(*ParseError::new(ParseErrorKind::Rejected(message), 0..text.len(), text));
        }
    }
    Ok(e)
}

fn parse_symbolic_parameter(graph: &mut Graph, text: &str) -> Result<ExprId, ParseError> {
    parse::parse_with(graph, text, &mut |_, name| {
        if is_joint_angle(name) {
            Resolution::Reject(format!("joint angle '{name}' cannot appear in a robot parameter"))
        } else if ["nan", "inf", "infinity"].contains(&name.to_ascii_lowercase().as_str()) {
            // Not a parameter symbol that happens to be called `nan`: a non-finite number.
            Resolution::Reject(format!("a robot parameter must be finite, found '{name}'"))
        } else {
            Resolution::Symbol
        }
    })
}

/// The value of an expression without free symbols other than `pi`, as a float; the name of a
/// free symbol otherwise.
pub(crate) fn constant_value(graph: &Graph, e: ExprId) -> Result<f64, String> {
    if let Some(&sym) = graph.free_symbols(&[e]).iter().find(|&&s| s != SymbolId::PI) {
        return Err(graph.symbol_name(sym).to_owned());
    }
    let value = tape::Tape::new(graph, &[e]).eval(&tape::Bindings::new(graph));
    Ok(value.first().copied().unwrap_or(f64::NAN))
}

/// Joint limits `(lower, upper)` from two constant expressions; an error message unless both
/// are finite constants with `lower < upper`.
pub(crate) fn limits(graph: &Graph, lower: ExprId, upper: ExprId) -> Result<(f64, f64), String> {
    let value = |e| {
        constant_value(graph, e)
            .map_err(|sym| format!("limits must be constants, found symbol '{sym}'"))
    };
    let (lo, hi) = (value(lower)?, value(upper)?);
    if !lo.is_finite() || !hi.is_finite() {
        return Err(format!("limits must be finite, found [{lo}, {hi}]"));
    }
    if lo > hi {
        return Err(format!("lower limit {lo} is above upper limit {hi}"));
    }
    if lo == hi {
        return Err(format!(
            "limits [{lo}, {hi}] leave the joint no range: leave 'limits' out for a joint without limits"
        ));
    }
    Ok((lo, hi))
}

/// Limits given as floats (URDF) as exact constants: the decimals the floats stand for.
/// `None` if either is not finite.
pub(crate) fn exact_limits(
    graph: &mut Graph,
    (lower, upper): (f64, f64),
) -> Option<(ExprId, ExprId)> {
    let (lower, upper) = (exact_decimal(lower)?, exact_decimal(upper)?);
    Some((graph.constant(lower), graph.constant(upper)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_become_the_decimals_they_print_as() {
        assert_eq!(exact_decimal(0.36), Rational::new(9, 25));
        assert_eq!(exact_decimal(-0.0203), Rational::new(-203, 10000));
        assert_eq!(exact_decimal(1e-20), Rational::parse_decimal("1e-20").ok());
        assert_eq!(exact_decimal(f64::NAN), None);
        assert_eq!(exact_decimal(f64::NEG_INFINITY), None);
    }

    #[test]
    fn urdf_values_snap_to_exact_constants() {
        let mut g = Graph::new();
        assert_eq!(snapped(6.123233995736766e-17), Some(Rational::ZERO));
        assert_eq!(snapped(-0.9999999999999999), Some(Rational::int(-1)));
        assert_eq!(snapped(0.4), Rational::new(2, 5));
        let half_pi = parse::parse(&mut g, "pi/2").unwrap();
        assert_eq!(snapped_angle(&mut g, std::f64::consts::FRAC_PI_2), Some(half_pi));
        let minus_pi = parse::parse(&mut g, "-pi").unwrap();
        assert_eq!(snapped_angle(&mut g, -std::f64::consts::PI + 1e-13), Some(minus_pi));
        let zero = g.int(0);
        assert_eq!(snapped_angle(&mut g, 1e-13), Some(zero));
        let c = g.constant(Rational::new(3, 10).unwrap());
        assert_eq!(snapped_angle(&mut g, 0.3), Some(c));
    }

    #[test]
    fn parameters_may_not_use_joint_angles() {
        let mut g = Graph::new();
        assert!(parse_parameter(&mut g, "r1 + 0.5").is_ok());
        let err = parse_parameter(&mut g, "2*θ3").unwrap_err();
        assert_eq!(
            err.to_string(),
            "joint angle 'q3' cannot appear in a robot parameter at column 3"
        );
        let r = parse_parameter(&mut g, "r1").unwrap();
        assert_eq!(constant_value(&g, r), Err("r1".into()));
        let e = parse_parameter(&mut g, "-170*pi/180").unwrap();
        let v = constant_value(&g, e).unwrap();
        assert!((v + 170f64.to_radians()).abs() < 1e-15);
    }
}
