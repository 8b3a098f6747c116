//! The witness of a law that is not repeatable: a configuration where d ≠ 0 and some
//! νₖ·[Nᵢ, Nⱼ] ≠ 0, searched among the exact candidates of `exact` (simplest first) so that
//! the value is computed in Q, and in floating point on the compiled brackets only when no
//! candidate evaluates exactly.

use nalgebra::{DMatrix, DVector};

use super::bracket::Brackets;
use super::columns::Columns;
use super::exact::{self, ExactAngle, ExactPoint};
use super::{parameters, Analysis, Options, Witness};
use crate::derivation::Derivation;
use crate::expr::{ExprId, Graph, SymbolId};
use crate::number::Rational;

/// The text of a witness.
pub(super) fn witness_text(w: &Witness) -> String {
    let q = match &w.q_exact {
        Some(exact) => exact.join(", "),
        None => w.q.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(", "),
    };
    let params =
        if w.params.is_empty() { String::new() } else { format!(" with {}", w.params.join(", ")) };
    let b: Vec<String> = w.bracket.iter().map(|v| format!("{v:.6}")).collect();
    let how = if w.exact { "computed exactly" } else { "in floating point" };
    format!(
        "Witness: at q = ({q}){params}, [a{}, a{}] = ({}) ({how}), at distance {:.6} from D.",
        w.pair.0,
        w.pair.1,
        b.join(", "),
        w.off_distribution
    )
}

/// A configuration where νₖ·[Nᵢ, Nⱼ] ≠ 0 and d ≠ 0, searched among exact candidates first
/// (the pair `pair_index` first, then any), then in floating point.
pub(super) fn witness(
    graph: &mut Graph,
    d: &Derivation,
    columns: &Columns,
    brackets: &Brackets,
    pair_index: usize,
    options: &Options,
    analysis: &Analysis,
) -> Option<Witness> {
    let n = d.model.dof();
    let angles = ExactAngle::candidates();
    // Parameter values: as given, 1 for the others (said in the witness).
    let params: Vec<(SymbolId, Rational)> = parameters(graph, d)
        .into_iter()
        .map(|s| {
            let name = graph.symbol_name(s);
            let v = options.params.iter().find(|(k, _)| k == name).map(|(_, v)| v.clone());
            (s, v.unwrap_or(Rational::ONE))
        })
        .collect();
    let param_text: Vec<String> =
        params.iter().map(|(s, v)| format!("{} = {v}", graph.symbol_name(*s))).collect();
    let mut order: Vec<usize> = vec![pair_index];
    order.extend((0..brackets.pairs.len()).filter(|&k| k != pair_index));
    let mut roots = vec![columns.denominator];
    roots.extend(brackets.off.iter().flatten());
    let r = columns.covectors.len();
    for tuple in exact::candidate_points(n, options.witness_tries) {
        let point = ExactPoint {
            angles: d
                .model
                .joints
                .iter()
                .zip(&tuple)
                .map(|(&s, &k)| (s, angles[k].clone()))
                .collect(),
            params: params.clone(),
        };
        let Some(values) = exact::eval(graph, &point, &roots) else { continue };
        if values[0].is_zero() {
            continue;
        }
        let Some(&k) = order
            .iter()
            .find(|&&k| values[1 + k * r..1 + (k + 1) * r].iter().any(|v| !v.is_zero()))
        else {
            continue;
        };
        let mut exact_roots: Vec<ExprId> = brackets.full[k].clone();
        exact_roots.extend(columns.covectors.iter().flatten());
        let Some(b) = exact::eval(graph, &point, &exact_roots) else { continue };
        let bracket: Vec<f64> = b[..n].iter().map(Rational::to_f64).collect();
        let c = DMatrix::from_row_iterator(r, n, b[n..].iter().map(Rational::to_f64));
        let off_distribution = distance_off_kernel(&c, &DVector::from_column_slice(&bracket));
        // Where the covectors are dependent (the minor basis Z degenerates) the distance is
        // not theirs to give: look further.
        if !off_distribution.is_finite() {
            continue;
        }
        let (i, j) = brackets.pairs[k];
        return Some(Witness {
            q: tuple.iter().map(|&t| angles[t].value).collect(),
            q_exact: Some(tuple.iter().map(|&t| angles[t].label.clone()).collect()),
            params: param_text,
            pair: (i + 1, j + 1),
            off_distribution,
            bracket,
            exact: true,
            error_estimate: None,
        });
    }
    // Floating point: the candidates again, on the compiled brackets.
    analysis.symbolic.as_ref()?;
    for tuple in exact::candidate_points(n, options.witness_tries) {
        let q: Vec<f64> = tuple.iter().map(|&t| angles[t].value).collect();
        let Ok(values) = analysis.at(&q) else { continue };
        if let Some(b) = values.iter().find(|b| b.off_distribution > 1e-8 * (1.0 + b.norm)) {
            return Some(Witness {
                q,
                q_exact: None,
                params: param_text,
                pair: b.pair,
                bracket: b.value.clone(),
                off_distribution: b.off_distribution,
                exact: false,
                error_estimate: None,
            });
        }
    }
    None
}

/// The Euclidean distance from b to ker C (C r×n of full rank): ‖Cᵀ(CCᵀ)⁻¹C·b‖; NaN when C
/// is (numerically) of lower rank.
fn distance_off_kernel(c: &DMatrix<f64>, b: &DVector<f64>) -> f64 {
    let gram = c * c.transpose();
    let sv = gram.clone().svd(false, false).singular_values;
    let (lo, hi) = sv.iter().fold((f64::INFINITY, 0.0f64), |(a, m), &s| (a.min(s), m.max(s)));
    if hi.is_nan() || hi <= 0.0 || lo <= 1e-12 * hi {
        return f64::NAN;
    }
    match gram.lu().solve(&(c * b)) {
        Some(y) => (c.transpose() * y).norm(),
        None => f64::NAN,
    }
}
