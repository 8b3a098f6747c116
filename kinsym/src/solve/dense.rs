//! The laws on dense dynamic matrices whose entries were computed elsewhere (by the
//! [`crate::evaluator::Evaluator`] for `kinsym eval`): (4.3), the pseudoinverse and
//! (5.2)–(5.3) generalised to r ≥ 1. Every law returns an error instead of a non-finite
//! velocity.

use nalgebra::{DMatrix, DVector};

use super::law::{classify, finite_qdot};
use super::linalg::is_singular;
use super::singularity::{algorithmic, kinematic_measure};
use super::{check_finite, SolveError};

/// Relative size below which a pivot counts as zero: a few hundred ulps of the matrix scale.
const SINGULAR_RELATIVE: f64 = 1e-13;

/// (4.3): q̇ = J_e⁻¹ [ẋ; 0] for a square J_e whose first m rows are J.
pub fn extended_jacobian_qdot(je: &DMatrix<f64>, xdot: &[f64]) -> Result<DVector<f64>, SolveError> {
    let n = je.nrows();
    if n == 0 || je.ncols() != n || xdot.len() > n {
        return Err(SolveError::Dimension(format!(
            "J_e is {}×{}, ẋ has {} entries",
            je.nrows(),
            je.ncols(),
            xdot.len()
        )));
    }
    check_finite(je, "J_e")?;
    check_finite(xdot, "ẋ")?;
    let mut rhs = DVector::zeros(n);
    rhs.rows_mut(0, xdot.len()).copy_from_slice(xdot);
    let lu = je.clone().full_piv_lu();
    let det = lu.determinant();
    // Kinematic when J (the first m rows) has lost rank, algorithmic otherwise (Prop. 4.2):
    // the classification every other law uses.
    let singular = || classify(je, xdot.len(), det, SINGULAR_RELATIVE);
    // Relative to Hadamard's bound Π‖row‖, not to ‖J_e‖ⁿ: the rows of J and of ∂G/∂q have
    // their own units and scales, and a well-conditioned J_e with rows of very different
    // sizes is not singular.
    if is_singular(det, je, SINGULAR_RELATIVE) {
        return Err(singular());
    }
    finite_qdot(lu.solve(&rhs).ok_or_else(singular)?)
}

/// J scaled by a power of two (exact) to entries of order 1, so that a perfectly conditioned J
/// of entries 1e150 or 1e-160 neither overflows nor underflows, with the scale; fails with the
/// kinematic test μ_K < 3·10⁻⁷ (`singularity::kinematic_measure`), which the scaling leaves
/// unchanged.
fn scaled_full_rank(j: &DMatrix<f64>) -> Result<(DMatrix<f64>, f64), SolveError> {
    let (m, n) = j.shape();
    if m == 0 || m >= n {
        return Err(SolveError::Dimension(format!(
            "J is {m}×{n}; the pseudoinverse law needs 0 < m < n"
        )));
    }
    check_finite(j, "J")?;
    let amax = j.amax();
    if amax == 0.0 {
        return Err(SolveError::Kinematic { measure: 0.0, threshold: SINGULAR_RELATIVE.sqrt() });
    }
    // 2^k with 2^k ≤ amax < 2^(k+1): multiplying by its inverse is exact.
    let scale = 2f64.powi(amax.log2().floor() as i32);
    let scaled = j / scale;
    // μ_K does not change with the scale.
    let measure = kinematic_measure(&scaled);
    if measure < SINGULAR_RELATIVE.sqrt() {
        return Err(SolveError::Kinematic { measure, threshold: SINGULAR_RELATIVE.sqrt() });
    }
    Ok((scaled, scale))
}

/// A⁺ = V Σ⁻¹ Uᵀ for a full-rank A with fewer rows than columns, from its SVD; forming AAᵀ
/// instead would square A's condition number.
fn svd_pseudo_inverse(a: DMatrix<f64>) -> Result<DMatrix<f64>, SolveError> {
    let svd = a.svd(true, true);
    let (Some(u), Some(v_t)) = (&svd.u, &svd.v_t) else {
        return Err(SolveError::Dimension("the SVD of J lacks its vectors".into()));
    };
    let mut sigma_inv_ut = u.transpose();
    for (mut row, &sigma) in sigma_inv_ut.row_iter_mut().zip(svd.singular_values.iter()) {
        row /= sigma;
    }
    Ok(v_t.transpose() * sigma_inv_ut)
}

