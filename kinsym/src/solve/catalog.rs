//! Every law by its command-line name, built from one derivation: what `kinsym simulate` and
//! the paper's report run side by side.
//!
//! [`Laws`] compiles, once, the derivation (for the symbolic laws), the forward kinematics,
//! g and ∇g (for the numeric ones) and the relations of the functional constraint, and
//! [`Laws::build`] makes any [`Law`] from them. The numeric laws see only these compiled
//! functions, never the symbolic engine.

use nalgebra::{DMatrix, DVector};

use super::{
    DampedLeastSquares, ExtendedJacobian, ExtendedJacobianNumeric, FnRelation,
    FunctionalConstraint, GeneralizedInverse, LinearRelation, NullSpaceGradient, PseudoInverse,
    SolveError, Stencil, SymbolicModel, TapeFunction, VelocitySolver, WithGradient,
    DEFAULT_SINGULAR_RATIO,
};
use crate::derivation::Derivation;
use crate::expr::{ExprId, Graph};
use crate::objective::Sense;
use crate::tape::EvalError;

/// A velocity law, by its command-line name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Law {
    /// (4.3) on the symbolic derivation.
    ExtendedJacobian,
    /// (5.2)–(5.3) on the symbolic derivation.
    GeneralizedInverse,
    /// (3.2).
    PseudoInverse,
    /// (3.3) with v = k∇g (Liégeois).
    NullSpace,
    /// Damped least squares.
    Dls,
    /// §3's functional constraint.
    Functional,
    /// (4.3) by finite differences of f and g.
    ExtendedJacobianNumeric,
}

impl Law {
    /// Every law, in the order `--law all` runs them.
    pub const ALL: [Law; 7] = [
        Law::ExtendedJacobian,
        Law::GeneralizedInverse,
        Law::PseudoInverse,
        Law::NullSpace,
        Law::Dls,
        Law::Functional,
        Law::ExtendedJacobianNumeric,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Law::ExtendedJacobian => "extended_jacobian",
            Law::GeneralizedInverse => "generalized_inverse",
            Law::PseudoInverse => "pseudoinverse",
            Law::NullSpace => "null_space",
            Law::Dls => "dls",
            Law::Functional => "functional",
            Law::ExtendedJacobianNumeric => "extended_jacobian_numeric",
        }
    }

    /// The law with this command-line name.
    pub fn from_name(name: &str) -> Option<Law> {
        Law::ALL.into_iter().find(|l| l.name() == name)
    }
}

/// The parameters of the laws.
#[derive(Clone, Debug, PartialEq)]
pub struct LawSettings {
    /// The null-space gain k ≥ 0; it climbs g for a maximised objective and descends it for a
    /// minimised one.
    pub gain: f64,
    /// The DLS damping λ (λ_max when adaptive).
    pub damping: f64,
    /// With `Some(ε)`, adaptive damping below σ_min = ε.
    pub damping_threshold: Option<f64>,
    /// The outer stencil of the numeric extended Jacobian.
    pub stencil: Stencil,
    /// The singularity threshold of the laws (see [`super::DEFAULT_SINGULAR_RATIO`]).
    pub singular_ratio: f64,
}

impl Default for LawSettings {
    /// k = 1, λ = 0.05 constant, Richardson differences, the default threshold.
    fn default() -> Self {
        LawSettings {
            gain: 1.0,
            damping: 0.05,
            damping_threshold: None,
            stencil: Stencil::default(),
            singular_ratio: DEFAULT_SINGULAR_RATIO,
        }
    }
}

/// The relations of the functional constraint.
#[derive(Clone, Debug)]
enum Relations {
    /// Linear rows (the default: lock the last r joints).
    Linear(DMatrix<f64>),
    /// Expressions compiled to a tape.
    Tape(TapeFunction),
}

/// A law boxed for the trajectory engine.
pub type BoxedLaw = Box<dyn VelocitySolver + Send + Sync>;

/// Everything needed to build any law for one robot, task and objective.
#[derive(Clone, Debug)]
pub struct Laws {
    model: SymbolicModel,
    g: TapeFunction,
    grad_g: TapeFunction,
    relations: Relations,
    sense: Sense,
    basis_columns: Vec<usize>,
}

