//! The paper's Example 5.1: its claimed common denominator (sin q2 + sin 2q2)·|n_J|² on
//! q3 = q2, compared factor by factor with the one computed in lowest terms.

use crate::derivation::Derivation;
use crate::expr::{ExprId, Graph, SymbolId};
use crate::half_angle::{HalfAngle, HalfAngleFn};
use crate::kinematics::Task;
use crate::number::Rational;
use crate::poly::factor;

use super::analysis::{
    Comparison, DenominatorFactor, FactorInfo, FactorPoly, OnRelation, RealZeros,
};
use super::factors::{factor_info, sort_infos};
use super::render::notation::product_text;
use super::restrict::RelationSubst;
use super::zeros::real_zeros;

/// The claimed denominator (sin q2 + sin 2q2)·|n_J|² restricted to the relation
/// (|n_J|² = det JJᵀ, here already restricted: `det_jjt`), when the setting is Example 5.1's.
pub(super) fn claim(
    graph: &mut Graph,
    d: &Derivation,
    relation: &RelationSubst,
    det_jjt: ExprId,
) -> Option<ExprId> {
    let joints = &d.model.joints;
    if !is_example_5_1(graph, d, joints, relation.target, relation.value) {
        return None;
    }
    let q2 = graph.sym(joints[1]);
    let two_q2 = graph.scale_by(Rational::int(2), q2);
    let (s1, s2) = (graph.sin(q2), graph.sin(two_q2));
    let sum = graph.add(&[s1, s2]);
    Some(graph.mul(&[sum, det_jjt]))
}

/// Compares the claim with the computed denominator factors; the verdict also says when the
/// example's premise (q3 = q2 is a branch of G = 0) fails for the robot at hand.
pub(super) fn compare(
    graph: &mut Graph,
    vars: &HalfAngle,
    claim: &HalfAngleFn,
    denominator: &[DenominatorFactor],
    relation: Option<&OnRelation>,
) -> Comparison {
    let mut c = compare_factors(graph, vars, claim, denominator);
    if relation.is_some_and(|r| !r.on_g_zero) {
        c.verdict = format!(
            "{}; note that the example's premise fails here: q3 = q2 is not a branch of G = 0 for these link lengths (it is exactly when r1 = r3)",
            c.verdict
        );
    }
    c
}

/// Whether the setting is the paper's Example 5.1: a planar 3-joint position task, the
/// objective sin_sq(2,3) and the relation q3 = q2 (or q2 = q3).
fn is_example_5_1(
    graph: &Graph,
    d: &Derivation,
    joints: &[SymbolId],
    target: SymbolId,
    value: ExprId,
) -> bool {
    let src: String = d.objective.source().chars().filter(|c| !c.is_whitespace()).collect();
    if d.model.task != Task::PlanarPosition || joints.len() != 3 || src != "sin_sq(2,3)" {
        return false;
    }
    let (q2, q3) = (joints[1], joints[2]);
    (target == q3 && graph.as_sym(value) == Some(q2))
        || (target == q2 && graph.as_sym(value) == Some(q3))
}

/// Compares the claimed denominator (Example 5.1) with the computed one.
fn compare_factors(
    graph: &mut Graph,
    vars: &HalfAngle,
    claim: &HalfAngleFn,
    denominator: &[DenominatorFactor],
) -> Comparison {
    let na = vars.n_angles();
    let low = claim.lowest_terms();
    let fz = factor(&low.num);
    let mut claimed: Vec<(FactorInfo, u32)> = Vec::new();
    for f in &fz.factors {
        let p = FactorPoly::Poly(f.poly.clone());
        claimed.push((factor_info(graph, vars, &p, f.proven_irreducible), f.multiplicity));
    }
    for i in 0..na as u32 {
        let zero_order = -low.order_at_pi(i);
        if zero_order > 0 {
            claimed.push((factor_info(graph, vars, &FactorPoly::AtPi(i), true), zero_order as u32));
        }
    }
    sort_infos(&mut claimed);
    let computed: Vec<(FactorInfo, u32)> =
        denominator.iter().map(|f| (f.info.clone(), f.multiplicity)).collect();
    let mult = |list: &[(FactorInfo, u32)], p: &FactorPoly| {
        list.iter().find(|(f, _)| f.factor == *p).map_or(0, |(_, k)| *k)
    };
    let mut all: Vec<FactorInfo> = computed.iter().map(|(f, _)| f.clone()).collect();
    for (f, _) in &claimed {
        if !all.iter().any(|g| g.factor == f.factor) {
            all.push(f.clone());
        }
    }
    let has_real = |f: &FactorInfo| match real_zeros(graph, vars, &f.factor) {
        RealZeros::Points { q, .. } => !q.is_empty(),
        RealZeros::Curve { witness, .. } => witness.is_some(),
        RealZeros::Parametric => true,
    };
    let mut same_zero_set = true;
    let mut differences = Vec::new();
    let mut claim_covers = true;
    for f in &all {
        let (kc, ko) = (mult(&claimed, &f.factor), mult(&computed, &f.factor));
        if (kc > 0) != (ko > 0) && has_real(f) {
            same_zero_set = false;
        }
        if kc != ko {
            differences.push((f.trig.clone(), kc, ko));
        }
        if kc < ko {
            claim_covers = false;
        }
    }
    let same_multiplicities = differences.is_empty();
    let claim_in_lowest_terms = same_multiplicities && low.den.as_constant().is_some();
    let extra = if claim_covers && !same_multiplicities {
        let list: Vec<(FactorInfo, u32)> = all
            .iter()
            .filter_map(|f| {
                let k = mult(&claimed, &f.factor) - mult(&computed, &f.factor);
                (k > 0).then(|| (f.clone(), k))
            })
            .collect();
        Some(product_text(&list, vars))
    } else {
        None
    };
    let claimed_product = product_text(&claimed, vars);
    let computed_product = product_text(&computed, vars);
    let diff_text: Vec<String> = differences
        .iter()
        .map(|(t, kc, ko)| format!("{t}: {kc} in the claim, {ko} in lowest terms"))
        .collect();
    let lowest = match &extra {
        Some(e) => format!(
            "the claimed expression is not in lowest terms: its extra factor {e} cancels against every numerator of (5.4)"
        ),
        None => "the claimed expression lacks factors of the computed denominator, so it cannot clear all the poles".to_owned(),
    };
    let verdict = if claim_in_lowest_terms {
        "confirmed: the claimed expression is the common denominator in lowest terms, factor by factor".to_owned()
    } else if same_zero_set {
        format!(
            "partly confirmed: the zero set is right (the same real singular configurations), but the multiplicities differ ({}); {lowest}",
            diff_text.join("; ")
        )
    } else {
        format!("not confirmed: the zero sets differ ({}); {lowest}", diff_text.join("; "))
    };
    Comparison {
        claim: "(sin q2 + sin 2q2)·|n_J|² on q3 = q2".to_owned(),
        claimed,
        claimed_product,
        computed_product,
        same_zero_set,
        same_multiplicities,
        claim_in_lowest_terms,
        differences,
        extra,
        verdict,
    }
}