/// The Moore–Penrose inverse J⁺ = Jᵀ(JJᵀ)⁻¹ of a full-rank m×n J (0 < m < n), computed as
/// V Σ⁻¹ Uᵀ from the SVD of J scaled to entries of order 1 (see `scaled_full_rank`).
pub fn pseudo_inverse(j: &DMatrix<f64>) -> Result<DMatrix<f64>, SolveError> {
    let (scaled, scale) = scaled_full_rank(j)?;
    let pinv = svd_pseudo_inverse(scaled)? / scale;
    if pinv.iter().all(|x| x.is_finite()) {
        Ok(pinv)
    } else {
        Err(SolveError::NonFiniteResult("J⁺"))
    }
}

/// A particular solution y of J y = ẋ (J m×n of full rank, m < n) that keeps its digits
/// whatever the scales of J's columns: y = D (JD)⁺ ẋ, with D the powers of two (exact) that
/// bring every nonzero column of J to a norm in [1, 2). It is J⁺ẋ when the columns have equal
/// norms; (5.2)–(5.3) give the same q̇ for any particular solution, but J⁺ẋ itself is accurate
/// only to κ(J)·ε relative to its largest entry, so on a planar arm with links 1e6, 1, 1e-6 the
/// small joint velocities of the long link lost five digits.
fn particular_solution(j: &DMatrix<f64>, xdot: &DVector<f64>) -> Result<DVector<f64>, SolveError> {
    let column_scale: Vec<f64> = j
        .column_iter()
        .map(|c| {
            let norm = c.norm();
            if norm > 0.0 && norm.is_finite() {
                2f64.powi(-(norm.log2().floor() as i32).clamp(-1000, 1000))
            } else {
                1.0
            }
        })
        .collect();
    let mut jd = j.clone();
    for (mut column, &d) in jd.column_iter_mut().zip(&column_scale) {
        column *= d;
    }
    let mut y = svd_pseudo_inverse(jd)? * xdot;
    for (yi, &d) in y.iter_mut().zip(&column_scale) {
        *yi *= d;
    }
    Ok(y)
}

/// q̇ with J q̇ = ẋ and ∂G q̇ = `rows` by (5.2)–(5.3) on the null-space basis `basis` (n×r):
/// q̇ = y + B (∂G B)⁻¹ (rows − ∂G y) with y the [`particular_solution`], then one step of
/// iterative refinement. The split into a particular solution and a null-space part loses
/// digits when the basis is badly scaled (on links 1e6, 1, 1e-6 the entries of n_J span 12
/// orders, and q̇ came out 1.8e-10 off), and solving the same way for the residual of
/// [J; ∂G] q̇ = [ẋ; rows] recovers them (to 1e-16 there). `singular` is the error for a
/// singular ∂G·B.
pub(crate) fn generalized_inverse_solve(
    j: &DMatrix<f64>,
    basis: &DMatrix<f64>,
    dg: &DMatrix<f64>,
    xdot: &DVector<f64>,
    rows: &DVector<f64>,
    singular: impl Fn() -> SolveError,
) -> Result<DVector<f64>, SolveError> {
    let lu = (dg * basis).lu(); // r×r; ∂G·n_J for r = 1, the denominator of (5.3)
    let solve = |a: &DVector<f64>, b: &DVector<f64>| -> Result<DVector<f64>, SolveError> {
        let y = particular_solution(j, a)?;
        let v = lu.solve(&(b - dg * &y)).ok_or_else(&singular)?;
        Ok(y + basis * v)
    };
    let first = solve(xdot, rows)?;
    let correction = solve(&(xdot - j * &first), &(rows - dg * &first))?;
    Ok(first + correction)
}

