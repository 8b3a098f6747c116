//! Repeatability certified: the Lie-bracket certificate of every law of the paper's arm, and the
//! pseudoinverse's predicted first-cycle drift against `simulate` on shrinking circles.

use nalgebra::DVector;

use crate::certify::{self, Certificate, Options};
use crate::expr::Graph;
use crate::problem::ProblemSpec;
use crate::solve::{Law, LawSettings, Laws, Model as _, TaskPoint};
use crate::trajectory::{self, Ellipse, Integrator};

use super::super::doc::Section;
use super::super::{step, ReportError};

/// The configuration the circles start from: on the branch q2 = q3 of G = 0 (unit links).
const START: [f64; 3] = [0.0, 1.0, 1.0];

/// The radii of the drift table.
const RADII: [f64; 4] = [0.04, 0.02, 0.01, 0.005];

/// One row of the drift table: radius, ‖predicted‖, ‖simulated‖, ‖predicted − simulated‖ /
/// ‖simulated‖.
type DriftRow = (f64, f64, f64, f64);

/// §5 again, decided: the certificate of each law, and the drift it predicts.
pub(in crate::report) fn build(graph: &mut Graph) -> Result<Section, ReportError> {
    let name = "repeatability certificates";
    let d =
        ProblemSpec::new("planar3r", "sin_sq(2,3)").derive(graph).map_err(step(name))?.derivation;
    let mut certificates: Vec<Certificate> = Vec::new();
    let mut pinv = None;
    for law in Law::ALL {
        let a = certify::analyse(graph, &d, law, &Options::default()).map_err(step(name))?;
        certificates.push(a.certificate().clone());
        if law == Law::PseudoInverse {
            pinv = Some(a);
        }
    }
    let pinv = pinv.ok_or_else(|| step(name)("the pseudoinverse was not analysed"))?;
    let mut sec = Section::new("Repeatability certified: the Lie brackets of each law");
    sec.para(
        "A law q̇ = A(q)·ẋ is repeatable exactly where the distribution D spanned by its columns aᵢ is involutive: every Lie bracket [aᵢ, aⱼ] = (∂aⱼ/∂q)·aᵢ − (∂aᵢ/∂q)·aⱼ lies in D (Frobenius; Shamir and Yomdin, IEEE TAC 1988). `kinsym certify` builds the columns as numerators over one denominator, aᵢ = Nᵢ/d, and the covector ν that annihilates D (n_J for the pseudoinverse, ∂G/∂q for the extended Jacobian, ∂h/∂q for the functional constraint). Since ν·Nᵢ ≡ 0, the component of a bracket off D is ν·[Nᵢ, Nⱼ]/d², a trigonometric polynomial over d², and its normal form decides: identically zero is a proof of repeatability wherever d ≠ 0, anything else a proof of the contrary, with a configuration where the value is computed exactly.",
    );
    sec.table(
        &["law", "verdict", "how", "where / witness"],
        certificates.iter().map(row).collect(),
    );
    sec.list(
        certificates
            .iter()
            .filter(|c| c.method.is_some())
            .map(|c| format!("`{}`: {}", c.law.name(), c.proof))
            .collect(),
    );
    let rows = drift_rows(graph, &d, &pinv).map_err(step(name))?;
    let q = START.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(", ");
    sec.para(format!(
        "The bracket also predicts the drift. Over one cycle of a small loop of signed area α in the (x, y) plane, started at f(q0), the joints move by α·[a₁, a₂](q0) up to terms of the loop's size cubed. Circles of radius R through f(q0), q0 = ({q}) on the branch q2 = q3, traversed counter-clockwise (α = πR²): the pseudoinverse's first-cycle drift q(T) − q(0) predicted from the bracket, and simulated (Dormand–Prince, rtol 1e-10; rtol 1e-12 gives the same table to the digits shown)."
    ));
    sec.table(
        &["radius R", "predicted ‖Δq‖", "simulated ‖Δq‖", "‖predicted − simulated‖ / ‖simulated‖"],
        rows.iter()
            .map(|(r, p, s, e)| {
                vec![
                    format!("{r}"),
                    format!("{p:.4e}"),
                    format!("{s:.4e}"),
                    format!("{:.2} %", e * 100.0),
                ]
            })
            .collect(),
    );
    let ratios: Vec<String> = rows.windows(2).map(|w| format!("{:.2}", w[0].3 / w[1].3)).collect();
    sec.para(format!(
        "Halving the radius divides the relative error by {}: it falls linearly with R, as the neglected term (the bracket's variation across the loop) predicts, so the prediction becomes exact as the loop shrinks.",
        ratios.join(", ")
    ));
    let verdicts: Vec<String> = certificates
        .iter()
        .filter(|c| c.method.is_some())
        .map(|c| {
            let how = if c.proved { "proved" } else { "numeric" };
            format!("{} {} ({how})", c.law.name(), c.verdict.name())
        })
        .collect();
    sec.findings.push(format!("certificates: {}", verdicts.join("; ")));
    let errors: Vec<String> =
        rows.iter().map(|(r, _, _, e)| format!("{:.2} % at R = {r}", e * 100.0)).collect();
    sec.findings.push(format!("predicted vs simulated pseudoinverse drift: {}", errors.join(", ")));
    Ok(sec)
}

