//! The laws on the symbolic derivation: (4.3) and its generalised-inverse form (5.2)–(5.3),
//! with J, n_J or Z, G, ∂G/∂q and det J_e evaluated from their expressions, so that no
//! derivative is approximated. [`SymbolicModel`] compiles them once onto one tape (shared
//! subexpressions evaluated once per point, as in [`crate::evaluator::Evaluator`], but
//! without computing every law's q̇ at each call), adds the tip pose for the trajectory
//! engine, and is shared by the laws built from it.
//!
//! Both laws use the same singularity test, the Hadamard ratio of J_e (Prop. 4.2: J_e is
//! singular exactly where ∂G/∂q·Z is, given J of full rank), so they stop at the same places;
//! errors report det J_e from its symbolic expression.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector, DefaultAllocator, Dim, OVector, U1};

use super::dense::generalized_inverse_solve;
use super::law::{classify, finite_qdot, with_zero_rows, Shape};
use super::linalg::{hadamard_ratio, is_singular, lu_solve_in_place};
use super::singularity::algorithmic;
use super::{
    check_finite, ConstrainedSolver, Linearization, Model, Regularity, SolveError, SolverAlloc,
    TapeFunction, TapeKinematics, TaskFunction, TaskKind, TaskPoint, VelocitySolver,
    DEFAULT_SINGULAR_RATIO,
};
use crate::derivation::Derivation;
use crate::expr::{ExprId, Graph};
use crate::tape::EvalError;

/// The derivation's quantities compiled to one tape.
#[derive(Clone, Debug)]
struct Compiled {
    tape: TapeFunction,
    shape: Shape,
}

/// The quantities at one configuration.
struct Values {
    jacobian: DMatrix<f64>,
    null_space: DMatrix<f64>,
    constraint: Vec<f64>,
    constraint_grad: DMatrix<f64>,
    extended_jacobian: DMatrix<f64>,
    det_je: f64,
}

impl Compiled {
    fn new(graph: &Graph, d: &Derivation, params: &[(&str, f64)]) -> Result<Compiled, EvalError> {
        let mut outputs: Vec<ExprId> = d.model.jacobian.iter().flatten().copied().collect();
        outputs.extend(d.null_space.columns().iter().flatten());
        outputs.extend(&d.extension.constraint);
        outputs.extend(d.extension.constraint_grad.iter().flatten());
        outputs.push(d.extension.det);
        Ok(Compiled {
            tape: TapeFunction::new(graph, &d.model.joints, &outputs, params)?,
            shape: Shape { n: d.model.dof(), m: d.model.task_dim() },
        })
    }

    /// The values at q (checked finite).
    fn at(&self, q: &[f64]) -> Result<Values, SolveError> {
        self.shape.check_q(q)?;
        let Shape { n, m } = self.shape;
        let r = self.shape.r();
        let v = self.tape.eval(q)?;
        let (j, rest) = v.split_at(m * n);
        let (z, rest) = rest.split_at(n * r);
        let (g, rest) = rest.split_at(r);
        let (dg, rest) = rest.split_at(r * n);
        let jacobian = DMatrix::from_row_slice(m, n, j);
        let constraint_grad = DMatrix::from_row_slice(r, n, dg);
        let mut extended_jacobian = DMatrix::zeros(n, n);
        extended_jacobian.rows_mut(0, m).copy_from(&jacobian);
        extended_jacobian.rows_mut(m, r).copy_from(&constraint_grad);
        let values = Values {
            jacobian,
            null_space: DMatrix::from_column_slice(n, r, z),
            constraint: g.to_vec(),
            constraint_grad,
            extended_jacobian,
            det_je: rest[0],
        };
        check_finite(&values.extended_jacobian, "J_e")?;
        check_finite(&values.null_space, "Z")?;
        Ok(values)
    }