/// (5.2)–(5.3) generalised to r ≥ 1: q̇ = y − Z (∂G Z)⁻¹ ∂G y, where Z (n×r) spans the null
/// space of J, ∂G is r×n and y is J⁺ẋ, or rather the column-equilibrated particular solution of
/// `particular_solution`, which gives the same q̇ without losing digits on badly scaled arms.
/// For r = 1 this is y − v·n_J with v = (∂G·y)/(∂G·n_J).
pub fn generalized_inverse_qdot(
    j: &DMatrix<f64>,
    z: &DMatrix<f64>,
    dg: &DMatrix<f64>,
    xdot: &[f64],
) -> Result<DVector<f64>, SolveError> {
    if xdot.len() != j.nrows()
        || z.nrows() != j.ncols()
        || dg.ncols() != j.ncols()
        || dg.nrows() != z.ncols()
    {
        return Err(SolveError::Dimension(format!(
            "J {}×{}, Z {}×{}, ∂G {}×{}, ẋ {}",
            j.nrows(),
            j.ncols(),
            z.nrows(),
            z.ncols(),
            dg.nrows(),
            dg.ncols(),
            xdot.len()
        )));
    }
    check_finite(z, "Z")?;
    check_finite(dg, "∂G/∂q")?;
    check_finite(xdot, "ẋ")?;
    scaled_full_rank(j)?;
    let dgz = dg * z; // r×r; for r = 1 this is ∂G·n_J, the denominator of (5.3)
    let det = dgz.determinant();
    // |det(∂G·Z)| ≤ Π‖∂Gₖ‖·Π‖zₖ‖ (Cauchy–Binet and Hadamard): the scale of each factor's rows
    // and columns, whatever their units.
    let bound: f64 = dg.row_iter().map(|r| r.norm()).product::<f64>()
        * z.column_iter().map(|c| c.norm()).product::<f64>();
    // The error names det J_e = det [J; ∂G] (Prop. 4.2), not det(∂G·Z), which has other
    // units and scale.
    let singular = || {
        if j.nrows() + dg.nrows() != j.ncols() {
            // Z is not a full basis: no square J_e to speak of; the measure is the ratio the
            // test below read.
            return SolveError::Algorithmic {
                det,
                measure: det.abs() / bound,
                threshold: SINGULAR_RELATIVE,
            };
        }
        let je = DMatrix::from_fn(j.ncols(), j.ncols(), |i, c| {
            if i < j.nrows() {
                j[(i, c)]
            } else {
                dg[(i - j.nrows(), c)]
            }
        });
        algorithmic(&je, je.determinant(), SINGULAR_RELATIVE)
    };
    if det.abs() <= SINGULAR_RELATIVE * bound {
        return Err(singular());
    }
    let x = DVector::from_column_slice(xdot);
    finite_qdot(generalized_inverse_solve(j, z, dg, &x, &DVector::zeros(dg.nrows()), singular)?)
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector};

    use super::SolveError;

    /// A singular J_e is kinematic when J itself has lost rank and algorithmic when only the
    /// constraint row has fallen into J's row space; the generalised-inverse law reports
    /// det J_e itself (by hand: det [[1,0,0],[0,1,0],[1,1,ε]] = ε), not det(∂G·Z).
    #[test]
    fn singularities_are_told_apart_and_name_det_je() {
        let rank_one =
            DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 1.0, 0.0, 0.0]);
        let e = super::extended_jacobian_qdot(&rank_one, &[1.0, 0.0]).unwrap_err();
        assert!(matches!(e, SolveError::Kinematic { .. }), "{e}");
        let dependent =
            DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]);
        let e = super::extended_jacobian_qdot(&dependent, &[1.0, 0.0]).unwrap_err();
        assert!(matches!(e, SolveError::Algorithmic { det, .. } if det == 0.0), "{e}");
        let j = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        let z = DMatrix::from_column_slice(3, 1, &[0.0, 0.0, 1e-3]);
        let dg = DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 1e-14]);
        let e = super::generalized_inverse_qdot(&j, &z, &dg, &[1.0, 0.0]).unwrap_err();
        assert!(
            matches!(e, SolveError::Algorithmic { det, .. } if (det - 1e-14).abs() < 1e-28),
            "{e}"
        );
        // A regular J_e solves: J_e q̇ = [ẋ; 0].
        let regular = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        let q = super::extended_jacobian_qdot(&regular, &[1.0, 2.0]).unwrap();
        assert_eq!(q, DVector::from_column_slice(&[1.0, 2.0, 0.0]));
    }

    #[test]
    fn pseudo_inverse_is_scale_free_and_checks_its_shape() {
        use nalgebra::DMatrix;
        // J = s·[[1,0,1],[0,1,1]] has J⁺ = (1/s)·[[2,−1],[−1,2],[1,1]]/3 (by hand: JJᵀ =
        // s²[[2,1],[1,2]], its inverse [[2,−1],[−1,2]]/(3s²), times Jᵀ).
        for s in [1.0, 1e150, 1e-160] {
            let j = DMatrix::from_row_slice(2, 3, &[s, 0.0, s, 0.0, s, s]);
            let p = super::pseudo_inverse(&j).unwrap();
            let expected = [2.0, -1.0, -1.0, 2.0, 1.0, 1.0].map(|x| x / 3.0 / s);
            for (k, (&a, &b)) in p.transpose().iter().zip(&expected).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-14 * b.abs().max(1.0 / s),
                    "s = {s}, entry {k}: {a} vs {b}"
                );
            }
        }
        for j in [DMatrix::zeros(0, 3), DMatrix::from_element(3, 2, 1.0), DMatrix::zeros(2, 2)] {
            assert!(
                matches!(super::pseudo_inverse(&j), Err(super::SolveError::Dimension(_))),
                "{j}"
            );
        }
        let e = super::extended_jacobian_qdot(&DMatrix::zeros(0, 0), &[]);
        assert!(matches!(e, Err(super::SolveError::Dimension(_))), "{e:?}");
    }

    use super::*;

    #[test]
    fn both_laws_agree_and_satisfy_the_rows() {
        // A 2×3 J, its cross-product null vector and some ∂G.
        let j = DMatrix::from_row_slice(2, 3, &[1.0, 0.5, -0.3, 0.2, 1.1, 0.7]);
        let r0 = j.row(0).transpose();
        let r1 = j.row(1).transpose();
        let n = nalgebra::Vector3::new(r0[0], r0[1], r0[2])
            .cross(&nalgebra::Vector3::new(r1[0], r1[1], r1[2]));
        let z = DMatrix::from_column_slice(3, 1, n.as_slice());
        let dg = DMatrix::from_row_slice(1, 3, &[0.3, -0.8, 0.25]);
        let mut je = DMatrix::zeros(3, 3);
        je.rows_mut(0, 2).copy_from(&j);
        je.rows_mut(2, 1).copy_from(&dg);
        let xdot = [0.4, -0.2];
        let a = extended_jacobian_qdot(&je, &xdot).unwrap();
        let b = generalized_inverse_qdot(&j, &z, &dg, &xdot).unwrap();
        assert!((&a - &b).norm() < 1e-12);
        let jx = &j * &a;
        assert!((jx[0] - 0.4).abs() < 1e-12 && (jx[1] + 0.2).abs() < 1e-12);
        assert!((dg * &a)[0].abs() < 1e-12);
    }

    #[test]
    fn rows_of_different_scales_are_not_a_singularity() {
        // Found by the cross-layer property test: a 6-joint arm whose ∂G/∂q rows are ~1e6
        // times J's has ‖J_e‖ⁿ far above Π‖row‖, and a test relative to ‖J_e‖ⁿ called this
        // well-conditioned matrix singular. Scaling a row must not change the verdict.
        let base = DMatrix::from_row_slice(3, 3, &[1.0, 0.5, -0.3, 0.2, 1.1, 0.7, 0.3, -0.8, 0.25]);
        let xdot = [0.4, -0.2];
        let expected = extended_jacobian_qdot(&base, &xdot).unwrap();
        for scale in [1e-6, 1e6, 1e12] {
            let mut je = base.clone();
            je.row_mut(2).scale_mut(scale);
            let qdot = extended_jacobian_qdot(&je, &xdot).unwrap();
            assert!((&qdot - &expected).norm() < 1e-12, "{scale:e}");
        }
        let j = base.rows(0, 2).into_owned();
        let r0 = j.row(0).transpose();
        let r1 = j.row(1).transpose();
        let n = nalgebra::Vector3::new(r0[0], r0[1], r0[2])
            .cross(&nalgebra::Vector3::new(r1[0], r1[1], r1[2]));
        let z = DMatrix::from_column_slice(3, 1, n.as_slice());
        for scale in [1e-6, 1e6] {
            let dg = base.rows(2, 1) * scale;
            let qdot = generalized_inverse_qdot(&j, &(&z * 1e-3), &dg, &xdot).unwrap();
            assert!((&qdot - &expected).norm() < 1e-12, "{scale:e}");
        }
    }

    #[test]
    fn singular_and_non_finite_inputs_are_errors() {
        let je = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert!(matches!(extended_jacobian_qdot(&je, &[1.0]), Err(SolveError::Algorithmic { .. })));
        let je = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.0]);
        assert_eq!(extended_jacobian_qdot(&je, &[f64::NAN]), Err(SolveError::NonFinite("ẋ")));
        let j = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 2.0, 0.0, 0.0]);
        assert!(matches!(pseudo_inverse(&j), Err(SolveError::Kinematic { .. })));
    }
}
