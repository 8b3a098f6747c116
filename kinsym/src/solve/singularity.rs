//! How far a configuration is from a singularity, as two scale-free numbers: the
//! definitions every back end computes (issue 17). The numeric form here works on matrices
//! already evaluated; generated code computes the same quantities from its kernels.
//!
//! - **Kinematic**, μ_K = √m / (‖J‖_F ‖J⁺‖_F) for the m×n task Jacobian J: 0 exactly when J
//!   loses rank. With σ₁ ≥ … ≥ σ_m its singular values, ‖J‖_F² = Σσᵢ² and ‖J⁺‖_F² = Σσᵢ⁻², so
//!   the Frobenius condition number κ_F = ‖J‖_F‖J⁺‖_F lies between κ₂ = σ₁/σ_m and m·κ₂, and
//!   `rcond/√m ≤ μ_K ≤ √m·rcond` with rcond = σ_m/σ₁: within a factor √m of the reciprocal
//!   condition number either way, whatever the length or the joint count of the arm (no
//!   product over rows, unlike Hadamard's ratio). Its largest value, 1/√m, is reached when all
//!   σᵢ are equal. J is not row-scaled: a tiny row means the tip hardly moves in that
//!   direction, which is a singularity to report.
//! - **Extended**, μ_E = 1/‖Ĵ_e⁻¹‖_F, where Ĵ_e is J_e = [J; ∂G/∂q] with each row divided by
//!   its norm (so that neither the units of the task nor the scale of g matter): 0 exactly
//!   when J_e is singular. As ‖Ĵ_e⁻¹‖_F² = Σσᵢ⁻² over Ĵ_e's singular values,
//!   σ_n/√n ≤ μ_E ≤ σ_n, and since unit rows put σ₁ in [1, √n], `rcond/√n ≤ μ_E ≤ √n·rcond`
//!   for the reciprocal condition number of Ĵ_e (largest value 1/√n, for orthogonal rows).
//!   σ_n of Ĵ_e is the relative distance to the
//!   nearest singular matrix, so μ_E reads as "the rows of J_e would have to move by about
//!   μ_E of their length to become dependent".
//!
//! J_e is singular where J is (its first m rows are J), so a classification reads μ_K first:
//! below its threshold the singularity is kinematic (move the task, not the objective); with
//! J regular and μ_E below its threshold it is algorithmic (∂G/∂q has fallen into J's row
//! space: Prop. 4.2).

use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DefaultAllocator, Dim, Dyn, OMatrix};

use super::SolveError;

/// The default smallest accepted kinematic measure μ_K: 1e-8, about where q̇ ≈ 1e8·ẋ, whose
/// relative rounding error in f64 (1e-16 times the condition number) reaches 1e-8.
pub const DEFAULT_MIN_KINEMATIC: f64 = 1e-8;

/// The default smallest accepted extended measure μ_E (see [`DEFAULT_MIN_KINEMATIC`]).
pub const DEFAULT_MIN_EXTENDED: f64 = 1e-8;

/// The two measures at one configuration (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularityDistance {
    /// μ_K = √m / (‖J‖_F ‖J⁺‖_F), in [0, 1/√m]: 0 at a kinematic singularity.
    pub kinematic: f64,
    /// μ_E = 1/‖Ĵ_e⁻¹‖_F with unit rows, in [0, 1/√n]: 0 where J_e is singular (kinematic or
    /// algorithmic).
    pub extended: f64,
}

/// The three values generated code computes for the measures, without square roots or
/// divisions: μ_K² = `kinematic_num / kinematic_den` (m·det JJᵀ over tr JJᵀ · tr adj JJᵀ) and
/// μ_E² = 1 / `inverse_norm_sq` (‖Ĵ_e⁻¹‖_F²). [`Guard::check`] compares them with thresholds by
/// multiplications; [`Guard::distance`] takes the roots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guard {
    /// m·det JJᵀ (by Cauchy–Binet).
    pub kinematic_num: f64,
    /// tr JJᵀ · tr adj JJᵀ.
    pub kinematic_den: f64,
    /// ‖Ĵ_e⁻¹‖_F² (infinite where J_e is singular).
    pub inverse_norm_sq: f64,
}