    /// The values at q where the laws solve for ẋ and the constraint right-hand side `rows`:
    /// ẋ, q and `rows` checked in that order, then J_e's regularity (`linalg::is_singular`),
    /// a singular one classified and reported with the symbolic det J_e.
    fn regular_at(
        &self,
        q: &[f64],
        xdot: &[f64],
        rows: &[f64],
        ratio: f64,
    ) -> Result<Values, SolveError> {
        self.shape.check_xdot(xdot)?;
        let e = self.at(q)?;
        self.shape.check_rows(rows)?;
        if is_singular(e.det_je, &e.extended_jacobian, ratio) {
            return Err(classify(&e.extended_jacobian, self.shape.m, e.det_je, ratio));
        }
        Ok(e)
    }
}

fn to_output<N: Dim>(like: &OVector<f64, N>, v: &DVector<f64>) -> OVector<f64, N>
where
    DefaultAllocator: nalgebra::allocator::Allocator<N>,
{
    OVector::<f64, N>::from_iterator_generic(like.shape_generic().0, U1, v.iter().copied())
}

/// (4.3): q̇ = J_e⁻¹[ẋ; 0] on the symbolic J_e.
#[derive(Clone, Debug)]
pub struct ExtendedJacobian {
    evaluator: Arc<Compiled>,
    ratio: f64,
}

impl ExtendedJacobian {
    fn solve<N: Dim, M: Dim>(
        &self,
        q: &OVector<f64, N>,
        xdot: &OVector<f64, M>,
        rows: &[f64],
    ) -> Result<OVector<f64, N>, SolveError>
    where
        DefaultAllocator: SolverAlloc<N, M>,
    {
        let e = self.evaluator.regular_at(q.as_slice(), xdot.as_slice(), rows, self.ratio)?;
        let n = self.evaluator.shape.n;
        let mut rhs = DVector::from_iterator(n, xdot.iter().chain(rows).copied());
        let mut je = e.extended_jacobian.clone();
        let det = lu_solve_in_place(&mut je, &mut rhs);
        if det == 0.0 {
            return Err(algorithmic(&e.extended_jacobian, e.det_je, self.ratio));
        }
        Ok(to_output(q, &finite_qdot(rhs)?))
    }
}

/// What the two symbolic laws share: construction on a model, the singularity threshold and
/// the trait impls; they differ only in their `solve`.
macro_rules! symbolic_law {
    ($law:ident, $name:literal) => {
        impl $law {
            /// The law on a compiled derivation (sharing its tape).
            pub fn new(model: &SymbolicModel) -> Self {
                $law { evaluator: model.compiled.clone(), ratio: DEFAULT_SINGULAR_RATIO }
            }

            /// Sets the threshold on the Hadamard ratio of J_e below which it counts as
            /// singular.
            #[must_use]
            pub fn with_singular_ratio(mut self, ratio: f64) -> Self {
                self.ratio = ratio;
                self
            }
        }

        impl<N: Dim, M: Dim> VelocitySolver<N, M> for $law
        where
            DefaultAllocator: SolverAlloc<N, M>,
        {
            fn name(&self) -> &str {
                $name
            }

            fn dof(&self) -> usize {
                self.evaluator.shape.n
            }

            fn task_dim(&self) -> usize {
                self.evaluator.shape.m
            }

            fn qdot(
                &self,
                q: &OVector<f64, N>,
                xdot: &OVector<f64, M>,
            ) -> Result<OVector<f64, N>, SolveError> {
                with_zero_rows(self.evaluator.shape.r(), |rows| self.solve(q, xdot, rows))
            }

            fn constrained(&self) -> Option<&dyn ConstrainedSolver<N, M>> {
                Some(self)
            }
        }

        impl<N: Dim, M: Dim> ConstrainedSolver<N, M> for $law
        where
            DefaultAllocator: SolverAlloc<N, M>,
        {
            fn rows(&self) -> usize {
                self.evaluator.shape.r()
            }

            fn residual(&self, q: &OVector<f64, N>) -> Result<Vec<f64>, SolveError> {
                Ok(self.evaluator.at(q.as_slice())?.constraint)
            }

            fn target(&self) -> Option<Vec<f64>> {
                Some(vec![0.0; self.evaluator.shape.r()])
            }

            fn qdot_with_rows(
                &self,
                q: &OVector<f64, N>,
                xdot: &OVector<f64, M>,
                rows_rhs: &[f64],
            ) -> Result<OVector<f64, N>, SolveError> {
                self.solve(q, xdot, rows_rhs)
            }

            fn regularity(&self, q: &OVector<f64, N>) -> Result<Regularity, SolveError> {
                // det J_e from its expression, and its Hadamard ratio.
                let e = self.evaluator.at(q.as_slice())?;
                Ok(Regularity {
                    det: e.det_je,
                    ratio: hadamard_ratio(e.det_je, &e.extended_jacobian),
                })
            }
        }
    };
}

