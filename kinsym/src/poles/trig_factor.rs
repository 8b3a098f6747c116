//! Factoring any trigonometric expression by the pole machinery (the report's §3 uses it for
//! det J_h; [`super::branches`] for G).

use crate::expr::{ExprId, Graph, SymbolId};
use crate::half_angle::{Converter, HalfAngle, HalfAngleFn};
use crate::number::Rational;
use crate::poly::factor;

use super::analysis::{FactorInfo, FactorPoly};
use super::factors::factor_info;
use super::PolesError;

/// The irreducible factors of a trigonometric expression, found by the pole machinery: the
/// half-angle form in lowest terms, its numerator factored over Q, and the zeros at qᵢ = π.
#[derive(Clone, Debug)]
pub struct TrigFactors {
    /// The half-angle variables (angles, then the parameters met).
    pub vars: HalfAngle,
    /// The constant factor of the numerator.
    pub unit: Rational,
    /// The irreducible factors with their multiplicities.
    pub factors: Vec<(FactorInfo, u32)>,
    /// Whether the expression has a non-constant denominator (whose zeros are poles, not zeros).
    pub has_denominator: bool,
}

/// Factors `e`, a polynomial in sines and cosines of `angles` (other symbols are parameters),
/// into irreducible trigonometric factors: the zero set of `e` is the union of the factors'.
///
/// # Example
/// ```
/// use kinsym::{expr::Graph, parse::parse, poles::factor_trig};
/// let mut g = Graph::new();
/// let e = parse(&mut g, "sin(q2) + sin(2*q2)").unwrap();
/// let q2 = g.find_symbol("q2").unwrap();
/// let f = factor_trig(&mut g, e, &[q2], 60_000).unwrap();
/// // sin q2 · (1 + 2 cos q2), and sin q2 = 2 sin(q2/2) cos(q2/2) over the half-angle tangent.
/// let shown: Vec<&str> = f.factors.iter().map(|(i, _)| i.trig.as_str()).collect();
/// assert_eq!(shown, ["sin(q2/2)", "1 + 2 cos q2", "cos(q2/2)"]);
/// ```
pub fn factor_trig(
    graph: &mut Graph,
    e: ExprId,
    angles: &[SymbolId],
    term_limit: usize,
) -> Result<TrigFactors, PolesError> {
    let mut conv = Converter::new(graph, angles, term_limit);
    let value = conv.convert(e).map_err(|err| PolesError::from(err).at("the half-angle form"))?;
    let vars = conv.vars.clone();
    let low = value.lowest_terms();
    let mut out = numerator_factors(graph, &vars, &low);
    out.has_denominator = !low.den.as_constant().is_some_and(|c| c.is_one());
    Ok(out)
}

/// The factors of the numerator of a half-angle function in lowest terms: the factors of its
/// polynomial numerator, then `cos(qᵢ/2)` for each angle where it vanishes at qᵢ = π.
pub(super) fn numerator_factors(
    graph: &mut Graph,
    vars: &HalfAngle,
    low: &HalfAngleFn,
) -> TrigFactors {
    let fz = factor(&low.num);
    let mut factors = Vec::new();
    for f in &fz.factors {
        let p = FactorPoly::Poly(f.poly.clone());
        factors.push((factor_info(graph, vars, &p, f.proven_irreducible), f.multiplicity));
    }
    for i in 0..vars.n_angles() as u32 {
        let zero_order = -low.order_at_pi(i);
        if zero_order > 0 {
            let p = FactorPoly::AtPi(i);
            factors.push((factor_info(graph, vars, &p, true), zero_order as u32));
        }
    }
    TrigFactors { vars: vars.clone(), unit: fz.unit, factors, has_denominator: false }
}
