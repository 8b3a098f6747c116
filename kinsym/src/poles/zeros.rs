//! Real zeros of factors: the roots in (−π, π] of a factor in one angle (exact isolation in the
//! half-angle tangent, q = π from the degree drop), and a witness point on a factor in several.

use crate::expr::Graph;
use crate::half_angle::{Form, HalfAngle};
use crate::number::Rational;
use crate::poly::{self, UPoly};

use super::analysis::{FactorPoly, RealZeros};

/// The angle of a half-angle tangent in (−π, π].
fn angle_of(t: f64) -> f64 {
    2.0 * t.atan()
}

/// Real roots in (−π, π] of a form in one angle variable (including q = π from the degree drop).
pub(super) fn form_roots(form: &Form, var: u32) -> Vec<f64> {
    let mut out = Vec::new();
    if let Some((_, u)) = UPoly::from_poly(&form.poly, var) {
        out.extend(poly::real_roots(&u, 1e-15).iter().map(|r| angle_of(r.to_f64())));
    }
    if form.order_at_pi(var) > 0 {
        out.push(std::f64::consts::PI);
    }
    out.sort_by(f64::total_cmp);
    out
}

/// The real zeros of a factor: points in one angle, a witness on a curve, or parametric.
pub(super) fn real_zeros(graph: &Graph, vars: &HalfAngle, p: &FactorPoly) -> RealZeros {
    let na = vars.n_angles();
    let name = |v: u32| graph.symbol_name(vars.angles[v as usize]).to_owned();
    match p {
        FactorPoly::AtPi(v) => RealZeros::Points { joint: name(*v), q: vec![std::f64::consts::PI] },
        FactorPoly::Poly(q) => {
            let all = q.variables();
            if all.iter().any(|&v| !vars.is_angle(v)) {
                return RealZeros::Parametric;
            }
            if all.len() == 1 {
                return RealZeros::Points {
                    joint: name(all[0]),
                    q: form_roots(&Form::of(q.clone(), na), all[0]),
                };
            }
            // Sample the other angles at tangents −3, −1, 0, 1, 3 and ∞ (q = π, where the
            // homogeneous form keeps only its top coefficient), and find the roots of the last
            // angle exactly, q = π included.
            let last = all[all.len() - 1];
            let samples: [Option<i64>; 6] = [Some(-3), Some(-1), Some(0), Some(1), Some(3), None];
            let form = Form::of(q.clone(), na);
            let mut witness = None;
            'search: for combo in 0..samples.len().pow(all.len() as u32 - 1) {
                let mut rest = form.clone();
                let mut point = vec![0.0; all.len()];
                let mut c = combo;
                for (k, &v) in all[..all.len() - 1].iter().enumerate() {
                    let t = samples[c % samples.len()];
                    c /= samples.len();
                    rest.poly = match t {
                        Some(t) => rest.poly.eval_var(v, &Rational::int(t)),
                        None => {
                            let coeffs = rest.poly.coefficients_in(v);
                            let e = rest.degrees[v as usize] as usize;
                            coeffs.get(e).cloned().unwrap_or_default()
                        }
                    };
                    rest.degrees[v as usize] = 0;
                    point[k] = t.map_or(std::f64::consts::PI, |t| angle_of(t as f64));
                }
                if rest.poly.is_zero() {
                    continue;
                }
                if let Some(&r) = form_roots(&rest, last).first() {
                    point[all.len() - 1] = r;
                    witness = Some(point);
                    break 'search;
                }
            }
            RealZeros::Curve { joints: all.iter().map(|&v| name(v)).collect(), witness }
        }
    }
}