symbolic_law!(ExtendedJacobian, "extended_jacobian");

/// (5.2)–(5.3), generalised to r ≥ 1: q̇ = J⁺ẋ − Z(∂G·Z)⁻¹·∂G·J⁺ẋ on the symbolic J, Z and
/// ∂G/∂q. For r = 1 this is q̇ = J⁺ẋ − v·n_J with v = (∂G·J⁺ẋ)/(∂G·n_J). It equals (4.3)
/// wherever both are defined, and stops where it does.
#[derive(Clone, Debug)]
pub struct GeneralizedInverse {
    evaluator: Arc<Compiled>,
    ratio: f64,
}

impl GeneralizedInverse {
    fn solve<N: Dim, M: Dim>(
        &self,
        q: &OVector<f64, N>,
        xdot: &OVector<f64, M>,
        rows: &[f64],
    ) -> Result<OVector<f64, N>, SolveError>
    where
        DefaultAllocator: SolverAlloc<N, M>,
    {
        let e = self.evaluator.regular_at(q.as_slice(), xdot.as_slice(), rows, self.ratio)?;
        let x = DVector::from_column_slice(xdot.as_slice());
        // The null-space directions: n_J for r = 1, as in (5.2). For r > 1 the minor basis Z
        // degenerates where the leading m×m minor of J vanishes although J_e is regular there
        // (∂G·Z is then singular and loses digits nearby), so an orthonormal basis of null(J)
        // is used instead: the null-space component Z·w does not depend on the basis.
        let basis = if e.null_space.ncols() == 1 {
            e.null_space.clone()
        } else {
            orthonormal_null_space(&e.jacobian)?
        };
        // (5.2)–(5.3) with a particular solution that stays accurate on badly scaled arms.
        let qdot = generalized_inverse_solve(
            &e.jacobian,
            &basis,
            &e.constraint_grad,
            &x,
            &DVector::from_column_slice(rows),
            || algorithmic(&e.extended_jacobian, e.det_je, self.ratio),
        )?;
        Ok(to_output(q, &finite_qdot(qdot)?))
    }
}

symbolic_law!(GeneralizedInverse, "generalized_inverse");

/// An orthonormal basis of the null space of the m×n matrix `j` (n − m columns, J of full rank):
/// the right singular vectors of the smallest singular values of J padded to n×n with zero rows.
fn orthonormal_null_space(j: &DMatrix<f64>) -> Result<DMatrix<f64>, SolveError> {
    let (m, n) = j.shape();
    let mut padded = DMatrix::zeros(n, n);
    padded.rows_mut(0, m).copy_from(j);
    let svd = padded.svd(false, true);
    let Some(v_t) = svd.v_t else {
        return Err(SolveError::Dimension("the SVD of J lacks its vectors".into()));
    };
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]));
    Ok(DMatrix::from_fn(n, n - m, |i, k| v_t[(order[k], i)]))
}

