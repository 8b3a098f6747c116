//! Numeric values of every derived quantity at one configuration (`kinsym eval`).
//!
//! An [`Evaluator`] compiles all quantities of a [`Derivation`] into one [`Tape`], so shared
//! subexpressions are evaluated once per point, binds the robot's free parameters, and turns
//! the values into an [`Evaluation`]: f, J, n_J or Z, g, ∇g, G, ∂G/∂q, J_e, det J_e and the
//! joint velocity of each law at a given ẋ.

use std::collections::BTreeMap;

use nalgebra::DMatrix;
use serde_json::{json, Value};

use crate::derivation::{Derivation, NullSpace};
use crate::expr::{ExprId, Graph, SymbolId};
use crate::solve::{self, SolveError};
use crate::tape::{Bindings, EvalError, Tape};

/// A compiled derivation, ready to be evaluated at many configurations.
#[derive(Clone, Debug)]
pub struct Evaluator {
    tape: Tape,
    bindings: Bindings,
    joints: Vec<SymbolId>,
    n: usize,
    m: usize,
    r: usize,
    has_f: bool,
    r_is_vector: bool,
}

/// The values of every derived quantity at one configuration.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// The configuration.
    pub q: Vec<f64>,
    /// The task velocity the joint velocities were computed for.
    pub xdot: Vec<f64>,
    /// f(q), when the task has a coordinate vector.
    pub f: Option<Vec<f64>>,
    /// J, m×n.
    pub jacobian: DMatrix<f64>,
    /// n_J (r = 1) or Z (r > 1), n×r.
    pub null_space: DMatrix<f64>,
    /// Whether the null space is a single vector (r = 1).
    pub null_space_is_vector: bool,
    /// g(q).
    pub g: f64,
    /// ∇g.
    pub grad_g: Vec<f64>,
    /// G (r entries).
    pub constraint: Vec<f64>,
    /// ∂G/∂q, r×n.
    pub constraint_grad: DMatrix<f64>,
    /// J_e, n×n.
    pub extended_jacobian: DMatrix<f64>,
    /// det J_e, from its symbolic expression.
    pub det_je: f64,
    /// det JJᵀ, from its symbolic expression.
    pub det_jjt: f64,
    /// The joint velocity of each law, or why it could not be computed.
    pub qdot: BTreeMap<&'static str, Result<Vec<f64>, SolveError>>,
}

impl Evaluator {
    /// Compiles `d`; `params` gives values to the robot's symbolic parameters (link lengths…).
    pub fn new(
        graph: &Graph,
        d: &Derivation,
        params: &[(&str, f64)],
    ) -> Result<Evaluator, EvalError> {
        let model = &d.model;
        let mut outputs: Vec<ExprId> = Vec::new();
        if let Some(f) = &model.f {
            outputs.extend(f);
        }
        outputs.extend(model.jacobian.iter().flatten());
        let columns = d.null_space.columns();
        outputs.extend(columns.iter().flatten());
        outputs.push(d.g);
        outputs.extend(&d.grad_g);
        outputs.extend(&d.extension.constraint);
        outputs.extend(d.extension.constraint_grad.iter().flatten());
        outputs.push(d.extension.det);
        outputs.push(d.det_jjt);
        let tape = Tape::new(graph, &outputs);
        let mut bindings = Bindings::new(graph);
        for &(name, value) in params {
            if let Some(s) = graph.find_symbol(name) {
                bindings.set(s, value);
            }
        }
        for &s in tape.symbols() {
            if s != SymbolId::PI && !model.joints.contains(&s) && bindings.get(s).is_nan() {
                return Err(EvalError::Unbound(graph.symbol_name(s).to_owned()));
            }
        }
        Ok(Evaluator {
            tape,
            bindings,
            joints: model.joints.clone(),
            n: model.dof(),
            m: model.task_dim(),
            r: d.redundancy(),
            has_f: model.f.is_some(),
            r_is_vector: matches!(d.null_space, NullSpace::Vector(_)),
        })
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The task dimension.
    pub fn task_dim(&self) -> usize {
        self.m
    }

    /// Evaluates at `q` (n values) with task velocity `xdot` (m values).
    pub fn at(&self, q: &[f64], xdot: &[f64]) -> Result<Evaluation, SolveError> {
        let (n, m, r) = (self.n, self.m, self.r);
        if q.len() != n || xdot.len() != m {
            return Err(SolveError::Dimension(format!(
                "expected {n} joint values and {m} task velocities, got {} and {}",
                q.len(),
                xdot.len()
            )));
        }
        if !q.iter().all(|x| x.is_finite()) {
            return Err(SolveError::NonFinite("q"));
        }
        let mut b = self.bindings.clone();
        for (&s, &v) in self.joints.iter().zip(q) {
            b.set(s, v);
        }
        let values = self.tape.eval(&b);
        let mut it = values.into_iter();
        let mut take = |k: usize| -> Vec<f64> { it.by_ref().take(k).collect() };
        let f = self.has_f.then(|| take(m));
        let jacobian = DMatrix::from_row_slice(m, n, &take(m * n));
        let null_space = DMatrix::from_column_slice(n, r, &take(n * r));
        let g = take(1)[0];
        let grad_g = take(n);
        let constraint = take(r);
        let constraint_grad = DMatrix::from_row_slice(r, n, &take(r * n));
        let det_je = take(1)[0];
        let det_jjt = take(1)[0];
        let mut extended_jacobian = DMatrix::zeros(n, n);
        extended_jacobian.rows_mut(0, m).copy_from(&jacobian);
        extended_jacobian.rows_mut(m, r).copy_from(&constraint_grad);
        let mut qdot = BTreeMap::new();
        qdot.insert(
            "extended_jacobian",
            solve::extended_jacobian_qdot(&extended_jacobian, xdot).map(|v| v.as_slice().to_vec()),
        );
        qdot.insert(
            "generalized_inverse",
            solve::generalized_inverse_qdot(&jacobian, &null_space, &constraint_grad, xdot)
                .map(|v| v.as_slice().to_vec()),
        );
        Ok(Evaluation {
            q: q.to_vec(),
            xdot: xdot.to_vec(),
            f,
            jacobian,
            null_space,
            null_space_is_vector: self.r_is_vector,
            g,
            grad_g,
            constraint,
            constraint_grad,
            extended_jacobian,
            det_je,
            det_jjt,
            qdot,
        })
    }
}

/// The law every other q̇ of [`Evaluation::qdot`] is measured against.
pub const REFERENCE_LAW: &str = "extended_jacobian";

/// How [`REFERENCE_LAW`] is computed, for the output.
const REFERENCE_METHOD: &str =
    "(4.3): J_e q̇ = [ẋ; 0] solved by LU with full pivoting (backward stable)";

impl Evaluation {
    /// ‖q̇ − q̇_ref‖∞ / ‖q̇_ref‖∞ of every other law against [`REFERENCE_LAW`], where both have
    /// a velocity.
    pub fn deviations(&self) -> BTreeMap<&'static str, f64> {
        let Some(Ok(reference)) = self.qdot.get(REFERENCE_LAW) else {
            return BTreeMap::new();
        };
        let scale = reference.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        self.qdot
            .iter()
            .filter(|(law, _)| **law != REFERENCE_LAW)
            .filter_map(|(law, v)| {
                let v = v.as_ref().ok()?;
                let worst = v.iter().zip(reference).fold(0.0f64, |s, (a, b)| s.max((a - b).abs()));
                Some((*law, if scale > 0.0 { worst / scale } else { worst }))
            })
            .collect()
    }
}

