//! Small dense linear algebra for the numeric laws, on nalgebra matrices of any dimension.
//!
//! The loops are written out (LU with partial pivoting, determinants of column subsets, the
//! generalised cross product of §4) rather than taken from nalgebra's decompositions, so that
//! they need no dimension arithmetic in their bounds and allocate nothing for static sizes. The
//! SVD, which the pseudoinverse laws take from nalgebra, gets its allocator bounds bundled in
//! [`SvdAlloc`].

use nalgebra::allocator::Allocator;
use nalgebra::{
    DMatrix, DefaultAllocator, Dim, DimDiff, DimMin, DimMinimum, DimSub, OMatrix, OVector, U1,
};

/// The allocator bounds of nalgebra's SVD of an m×n matrix, in one name (see
/// [`super::SolverAlloc`]); `DefaultAllocator` implements it for every static or `Dyn` pair.
pub trait SvdAlloc<N: Dim, M: DimMin<N>>:
    Allocator<DimMinimum<M, N>>
    + Allocator<DimMinimum<M, N>, N>
    + Allocator<M, DimMinimum<M, N>>
    + Allocator<DimDiff<DimMinimum<M, N>, U1>>
where
    DimMinimum<M, N>: DimSub<U1>,
{
}

impl<N: Dim, M: DimMin<N>, A> SvdAlloc<N, M> for A
where
    DimMinimum<M, N>: DimSub<U1>,
    A: Allocator<DimMinimum<M, N>>
        + Allocator<DimMinimum<M, N>, N>
        + Allocator<M, DimMinimum<M, N>>
        + Allocator<DimDiff<DimMinimum<M, N>, U1>>,
{
}

/// Solves `a x = b` in place by Gaussian elimination with partial pivoting: `a` is destroyed
/// and `b` becomes x. Returns det a; when it is exactly zero, `b` is left unspecified.
pub(crate) fn lu_solve_in_place<N: Dim>(a: &mut OMatrix<f64, N, N>, b: &mut OVector<f64, N>) -> f64
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    let n = a.nrows();
    let mut det = 1.0;
    for k in 0..n {
        let pivot =
            (k..n).max_by(|&i, &j| a[(i, k)].abs().total_cmp(&a[(j, k)].abs())).unwrap_or(k);
        if pivot != k {
            a.swap_rows(k, pivot);
            b.swap_rows(k, pivot);
            det = -det;
        }
        let p = a[(k, k)];
        det *= p;
        if p == 0.0 {
            return 0.0;
        }
        for i in k + 1..n {
            let l = a[(i, k)] / p;
            if l != 0.0 {
                for c in k + 1..n {
                    a[(i, c)] -= l * a[(k, c)];
                }
                b[i] -= l * b[k];
            }
        }
    }
    for k in (0..n).rev() {
        let mut s = b[k];
        for c in k + 1..n {
            s -= a[(k, c)] * b[c];
        }
        b[k] = s / a[(k, k)];
    }
    det
}

/// det a by elimination with partial pivoting; `a` is destroyed.
pub(crate) fn det_in_place<N: Dim>(a: &mut OMatrix<f64, N, N>) -> f64
where
    DefaultAllocator: Allocator<N, N>,
{
    let n = a.nrows();
    let mut det = 1.0;
    for k in 0..n {
        let pivot =
            (k..n).max_by(|&i, &j| a[(i, k)].abs().total_cmp(&a[(j, k)].abs())).unwrap_or(k);
        if pivot != k {
            a.swap_rows(k, pivot);
            det = -det;
        }
        let p = a[(k, k)];
        det *= p;
        if p == 0.0 {
            return 0.0;
        }
        for i in k + 1..n {
            let l = a[(i, k)] / p;
            for c in k + 1..n {
                a[(i, c)] -= l * a[(k, c)];
            }
        }
    }
    det
}

