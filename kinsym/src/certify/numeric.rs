//! The numeric side of a certificate: a law's columns A(q) from its interpreted kernels, Lie
//! brackets by central differences of them with an error estimate, and the component of a
//! vector off the distribution D = span A(q).
//!
//! The columns come from the same compiled expressions the laws run on, so that no derivative
//! in them is approximated: J from the derivation's tape (not the differenced forward
//! kinematics of the numeric laws), the extended Jacobian and the generalised-inverse form from
//! the catalog's symbolic laws ([`crate::solve::Laws`]), the functional constraint from
//! [J; ∂h/∂q] on a tape. Only the bracket is differenced.
//!
//! The derivative of aⱼ along v = aᵢ is the central difference c(h) = (aⱼ(q + hv) −
//! aⱼ(q − hv))/2h at h, h/2 and h/4, extrapolated (Richardson) to R(h) = (4c(h/2) − c(h))/3
//! and R(h/2); the value is R(h/2), and |R(h/2) − R(h)| (about 16 times R(h/2)'s truncation
//! error) plus the rounding of the smallest step is its error estimate.

use nalgebra::{DMatrix, DVector};

use crate::derivation::Derivation;
use crate::expr::{ExprId, Graph};
use crate::solve::{
    is_singular, pseudo_inverse, BoxedLaw, Law, LawSettings, Laws, SolveError, TapeFunction,
};
use crate::tape::EvalError;

/// The displacement of q (in radians or metres) of the largest difference step.
pub(super) const STEP: f64 = 1e-3;

/// A law's columns as a numeric function of q.
pub(super) struct NumericLaw {
    law: Law,
    n: usize,
    m: usize,
    /// J (m·n entries, row-major), then for the functional constraint ∂h/∂q (r·n).
    tape: TapeFunction,
    /// The catalog's law, for the extended Jacobian and the generalised-inverse form.
    solver: Option<BoxedLaw>,
    ratio: f64,
}

/// Why the columns are not available at a configuration.
pub(super) type Singular = String;

impl NumericLaw {
    /// The columns of `law` with parameter values `params`; `relations` are the functional
    /// constraint's hₖ.
    pub(super) fn new(
        graph: &mut Graph,
        d: &Derivation,
        law: Law,
        relations: &[ExprId],
        params: &[(&str, f64)],
        ratio: f64,
    ) -> Result<NumericLaw, EvalError> {
        let mut outputs: Vec<ExprId> = d.model.jacobian.iter().flatten().copied().collect();
        if law == Law::Functional {
            for &h in relations {
                for &q in &d.model.joints {
                    let dh = crate::diff(graph, h, q);
                    outputs.push(dh);
                }
            }
        }
        let tape = TapeFunction::new(graph, &d.model.joints, &outputs, params)?;
        let solver = match law {
            Law::ExtendedJacobian | Law::GeneralizedInverse => {
                let laws = Laws::new(graph, d, params)?;
                let settings = LawSettings { singular_ratio: ratio, ..LawSettings::default() };
                laws.build(law, &settings).ok()
            }
            _ => None,
        };
        Ok(NumericLaw { law, n: d.model.dof(), m: d.model.task_dim(), tape, solver, ratio })
    }

    /// J at q.
    pub(super) fn jacobian(&self, q: &[f64]) -> Result<DMatrix<f64>, Singular> {
        let v = self.tape.eval(q).map_err(|e| e.to_string())?;
        let j = DMatrix::from_row_slice(self.m, self.n, &v[..self.m * self.n]);
        if j.iter().any(|x| !x.is_finite()) {
            return Err("J is not finite there".into());
        }
        Ok(j)
    }

    /// A(q), n×m: column i is q̇ for ẋ = eᵢ. Fails at the law's singularities (with the
    /// singular value or determinant that says so).
    pub(super) fn columns(&self, q: &[f64]) -> Result<DMatrix<f64>, Singular> {
        let (n, m) = (self.n, self.m);
        let j = self.jacobian(q)?;
        // The kinematic measure every law uses (`solve::singularity`).
        let measure = crate::solve::singularity::kinematic_measure(&j);
        if measure < self.ratio {
            return Err(SolveError::Kinematic { measure, threshold: self.ratio }.to_string());
        }
        match self.law {
            Law::PseudoInverse => pseudo_inverse(&j).map_err(|e| e.to_string()),
            Law::Functional => {
                let v = self.tape.eval(q).map_err(|e| e.to_string())?;
                let mut e = DMatrix::zeros(n, n);
                e.rows_mut(0, m).copy_from(&j);
                let r = n - m;
                e.rows_mut(m, r).copy_from(&DMatrix::from_row_slice(r, n, &v[m * n..]));
                let lu = e.clone().lu();
                let det = lu.determinant();
                if is_singular(det, &e, self.ratio) {
                    return Err(format!(
                        "singularity of the functional constraint: det [J; ∂h/∂q] = {det:e}"
                    ));
                }
                let mut rhs = DMatrix::zeros(n, m);
                rhs.view_mut((0, 0), (m, m)).fill_with_identity();
                lu.solve(&rhs).ok_or_else(|| format!("det [J; ∂h/∂q] = {det:e}"))
            }
            _ => {
                let Some(solver) = &self.solver else {
                    return Err("the law could not be built".into());
                };
                let qv = DVector::from_column_slice(q);
                let mut a = DMatrix::zeros(n, m);
                for i in 0..m {
                    let mut x = DVector::zeros(m);
                    x[i] = 1.0;
                    let col = solver.qdot(&qv, &x).map_err(|e| e.to_string())?;
                    a.set_column(i, &col);
                }
                Ok(a)
            }
        }
    }

