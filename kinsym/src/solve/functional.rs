//! §3's functional constraint: resolve the redundancy by r relations h(q) = C, solving
//! [J; ∂h/∂q]·q̇ = [ẋ; 0]. The motion keeps h at its initial value, so it is repeatable, but
//! the extended matrix has singularities of its own: for the paper's planar 3R with
//! h = q2 + q3, where r1 sin q2 + r3 sin(q2 − C) = 0.
//!
//! A [`Relation`] is h with its gradient: [`LinearRelation`] (A·q, exact rows, such as
//! q2 + q3) or [`FnRelation`] (any closure, rows by central differences).

use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DefaultAllocator, Dim, OMatrix, OVector};

use super::law::{regularity_of, solve_extended, task_law_accessors, with_zero_rows, Shape};
use super::task::{fd_center, fd_step, FD_STEP};
use super::{
    check_finite, check_len, ConstrainedSolver, Regularity, SolveError, SolverAlloc, TaskFunction,
    VelocitySolver, DEFAULT_SINGULAR_RATIO,
};

/// The relations h(q) of a functional constraint.
pub trait Relation<N: Dim>
where
    DefaultAllocator: Allocator<N>,
{
    /// The number r of relations.
    fn rows(&self) -> usize;

    /// h(q), written to `out` (r values).
    fn eval(&self, q: &OVector<f64, N>, out: &mut [f64]);

    /// Whether every relation is 2π-periodic in joint `joint`; false by default (see
    /// [`super::TaskFunction::periodic`]).
    fn periodic(&self, joint: usize) -> bool {
        let _ = joint;
        false
    }

    /// ∂hₖ/∂qᵢ, written to `out` (r rows of n); by default central differences, centred at the
    /// reduced angle of each periodic joint.
    fn gradient(&self, q: &OVector<f64, N>, out: &mut DMatrix<f64>) {
        let r = self.rows();
        let mut plus = vec![0.0; r];
        let mut minus = vec![0.0; r];
        let center = fd_center(q, |i| self.periodic(i));
        let mut qs = center.clone();
        for i in 0..q.len() {
            let h = fd_step(center[i], FD_STEP);
            let (a, b) = (center[i] + h, center[i] - h);
            qs[i] = a;
            self.eval(&qs, &mut plus);
            qs[i] = b;
            self.eval(&qs, &mut minus);
            qs[i] = center[i];
            for k in 0..r {
                out[(k, i)] = (plus[k] - minus[k]) / (a - b);
            }
        }
    }
}

/// Linear relations h(q) = A·q, with exact gradient A (r×n): `q2 + q3` is the row (0, 1, 1).
#[derive(Clone, Debug, PartialEq)]
pub struct LinearRelation {
    a: DMatrix<f64>,
}

impl LinearRelation {
    /// The relations with coefficient rows `a` (r×n).
    pub fn new(a: DMatrix<f64>) -> Self {
        LinearRelation { a }
    }
}

impl<N: Dim> Relation<N> for LinearRelation
where
    DefaultAllocator: Allocator<N>,
{
    fn rows(&self) -> usize {
        self.a.nrows()
    }

    fn eval(&self, q: &OVector<f64, N>, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate().take(self.a.nrows()) {
            *o = self.a.row(k).iter().zip(q.iter()).map(|(a, x)| a * x).sum();
        }
    }

    fn gradient(&self, _q: &OVector<f64, N>, out: &mut DMatrix<f64>) {
        out.copy_from(&self.a);
    }
}

/// Relations given by a closure writing r values; gradient by central differences.
#[derive(Clone, Debug)]
pub struct FnRelation<F> {
    rows: usize,
    f: F,
    periodic: Vec<bool>,
}

impl<F> FnRelation<F> {
    /// `rows` relations computed by `f(q, out)`.
    pub fn new(rows: usize, f: F) -> Self {
        FnRelation { rows, f, periodic: Vec::new() }
    }

    /// Declares which joints the relations are 2π-periodic in (`true` per joint), so that their
    /// gradients are differenced at the reduced angles.
    #[must_use]
    pub fn with_periodic_joints(mut self, periodic: &[bool]) -> Self {
        self.periodic = periodic.to_vec();
        self
    }
}

impl<N: Dim, F> Relation<N> for FnRelation<F>
where
    F: Fn(&OVector<f64, N>, &mut [f64]),
    DefaultAllocator: Allocator<N>,
{
    fn rows(&self) -> usize {
        self.rows
    }

    fn eval(&self, q: &OVector<f64, N>, out: &mut [f64]) {
        (self.f)(q, out)
    }

    fn periodic(&self, joint: usize) -> bool {
        self.periodic.get(joint).copied().unwrap_or(false)
    }
}