impl Laws {
    /// Compiles `derivation`; `params` gives values to the robot's symbolic parameters. The
    /// functional constraint defaults to locking the last r joints (qᵢ = C for i > m); see
    /// [`Laws::with_relations`].
    pub fn new(
        graph: &Graph,
        derivation: &Derivation,
        params: &[(&str, f64)],
    ) -> Result<Laws, EvalError> {
        let joints = &derivation.model.joints;
        let (n, m) = (derivation.model.dof(), derivation.model.task_dim());
        let lock =
            DMatrix::from_fn(n.saturating_sub(m), n, |k, i| if i == m + k { 1.0 } else { 0.0 });
        Ok(Laws {
            model: SymbolicModel::new(graph, derivation, params)?,
            g: TapeFunction::new(graph, joints, &[derivation.g], params)?,
            grad_g: TapeFunction::new(graph, joints, &derivation.grad_g, params)?,
            relations: Relations::Linear(lock),
            sense: derivation.objective.sense(),
            basis_columns: derivation.basis_columns.clone(),
        })
    }

    /// Uses the relations h(q) = C given as expressions in the joints for the functional
    /// constraint (r of them, such as the paper's `q2 + q3`).
    pub fn with_relations(
        mut self,
        graph: &Graph,
        derivation: &Derivation,
        relations: &[ExprId],
        params: &[(&str, f64)],
    ) -> Result<Laws, SolveError> {
        let r = derivation.redundancy();
        if relations.len() != r {
            return Err(SolveError::Relation(format!(
                "needs r = {r} relations, got {}",
                relations.len()
            )));
        }
        let tape = TapeFunction::new(graph, &derivation.model.joints, relations, params)
            .map_err(|e| SolveError::Relation(e.to_string()))?;
        self.relations = Relations::Tape(tape);
        Ok(self)
    }

    /// The model (for the metrics and the initial configuration).
    pub fn model(&self) -> &SymbolicModel {
        &self.model
    }

