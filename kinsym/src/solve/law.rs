//! What the interpreted laws share, written once: their dimensions and the checks of their
//! inputs against them (`Shape`), the `name`/`dof`/`task_dim` accessors of a law on a task
//! function (`task_law_accessors!`), the check that keeps a non-finite q̇ from escaping, and,
//! for the laws with constraint rows, the LU solve of J_e q̇ = [ẋ; rows] with the
//! classification of a singular J_e.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1};

use super::linalg::{det_in_place, hadamard_ratio, is_singular, lu_solve_in_place};
use super::singularity::singularity_distance;
use super::{check_finite, check_len, Regularity, SolveError, SolverAlloc, TaskFunction};

/// A law's dimensions: n joints and m task coordinates, so r = n − m constraint rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Shape {
    /// The number of joints n.
    pub(crate) n: usize,
    /// The task dimension m.
    pub(crate) m: usize,
}

impl Shape {
    /// The dimensions of a task function.
    pub(crate) fn of<T: TaskFunction>(task: &T) -> Shape
    where
        DefaultAllocator: SolverAlloc<T::Dof, T::Task>,
    {
        let (n, m) = task.dims();
        Shape { n: n.value(), m: m.value() }
    }

    /// The number r = n − m of constraint rows (0 without redundancy).
    pub(crate) fn r(self) -> usize {
        self.n.saturating_sub(self.m)
    }

    /// Checks the lengths of q and ẋ, then their entries.
    pub(crate) fn check_inputs<N: Dim, M: Dim>(
        self,
        q: &OVector<f64, N>,
        xdot: &OVector<f64, M>,
    ) -> Result<(), SolveError>
    where
        DefaultAllocator: SolverAlloc<N, M>,
    {
        check_len("q", q.len(), self.n)?;
        check_len("ẋ", xdot.len(), self.m)?;
        check_finite(q, "q")?;
        check_finite(xdot, "ẋ")
    }

    /// Checks the length of q, then its entries.
    pub(crate) fn check_q(self, q: &[f64]) -> Result<(), SolveError> {
        check_len("q", q.len(), self.n)?;
        check_finite(q, "q")
    }

    /// Checks the length of ẋ, then its entries (the symbolic laws check ẋ before q).
    #[cfg(feature = "symbolic")]
    pub(crate) fn check_xdot(self, xdot: &[f64]) -> Result<(), SolveError> {
        check_len("ẋ", xdot.len(), self.m)?;
        check_finite(xdot, "ẋ")
    }

    /// Checks the length of the right-hand side of the constraint rows (r values).
    pub(crate) fn check_rows(self, rows: &[f64]) -> Result<(), SolveError> {
        check_len("the constraint right-hand side", rows.len(), self.r())
    }
}

/// `name`, `dof` and `task_dim` of a `VelocitySolver` impl for a law on a task function held
/// in `self.task`: the name given, the dimensions the task's.
macro_rules! task_law_accessors {
    ($name:literal) => {
        fn name(&self) -> &str {
            $name
        }

        fn dof(&self) -> usize {
            $crate::solve::law::Shape::of(&self.task).n
        }

        fn task_dim(&self) -> usize {
            $crate::solve::law::Shape::of(&self.task).m
        }
    };
}
pub(crate) use task_law_accessors;

/// Calls `f` with r zeros, the constraint right-hand side of plain q̇ (without drift
/// correction); on the stack for up to 8 rows.
pub(crate) fn with_zero_rows<R>(r: usize, f: impl FnOnce(&[f64]) -> R) -> R {
    const ZEROS: [f64; 8] = [0.0; 8];
    match ZEROS.get(..r) {
        Some(zeros) => f(zeros),
        None => f(&vec![0.0; r]),
    }
}

/// The law's result, or [`SolveError::NonFiniteResult`] when an entry overflowed (huge inputs
/// or gains can overflow even where J is regular): a law never returns a non-finite q̇.
pub(crate) fn finite_qdot<N: Dim>(qdot: OVector<f64, N>) -> Result<OVector<f64, N>, SolveError>
where
    DefaultAllocator: Allocator<N>,
{
    if qdot.iter().all(|v| v.is_finite()) {
        Ok(qdot)
    } else {
        Err(SolveError::NonFiniteResult("q̇"))
    }
}

/// The error for a J_e found singular at `ratio` (μ_E below it): kinematic when J, its first
/// `m` rows, is itself nearly rank deficient (μ_K < √ratio: Prop. 4.2's "J has full rank"
/// fails), algorithmic otherwise; each with its measure and threshold.
pub(crate) fn classify<N: Dim>(
    je: &OMatrix<f64, N, N>,
    m: usize,
    det: f64,
    ratio: f64,
) -> SolveError
where
    DefaultAllocator: Allocator<N, N>,
{
    let distance = singularity_distance(je, m);
    let threshold = ratio.sqrt();
    if distance.kinematic < threshold {
        SolveError::Kinematic { measure: distance.kinematic, threshold }
    } else {
        SolveError::Algorithmic { det, measure: distance.extended, threshold: ratio }
    }
}

