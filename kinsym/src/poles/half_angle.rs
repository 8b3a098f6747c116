//! The second pass: the restricted quantities as rational functions of the half-angle tangents
//! tᵢ = tan(qᵢ/2) (see [`crate::half_angle`]).

use crate::half_angle::{Converter, HalfAngle, HalfAngleFn, RationalError};

use super::restrict::Restricted;
use super::PolesError;
use crate::expr::Graph;

/// J, ∂G/∂q, n_J, det JJᵀ, G and the Example 5.1 claim in half-angle tangents.
pub(super) struct HalfAngleInputs {
    /// The variables: the angles, then the parameters met.
    pub vars: HalfAngle,
    /// J (m × n).
    pub jac: Vec<Vec<HalfAngleFn>>,
    /// ∂G/∂q.
    pub dg: Vec<HalfAngleFn>,
    /// n_J.
    pub n_j: Vec<HalfAngleFn>,
    /// det JJᵀ.
    pub det_jjt: HalfAngleFn,
    /// G over the whole torus (parameters substituted).
    pub g_full: HalfAngleFn,
    /// G on the relation.
    pub g: HalfAngleFn,
    /// Example 5.1's claim, in that setting.
    pub claim: Option<HalfAngleFn>,
}

/// Converts every restricted quantity; a size error names this stage.
pub(super) fn convert(
    graph: &mut Graph,
    r: &Restricted,
    term_limit: usize,
) -> Result<HalfAngleInputs, PolesError> {
    let mut conv = Converter::new(graph, &r.angles, term_limit);
    let stage = |e: RationalError| {
        PolesError::from(e).at("the half-angle form of J, ∂G/∂q, n_J, G or det JJᵀ")
    };
    let jac: Vec<Vec<HalfAngleFn>> = r
        .jac
        .iter()
        .map(|row| row.iter().map(|&e| conv.convert(e)).collect::<Result<Vec<_>, _>>())
        .collect::<Result<_, _>>()
        .map_err(stage)?;
    let dg: Vec<HalfAngleFn> =
        r.dg.iter().map(|&e| conv.convert(e)).collect::<Result<_, _>>().map_err(stage)?;
    let n_j: Vec<HalfAngleFn> =
        r.n_j.iter().map(|&e| conv.convert(e)).collect::<Result<_, _>>().map_err(stage)?;
    let det_jjt = conv.convert(r.det_jjt).map_err(stage)?;
    let g_full = conv.convert(r.g_full).map_err(stage)?;
    let g = conv.convert(r.g).map_err(stage)?;
    let claim = match r.claim {
        Some(e) => Some(conv.convert(e).map_err(stage)?),
        None => None,
    };
    Ok(HalfAngleInputs { vars: conv.vars.clone(), jac, dg, n_j, det_jjt, g_full, g, claim })
}
