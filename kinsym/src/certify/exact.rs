//! Exact evaluation of expressions at configurations where every sine and cosine is rational:
//! multiples of π/2 and the "Pythagorean" angles 2·atan(t) for rational t (sin = 2t/(1 + t²),
//! cos = (1 − t²)/(1 + t²)), with exact rational parameters. A witness evaluated here is a
//! computation in Q, not a floating-point estimate.
//!
//! Sines and cosines of integer combinations of angles (and of multiples of π/2) are expanded
//! by the addition formulas on the exact values; a bare angle is rational only when it is 0,
//! and anything else (√ of a non-square, exp, …) makes the value unavailable rather than
//! approximated.

use rustc_hash::FxHashMap;

use crate::expr::{ExprId, Func, Graph, Node, SymbolId};
use crate::number::Rational;

/// The bits beyond which an intermediate value gives up (a witness is meant to be small).
const MAX_BITS: u64 = 1 << 14;

/// An angle whose sine and cosine are rational.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct ExactAngle {
    /// sin.
    pub(super) sin: Rational,
    /// cos.
    pub(super) cos: Rational,
    /// The angle in floating point.
    pub(super) value: f64,
    /// The angle as text: `0`, `π/2`, `2·atan(1/2)`.
    pub(super) label: String,
}

impl ExactAngle {
    /// The candidate angles, simplest first: 0, ±π/2, π, then 2·atan(t) for t = ±1/2, ±2,
    /// ±1/3, ±3.
    pub(super) fn candidates() -> Vec<ExactAngle> {
        let r = |n: i64, d: i64| Rational::new(n, d).unwrap_or(Rational::ZERO);
        let pi = std::f64::consts::PI;
        let mut out = vec![
            ExactAngle { sin: r(0, 1), cos: r(1, 1), value: 0.0, label: "0".into() },
            ExactAngle { sin: r(1, 1), cos: r(0, 1), value: pi / 2.0, label: "π/2".into() },
            ExactAngle { sin: r(-1, 1), cos: r(0, 1), value: -pi / 2.0, label: "−π/2".into() },
        ];
        for (n, d) in [(1, 2), (-1, 2), (2, 1), (-2, 1), (1, 3), (-1, 3), (3, 1), (-3, 1)] {
            let t = r(n, d);
            let t2 = t.mul(&t);
            let den = Rational::ONE.add(&t2);
            let sin = Rational::int(2).mul(&t).div(&den).unwrap_or(Rational::ZERO);
            let cos = Rational::ONE.sub(&t2).div(&den).unwrap_or(Rational::ZERO);
            let text = if d == 1 { format!("{n}") } else { format!("{n}/{d}") };
            let label = format!("2·atan({})", text.replace('-', "−"));
            out.push(ExactAngle { sin, cos, value: 2.0 * (n as f64 / d as f64).atan(), label });
        }
        out.push(ExactAngle { sin: r(0, 1), cos: r(-1, 1), value: pi, label: "π".into() });
        out
    }
}

/// A configuration with exact sines and cosines, and exact parameter values.
#[derive(Clone, Debug)]
pub(super) struct ExactPoint {
    /// The joints and their angles.
    pub(super) angles: Vec<(SymbolId, ExactAngle)>,
    /// The parameters and their values.
    pub(super) params: Vec<(SymbolId, Rational)>,
}

fn too_big(x: &Rational) -> bool {
    x.bits() > MAX_BITS
}

/// The value of every root at `point`, or `None` where one is not a rational number there (or
/// an intermediate value exceeds the size a witness should have, or a denominator vanishes).
pub(super) fn eval(graph: &Graph, point: &ExactPoint, roots: &[ExprId]) -> Option<Vec<Rational>> {
    let mut e =
        Evaluator { graph, point, values: FxHashMap::default(), angles: FxHashMap::default() };
    for id in graph.reachable(roots) {
        let v = e.node(id);
        e.values.insert(id, v);
    }
    roots.iter().map(|r| e.values.get(r).cloned().flatten()).collect()
}

struct Evaluator<'a> {
    graph: &'a Graph,
    point: &'a ExactPoint,
    /// Rational values of the nodes seen (`None`: not rational here).
    values: FxHashMap<ExprId, Option<Rational>>,
    /// (sin, cos) of angle expressions.
    angles: FxHashMap<ExprId, Option<(Rational, Rational)>>,
}