/// The Hadamard ratio |det a| / Π‖row i‖ of a square matrix with determinant `det`: 1 for
/// orthogonal rows, 0 for dependent ones, and independent of the scale of each row (so of the
/// units of J's rows and of ∂G/∂q). A zero row gives 0.
pub fn hadamard_ratio<R: Dim, C: Dim>(det: f64, a: &OMatrix<f64, R, C>) -> f64
where
    DefaultAllocator: Allocator<R, C>,
{
    let mut ratio = det.abs();
    for row in a.row_iter() {
        let norm = row.norm();
        if norm == 0.0 {
            return 0.0;
        }
        ratio /= norm;
    }
    ratio
}

/// Whether a square matrix with determinant `det` counts as singular at `ratio`: when its μ_E
/// ([`super::singularity::extended_measure`], 1/‖Â⁻¹‖_F with unit rows) is below `ratio`. The
/// [`hadamard_ratio`] decides the common regular case without an SVD: |det Â| = Πσᵢ ≤
/// σ_n·n^((n−1)/2) and σ_n ≤ √n·μ_E, so a Hadamard ratio above ratio·n^(n/2) implies μ_E > ratio.
/// Below that the rows may only be far from orthogonal, as the constraint rows of long arms
/// are (a planar 12R's J_e of condition 1.4e3 has a Hadamard ratio near 1e-26), and μ_E
/// decides. A non-finite determinant or a zero row is singular.
pub fn is_singular<N: Dim>(det: f64, a: &OMatrix<f64, N, N>, ratio: f64) -> bool
where
    DefaultAllocator: Allocator<N, N>,
{
    if !det.is_finite() {
        return true;
    }
    let n = a.nrows() as f64;
    if hadamard_ratio(det, a) > ratio * n.powf(0.5 * n) {
        return false;
    }
    super::singularity::extended_measure(a) < ratio
}

/// A basis of the null space of an m×n matrix `j` (m < n), in the first r = n − m columns of
/// an n×n matrix: column k is the generalised cross product of the `basis` columns of J
/// (`None`: the first m) and the k-th of the others, scattered into those rows, entry at
/// position p (0-based, in increasing column order) being (−1)^p·det(J on those columns
/// without the p-th). For r = 1 this is n_J of §4, component i being (−1)^(i+1)·det(J without
/// column i) as in [`crate::derivation`]; for r > 1 it is the partitioned-adjugate basis of
/// [`crate::derivation::Derivation::basis_columns`], which loses rank where the minor of the
/// basis columns vanishes.
pub(crate) fn null_basis<N: Dim, M: Dim>(
    j: &OMatrix<f64, M, N>,
    basis: Option<&[usize]>,
) -> OMatrix<f64, N, N>
where
    DefaultAllocator: Allocator<M, N> + Allocator<N, N> + Allocator<M, M>,
{
    let (m_dim, n_dim) = j.shape_generic();
    let (m, n) = (m_dim.value(), n_dim.value());
    let mut z = OMatrix::<f64, N, N>::zeros_generic(n_dim, n_dim);
    let mut sub = OMatrix::<f64, M, M>::zeros_generic(m_dim, m_dim);
    let first: Vec<usize> = (0..m).collect();
    // Validated by the caller (`ExtendedJacobianNumeric::with_basis_columns`).
    let basis = basis.unwrap_or(&first);
    debug_assert!(basis.len() == m && basis.iter().all(|&c| c < n), "basis {basis:?}");
    let others: Vec<usize> = (0..n).filter(|c| !basis.contains(c)).collect();
    for (k, &other) in others.iter().enumerate().take(n.saturating_sub(m)) {
        // The basis columns and this other one, in increasing order.
        let mut cols = basis.to_vec();
        cols.push(other);
        cols.sort_unstable();
        let col = |p: usize| cols[p];
        for omit in 0..=m {
            for (c, p) in (0..=m).filter(|&p| p != omit).enumerate() {
                sub.set_column(c, &j.column(col(p)));
            }
            let sign = if omit % 2 == 0 { 1.0 } else { -1.0 };
            z[(col(omit), k)] = sign * det_in_place(&mut sub);
        }
    }
    z
}