/// The symbolic derivation as a [`Model`]: J, G, ∂G/∂q and det J_e from their expressions on
/// one tape, the task point from the tip pose compiled to another.
#[derive(Clone, Debug)]
pub struct SymbolicModel {
    compiled: Arc<Compiled>,
    kinematics: TapeKinematics,
}

impl SymbolicModel {
    /// Compiles `derivation`; `params` gives values to the robot's symbolic parameters.
    pub fn new(
        graph: &Graph,
        derivation: &Derivation,
        params: &[(&str, f64)],
    ) -> Result<SymbolicModel, EvalError> {
        Ok(SymbolicModel {
            compiled: Arc::new(Compiled::new(graph, derivation, params)?),
            kinematics: TapeKinematics::new(graph, &derivation.model, params)?,
        })
    }

    /// The compiled forward kinematics (for the numeric laws).
    pub fn kinematics(&self) -> &TapeKinematics {
        &self.kinematics
    }
}

impl Model for SymbolicModel {
    fn dof(&self) -> usize {
        self.compiled.shape.n
    }

    fn task_dim(&self) -> usize {
        self.compiled.shape.m
    }

    fn kind(&self) -> TaskKind {
        self.kinematics.kind()
    }

    fn point(&self, q: &DVector<f64>) -> Result<TaskPoint, SolveError> {
        check_finite(q, "q")?;
        self.kinematics.point(q)
    }

