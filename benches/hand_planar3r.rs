//! A hand-written q̇ for the planar 3R with unit links and g = sin²q2 + sin²q3 (Example 4.3):
//! the floor the generated solver is measured against. Written from the closed forms, not from
//! kinsym's output: three `sin_cos`, angle sums by the addition formulas, ∂G/∂q by hand, and
//! Cramer's rule on J_e = [J; ∂G/∂q], whose first entry of the last row is 0.
//!
//! Cost, counted by hand: 3 `sin_cos` and 73 arithmetic operations — 18 for the angle sums, 5
//! for J, 26 for the last row of J_e (2 of them the factor 2 that cancels in q̇), 9 for the
//! cofactors and det J_e, 1 division and 14 for q̇.

/// (q̇, det J_e) for the task velocity ẋ.
#[inline]
pub fn qdot(q: &[f64; 3], xdot: &[f64; 2]) -> ([f64; 3], f64) {
    let [q1, q2, q3] = *q;
    let (s1, c1) = q1.sin_cos();
    let (s2, c2) = q2.sin_cos();
    let (s3, c3) = q3.sin_cos();
    let (s12, c12) = (s1 * c2 + c1 * s2, c1 * c2 - s1 * s2);
    let (s123, c123) = (s12 * c3 + c12 * s3, c12 * c3 - s12 * s3);
    let (s23, c23) = (s2 * c3 + c2 * s3, c2 * c3 - s2 * s3);
    // J = [a11 a12 a13; a21 a22 a23].
    let a13 = -s123;
    let a12 = a13 - s12;
    let a11 = a12 - s1;
    let a23 = c123;
    let a22 = a23 + c12;
    let a21 = a22 + c1;
    // G = 2 s2 c2 n2 + 2 s3 c3 n3 with n2 = −(s23 + s3), n3 = s2 + s23 (unit links); its
    // gradient, with cos² − sin² written as cos 2q:
    let (sc2, sc3) = (s2 * c2, s3 * c3);
    let (cos2q2, cos2q3) = (c2 * c2 - s2 * s2, c3 * c3 - s3 * s3);
    let (n2, n3) = (-(s23 + s3), s2 + s23);
    let b2 = 2.0 * (cos2q2 * n2 - sc2 * c23 + sc3 * (c2 + c23));
    let b3 = 2.0 * (-sc2 * (c23 + c3) + cos2q3 * n3 + sc3 * c23);
    // Cramer's rule: the cofactors of the task rows, then the determinant along the first column.
    let m0 = a22 * b3 - a23 * b2;
    let m1 = a12 * b3 - a13 * b2;
    let det = a11 * m0 - a21 * m1;
    let inv = 1.0 / det;
    let [x1, x2] = *xdot;
    (
        [
            (m0 * x1 - m1 * x2) * inv,
            (a11 * x2 - a21 * x1) * b3 * inv,
            (a21 * x1 - a11 * x2) * b2 * inv,
        ],
        det,
    )
}