/// The smallest singular value of a matrix (0 for an empty one).
pub fn sigma_min(a: &DMatrix<f64>) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    a.singular_values().min()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix3, SMatrix, Vector3};

    #[test]
    fn lu_solves_and_gives_the_determinant() {
        let a = Matrix3::new(0.0, 2.0, 1.0, 1.0, -1.0, 3.0, 2.0, 0.5, -2.0);
        let b = Vector3::new(1.0, -2.0, 0.5);
        let (mut a2, mut x) = (a, b);
        let det = lu_solve_in_place(&mut a2, &mut x);
        assert!((det - a.determinant()).abs() < 1e-12);
        assert!((a * x - b).norm() < 1e-12);
        let mut a3 = a;
        assert!((det_in_place(&mut a3) - det).abs() < 1e-12);
        let mut singular = Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0);
        assert!(det_in_place(&mut singular).abs() < 1e-12);
    }

    #[test]
    fn null_basis_spans_the_kernel() {
        // r = 1: the cross product of the two rows, with §4's signs.
        let j = SMatrix::<f64, 2, 3>::new(1.0, 0.5, -0.3, 0.2, 1.1, 0.7);
        let z = null_basis(&j, None);
        let cross = Vector3::new(1.0, 0.5, -0.3).cross(&Vector3::new(0.2, 1.1, 0.7));
        assert!((z.column(0) - cross).norm() < 1e-14);
        assert!(z.columns(1, 2).iter().all(|&v| v == 0.0));
        // r = 2: both columns are in the kernel and independent.
        let j = SMatrix::<f64, 2, 4>::new(1.0, 0.5, -0.3, 2.0, 0.2, 1.1, 0.7, -1.0);
        let z = null_basis(&j, None);
        let basis = z.columns(0, 2).into_owned();
        assert!((j * &basis).norm() < 1e-14);
        assert!((basis.transpose() * &basis).determinant() > 1e-3);
        // On other columns: J's first two columns parallel, so columns 1 and 3 carry the basis.
        let j = SMatrix::<f64, 2, 4>::new(1.0, 2.0, -0.3, 2.0, 0.5, 1.0, 0.7, -1.0);
        let first = null_basis(&j, None).columns(0, 2).into_owned();
        assert!((first.transpose() * &first).determinant().abs() < 1e-12, "rank one on 1, 2");
        let z = null_basis(&j, Some(&[0, 2])).columns(0, 2).into_owned();
        assert!((j * &z).norm() < 1e-14);
        assert!((z.transpose() * &z).determinant() > 1e-3);
    }

    #[test]
    fn well_conditioned_rows_far_from_orthogonal_are_not_singular() {
        // Row k = (1, …, 1, 0, …) with k ones: lower triangular with unit diagonal, so det = 1
        // by hand; the Hadamard ratio is 1/√(30!) ≈ 2e-16, but the inverse is the bidiagonal
        // (1, −1), so the matrix is well conditioned (nalgebra's σ, independently).
        let n = 30;
        let a = DMatrix::from_fn(n, n, |i, j| if j <= i { 1.0 } else { 0.0 });
        assert!(hadamard_ratio(1.0, &a) < 1e-15);
        let s = a.singular_values();
        assert!(s.min() / s.max() > 1e-3, "σ = {s}");
        assert!(!is_singular(1.0, &a, 1e-10));
        // Truly singular and nearly singular matrices still are.
        let mut equal = a.clone();
        let row = equal.row(3).into_owned();
        equal.set_row(4, &row);
        assert!(is_singular(0.0, &equal, 1e-10));
        let near = Matrix2::new(1.0, 0.0, 1.0, 1e-12);
        assert!(is_singular(near.determinant(), &near, 1e-10));
        assert!(is_singular(f64::NAN, &a, 1e-10));
    }

    #[test]
    fn hadamard_ratio_is_scale_free() {
        let a = Matrix3::new(1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 3.0);
        assert!((hadamard_ratio(a.determinant(), &a) - 1.0).abs() < 1e-15);
        let b = Matrix3::new(1.0, 1.0, 0.0, 1.0, 1.0 + 1e-8, 0.0, 0.0, 0.0, 1e6);
        assert!(hadamard_ratio(b.determinant(), &b) < 1e-8);
    }
}