impl Guard {
    /// μ_K and μ_E. A NaN (0/0 at an exactly singular J) or a negative value from rounding
    /// gives 0, an infinite ‖Ĵ_e⁻¹‖_F² gives μ_E = 0: never NaN.
    #[must_use]
    pub fn distance(&self) -> SingularityDistance {
        // `f64::max` returns the other operand for NaN.
        SingularityDistance {
            kinematic: (self.kinematic_num / self.kinematic_den).max(0.0).sqrt(),
            extended: (1.0 / self.inverse_norm_sq).max(0.0).sqrt(),
        }
    }

    /// `Ok` when μ_K ≥ `min_kinematic` and μ_E ≥ `min_extended` (tested as
    /// num ≥ t²·den and S·t² ≤ 1: no root, no division); otherwise
    /// [`SolveError::Kinematic`] when μ_K is below its threshold, else
    /// [`SolveError::Algorithmic`] (J regular, J_e not) with `det` = det J_e, each with the
    /// measure and the threshold. NaN fails.
    pub fn check(&self, min_kinematic: f64, min_extended: f64, det: f64) -> Result<(), SolveError> {
        let kinematic = self.kinematic_num >= min_kinematic * min_kinematic * self.kinematic_den;
        let extended = self.inverse_norm_sq * (min_extended * min_extended) <= 1.0;
        if kinematic && extended {
            return Ok(());
        }
        let d = self.distance();
        if !kinematic {
            Err(SolveError::Kinematic { measure: d.kinematic, threshold: min_kinematic })
        } else {
            Err(SolveError::Algorithmic { det, measure: d.extended, threshold: min_extended })
        }
    }
}

/// μ_K from J's singular values (m of them, m ≤ n); 0 when one is 0 or any is not finite.
pub fn kinematic_measure_of(singular_values: &[f64]) -> f64 {
    let sum_sq: f64 = singular_values.iter().map(|v| v * v).sum();
    let sum_inv_sq: f64 = singular_values.iter().map(|v| 1.0 / (v * v)).sum();
    let mu = (singular_values.len() as f64 / (sum_sq * sum_inv_sq)).sqrt();
    if mu.is_finite() {
        mu
    } else {
        0.0
    }
}

/// [`SolveError::Algorithmic`] for a J_e found singular by a test at `threshold`, with its μ_E.
pub(crate) fn algorithmic<N: Dim>(je: &OMatrix<f64, N, N>, det: f64, threshold: f64) -> SolveError
where
    DefaultAllocator: Allocator<N, N>,
{
    SolveError::Algorithmic { det, measure: extended_measure(je), threshold }
}

/// The singular values of `a` (real, as nalgebra returns them), in a dynamic vector.
fn singular_values<R: Dim, C: Dim>(a: &OMatrix<f64, R, C>) -> Vec<f64>
where
    DefaultAllocator: Allocator<R, C>,
{
    let (rows, cols) = a.shape();
    DMatrix::from_fn(rows, cols, |i, j| a[(i, j)]).singular_values().iter().copied().collect()
}

/// μ_K of an m×n Jacobian (m ≤ n): 0 for a rank-deficient or non-finite J.
pub fn kinematic_measure<R: Dim, C: Dim>(j: &OMatrix<f64, R, C>) -> f64
where
    DefaultAllocator: Allocator<R, C>,
{
    if !j.iter().all(|v| v.is_finite()) || j.nrows() == 0 {
        return 0.0;
    }
    kinematic_measure_of(&singular_values(j))
}

/// μ_E of a square J_e: 0 for a singular or non-finite J_e, or one with a zero row.
pub fn extended_measure<N: Dim>(je: &OMatrix<f64, N, N>) -> f64
where
    DefaultAllocator: Allocator<N, N>,
{
    let mut scaled = je.clone();
    for mut row in scaled.row_iter_mut() {
        let norm = row.norm();
        if !(norm > 0.0 && norm.is_finite()) {
            return 0.0;
        }
        row /= norm;
    }
    let sum_inv_sq: f64 = singular_values(&scaled).iter().map(|v| 1.0 / (v * v)).sum();
    let mu = 1.0 / sum_inv_sq.sqrt();
    if mu.is_finite() {
        mu
    } else {
        0.0
    }
}

