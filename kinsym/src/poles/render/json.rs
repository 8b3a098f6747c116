//! `kinsym poles --format json`: the analysis as one JSON object (keys `denominator_factors`,
//! `roots`, `G_factors`, `crossings`, …; factors in plain ASCII that parses back).

use serde_json::{json, Value};

use crate::expr::Graph;

use super::super::analysis::{Analysis, DenominatorFactor};

impl Analysis {
    /// The report as JSON (keys `denominator_factors`, `roots`, `G_factors`, `crossings`, …).
    pub fn to_json(&self, graph: &Graph) -> Value {
        let factor_json = |f: &DenominatorFactor| {
            json!({
                "trig": f.info.trig_plain,
                "halfangle": f.info.halfangle_plain,
                "multiplicity": f.multiplicity,
                "kind": f.kind.name(),
                "display": f.info.trig,
                "raw_multiplicity": f.raw_multiplicity,
                "proven_irreducible": f.info.proven_irreducible,
            })
        };
        let tangents: Vec<Value> = (0..self.vars.n_angles())
            .map(|i| json!({ "t": self.vars.var_name(graph, i as u32), "q": graph.symbol_name(self.vars.angles[i]) }))
            .collect();
        let relation = self.relation.as_ref().map(|r| {
            json!({
                "text": r.text,
                "on_G_zero": r.on_g_zero,
                "branches": r.branches,
                "multiple_branches": r.multiple,
            })
        });
        let example = self.example_5_1.as_ref().map(|c| {
            json!({
                "claim": c.claim,
                "claimed_factors": c.claimed.iter().map(|(f, k)| json!({"trig": f.trig_plain, "halfangle": f.halfangle_plain, "multiplicity": k})).collect::<Vec<_>>(),
                "claimed_product": c.claimed_product,
                "computed_product": c.computed_product,
                "same_zero_set": c.same_zero_set,
                "same_multiplicities": c.same_multiplicities,
                "claim_in_lowest_terms": c.claim_in_lowest_terms,
                "extra_factor": c.extra,
                "verdict": c.verdict,
            })
        });
        json!({
            "robot": self.robot,
            "objective": self.objective,
            "n": self.dims.0,
            "m": self.dims.1,
            "tangents": tangents,
            "relation": relation,
            "entries": self.entries.iter().map(|e| json!({"numerator": e.numerator_plain, "denominator": e.denominator_plain})).collect::<Vec<_>>(),
            "denominator_factors": self.denominator.iter().map(factor_json).collect::<Vec<_>>(),
            "roots": self.roots.iter().map(|r| json!({"factor": r.factor, "joint": r.joint, "q": r.q})).collect::<Vec<_>>(),
            "cancelled_factors": self.cancelled.iter().map(factor_json).collect::<Vec<_>>(),
            "G_factors": self.g_factors.iter().map(|b| json!({
                "name": b.name,
                "trig": b.info.trig_plain,
                "halfangle": b.info.halfangle_plain,
                "multiplicity": b.multiplicity,
                "degree": b.degree,
                "proven_irreducible": b.info.proven_irreducible,
            })).collect::<Vec<_>>(),
            "crossings": self.crossings.iter().map(|c| json!({
                "q": c.q.iter().map(|(n, v)| (n.clone(), json!(v))).collect::<serde_json::Map<String, Value>>(),
                "branches": c.branches,
                "exact": c.exact,
            })).collect::<Vec<_>>(),
            "example_5_1": example,
            "notes": self.notes,
        })
    }
}