    /// Builds a law.
    pub fn build(&self, law: Law, settings: &LawSettings) -> Result<BoxedLaw, SolveError> {
        let kin = || self.model.kinematics().clone();
        let ratio = settings.singular_ratio;
        let n = super::Model::dof(&self.model);
        let g = self.g.clone();
        let value = move |q: &DVector<f64>| g.eval(q.as_slice()).map_or(f64::NAN, |v| v[0]);
        Ok(match law {
            Law::ExtendedJacobian => {
                Box::new(ExtendedJacobian::new(&self.model).with_singular_ratio(ratio))
            }
            Law::GeneralizedInverse => {
                Box::new(GeneralizedInverse::new(&self.model).with_singular_ratio(ratio))
            }
            Law::PseudoInverse => Box::new(PseudoInverse::new(kin()).with_singular_ratio(ratio)),
            Law::NullSpace => {
                let grad = self.grad_g.clone();
                let gradient = move |q: &DVector<f64>| {
                    grad.eval(q.as_slice())
                        .map_or_else(|_| DVector::repeat(n, f64::NAN), DVector::from_vec)
                };
                let gain = match self.sense {
                    Sense::Maximize => settings.gain,
                    Sense::Minimize => -settings.gain,
                };
                Box::new(
                    NullSpaceGradient::new(kin(), WithGradient { value, gradient }, gain)?
                        .with_singular_ratio(ratio),
                )
            }
            Law::Dls => match settings.damping_threshold {
                Some(eps) => Box::new(DampedLeastSquares::adaptive(kin(), settings.damping, eps)?),
                None => Box::new(DampedLeastSquares::new(kin(), settings.damping)?),
            },
            Law::Functional => match &self.relations {
                Relations::Linear(a) => Box::new(
                    FunctionalConstraint::new(kin(), LinearRelation::new(a.clone()))?
                        .with_singular_ratio(ratio),
                ),
                Relations::Tape(tape) => {
                    let tape = tape.clone();
                    let r = tape.outputs();
                    let periodic: Vec<bool> = (0..n).map(|i| tape.periodic(i)).collect();
                    let h = move |q: &DVector<f64>, out: &mut [f64]| {
                        if tape.eval_into(q.as_slice(), out).is_err() {
                            out.fill(f64::NAN);
                        }
                    };
                    Box::new(
                        FunctionalConstraint::new(
                            kin(),
                            FnRelation::new(r, h).with_periodic_joints(&periodic),
                        )?
                        .with_singular_ratio(ratio),
                    )
                }
            },
            Law::ExtendedJacobianNumeric => Box::new(
                // g as a tape, which knows the joints it is periodic in.
                ExtendedJacobianNumeric::new(kin(), self.g.clone())?
                    .with_stencil(settings.stencil)
                    .with_singular_ratio(ratio)
                    .with_basis_columns(&self.basis_columns),
            ),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::testkit::derivation;

    #[test]
    fn every_law_builds_and_tracks_the_task() {
        let (mut g, d) = derivation("planar3r", "sin_sq(2,3)");
        let laws = Laws::new(&g, &d, &[]).unwrap();
        let q = DVector::from_vec(vec![0.3, 0.9, 0.4]);
        let xdot = DVector::from_vec(vec![0.1, -0.2]);
        let lin = crate::solve::Model::linearize(laws.model(), &q).unwrap();
        for law in Law::ALL {
            assert_eq!(Law::from_name(law.name()), Some(law));
            let solver = laws.build(law, &LawSettings::default()).unwrap();
            assert_eq!(solver.name(), law.name());
            let qdot = solver.qdot(&q, &xdot).unwrap();
            // J q̇ = ẋ for every exact law; DLS misses by O(λ²).
            let tol = if law == Law::Dls { 1e-2 } else { 1e-8 };
            assert!((&lin.jacobian * &qdot - &xdot).norm() < tol, "{}", law.name());
        }
        let sum = crate::parse::parse(&mut g, "q2 + q3").unwrap();
        let laws = laws.with_relations(&g, &d, &[sum], &[]).unwrap();
        let qdot = laws.build(Law::Functional, &LawSettings::default()).unwrap();
        let v = qdot.qdot(&q, &xdot).unwrap();
        assert!((v[1] + v[2]).abs() < 1e-9);
        assert!(laws.clone().with_relations(&g, &d, &[], &[]).is_err());
    }

    /// See: issue #14, defect 6. The symbolic laws of `simulate` agree with the 60-digit q̇ of
    /// the badly scaled arm (links 1e6, 1, 1e-6) to 1e-12 relative; the generalised-inverse law
    /// was 4.7e-11 off (J⁺ẋ by the SVD of J, unequilibrated).
    #[test]
    fn badly_scaled_arms_keep_the_symbolic_laws_accurate() {
        let (g, d) = derivation("planar:1e6,1,1e-6", "sin_sq(2,3)");
        let laws = Laws::new(&g, &d, &[]).unwrap();
        let expected = crate::evaluator::BADLY_SCALED_QDOT;
        let scale = expected.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for law in [Law::ExtendedJacobian, Law::GeneralizedInverse] {
            let solver = laws.build(law, &LawSettings::default()).unwrap();
            let q = DVector::from_vec(vec![0.3, 0.7, -0.4]);
            let v = solver.qdot(&q, &DVector::from_vec(vec![0.1, -0.2])).unwrap();
            for (a, b) in v.iter().zip(expected) {
                assert!((a - b).abs() <= 1e-12 * scale, "{}: {v}", law.name());
            }
        }
    }

    /// See: issue #14, defect 5. Every law, including those that difference the compiled
    /// kinematics (J) and g (∂G/∂q), gives at q1 = 1e8, 1e12 and 1e20 the q̇ it gives at q1
    /// reduced by hand; before, the step grew with |q1| (6e14 rad at 1e20). The reduced angle
    /// may differ from the hand value by an ulp of π (4e-16): the symbolic laws pass that on
    /// as it is, one difference with h ≈ 6e-6 amplifies it to ~1e-10, and the numeric extended
    /// Jacobian's nested differences (outer h = 5e-3) to ~1e-7 (7e-9 seen).
    #[test]
    fn large_joint_angles_give_the_same_velocities() {
        let (g, d) = derivation("planar3r", "sin_sq(2,3)");
        let laws = Laws::new(&g, &d, &[]).unwrap();
        let xdot = DVector::from_vec(vec![0.1, -0.2]);
        let tolerance = |law: Law| match law {
            Law::ExtendedJacobian | Law::GeneralizedInverse => 1e-14,
            Law::ExtendedJacobianNumeric => 1e-7,
            _ => 1e-10,
        };
        for law in Law::ALL {
            let solver = laws.build(law, &LawSettings::default()).unwrap();
            for (q1, reduced) in crate::angle::REDUCED_BY_HAND {
                let big = solver.qdot(&DVector::from_vec(vec![q1, 0.7, 0.1]), &xdot);
                let hand = solver.qdot(&DVector::from_vec(vec![reduced, 0.7, 0.1]), &xdot).unwrap();
                let big = big.unwrap_or_else(|e| panic!("{} at q1 = {q1:e}: {e}", law.name()));
                let error = (&big - &hand).norm() / hand.norm();
                assert!(error < tolerance(law), "{} at q1 = {q1:e}: {error:e}", law.name());
            }
        }
    }
}