impl Evaluator<'_> {
    fn value(&self, id: ExprId) -> Option<&Rational> {
        self.values.get(&id).and_then(Option::as_ref)
    }

    fn node(&mut self, id: ExprId) -> Option<Rational> {
        let v = match self.graph.node(id).clone() {
            Node::Const(c) => Some(c),
            Node::Sym(s) => self.symbol(s),
            Node::Add(terms) => {
                let mut acc = Rational::ZERO;
                for t in terms.iter() {
                    acc = acc.add(self.value(*t)?);
                }
                Some(acc)
            }
            Node::Mul(factors) => {
                // A zero factor makes the product zero even beside an irrational one.
                if factors.iter().any(|f| self.value(*f).is_some_and(Rational::is_zero)) {
                    return Some(Rational::ZERO);
                }
                let mut acc = Rational::ONE;
                for f in factors.iter() {
                    acc = acc.mul(self.value(*f)?);
                }
                Some(acc)
            }
            Node::Pow(base, exp) => self.value(base)?.pow(exp),
            Node::Func(Func::Sin, arg) => self.angle(arg).map(|(s, _)| s),
            Node::Func(Func::Cos, arg) => self.angle(arg).map(|(_, c)| c),
            Node::Func(Func::Sqrt, arg) => self.value(arg)?.sqrt_exact(),
            Node::Func(Func::Abs, arg) => Some(self.value(arg)?.abs()),
            Node::Func(Func::Sign, arg) => {
                let v = self.value(arg)?;
                Some(Rational::int(if v.is_zero() {
                    0
                } else if v.is_negative() {
                    -1
                } else {
                    1
                }))
            }
            Node::Func(Func::Exp, arg) => self.value(arg)?.is_zero().then_some(Rational::ONE),
            Node::Func(Func::Ln, arg) => self.value(arg)?.is_one().then_some(Rational::ZERO),
        };
        v.filter(|x| !too_big(x))
    }

    fn symbol(&self, s: SymbolId) -> Option<Rational> {
        if let Some((_, v)) = self.point.params.iter().find(|(p, _)| *p == s) {
            return Some(v.clone());
        }
        // A bare angle is rational only at 0 (π is not).
        let (_, a) = self.point.angles.iter().find(|(p, _)| *p == s)?;
        (a.value == 0.0).then_some(Rational::ZERO)
    }

    /// (sin, cos) of an angle expression: a joint, π, 0, sums and integer multiples of those,
    /// and half-integer multiples of π.
    fn angle(&mut self, id: ExprId) -> Option<(Rational, Rational)> {
        if let Some(v) = self.angles.get(&id) {
            return v.clone();
        }
        let v = self.angle_uncached(id);
        self.angles.insert(id, v.clone());
        v
    }

    fn angle_uncached(&mut self, id: ExprId) -> Option<(Rational, Rational)> {
        match self.graph.node(id).clone() {
            Node::Sym(SymbolId::PI) => Some((Rational::ZERO, Rational::int(-1))),
            Node::Sym(s) => {
                let (_, a) = self.point.angles.iter().find(|(p, _)| *p == s)?;
                Some((a.sin.clone(), a.cos.clone()))
            }
            Node::Const(c) if c.is_zero() => Some((Rational::ZERO, Rational::ONE)),
            Node::Add(terms) => {
                let mut acc = (Rational::ZERO, Rational::ONE);
                for t in terms.iter() {
                    let b = self.angle(*t)?;
                    acc = sum(&acc, &b);
                }
                Some(acc)
            }
            Node::Mul(factors) if factors.len() == 2 => {
                let k = self.graph.as_const(factors[0])?.clone();
                if self.graph.as_sym(factors[1]) == Some(SymbolId::PI) {
                    // k·π with 2k an integer: a whole number of quarter turns.
                    let quarters = k.mul(&Rational::int(2)).to_i64()?.rem_euclid(4);
                    let (s, c) = match quarters {
                        0 => (0, 1),
                        1 => (1, 0),
                        2 => (0, -1),
                        _ => (-1, 0),
                    };
                    return Some((Rational::int(s), Rational::int(c)));
                }
                let k = k.to_i64().filter(|k| k.abs() <= 64)?;
                let base = self.angle(factors[1])?;
                let mut acc = (Rational::ZERO, Rational::ONE);
                for _ in 0..k.unsigned_abs() {
                    acc = sum(&acc, &base);
                }
                Some(if k < 0 { (acc.0.neg(), acc.1) } else { acc })
            }
            _ => None,
        }
    }
}