    /// The derivatives of every column along v, by Richardson-extrapolated central
    /// differences: (value, error estimate per column).
    fn along(&self, q: &[f64], v: &DVector<f64>) -> Result<(DMatrix<f64>, Vec<f64>), Singular> {
        let norm = v.norm();
        if norm == 0.0 || !norm.is_finite() {
            return Err("a column is zero or not finite".into());
        }
        let h = STEP / norm;
        let q0 = DVector::from_column_slice(q);
        let central = |h: f64| -> Result<DMatrix<f64>, Singular> {
            let plus = self.columns((&q0 + v * h).as_slice())?;
            let minus = self.columns((&q0 - v * h).as_slice())?;
            Ok((plus - minus) / (2.0 * h))
        };
        let (c1, c2, c3) = (central(h)?, central(h / 2.0)?, central(h / 4.0)?);
        let r1 = (&c2 * 4.0 - &c1) / 3.0;
        let r2 = (&c3 * 4.0 - &c2) / 3.0;
        let a = self.columns(q)?;
        let errors = (0..self.m)
            .map(|j| {
                // Rounding: the columns' last bits over the smallest step, amplified by the
                // extrapolation (weights 4/3 + 1/3 on two differences of 1/(2h) each).
                let rounding = 8.0 * f64::EPSILON * a.column(j).norm() / (h / 4.0);
                (r2.column(j) - r1.column(j)).norm() + rounding
            })
            .collect();
        Ok((r2, errors))
    }

    /// Every bracket [aᵢ, aⱼ] (i < j, 0-based pairs in order) at q by differences, with its
    /// error estimate, and the magnitude of its two terms (the scale its rounding is relative
    /// to).
    pub(super) fn brackets(&self, q: &[f64]) -> Result<Vec<NumericBracket>, Singular> {
        let a = self.columns(q)?;
        let mut derivatives = Vec::with_capacity(self.m);
        for i in 0..self.m {
            derivatives.push(self.along(q, &a.column(i).into_owned())?);
        }
        let mut out = Vec::new();
        for i in 0..self.m {
            for j in i + 1..self.m {
                let (di, ei) = &derivatives[i];
                let (dj, ej) = &derivatives[j];
                // [aᵢ, aⱼ] = D_{aᵢ}aⱼ − D_{aⱼ}aᵢ.
                let value = di.column(j) - dj.column(i);
                out.push(NumericBracket {
                    i,
                    j,
                    scale: di.column(j).norm() + dj.column(i).norm(),
                    error: ei[j] + ej[i],
                    value,
                });
            }
        }
        Ok(out)
    }
}

/// One bracket by differences.
pub(super) struct NumericBracket {
    /// The pair, 0-based.
    pub(super) i: usize,
    /// The pair, 0-based.
    pub(super) j: usize,
    /// [aᵢ, aⱼ].
    pub(super) value: DVector<f64>,
    /// Its error estimate (Euclidean norm).
    pub(super) error: f64,
    /// ‖D_{aᵢ}aⱼ‖ + ‖D_{aⱼ}aᵢ‖.
    pub(super) scale: f64,
}

/// The Euclidean distance from `b` to the span of the columns of `a` (full column rank): the
/// norm of b's component orthogonal to D.
pub(super) fn off_distribution(a: &DMatrix<f64>, b: &DVector<f64>) -> f64 {
    let q = a.clone().qr().q();
    let inside = &q * (q.transpose() * b);
    (b - inside).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_to_a_plane() {
        let a = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 2.0, 0.0, 0.0]);
        let b = DVector::from_vec(vec![3.0, -1.0, 0.5]);
        assert!((off_distribution(&a, &b) - 0.5).abs() < 1e-15);
    }
}
