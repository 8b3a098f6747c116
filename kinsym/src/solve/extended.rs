//! (4.3) by finite differences: the "numeric extended Jacobian" baseline that the generated
//! solvers are benchmarked against.
//!
//! From closures for f (a [`TaskFunction`]) and g (an [`ObjectiveFunction`]) only:
//! J by central differences of f; n_J (r = 1) or the partitioned-adjugate basis Z (r > 1) from
//! J by determinants of column subsets, as in [`crate::derivation`]; G = Zᵀ∇g; ∂G/∂q by a
//! second, outer difference of G; then J_e = [J; ∂G/∂q] is solved by LU with partial
//! pivoting. Nothing is allocated for static dimensions (the null-space basis and G live in
//! n×n and n-vector storage, using r columns and r entries), and the cost is what a user
//! without symbolic derivatives would pay: 2n evaluations of G for ∂G/∂q (4n with
//! [`Stencil::Richardson`]), each of 2n evaluations of f and of g.
//!
//! Accuracy: G carries the ~1e-11 error of the inner differences, so the outer step trades that
//! noise against truncation: h ≈ 2e-4 for central differences (error ≈ 1e-7 in ∂G/∂q) and
//! h ≈ 5e-3 for the fourth-order Richardson stencil (≈ 1e-9). The error in ∂G/∂q is not a
//! gradient, so the motion leaves G = 0 slowly and a closed path closes only to about that
//! accuracy; the derivation-backed [`super::ExtendedJacobian`] has no such floor.

use nalgebra::{DMatrix, DVector, DefaultAllocator, OMatrix, OVector};

use super::law::{regularity_of, solve_extended, task_law_accessors, with_zero_rows, Shape};
use super::linalg::{det_in_place, null_basis};
use super::task::{fd_center, fd_step};
use super::{
    check_finite, check_len, to_dim, ConstrainedSolver, Linearization, Model, ObjectiveFunction,
    Regularity, SolveError, SolverAlloc, TaskFunction, TaskKind, TaskPoint, VelocitySolver,
    DEFAULT_SINGULAR_RATIO,
};

/// The outer difference for ∂G/∂q.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Stencil {
    /// Second-order central differences (2n evaluations of G): half the cost, but ∂G/∂q is
    /// only ≈ 1e-7 accurate, and that noise makes tight adaptive integration crawl.
    Central,
    /// Fourth-order Richardson extrapolation of central differences (4n evaluations of G),
    /// ≈ 1e-9 accurate: the default.
    #[default]
    Richardson,
}

impl Stencil {
    /// The relative outer step (see the module documentation).
    fn step(self) -> f64 {
        match self {
            Stencil::Central => 2e-4,
            Stencil::Richardson => 5e-3,
        }
    }
}

/// J (m×n) and G (in the first r entries of an n-vector).
type WithConstraint<T> = (
    OMatrix<f64, <T as TaskFunction>::Task, <T as TaskFunction>::Dof>,
    OVector<f64, <T as TaskFunction>::Dof>,
);

/// J_e (n×n) and G (in the first r entries of an n-vector).
type Extended<T> = (
    OMatrix<f64, <T as TaskFunction>::Dof, <T as TaskFunction>::Dof>,
    OVector<f64, <T as TaskFunction>::Dof>,
);

/// (4.3) with J and ∂G/∂q by finite differences of closures for f and g.
#[derive(Clone, Debug)]
pub struct ExtendedJacobianNumeric<T, G> {
    task: T,
    objective: G,
    stencil: Stencil,
    ratio: f64,
    basis: Option<Vec<usize>>,
}

