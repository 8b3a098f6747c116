//! Step 4 of a certificate: when the normal forms exceed the budget, brackets by finite
//! differences of the interpreted law at sample configurations, and a verdict that says it is
//! numeric. A bracket far outside D (100 times its error estimate) is a numerical disproof
//! subject to that estimate; every bracket within 10 times its estimate is consistent with an
//! involutive D, never a proof; in between, the test is inconclusive.

use super::numeric::{self, NumericLaw};
use super::{Analysis, Method, Options, Verdict, Witness};
use crate::derivation::Derivation;

/// Step 4: brackets by differences at sample configurations.
pub(super) fn numeric_verdict(
    d: &Derivation,
    analysis: &mut Analysis,
    why: &str,
    options: &Options,
) {
    let cert = &mut analysis.certificate;
    cert.method = Some(Method::Numeric);
    let law = match &analysis.numeric {
        Ok(law) => law,
        Err(e) => {
            cert.proof = format!(
                "Not decided symbolically: {why}; the numeric fallback needs numbers: {e}."
            );
            return;
        }
    };
    let samples = sample_configurations(d, law, options);
    // Per sample and pair: (distance from D, error estimate, scale).
    let mut worst: Option<(f64, Witness)> = None;
    let mut largest_consistent: f64 = 0.0;
    let mut checked = 0;
    let mut inconclusive = false;
    for q in &samples {
        let (Ok(a), Ok(brackets)) = (law.columns(q), law.brackets(q)) else { continue };
        checked += 1;
        for b in brackets {
            let delta = numeric::off_distribution(&a, &b.value);
            // What rounding alone leaves in a bracket of this size.
            let floor = 1e-10 * b.scale;
            let noise = b.error + floor;
            let ratio = delta / noise;
            if ratio > 100.0 {
                if worst.as_ref().is_none_or(|(r, _)| ratio > *r) {
                    worst = Some((
                        ratio,
                        Witness {
                            q: q.clone(),
                            q_exact: None,
                            params: options
                                .params
                                .iter()
                                .map(|(k, v)| format!("{k} = {v}"))
                                .collect(),
                            pair: (b.i + 1, b.j + 1),
                            bracket: b.value.as_slice().to_vec(),
                            off_distribution: delta,
                            exact: false,
                            error_estimate: Some(b.error),
                        },
                    ));
                }
            } else if ratio > 10.0 {
                inconclusive = true;
            } else {
                largest_consistent = largest_consistent.max(delta / b.scale.max(f64::MIN_POSITIVE));
            }
        }
    }
    let how = format!(
        "central differences of the interpreted law (Richardson extrapolation over joint steps of {}, half and a quarter of it) at {checked} configurations",
        numeric::STEP
    );
    if checked == 0 {
        cert.proof = format!("Not decided symbolically: {why}; numeric fallback: no regular sample configuration was found.");
        return;
    }
    if let Some((ratio, w)) = worst {
        cert.verdict = Verdict::NotRepeatable;
        cert.proof = format!(
            "Numeric, not a proof: {why}. With brackets by {how}: at q = ({}) the bracket [a{}, a{}] is at distance {:.3e} from D, {ratio:.1e} times its error estimate {:.1e}, so D is not involutive there and the law is not repeatable (subject to the error estimate).",
            w.q.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(", "),
            w.pair.0,
            w.pair.1,
            w.off_distribution,
            w.error_estimate.unwrap_or(f64::NAN)
        );
        cert.witness = Some(w);
    } else if inconclusive {
        cert.verdict = Verdict::NotAnalysed;
        cert.proof = format!("Numeric and inconclusive: {why}. With brackets by {how}, some bracket leaves D by between 10 and 100 times its error estimate.");
    } else {
        cert.verdict = Verdict::Repeatable;
        cert.proof = format!(
            "Numeric, not a proof: {why}. With brackets by {how}, every bracket is within 10 times its error estimate of D (largest distance {largest_consistent:.1e} relative to the bracket's terms): consistent with an involutive D at these configurations."
        );
    }
}

/// Up to `options.samples` configurations where the law is regular and well conditioned:
/// deterministic pseudo-random points inside the joint limits (within [−π, π] for a joint
/// without limits).
fn sample_configurations(d: &Derivation, law: &NumericLaw, options: &Options) -> Vec<Vec<f64>> {
    let mut state: u64 = 0x6365_7274_6966_7921;
    let mut next = move || {
        state =
            state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut out = Vec::new();
    for _ in 0..options.samples * 20 {
        if out.len() >= options.samples {
            break;
        }
        let q: Vec<f64> = d
            .model
            .limits
            .iter()
            .map(|l| {
                let (lo, hi) = match l {
                    Some((lo, hi)) if lo.is_finite() && hi.is_finite() => (*lo, *hi),
                    _ => (-std::f64::consts::PI, std::f64::consts::PI),
                };
                // The middle 80 % of the range.
                let mid = 0.5 * (lo + hi);
                mid + 0.8 * (hi - lo) * (next() - 0.5)
            })
            .collect();
        // Well away from singularities, where differences are reliable: the columns must
        // exist at the largest step around q too, and J must be well conditioned.
        let Ok(j) = law.jacobian(&q) else { continue };
        let sv = j.svd(false, false).singular_values;
        let (lo, hi) = sv.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &s| (a.min(s), b.max(s)));
        if lo.is_nan() || lo <= 1e-3 * hi || law.columns(&q).is_err() {
            continue;
        }
        out.push(q);
    }
    out
}