fn rows(m: &DMatrix<f64>) -> Value {
    Value::Array(
        (0..m.nrows()).map(|i| json!(m.row(i).iter().copied().collect::<Vec<f64>>())).collect(),
    )
}

impl Evaluation {
    /// The JSON object of `kinsym eval`: keys `q`, `xdot`, `f` (absent for spatial tasks), `J`,
    /// `nJ` (r = 1) or `Z` (r > 1, n×r rows), `g`, `grad_g`, `G` (a number for r = 1, else an
    /// array), `dG` (a row for r = 1, else rows), `Je`, `det_Je`, `det_JJt`, and `qdot` (an object
    /// with the velocity of each law, or `null` with the reason under `qdot_errors`),
    /// `qdot_reference` (which law the others are measured against, and how it is computed) and
    /// `qdot_deviation` (each other law's ‖q̇ − q̇_ref‖∞ / ‖q̇_ref‖∞, when both exist).
    pub fn to_json(&self) -> Value {
        let mut obj = serde_json::Map::new();
        obj.insert("q".into(), json!(self.q));
        obj.insert("xdot".into(), json!(self.xdot));
        if let Some(f) = &self.f {
            obj.insert("f".into(), json!(f));
        }
        obj.insert("J".into(), rows(&self.jacobian));
        if self.null_space_is_vector {
            obj.insert(
                "nJ".into(),
                json!(self.null_space.column(0).iter().copied().collect::<Vec<f64>>()),
            );
            obj.insert("G".into(), json!(self.constraint[0]));
            obj.insert(
                "dG".into(),
                json!(self.constraint_grad.row(0).iter().copied().collect::<Vec<f64>>()),
            );
        } else {
            obj.insert("Z".into(), rows(&self.null_space));
            obj.insert("G".into(), json!(self.constraint));
            obj.insert("dG".into(), rows(&self.constraint_grad));
        }
        obj.insert("g".into(), json!(self.g));
        obj.insert("grad_g".into(), json!(self.grad_g));
        obj.insert("Je".into(), rows(&self.extended_jacobian));
        obj.insert("det_Je".into(), json!(self.det_je));
        obj.insert("det_JJt".into(), json!(self.det_jjt));
        let mut qdot = serde_json::Map::new();
        let mut errors = serde_json::Map::new();
        for (law, result) in &self.qdot {
            match result {
                Ok(v) => {
                    qdot.insert((*law).into(), json!(v));
                }
                Err(e) => {
                    qdot.insert((*law).into(), Value::Null);
                    errors.insert((*law).into(), json!(e.to_string()));
                }
            }
        }
        obj.insert("qdot".into(), Value::Object(qdot));
        if !errors.is_empty() {
            obj.insert("qdot_errors".into(), Value::Object(errors));
        }
        obj.insert(
            "qdot_reference".into(),
            json!({ "law": REFERENCE_LAW, "method": REFERENCE_METHOD }),
        );
        let deviation = self.deviations();
        if !deviation.is_empty() {
            obj.insert("qdot_deviation".into(), json!(deviation));
        }
        Value::Object(obj)
    }
}