impl<T, G> ExtendedJacobianNumeric<T, G>
where
    T: TaskFunction,
    G: ObjectiveFunction<T::Dof>,
    DefaultAllocator: SolverAlloc<T::Dof, T::Task>,
{
    /// The law for a task and objective; fails without redundancy (n ≤ m).
    pub fn new(task: T, objective: G) -> Result<Self, SolveError> {
        let Shape { n, m } = Shape::of(&task);
        if n <= m {
            return Err(SolveError::Dimension(format!(
                "no redundancy: {n} joints and {m} task coordinates"
            )));
        }
        Ok(ExtendedJacobianNumeric {
            task,
            objective,
            stencil: Stencil::default(),
            ratio: DEFAULT_SINGULAR_RATIO,
            basis: None,
        })
    }

    /// Builds Z (r > 1) on these m columns of J (0-based) instead of the first m: the
    /// derivation's [`crate::derivation::Derivation::basis_columns`], so that both laws have the
    /// same constraint G. Ignored unless it names m distinct columns.
    #[must_use]
    pub fn with_basis_columns(mut self, columns: &[usize]) -> Self {
        let Shape { n, m } = self.shape();
        let mut distinct = columns.to_vec();
        distinct.sort_unstable();
        distinct.dedup();
        let valid = distinct.len() == m && distinct.iter().all(|&c| c < n);
        self.basis = valid.then_some(distinct);
        self
    }

    /// Chooses the outer difference stencil.
    #[must_use]
    pub fn with_stencil(mut self, stencil: Stencil) -> Self {
        self.stencil = stencil;
        self
    }

    /// Sets the threshold on the Hadamard ratio of J_e (and on σ_min/σ_max of J) below which
    /// the matrix counts as singular.
    #[must_use]
    pub fn with_singular_ratio(mut self, ratio: f64) -> Self {
        self.ratio = ratio;
        self
    }

    /// The task function.
    pub fn task(&self) -> &T {
        &self.task
    }

    fn shape(&self) -> Shape {
        Shape::of(&self.task)
    }

    /// J and G at q (G in the first r entries of an n-vector).
    fn constraint(&self, q: &OVector<f64, T::Dof>) -> Result<WithConstraint<T>, SolveError> {
        let j = self.task.jacobian(q)?;
        let grad = self.objective.gradient(q);
        check_finite(&grad, "∇g")?;
        let z = null_basis(&j, self.basis.as_deref());
        let mut g = grad.clone();
        g.fill(0.0);
        for k in 0..self.shape().r() {
            g[k] = z.column(k).dot(&grad); // G = Zᵀ∇g, §4
        }
        Ok((j, g))
    }

    /// J_e = [J; ∂G/∂q] and G at q.
    fn extended(&self, q: &OVector<f64, T::Dof>) -> Result<Extended<T>, SolveError> {
        let Shape { n, m } = self.shape();
        let (n_dim, _) = self.task.dims();
        let (j, g) = self.constraint(q)?;
        let mut je = OMatrix::<f64, T::Dof, T::Dof>::zeros_generic(n_dim, n_dim);
        for row in 0..m {
            for col in 0..n {
                je[(row, col)] = j[(row, col)];
            }
        }
        // G is periodic in a joint when both f and g are.
        let center = fd_center(q, |i| self.task.periodic(i) && self.objective.periodic(i));
        let mut qs = center.clone();
        let g_at = |qs: &mut OVector<f64, T::Dof>, i: usize, x: f64| {
            qs[i] = x;
            let g = self.constraint(qs).map(|(_, g)| g);
            qs[i] = center[i];
            g
        };
        for i in 0..n {
            let x = center[i];
            let h = fd_step(x, self.stencil.step());
            let (plus, minus) = (x + h, x - h);
            let central = (g_at(&mut qs, i, plus)? - g_at(&mut qs, i, minus)?) / (plus - minus);
            let column = match self.stencil {
                Stencil::Central => central,
                Stencil::Richardson => {
                    let (plus2, minus2) = (x + 2.0 * h, x - 2.0 * h);
                    let wide =
                        (g_at(&mut qs, i, plus2)? - g_at(&mut qs, i, minus2)?) / (plus2 - minus2);
                    // D(h) − (D(2h) − D(h))/3 cancels the h² term of the central difference.
                    &central + (&central - wide) / 3.0
                }
            };
            for k in 0..n - m {
                je[(m + k, i)] = column[k];
            }
        }
        check_finite(&je, "J_e")?;
        Ok((je, g))
    }

    /// Solves J_e q̇ = [ẋ; rows], classifying a singular J_e.
    fn solve(
        &self,
        q: &OVector<f64, T::Dof>,
        xdot: &OVector<f64, T::Task>,
        rows: &[f64],
    ) -> Result<OVector<f64, T::Dof>, SolveError> {
        let shape = self.shape();
        shape.check_inputs(q, xdot)?;
        shape.check_rows(rows)?;
        solve_extended(self.extended(q)?.0, xdot, rows, self.ratio)
    }
}

impl<T, G> VelocitySolver<T::Dof, T::Task> for ExtendedJacobianNumeric<T, G>
where
    T: TaskFunction,
    G: ObjectiveFunction<T::Dof>,
    DefaultAllocator: SolverAlloc<T::Dof, T::Task>,
{
    task_law_accessors!("extended_jacobian_numeric");

    fn qdot(
        &self,
        q: &OVector<f64, T::Dof>,
        xdot: &OVector<f64, T::Task>,
    ) -> Result<OVector<f64, T::Dof>, SolveError> {
        with_zero_rows(self.shape().r(), |rows| self.solve(q, xdot, rows))
    }

    fn constrained(&self) -> Option<&dyn ConstrainedSolver<T::Dof, T::Task>> {
        Some(self)
    }
}

impl<T, G> ConstrainedSolver<T::Dof, T::Task> for ExtendedJacobianNumeric<T, G>
where
    T: TaskFunction,
    G: ObjectiveFunction<T::Dof>,
    DefaultAllocator: SolverAlloc<T::Dof, T::Task>,
{
    fn rows(&self) -> usize {
        self.shape().r()
    }

    fn residual(&self, q: &OVector<f64, T::Dof>) -> Result<Vec<f64>, SolveError> {
        check_len("q", q.len(), self.shape().n)?;
        let (_, g) = self.constraint(q)?;
        Ok(g.as_slice()[..self.rows()].to_vec())
    }

    fn target(&self) -> Option<Vec<f64>> {
        Some(vec![0.0; self.rows()])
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
        self.shape().check_q(q.as_slice())?;
        Ok(regularity_of(&self.extended(q)?.0))
    }
}