/// (sin, cos) of a + b.
fn sum(a: &(Rational, Rational), b: &(Rational, Rational)) -> (Rational, Rational) {
    (a.0.mul(&b.1).add(&a.1.mul(&b.0)), a.1.mul(&b.1).sub(&a.0.mul(&b.0)))
}

/// The candidate configurations, simplest first: tuples of [`ExactAngle::candidates`] by
/// increasing total index (then lexicographically), at most `limit` of them.
pub(super) fn candidate_points(n: usize, limit: usize) -> Vec<Vec<usize>> {
    let k = ExactAngle::candidates().len();
    let mut out = Vec::new();
    let max_total = n * (k - 1);
    for total in 0..=max_total {
        let mut tuple = vec![0usize; n];
        tuples_with_total(&mut tuple, 0, total, k, &mut out, limit);
        if out.len() >= limit {
            break;
        }
    }
    out.truncate(limit);
    out
}

fn tuples_with_total(
    tuple: &mut Vec<usize>,
    at: usize,
    left: usize,
    k: usize,
    out: &mut Vec<Vec<usize>>,
    limit: usize,
) {
    if out.len() >= limit {
        return;
    }
    if at + 1 == tuple.len() {
        if left < k {
            tuple[at] = left;
            out.push(tuple.clone());
        }
        return;
    }
    for v in 0..k.min(left + 1) {
        tuple[at] = v;
        tuples_with_total(tuple, at + 1, left - v, k, out, limit);
        if out.len() >= limit {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pythagorean_angles_have_rational_sines() {
        for a in ExactAngle::candidates() {
            let one = a.sin.mul(&a.sin).add(&a.cos.mul(&a.cos));
            assert!(one.is_one(), "{}", a.label);
            assert!((a.sin.to_f64() - a.value.sin()).abs() < 1e-15, "{}", a.label);
            assert!((a.cos.to_f64() - a.value.cos()).abs() < 1e-15, "{}", a.label);
        }
    }

    #[test]
    fn sums_and_multiples_of_angles_evaluate_exactly() {
        let mut g = Graph::new();
        let e = crate::parse::parse(&mut g, "sin(q1 + 2*q2) * r + cos(q1 - pi/2) + (q3 - 1)^2")
            .unwrap();
        let (q1, q2, q3, r) = (
            g.find_symbol("q1").unwrap(),
            g.find_symbol("q2").unwrap(),
            g.find_symbol("q3").unwrap(),
            g.find_symbol("r").unwrap(),
        );
        let c = ExactAngle::candidates();
        // q1 = π/2, q2 = 2·atan(1/2), q3 = 0, r = 3/4.
        let point = ExactPoint {
            angles: vec![(q1, c[1].clone()), (q2, c[3].clone()), (q3, c[0].clone())],
            params: vec![(r, Rational::new(3, 4).unwrap())],
        };
        let v = eval(&g, &point, &[e]).unwrap()[0].clone();
        let expected = ((std::f64::consts::FRAC_PI_2 + 2.0 * c[3].value).sin()) * 0.75
            + (std::f64::consts::FRAC_PI_2 - std::f64::consts::FRAC_PI_2).cos()
            + 1.0;
        assert!((v.to_f64() - expected).abs() < 1e-14, "{v} vs {expected}");
        // A bare nonzero angle is irrational: no value.
        let bare = crate::parse::parse(&mut g, "q2 + sin(q1)").unwrap();
        assert!(eval(&g, &point, &[bare]).is_none());
    }

    #[test]
    fn candidates_come_simplest_first_and_distinct() {
        let points = candidate_points(3, 50);
        assert_eq!(points.len(), 50);
        assert_eq!(points[0], vec![0, 0, 0]);
        assert_eq!(points[1], vec![0, 0, 1]);
        let totals: Vec<usize> = points.iter().map(|p| p.iter().sum()).collect();
        assert!(totals.windows(2).all(|w| w[0] <= w[1]));
        let mut unique = points.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), points.len());
    }
}
