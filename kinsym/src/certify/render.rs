//! The text and JSON of `kinsym certify`: one entry per law, its certificate, and with a
//! configuration its brackets there (and the predicted drift of a loop).

use serde_json::{json, Value};

use super::{BracketValue, Certificate, Witness};

/// What `kinsym certify` reports for one law.
#[derive(Clone, Debug, PartialEq)]
pub struct LawReport {
    /// The certificate.
    pub certificate: Certificate,
    /// The configuration of `--at`, if given.
    pub at: Option<Vec<f64>>,
    /// The brackets there.
    pub brackets: Vec<BracketValue>,
    /// The predicted first-cycle drift of `--loop` from there (n numbers).
    pub predicted_drift: Option<Vec<f64>>,
}

fn witness_json(w: &Witness) -> Value {
    json!({
        "q": w.q,
        "q_exact": w.q_exact,
        "params": w.params,
        "i": w.pair.0,
        "j": w.pair.1,
        "bracket": w.bracket,
        "off_distribution": w.off_distribution,
        "exact": w.exact,
        "error_estimate": w.error_estimate,
    })
}

fn bracket_json(b: &BracketValue) -> Value {
    json!({
        "i": b.pair.0,
        "j": b.pair.1,
        "value": b.value,
        "off_distribution": b.off_distribution,
        "norm": b.norm,
        "error_estimate": b.error_estimate,
    })
}

/// The JSON array: per law `law`, `verdict`, `method`, `proved`, `proof`, `domain`, `witness`
/// (`q`, `q_exact`, `params`, `i`, `j`, `bracket`, `off_distribution`, `exact`,
/// `error_estimate`) and, with a configuration, `at` and `brackets` (`i`, `j`, `value`,
/// `off_distribution`, `norm`, `error_estimate`), with a loop `predicted_drift`.
pub fn json(reports: &[LawReport]) -> Value {
    Value::Array(
        reports
            .iter()
            .map(|r| {
                let c = &r.certificate;
                let mut v = json!({
                    "law": c.law.name(),
                    "verdict": c.verdict.name(),
                    "method": c.method.map(|m| m.name()),
                    "proved": c.proved,
                    "proof": c.proof,
                    "domain": c.domain,
                    "witness": c.witness.as_ref().map(witness_json),
                });
                if let Some(q) = &r.at {
                    v["at"] = json!(q);
                    v["brackets"] = Value::Array(r.brackets.iter().map(bracket_json).collect());
                }
                if let Some(drift) = &r.predicted_drift {
                    v["predicted_drift"] = json!(drift);
                }
                v
            })
            .collect(),
    )
}

fn numbers(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:.6e}")).collect::<Vec<_>>().join(", ")
}

/// The text: per law its verdict and how it was reached, the argument, and the values.
pub fn text(reports: &[LawReport]) -> String {
    let mut s = String::new();
    for r in reports {
        let c = &r.certificate;
        let how = match (c.method, c.proved) {
            (None, _) => String::new(),
            (Some(m), true) => format!(" (proved, {})", m.name()),
            (Some(m), false) => format!(" ({}, not a proof)", m.name()),
        };
        s.push_str(&format!("{}: {}{how}\n", c.law.name(), c.verdict.name().replace('_', " ")));
        s.push_str(&format!("  {}\n", c.proof));
        if let Some(q) = &r.at {
            let q: Vec<String> = q.iter().map(|v| v.to_string()).collect();
            s.push_str(&format!("  at q = ({}):\n", q.join(", ")));
            for b in &r.brackets {
                let error = b.error_estimate.map_or(String::new(), |e| format!(" ± {e:.1e}"));
                s.push_str(&format!(
                    "    [a{}, a{}] = ({}){error}, |·| = {:.6e}, off D {:.6e}\n",
                    b.pair.0,
                    b.pair.1,
                    numbers(&b.value),
                    b.norm,
                    b.off_distribution
                ));
            }
        }
        if let Some(drift) = &r.predicted_drift {
            s.push_str(&format!(
                "  predicted first-cycle drift q(T) − q(0) = ({})\n",
                numbers(drift)
            ));
        }
    }
    s
}