/// Solves J_e q̇ = [ẋ; rows] by LU with partial pivoting, J_e being n×n with J (m = |ẋ| rows)
/// on top and the r = n − m constraint rows below (the caller has checked the lengths); a
/// J_e that `is_singular` at `ratio` is [`classify`]'d instead.
pub(crate) fn solve_extended<N: Dim, M: Dim>(
    mut je: OMatrix<f64, N, N>,
    xdot: &OVector<f64, M>,
    rows: &[f64],
    ratio: f64,
) -> Result<OVector<f64, N>, SolveError>
where
    DefaultAllocator: SolverAlloc<N, M>,
{
    let m = xdot.len();
    let mut rhs = OVector::<f64, N>::zeros_generic(je.shape_generic().0, U1);
    for (slot, &value) in rhs.iter_mut().zip(xdot.iter().chain(rows)) {
        *slot = value;
    }
    let original = je.clone();
    let det = lu_solve_in_place(&mut je, &mut rhs);
    if is_singular(det, &original, ratio) {
        return Err(classify(&original, m, det, ratio));
    }
    finite_qdot(rhs)
}

/// det J_e (by elimination) and its Hadamard ratio.
pub(crate) fn regularity_of<N: Dim>(je: &OMatrix<f64, N, N>) -> Regularity
where
    DefaultAllocator: Allocator<N, N>,
{
    let det = det_in_place(&mut je.clone());
    Regularity { det, ratio: hadamard_ratio(det, je) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector2, Vector3};

    #[test]
    fn shapes_check_lengths_before_entries() {
        let shape = Shape { n: 3, m: 2 };
        assert_eq!(shape.r(), 1);
        assert_eq!(Shape { n: 2, m: 3 }.r(), 0);
        let q = Vector3::new(0.1, f64::NAN, 0.3);
        let short = nalgebra::DVector::from_vec(vec![0.1]);
        // A wrong length is reported before a non-finite entry, of q or of ẋ.
        assert!(matches!(
            shape.check_inputs(&q, &short),
            Err(SolveError::Dimension(m)) if m == "ẋ has 1 entries, expected 2"
        ));
        assert_eq!(shape.check_inputs(&q, &Vector2::zeros()), Err(SolveError::NonFinite("q")));
        assert_eq!(shape.check_q(&[0.0, 1.0, f64::INFINITY]), Err(SolveError::NonFinite("q")));
        assert!(matches!(shape.check_q(&[0.0]), Err(SolveError::Dimension(_))));
        #[cfg(feature = "symbolic")]
        assert_eq!(shape.check_xdot(&[f64::NAN, 0.0]), Err(SolveError::NonFinite("ẋ")));
        assert!(shape.check_rows(&[0.0]).is_ok() && shape.check_rows(&[]).is_err());
    }

    #[test]
    fn zero_rows_of_any_count() {
        for r in [0, 1, 8, 9, 20] {
            assert_eq!(
                with_zero_rows(r, |rows| (rows.len(), rows.iter().all(|&v| v == 0.0))),
                (r, true)
            );
        }
    }

    #[test]
    fn the_extended_solve_solves_and_classifies() {
        // By hand: [[1, 0, 0], [0, 2, 0], [1, 1, 1]] q̇ = [1, 2, 3] gives q̇ = (1, 1, 1).
        let je = Matrix3::new(1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 1.0, 1.0, 1.0);
        let qdot = solve_extended(je, &Vector2::new(1.0, 2.0), &[3.0], 1e-10).unwrap();
        assert!((qdot - Vector3::new(1.0, 1.0, 1.0)).norm() < 1e-15);
        assert_eq!(regularity_of(&je).det, 2.0);
        // The constraint row in J's row space: algorithmic; J of rank one: kinematic.
        let dependent = Matrix3::new(1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 1.0, 1.0, 0.0);
        let err = solve_extended(dependent, &Vector2::new(1.0, 2.0), &[0.0], 1e-10);
        assert!(matches!(err, Err(SolveError::Algorithmic { .. })), "{err:?}");
        let rank_one = Matrix3::new(1.0, 2.0, 0.0, 2.0, 4.0, 0.0, 0.0, 0.0, 1.0);
        let err = solve_extended(rank_one, &Vector2::new(1.0, 2.0), &[0.0], 1e-10);
        assert!(matches!(err, Err(SolveError::Kinematic { .. })), "{err:?}");
        // A regular J_e whose solution overflows (1e300 / 1e-150; a smaller pivot would make
        // the row's squared norm underflow and the matrix singular).
        let huge = Matrix3::new(1e-150, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        let err = solve_extended(huge, &Vector2::new(1e300, 0.0), &[0.0], 1e-10);
        assert_eq!(err, Err(SolveError::NonFiniteResult("q̇")));
    }
}