/// q̇ of the planar arm with links 1e6, 1, 1e-6 under sin_sq(2,3) at q = (0.3, 0.7, −0.4),
/// ẋ = (0.1, −0.2), for tests: computed with 60 digits and rounded to f64, J_e = [J; ∂G/∂q]
/// with ∂G/∂q by mpmath's `diff`, solved by LU (n_J as the cross product of J's rows; q̇ does
/// not depend on its scale).
#[cfg(test)]
pub(crate) const BADLY_SCALED_QDOT: [f64; 3] =
    [-1.7736850936840208e-7, -0.05654837970554583, -0.0345633725528312];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::Chain;
    use crate::objective::Objective;

    fn planar3r_sin_sq(graph: &mut Graph) -> Evaluator {
        let (chain, task) = Chain::preset(graph, "planar3r").unwrap();
        let model = chain.model(graph, task).unwrap();
        let d = Derivation::new(graph, model, Objective::parse("sin_sq(2,3)").unwrap()).unwrap();
        Evaluator::new(graph, &d, &[]).unwrap()
    }

    fn close(a: &[f64], b: &[f64], what: &str) {
        let scale = b.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for (x, y) in a.iter().zip(b) {
            // A few roundings of unit-sized trigonometric terms.
            assert!((x - y).abs() <= 2e-15 * scale, "{what}: {a:?} vs {b:?}");
        }
    }

    /// See: issue #14, defect 6. Both laws of `eval` agree with the 60-digit q̇ on a badly
    /// scaled arm to 1e-12 relative (κ of J_e with unit rows is modest here; the f64 inputs
    /// differ from the decimal ones by ~1e-17); the generalised-inverse law was off by 3.8e-5,
    /// its J⁺ = Jᵀ(JJᵀ)⁻¹ squaring J's condition number.
    #[test]
    fn badly_scaled_arms_keep_both_laws_accurate() {
        let mut g = Graph::new();
        let (chain, task) = Chain::preset(&mut g, "planar:1e6,1,1e-6").unwrap();
        let model = chain.model(&mut g, task).unwrap();
        let d = Derivation::new(&mut g, model, Objective::parse("sin_sq(2,3)").unwrap()).unwrap();
        let ev = Evaluator::new(&g, &d, &[]).unwrap();
        let e = ev.at(&[0.3, 0.7, -0.4], &[0.1, -0.2]).unwrap();
        let scale = BADLY_SCALED_QDOT.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for law in ["extended_jacobian", "generalized_inverse"] {
            let v = e.qdot[law].as_ref().unwrap();
            for (a, b) in v.iter().zip(BADLY_SCALED_QDOT) {
                assert!((a - b).abs() <= 1e-12 * scale, "{law}: {v:?}");
            }
        }
        // The output names the reference and how far the other law is from it.
        let json = e.to_json();
        assert_eq!(json["qdot_reference"]["law"], "extended_jacobian");
        let deviation = json["qdot_deviation"]["generalized_inverse"].as_f64().unwrap();
        assert!(deviation < 1e-12, "{deviation:e}");
    }

    /// See: issue #14, defect 5. G does not depend on q1, and every quantity at q1 = 1e8, 1e12
    /// and 1e20 equals its value at q1 reduced by hand (60 digits); before, G drifted from
    /// −0.5347962282 (q1 = 0) to −0.53479622030 (1e8) and −0.5347396 (1e12), and q1 = 1e20
    /// was a "kinematic singularity".
    #[test]
    fn large_joint_angles_keep_their_precision() {
        let mut g = Graph::new();
        let ev = planar3r_sin_sq(&mut g);
        let xdot = [0.1, -0.2];
        let at_zero = ev.at(&[0.0, 0.7, 0.1], &xdot).unwrap();
        for (q1, reduced) in crate::angle::REDUCED_BY_HAND {
            let big = ev.at(&[q1, 0.7, 0.1], &xdot).unwrap();
            let hand = ev.at(&[reduced, 0.7, 0.1], &xdot).unwrap();
            close(&big.constraint, &at_zero.constraint, "G against q1 = 0");
            close(&big.constraint, &hand.constraint, "G");
            close(big.jacobian.as_slice(), hand.jacobian.as_slice(), "J");
            close(big.extended_jacobian.as_slice(), hand.extended_jacobian.as_slice(), "J_e");
            for law in ["extended_jacobian", "generalized_inverse"] {
                let (Ok(a), Ok(b)) = (&big.qdot[law], &hand.qdot[law]) else {
                    panic!("{law} at q1 = {q1:e}: {:?}", big.qdot[law]);
                };
                close(a, b, law);
            }
        }
    }
}