/// Both measures, from J_e (whose first `m` rows are J).
pub fn singularity_distance<N: Dim>(je: &OMatrix<f64, N, N>, m: usize) -> SingularityDistance
where
    DefaultAllocator: Allocator<N, N>,
{
    let (rows, cols) = je.shape();
    let j = DMatrix::from_fn(m.min(rows), cols, |i, k| je[(i, k)]);
    let square = DMatrix::from_fn(rows, cols, |i, k| je[(i, k)]);
    SingularityDistance {
        kinematic: kinematic_measure::<Dyn, Dyn>(&j),
        extended: extended_measure::<Dyn>(&square),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, Matrix3};

    fn lcg(state: &mut u64) -> f64 {
        *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The planar nR's position Jacobian (unit links) at q, by hand.
    fn planar_jacobian(q: &[f64]) -> DMatrix<f64> {
        let n = q.len();
        let angles: Vec<f64> = q
            .iter()
            .scan(0.0, |a, v| {
                *a += v;
                Some(*a)
            })
            .collect();
        DMatrix::from_fn(2, n, |r, c| {
            angles[c..].iter().map(|a| if r == 0 { -a.sin() } else { a.cos() }).sum()
        })
    }

    /// rcond by SVD, the reference.
    fn rcond(a: &DMatrix<f64>) -> f64 {
        let s = a.singular_values();
        s.min() / s.max()
    }

    #[test]
    fn the_measures_stay_within_their_stated_factors_of_the_condition_number() {
        // Planar chains of 3…12 joints at random configurations, J_e = [J; random rows]: the
        // bounds of the module documentation are theorems, so every sample must satisfy them.
        let mut state = 3;
        for n in 3..=12 {
            for _ in 0..200 {
                let q: Vec<f64> = (0..n).map(|_| 6.0 * lcg(&mut state) - 3.0).collect();
                let j = planar_jacobian(&q);
                let je = DMatrix::from_fn(n, n, |r, c| {
                    if r < 2 {
                        j[(r, c)]
                    } else {
                        // Rows of very different scales: unit rows must make that irrelevant.
                        (lcg(&mut state) - 0.5) * 10f64.powi(r as i32 - 6)
                    }
                });
                let mu_k = kinematic_measure(&j);
                let rk = rcond(&j);
                assert!(mu_k >= rk / 2f64.sqrt() * (1.0 - 1e-12), "n={n}: {mu_k} vs {rk}");
                assert!(mu_k <= rk * 2f64.sqrt() * (1.0 + 1e-12), "n={n}: {mu_k} vs {rk}");
                let mut unit = je.clone();
                for mut row in unit.row_iter_mut() {
                    let norm = row.norm();
                    row /= norm;
                }
                let re = rcond(&unit);
                let mu_e = extended_measure(&je);
                let root_n = (n as f64).sqrt();
                assert!(mu_e >= re / root_n * (1.0 - 1e-9), "n={n}: {mu_e} vs {re}");
                assert!(mu_e <= re * root_n * (1.0 + 1e-9), "n={n}: {mu_e} vs {re}");
                // And exactly 1/‖Ĵ_e⁻¹‖_F, by an inverse (a second method).
                if let Some(inv) = unit.clone().try_inverse() {
                    let exact = 1.0 / inv.norm();
                    assert!((mu_e - exact).abs() <= 1e-8 * exact, "n={n}: {mu_e} vs {exact}");
                }
            }
        }
    }

    /// The closed form for r = 1 that generated code is to use (notes/issue17.md):
    /// ‖Ĵ_e⁻¹‖_F² = Σᵢ ρᵢ (A⁻¹)ᵢᵢ + d (‖a‖² + Σᵢ ρᵢ wᵢ²) / det J_e², A = JJᵀ, d = det A,
    /// ρᵢ = ‖Jᵢ‖², w = A⁻¹Jaᵀ; and μ_K² = m / (tr A · tr A⁻¹). Checked against the SVD forms.
    #[test]
    fn the_closed_form_for_one_constraint_row_agrees() {
        let mut state = 17;
        for n in 3..=8 {
            for _ in 0..50 {
                let q: Vec<f64> = (0..n - 1).map(|_| 6.0 * lcg(&mut state) - 3.0).collect();
                // An (n−1)-dimensional task: the planar chain's two rows and random ones.
                let planar = planar_jacobian(&(0..n).map(|i| q[i % (n - 1)]).collect::<Vec<_>>());
                let j = DMatrix::from_fn(n - 1, n, |r, c| {
                    if r < 2 {
                        planar[(r, c)]
                    } else {
                        3.0 * lcg(&mut state) - 1.5
                    }
                });
                let a: Vec<f64> = (0..n).map(|_| (lcg(&mut state) - 0.5) * 40.0).collect();
                let je = DMatrix::from_fn(n, n, |r, c| if r < n - 1 { j[(r, c)] } else { a[c] });
                let gram = &j * j.transpose();
                let inv = gram.clone().try_inverse().unwrap();
                let d = gram.determinant();
                let rho: Vec<f64> = j.row_iter().map(|r| r.norm_squared()).collect();
                let ja = &j * nalgebra::DVector::from_column_slice(&a);
                let w = &inv * ja;
                let det = je.determinant();
                let a_sq: f64 = a.iter().map(|v| v * v).sum();
                let s: f64 = (0..n - 1).map(|i| rho[i] * inv[(i, i)]).sum::<f64>()
                    + d * (a_sq + (0..n - 1).map(|i| rho[i] * w[i] * w[i]).sum::<f64>())
                        / (det * det);
                let closed = 1.0 / s.sqrt();
                let reference = extended_measure(&je);
                assert!((closed - reference).abs() <= 1e-9 * reference, "{closed} vs {reference}");
                let mu_k = ((n - 1) as f64 / (gram.trace() * inv.trace())).sqrt();
                let reference = kinematic_measure(&j);
                assert!((mu_k - reference).abs() <= 1e-9 * reference, "{mu_k} vs {reference}");
            }
        }
    }

    #[test]
    fn a_straight_arm_is_kinematic_and_a_dependent_constraint_row_algorithmic() {
        // Planar 3R bent 1e-10 rad away from straight: J's rows are nearly dependent.
        let j = planar_jacobian(&[0.4, 1e-10, 0.0]);
        let mu = kinematic_measure(&j);
        assert!(mu < 1e-9 && mu > 0.0, "{mu}");
        let je = Matrix3::new(
            j[(0, 0)],
            j[(0, 1)],
            j[(0, 2)],
            j[(1, 0)],
            j[(1, 1)],
            j[(1, 2)],
            0.0,
            1.0,
            -1.0,
        );
        let d = singularity_distance(&je, 2);
        assert!(d.kinematic < DEFAULT_MIN_KINEMATIC && d.extended < DEFAULT_MIN_EXTENDED, "{d:?}");
        // A regular J and a third row in its row space (J row 1 + 2·row 2): algorithmic.
        let j = planar_jacobian(&[0.3, 0.9, 0.6]);
        let je =
            Matrix3::from_fn(|r, c| if r < 2 { j[(r, c)] } else { j[(0, c)] + 2.0 * j[(1, c)] });
        let d = singularity_distance(&je, 2);
        assert!(d.kinematic > 0.1 && d.extended < 1e-14, "{d:?}");
        // Orthonormal rows: both measures are at their largest.
        let d = singularity_distance(&Matrix3::<f64>::identity(), 2);
        assert!((d.kinematic - 1.0 / 2f64.sqrt()).abs() < 1e-15, "{d:?}");
        assert!((d.extended - 1.0 / 3f64.sqrt()).abs() < 1e-15, "{d:?}");
        // Non-finite and zero rows count as singular, never as NaN.
        let mut bad = Matrix3::<f64>::identity();
        bad[(2, 2)] = f64::NAN;
        assert_eq!(extended_measure(&bad), 0.0);
        bad[(2, 2)] = 0.0;
        assert_eq!(extended_measure(&bad), 0.0);
    }
}