    fn linearize(&self, q: &DVector<f64>) -> Result<Linearization, SolveError> {
        let e = self.compiled.at(q.as_slice())?;
        Ok(Linearization {
            jacobian: e.jacobian,
            constraint: DVector::from_vec(e.constraint),
            constraint_grad: e.constraint_grad,
            det_je: e.det_je,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::testkit::derivation;
    use crate::solve::{ExtendedJacobianNumeric, Stencil};
    use nalgebra::{Vector2, Vector3};

    fn model(robot: &str, objective: &str) -> SymbolicModel {
        let (g, d) = derivation(robot, objective);
        SymbolicModel::new(&g, &d, &[]).unwrap()
    }

    /// For r > 1 the generalised inverse must not inherit the minor basis' degeneracy: on a
    /// planar 6R (r = 4) it agrees with the LU solve of J_e to cond(J_e)·1e-13 everywhere J_e is
    /// regular. With the minor basis it lost 6 digits at cond(J_e) ≈ 50.
    #[test]
    fn generalized_inverse_is_accurate_for_r_above_one() {
        let sm = model("planar:1,1,1,1,1,1", "sin_sq(2,3,4,5,6)");
        let (ej, gi) = (ExtendedJacobian::new(&sm), GeneralizedInverse::new(&sm));
        let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 6.0 - 3.0
        };
        let mut compared = 0;
        for _ in 0..3000 {
            let q = DVector::from_fn(6, |_, _| next());
            let xdot = DVector::from_vec(vec![0.3, -0.2]);
            let (Ok(a), Ok(b)) = (ej.qdot(&q, &xdot), gi.qdot(&q, &xdot)) else { continue };
            let e = sm.compiled.at(q.as_slice()).unwrap();
            let sv = e.extended_jacobian.clone().singular_values();
            let cond = sv.max() / sv.min();
            // Both solves are backward stable: their difference is a few cond·ε.
            let gap = (&a - &b).amax() / a.amax().max(1.0);
            assert!(gap < 1e-13 * cond.max(1.0) * 10.0, "gap {gap:e} at cond {cond:e}, q = {q}");
            compared += 1;
        }
        assert!(compared > 2000, "only {compared} regular samples");
        // On the set where the minor basis degenerates (the tip on the line of link 1) and next
        // to it, J_e is well conditioned (cond ≈ 32): the minor basis made this law report an
        // algorithmic singularity exactly there and lose 7 digits at 1e-9 from it.
        for eps in [0.0, 1e-9, 1e-6, 1e-3] {
            let q = DVector::from_vec(vec![0.0, 1.0 + eps, -2.0, 1.0, 0.5, -1.0]);
            let xdot = DVector::from_vec(vec![0.3, -0.2]);
            let a = ej.qdot(&q, &xdot).unwrap();
            let b = gi.qdot(&q, &xdot).unwrap_or_else(|err| panic!("eps {eps:e}: {err}"));
            let gap = (&a - &b).amax() / a.amax();
            assert!(gap < 1e-12, "eps {eps:e}: gap {gap:e}");
        }
    }

    #[test]
    fn both_forms_agree_with_the_numeric_baseline() {
        for (robot, objective) in [("planar3r", "sin_sq(2,3)"), ("wrist4", "manipulability2")] {
            let (graph, d) = derivation(robot, objective);
            let sm = SymbolicModel::new(&graph, &d, &[]).unwrap();
            let ej = ExtendedJacobian::new(&sm);
            let gi = GeneralizedInverse::new(&sm);
            let g_tape = TapeFunction::new(&graph, &d.model.joints, &[d.g], &[]).unwrap();
            let g = move |q: &DVector<f64>| g_tape.eval(q.as_slice()).map_or(f64::NAN, |v| v[0]);
            let numeric = ExtendedJacobianNumeric::new(sm.kinematics().clone(), g)
                .unwrap()
                .with_stencil(Stencil::Richardson);
            let n = sm.dof();
            let q = DVector::from_fn(n, |i, _| 0.4 + 0.3 * i as f64);
            let xdot = DVector::from_fn(sm.task_dim(), |i, _| 0.1 - 0.07 * i as f64);
            let a = ej.qdot(&q, &xdot).unwrap();
            let b = gi.qdot(&q, &xdot).unwrap();
            let c = numeric.qdot(&q, &xdot).unwrap();
            // (4.3) and (5.2)–(5.3) are the same law: agreement to rounding.
            assert!((&a - &b).norm() < 1e-12 * a.norm(), "{robot}");
            // The numeric baseline carries its difference error (≈ 1e-9 with Richardson).
            assert!((&a - &c).norm() < 1e-6 * a.norm(), "{robot}: {}", (&a - &c).norm());
            // Drift correction rows: J_e q̇ = [ẋ; b].
            let lin = sm.linearize(&q).unwrap();
            let rows = [0.3];
            let d = ConstrainedSolver::qdot_with_rows(&gi, &q, &xdot, &rows).unwrap();
            assert!(((&lin.constraint_grad * &d)[0] - 0.3).abs() < 1e-12);
            let e = ConstrainedSolver::qdot_with_rows(&ej, &q, &xdot, &rows).unwrap();
            assert!((&d - &e).norm() < 1e-12 * d.norm());
        }
    }

    #[test]
    fn singularities_are_named() {
        let sm = model("planar3r", "sin_sq(2,3)");
        let ej = ExtendedJacobian::new(&sm);
        let gi = GeneralizedInverse::new(&sm);
        let t = 2.0 * std::f64::consts::FRAC_PI_3;
        let xdot = Vector2::new(0.1, 0.0);
        for law in [&ej as &dyn VelocitySolver<_, _>, &gi] {
            let err = law.qdot(&Vector3::new(0.2, t, t), &xdot).unwrap_err();
            assert!(matches!(err, SolveError::Algorithmic { .. }), "{err}");
            let err = law.qdot(&Vector3::new(0.2, 0.0, 0.0), &xdot).unwrap_err();
            assert!(matches!(err, SolveError::Kinematic { .. }), "{err}");
            let err = law.qdot(&Vector3::new(0.2, 0.5, 0.5), &Vector2::new(f64::NAN, 0.0));
            assert_eq!(err, Err(SolveError::NonFinite("ẋ")));
        }
    }
}