/// §3: J extended by the gradients of relations h(q) = C.
#[derive(Clone, Debug)]
pub struct FunctionalConstraint<T, H> {
    task: T,
    relation: H,
    target: Option<Vec<f64>>,
    ratio: f64,
}

impl<T, H> FunctionalConstraint<T, H>
where
    T: TaskFunction,
    H: Relation<T::Dof>,
    DefaultAllocator: SolverAlloc<T::Dof, T::Task>,
{
    /// The law for a task and r = n − m relations (fails on another count).
    pub fn new(task: T, relation: H) -> Result<Self, SolveError> {
        let r = Shape::of(&task).r();
        if r == 0 || relation.rows() != r {
            return Err(SolveError::Dimension(format!(
                "a functional constraint needs r = n − m = {r} ≥ 1 relations, got {}",
                relation.rows()
            )));
        }
        Ok(FunctionalConstraint { task, relation, target: None, ratio: DEFAULT_SINGULAR_RATIO })
    }

    /// The constants C the relations are held at by drift correction (default: their values
    /// at the start of a trajectory).
    pub fn with_target(mut self, target: Vec<f64>) -> Result<Self, SolveError> {
        check_len("the target C", target.len(), self.relation.rows())?;
        self.target = Some(target);
        Ok(self)
    }

    /// Sets the threshold on the Hadamard ratio of [J; ∂h/∂q].
    #[must_use]
    pub fn with_singular_ratio(mut self, ratio: f64) -> Self {
        self.ratio = ratio;
        self
    }

    fn extended(
        &self,
        q: &OVector<f64, T::Dof>,
    ) -> Result<OMatrix<f64, T::Dof, T::Dof>, SolveError> {
        let (n_dim, _) = self.task.dims();
        let Shape { n, m } = Shape::of(&self.task);
        let j = self.task.jacobian(q)?;
        let mut dh = DMatrix::zeros(n - m, n);
        self.relation.gradient(q, &mut dh);
        let mut je = OMatrix::<f64, T::Dof, T::Dof>::zeros_generic(n_dim, n_dim);
        for col in 0..n {
            for row in 0..m {
                je[(row, col)] = j[(row, col)];
            }
            for k in 0..n - m {
                je[(m + k, col)] = dh[(k, col)];
            }
        }
        check_finite(&je, "[J; ∂h/∂q]")?;
        Ok(je)
    }

    /// Solves [J; ∂h/∂q] q̇ = [ẋ; rows], classifying a singular matrix.
    fn solve(
        &self,
        q: &OVector<f64, T::Dof>,
        xdot: &OVector<f64, T::Task>,
        rows: &[f64],
    ) -> Result<OVector<f64, T::Dof>, SolveError> {
        let shape = Shape::of(&self.task);
        shape.check_inputs(q, xdot)?;
        shape.check_rows(rows)?;
        solve_extended(self.extended(q)?, xdot, rows, self.ratio)
    }
}

impl<T, H> VelocitySolver<T::Dof, T::Task> for FunctionalConstraint<T, H>
where
    T: TaskFunction,
    H: Relation<T::Dof>,
    DefaultAllocator: SolverAlloc<T::Dof, T::Task>,
{
    task_law_accessors!("functional");

    fn qdot(
        &self,
        q: &OVector<f64, T::Dof>,
        xdot: &OVector<f64, T::Task>,
    ) -> Result<OVector<f64, T::Dof>, SolveError> {
        with_zero_rows(self.relation.rows(), |rows| self.solve(q, xdot, rows))
    }

    fn constrained(&self) -> Option<&dyn ConstrainedSolver<T::Dof, T::Task>> {
        Some(self)
    }
}