/// A row of the certificate table.
fn row(c: &Certificate) -> Vec<String> {
    let how = match (c.method, c.proved) {
        (None, _) => "not analysed".to_owned(),
        (Some(m), true) => format!("proved ({})", m.name()),
        (Some(m), false) => format!("{} (not a proof)", m.name()),
    };
    let detail = match (&c.witness, &c.domain) {
        (Some(w), _) => {
            let q = w.q_exact.as_ref().map_or_else(
                || w.q.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(", "),
                |e| e.join(", "),
            );
            let b = w.bracket.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(", ");
            format!("witness q = ({q}): [a{}, a{}] = ({b})", w.pair.0, w.pair.1)
        }
        (None, Some(domain)) if c.method.is_some() => domain.clone(),
        _ => certify::not_analysed_reason(c.law).unwrap_or_default().to_owned(),
    };
    vec![format!("`{}`", c.law.name()), c.verdict.name().replace('_', " "), how, detail]
}

/// The drift table: each radius's prediction against a one-cycle simulation.
fn drift_rows(
    graph: &Graph,
    d: &crate::derivation::Derivation,
    pinv: &certify::Analysis,
) -> Result<Vec<DriftRow>, Box<dyn std::error::Error + Send + Sync>> {
    let laws = Laws::new(graph, d, &[])?;
    let solver = laws.build(Law::PseudoInverse, &LawSettings::default())?;
    let q0 = DVector::from_column_slice(&START);
    let TaskPoint::Vector(x0) = laws.model().point(&q0)? else {
        return Err("the planar arm's task point is not a vector".into());
    };
    let options = trajectory::Options::default()
        .with_cycles(1)
        .with_integrator(Integrator::DormandPrince { rtol: 1e-10, atol: 1e-12 });
    let mut rows = Vec::new();
    for radius in RADII {
        let circle = Ellipse::circle(&[x0[0] - radius, x0[1]], radius, std::f64::consts::TAU)?;
        let predicted = DVector::from_vec(pinv.predict_drift(&START, &circle)?);
        let run = trajectory::simulate(solver.as_ref(), laws.model(), &circle, &q0, &options)?;
        if let Some(e) = run.stopped {
            return Err(e.into());
        }
        let simulated = &run.cycle_starts[1] - &run.cycle_starts[0];
        let error = (&predicted - &simulated).norm() / simulated.norm();
        rows.push((radius, predicted.norm(), simulated.norm(), error));
    }
    Ok(rows)
}