impl<T, G> Model for ExtendedJacobianNumeric<T, G>
where
    T: TaskFunction,
    G: ObjectiveFunction<T::Dof>,
    DefaultAllocator: SolverAlloc<T::Dof, T::Task>,
{
    fn dof(&self) -> usize {
        self.shape().n
    }

    fn task_dim(&self) -> usize {
        self.shape().m
    }

    fn kind(&self) -> TaskKind {
        self.task.kind()
    }

    fn point(&self, q: &DVector<f64>) -> Result<TaskPoint, SolveError> {
        let q = to_dim(q.as_slice(), self.task.dims().0, "q")?;
        check_finite(&q, "q")?;
        self.task.point(&q)
    }

    fn linearize(&self, q: &DVector<f64>) -> Result<Linearization, SolveError> {
        let q = to_dim(q.as_slice(), self.task.dims().0, "q")?;
        check_finite(&q, "q")?;
        let Shape { n, m } = self.shape();
        let (je, g) = self.extended(&q)?;
        let mut copy = je.clone();
        let det_je = det_in_place(&mut copy);
        let je = DMatrix::from_iterator(n, n, je.iter().copied());
        Ok(Linearization {
            jacobian: je.rows(0, m).into_owned(),
            constraint: DVector::from_column_slice(&g.as_slice()[..n - m]),
            constraint_grad: je.rows(m, n - m).into_owned(),
            det_je,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::testkit::{planar3r_jacobian, planar3r_task, sin_sq};
    use nalgebra::{Matrix3, RowVector3, Vector2, Vector3};

    /// The closed forms of DESIGN.md for unit links: J, n_J and G = ∇g·n_J, and ∂G/∂q by
    /// differentiating them by hand (checked against the printed Table 4.1 with unit links).
    fn exact_je(q: &Vector3<f64>) -> Matrix3<f64> {
        let (q2, q3) = (q[1], q[2]);
        // G = sin 2q2 · n2 + sin 2q3 · n3 with n2 = −(sin(q2+q3) + sin q3),
        // n3 = sin q2 + sin(q2+q3).
        let n2 = -((q2 + q3).sin() + q3.sin());
        let n3 = q2.sin() + (q2 + q3).sin();
        let dn2 = [-(q2 + q3).cos(), -(q2 + q3).cos() - q3.cos()];
        let dn3 = [q2.cos() + (q2 + q3).cos(), (q2 + q3).cos()];
        let (a, b) = ((2.0 * q2).sin(), (2.0 * q3).sin());
        let g2 = 2.0 * (2.0 * q2).cos() * n2 + a * dn2[0] + b * dn3[0];
        let g3 = a * dn2[1] + 2.0 * (2.0 * q3).cos() * n3 + b * dn3[1];
        let j = planar3r_jacobian(q);
        Matrix3::from_rows(&[
            j.row(0).into_owned(),
            j.row(1).into_owned(),
            RowVector3::new(0.0, g2, g3),
        ])
    }

    #[test]
    fn matches_the_closed_form_extended_jacobian() {
        let q = Vector3::new(0.3, 0.9, 0.4);
        let xdot = Vector2::new(0.1, -0.2);
        let exact = exact_je(&q).try_inverse().unwrap() * Vector3::new(xdot[0], xdot[1], 0.0);
        for (stencil, tol) in [(Stencil::Central, 1e-6), (Stencil::Richardson, 1e-8)] {
            let law = ExtendedJacobianNumeric::new(planar3r_task(), sin_sq)
                .unwrap()
                .with_stencil(stencil);
            let qdot = law.qdot(&q, &xdot).unwrap();
            // Tolerances: the outer-difference errors of the module documentation.
            assert!((qdot - exact).norm() < tol, "{stencil:?}: {}", (qdot - exact).norm());
            let (je, _) = law.extended(&q).unwrap();
            assert!((je - exact_je(&q)).abs().max() < tol * 10.0);
        }
    }

    #[test]
    fn names_the_singularity() {
        // The differences leave ∂G/∂q ≈ 1e-7 off, so J_e is never singular to better than that:
        // a threshold above that floor is what this law can resolve.
        let law = ExtendedJacobianNumeric::new(planar3r_task(), sin_sq)
            .unwrap()
            .with_singular_ratio(1e-5);
        // Wrist at the origin on the branch q2 = q3 = 2π/3: J has full rank, J_e does not.
        let t = 2.0 * std::f64::consts::FRAC_PI_3;
        let err = law.qdot(&Vector3::new(0.2, t, t), &Vector2::new(0.1, 0.0)).unwrap_err();
        assert!(matches!(err, SolveError::Algorithmic { .. }), "{err}");
        // Stretched out: J itself is singular.
        let err = law.qdot(&Vector3::new(0.2, 0.0, 0.0), &Vector2::new(0.1, 0.0)).unwrap_err();
        assert!(matches!(err, SolveError::Kinematic { .. }), "{err}");
        let err = law.qdot(&Vector3::new(0.2, 0.5, 0.5), &Vector2::new(f64::NAN, 0.0));
        assert_eq!(err, Err(SolveError::NonFinite("ẋ")));
    }
}
