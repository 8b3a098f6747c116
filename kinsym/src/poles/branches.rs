//! The fifth pass: the branches of G = 0, the irreducible factors of G over the whole torus,
//! each named after the angle relation it stands for (`q2 − q3`, `q2 + q3 − π`, …) or
//! `P (degree d)`.

use crate::expr::Graph;
use crate::half_angle::{HalfAngle, HalfAngleFn};
use crate::number::Rational;
use crate::poly::Poly;

use super::analysis::{Branch, FactorPoly};
use super::trig_factor::numerator_factors;

/// The factors of G.
pub(super) struct GFactors {
    /// The branches, in the order of the factorisation.
    pub branches: Vec<Branch>,
    /// The constant factor of G's numerator.
    pub unit: Rational,
}

/// Factors G (over the whole torus, parameters substituted) into named branches; a note says
/// when G has a denominator, whose zeros are poles rather than branches.
pub(super) fn of_g(
    graph: &mut Graph,
    vars: &HalfAngle,
    g: &HalfAngleFn,
    notes: &mut Vec<String>,
) -> GFactors {
    let g_low = g.lowest_terms();
    let gfz = numerator_factors(graph, vars, &g_low);
    let mut branches = Vec::new();
    let mut nonlinear = Vec::new();
    for (info, multiplicity) in gfz.factors {
        let (name, degree) = match &info.factor {
            FactorPoly::Poly(p) => (branch_name(graph, vars, p), p.total_degree().max(0) as u32),
            FactorPoly::AtPi(i) => {
                (Some(format!("{} − π", graph.symbol_name(vars.angles[*i as usize]))), 1)
            }
        };
        if name.is_none() {
            nonlinear.push(branches.len());
        }
        branches.push(Branch { name: name.unwrap_or_default(), info, multiplicity, degree });
    }
    for (k, &i) in nonlinear.iter().enumerate() {
        let deg = branches[i].degree;
        branches[i].name = if nonlinear.len() == 1 {
            format!("P (degree {deg})")
        } else {
            format!("P{} (degree {deg})", k + 1)
        };
    }
    if !g_low.den.as_constant().is_some_and(|c| c.is_one()) {
        notes.push("G has a denominator; its poles are not branches of G = 0".to_owned());
    }
    GFactors { branches, unit: gfz.unit }
}

/// `qa ± qb ± …` with an offset, when the factor is `Re(e^{iθ}·Π(1 + i sᵢ tᵢ))` for
/// θ ∈ {0, ±π/4, π/2}: the branch `Σ sᵢ qᵢ = c`.
fn branch_name(graph: &Graph, vars: &HalfAngle, p: &Poly) -> Option<String> {
    let vs = p.variables();
    if vs.is_empty() || vs.iter().any(|&v| !vars.is_angle(v) || p.degree_in(v) != 1) {
        return None;
    }
    let target = p.primitive();
    for signs in 0..(1u32 << (vs.len() - 1)) {
        let s: Vec<i64> = (0..vs.len())
            .map(|k| if k > 0 && signs & (1 << (k - 1)) != 0 { -1 } else { 1 })
            .collect();
        let (mut re, mut im) = (Poly::one(), Poly::zero());
        for (&v, &sk) in vs.iter().zip(&s) {
            let st = Poly::var(v).scale(&Rational::int(sk));
            let re2 = re.sub(&st.mul(&im));
            let im2 = im.add(&st.mul(&re));
            (re, im) = (re2, im2);
        }
        let mut phi = String::new();
        for (k, (&v, &sk)) in vs.iter().zip(&s).enumerate() {
            let nm = graph.symbol_name(vars.angles[v as usize]);
            if k == 0 {
                phi.push_str(nm);
            } else {
                phi.push_str(if sk > 0 { " + " } else { " − " });
                phi.push_str(nm);
            }
        }
        for (cand, offset) in [
            (im.clone(), ""),
            (re.clone(), " − π"),
            (re.sub(&im), " − π/2"),
            (re.add(&im), " + π/2"),
        ] {
            if cand.primitive() == target {
                return Some(format!("{phi}{offset}"));
            }
        }
    }
    None
}
