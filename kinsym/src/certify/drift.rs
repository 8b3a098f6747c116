//! The first-cycle drift of a small closed task loop, predicted from the brackets.
//!
//! Write the law as q̇ = Σₖ aₖ(q)·uₖ with u = ẋ (for orientation and pose tasks the twist,
//! which is not the derivative of coordinates) and X(t) = ∫₀ᵗ u. Expanding aₖ(q(t)) about
//! q₀ = q(0) to first order in q(t) − q₀ ≈ A(q₀)·X(t) and integrating over one cycle:
//!
//! ```text
//! q(T) − q₀ = A·X(T) + Σₖₗ (∂aₖ/∂q·aₗ)·∫₀ᵀ Xₗ dXₖ + O(ε³)
//!           = A·X(T) + Σ_{i<j} αᵢⱼ·[aᵢ, aⱼ] + O(ε³),
//! ```
//!
//! because ∫ Xₗ dXₖ + ∫ Xₖ dXₗ = Xₗ(T)Xₖ(T) is O(ε⁴) on a closed loop of size ε, leaving its
//! antisymmetric part αₗₖ = ½∫₀ᵀ (Xₗ dXₖ − Xₖ dXₗ): the signed area of the loop's projection
//! on the (xₗ, xₖ) plane, counter-clockwise positive, for a vector task (X = x − x(0)). The
//! loop is closed, so q(T) lies on the fibre of q₀ and J·(q(T) − q₀) = O(ε⁴); since J·A = I,
//! X(T) = −J·Σ αᵢⱼ[aᵢ, aⱼ] + O(ε³), and
//!
//! ```text
//! q(T) − q₀ ≈ Σ_{i<j} αᵢⱼ·(I − A·J)·[aᵢ, aⱼ],
//! ```
//!
//! the part of the brackets along the fibre (ker J), split from D. For a vector task
//! J·[aᵢ, aⱼ] = 0 (the aᵢ are f-related to the constant fields eᵢ), so the drift is
//! Σ αᵢⱼ[aᵢ, aⱼ] itself: ε² times the bracket, with a relative error O(ε). For orientation and
//! pose tasks (I − A·J) removes the part of the bracket that the non-commuting rotations put in
//! D, so a repeatable law is predicted to drift by zero there too.

use nalgebra::{DMatrix, DVector};

use crate::trajectory::Path;

/// Steps of the quadrature over one cycle (between breakpoints, in proportion).
const STEPS: usize = 20_000;

/// The signed areas αᵢⱼ = ½∫₀ᵀ (Xᵢ dXⱼ − Xⱼ dXᵢ) of one cycle of `path`, X = ∫ ẋ (m×m,
/// antisymmetric), by the classical fourth-order Runge–Kutta rule on [X, α] (Simpson's rule
/// for this quadrature), stepping onto the path's breakpoints.
pub(super) fn loop_areas(path: &dyn Path) -> DMatrix<f64> {
    let m = path.dim();
    let period = path.period();
    let mut knots: Vec<f64> =
        path.breakpoints().into_iter().filter(|t| *t > 0.0 && *t < period).collect();
    knots.insert(0, 0.0);
    knots.push(period);
    let mut x = DVector::<f64>::zeros(m);
    let mut alpha = DMatrix::<f64>::zeros(m, m);
    let rate = |x: &DVector<f64>, t: f64| -> (DVector<f64>, DMatrix<f64>) {
        let (_, u) = path.sample(t);
        let a = (x * u.transpose() - &u * x.transpose()) * 0.5;
        (u, a)
    };
    for w in knots.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        let steps = ((STEPS as f64 * (t1 - t0) / period).ceil() as usize).max(16);
        let h = (t1 - t0) / steps as f64;
        // A path gives the outgoing velocity at a breakpoint: the last stage of a piece reads
        // its velocity just before the end.
        let end = t1 - (t1 - t0) * 1e-12;
        for s in 0..steps {
            let t = t0 + s as f64 * h;
            let (k1, l1) = rate(&x, t);
            let (k2, l2) = rate(&(&x + &k1 * (h / 2.0)), t + h / 2.0);
            let (k3, l3) = rate(&(&x + &k2 * (h / 2.0)), t + h / 2.0);
            let (k4, l4) = rate(&(&x + &k3 * h), (t + h).min(end));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            alpha += (l1 + l2 * 2.0 + l3 * 2.0 + l4) * (h / 6.0);
        }
    }
    alpha
}

/// Σ_{i<j} αᵢⱼ·(I − A·J)·bᵢⱼ for brackets `brackets` = ((i, j), bᵢⱼ).
pub(super) fn predict(
    areas: &DMatrix<f64>,
    a: &DMatrix<f64>,
    j: &DMatrix<f64>,
    brackets: &[((usize, usize), DVector<f64>)],
) -> DVector<f64> {
    let n = a.nrows();
    let along_fibre = DMatrix::<f64>::identity(n, n) - a * j;
    let mut drift = DVector::zeros(n);
    for ((i, k), b) in brackets {
        drift += &along_fibre * b * areas[(*i, *k)];
    }
    drift
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::Ellipse;

    #[test]
    fn a_circle_encloses_pi_r_squared_counter_clockwise() {
        let circle = Ellipse::circle(&[1.5, -0.2], 0.3, 2.0).unwrap();
        let areas = loop_areas(&circle);
        let expected = std::f64::consts::PI * 0.09;
        assert!((areas[(0, 1)] - expected).abs() < 1e-12 * expected, "{}", areas[(0, 1)]);
        assert!((areas[(1, 0)] + expected).abs() < 1e-12 * expected);
        // An ellipse in 3-D (position task) lies in the (x, y) plane: no other area.
        let ellipse = Ellipse::new(&[0.0, 0.0, 1.0], 0.2, 0.1, 1.0).unwrap();
        let areas = loop_areas(&ellipse);
        assert!((areas[(0, 1)] - std::f64::consts::PI * 0.02).abs() < 1e-14);
        assert!(areas[(0, 2)].abs() < 1e-16 && areas[(1, 2)].abs() < 1e-16);
    }

    #[test]
    fn a_polygon_encloses_its_shoelace_area() {
        // A unit square, counter-clockwise, and the same square clockwise.
        let square = [vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 1.0], vec![0.0, 1.0]];
        let ccw = crate::trajectory::Polyline::closed(&square, 4.0).unwrap();
        assert!((loop_areas(&ccw)[(0, 1)] - 1.0).abs() < 1e-12);
        let mut reversed = square.to_vec();
        reversed.reverse();
        let cw = crate::trajectory::Polyline::closed(&reversed, 4.0).unwrap();
        assert!((loop_areas(&cw)[(0, 1)] + 1.0).abs() < 1e-12);
    }
}