impl<T, H> ConstrainedSolver<T::Dof, T::Task> for FunctionalConstraint<T, H>
where
    T: TaskFunction,
    H: Relation<T::Dof>,
    DefaultAllocator: SolverAlloc<T::Dof, T::Task>,
{
    fn rows(&self) -> usize {
        self.relation.rows()
    }

    fn residual(&self, q: &OVector<f64, T::Dof>) -> Result<Vec<f64>, SolveError> {
        check_len("q", q.len(), self.dof())?;
        let mut out = vec![0.0; self.relation.rows()];
        self.relation.eval(q, &mut out);
        check_finite(&out, "h(q)")?;
        Ok(out)
    }

    fn target(&self) -> Option<Vec<f64>> {
        self.target.clone()
    }

    fn qdot_with_rows(
        &self,
        q: &OVector<f64, T::Dof>,
        xdot: &OVector<f64, T::Task>,
        rows_rhs: &[f64],
    ) -> Result<OVector<f64, T::Dof>, SolveError> {
        self.solve(q, xdot, rows_rhs)
    }

    fn regularity(&self, q: &OVector<f64, T::Dof>) -> Result<Regularity, SolveError> {
        Shape::of(&self.task).check_q(q.as_slice())?;
        Ok(regularity_of(&self.extended(q)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::testkit::{planar3r_task, regular_q, xdot};
    use nalgebra::{Vector2, Vector3, U3};

    /// See: issue #14, defect 5. A relation declared periodic is differenced at the reduced
    /// angle: ∂h/∂q of h = sin(q1 + q2) at q1 = 1e8 … 1e20 is its value at q1 reduced by hand.
    #[test]
    fn periodic_relations_are_differenced_at_the_reduced_angle() {
        let h = |q: &Vector3<f64>, out: &mut [f64]| out[0] = (q[0] + q[1]).sin();
        let relation = FnRelation::new(1, h).with_periodic_joints(&[true, true, false]);
        assert!(Relation::<U3>::periodic(&relation, 1) && !Relation::<U3>::periodic(&relation, 2));
        let gradient = |q: Vector3<f64>| {
            let mut out = DMatrix::zeros(1, 3);
            relation.gradient(&q, &mut out);
            out
        };
        for (q1, reduced) in crate::angle::REDUCED_BY_HAND {
            let (big, hand) =
                (gradient(Vector3::new(q1, 0.7, 0.1)), gradient(Vector3::new(reduced, 0.7, 0.1)));
            // One difference turns the ulp of π by which the centres may differ into ~1e-10.
            assert!((big - &hand).abs().max() < 1e-10, "q1 = {q1:e}: {hand}");
            assert!((hand[(0, 0)] - (reduced + 0.7).cos()).abs() < 1e-9);
        }
    }

    #[test]
    fn keeps_the_relation_and_tracks_the_task() {
        let task = planar3r_task();
        let linear = LinearRelation::new(DMatrix::from_row_slice(1, 3, &[0.0, 1.0, 1.0]));
        let closure = FnRelation::new(1, |q: &Vector3<f64>, out: &mut [f64]| out[0] = q[1] + q[2]);
        let (q, xdot) = (regular_q(), xdot());
        let a = FunctionalConstraint::new(task.clone(), linear).unwrap().qdot(&q, &xdot).unwrap();
        let b = FunctionalConstraint::new(task.clone(), closure).unwrap().qdot(&q, &xdot).unwrap();
        assert!((a[1] + a[2]).abs() < 1e-14);
        // The closure's rows are central differences of a linear function: exact up to
        // rounding, ε·|q|/h ≈ 1e-10.
        assert!((a - b).norm() < 1e-9);
        let j = task.jacobian(&q).unwrap();
        assert!((j * a - xdot).norm() < 1e-12);
    }

    #[test]
    fn the_constrained_mechanism_has_its_own_singularities() {
        // With unit links and C = q2 + q3, J_e is singular where sin q2 + sin(q2 − C) = 0,
        // e.g. q2 = C/2 (so q3 = q2).
        let task = planar3r_task();
        let linear = LinearRelation::new(DMatrix::from_row_slice(1, 3, &[0.0, 1.0, 1.0]));
        // J by central differences is ≈ 1e-11 off, so det J_e is only ≈ 1e-11 at the exact
        // singularity: the threshold must sit above that.
        let law = FunctionalConstraint::new(task, linear).unwrap().with_singular_ratio(1e-8);
        let c = 1.2;
        let q = Vector3::new(0.1, c / 2.0, c / 2.0);
        let det = law.regularity(&q).unwrap().det;
        assert!(det.abs() < 1e-9, "{det}");
        let err = law.qdot(&q, &Vector2::new(0.1, 0.0)).unwrap_err();
        assert!(matches!(err, SolveError::Algorithmic { .. }), "{err}");
        let wrong = LinearRelation::new(DMatrix::from_row_slice(2, 3, &[0.0; 6]));
        assert!(FunctionalConstraint::new(planar3r_task(), wrong).is_err());
    }
}
