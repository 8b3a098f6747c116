//! Small dense solves on the stack, on fixed-size arrays (the loops have constant bounds, so
//! the compiler drops the bounds checks and unrolls them: on the iiwa's IK these solves took a
//! fifth of the time through nalgebra's generic indexing).

/// The solution of A x = b and det A, by Gaussian elimination with partial pivoting; `None`
/// when A is singular to working precision or the solution is not finite.
pub(super) fn solve_square<const K: usize>(
    a: &[[f64; K]; K],
    b: &[f64; K],
) -> Option<([f64; K], f64)> {
    let (mut a, mut x) = (*a, *b);
    let mut det = 1.0;
    for k in 0..K {
        let mut pivot = k;
        let mut largest = a[k][k].abs();
        for (i, row) in a.iter().enumerate().skip(k + 1) {
            if row[k].abs() > largest {
                (pivot, largest) = (i, row[k].abs());
            }
        }
        if pivot != k {
            a.swap(k, pivot);
            x.swap(k, pivot);
            det = -det;
        }
        let pivot_row = a[k];
        let p = pivot_row[k];
        det *= p;
        if p == 0.0 || !p.is_finite() {
            return None;
        }
        let inverse = 1.0 / p;
        let xk = x[k];
        // Whole rows, a fixed length the compiler unrolls and vectorises: the entries left of
        // column k are not read again.
        for i in k + 1..K {
            let l = a[i][k] * inverse;
            for (r, p) in a[i].iter_mut().zip(&pivot_row) {
                *r -= l * p;
            }
            x[i] -= l * xk;
        }
    }
    for k in (0..K).rev() {
        let mut s = x[k];
        for j in k + 1..K {
            s -= a[k][j] * x[j];
        }
        x[k] = s / a[k][k];
    }
    (det != 0.0 && det.is_finite() && x.iter().all(|v| v.is_finite())).then_some((x, det))
}

/// The solution of A x = b for a symmetric positive definite A, by Cholesky (A = LLᵀ, half the
/// work of elimination and no pivoting); `None` when A is not positive definite to working
/// precision or the solution is not finite.
fn solve_spd<const K: usize>(a: &[[f64; K]; K], b: &[f64; K]) -> Option<[f64; K]> {
    let mut l = [[0.0; K]; K];
    for i in 0..K {
        for j in 0..=i {
            let mut s = a[i][j];
            for (x, y) in l[i][..j].iter().zip(&l[j][..j]) {
                s -= x * y;
            }
            if i == j {
                if s.is_nan() || s <= 0.0 {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = *b;
    for i in 0..K {
        for k in 0..i {
            y[i] -= l[i][k] * y[k];
        }
        y[i] /= l[i][i];
    }
    for i in (0..K).rev() {
        for k in i + 1..K {
            y[i] -= l[k][i] * y[k];
        }
        y[i] /= l[i][i];
    }
    y.iter().all(|v| v.is_finite()).then_some(y)
}

/// JJᵀ (M×M): the entries on and below the diagonal, mirrored.
pub(super) fn gram<const N: usize, const M: usize>(j: &[[f64; N]; M]) -> [[f64; M]; M] {
    let mut out = [[0.0; M]; M];
    for r in 0..M {
        for c in 0..=r {
            let v: f64 = j[r].iter().zip(&j[c]).map(|(a, b)| a * b).sum();
            out[r][c] = v;
            out[c][r] = v;
        }
    }
    out
}

/// Jᵀy.
pub(super) fn transpose_times<const N: usize, const M: usize>(
    j: &[[f64; N]; M],
    y: &[f64; M],
) -> [f64; N] {
    let mut out = [0.0; N];
    for (row, &yi) in j.iter().zip(y) {
        for (o, &v) in out.iter_mut().zip(row) {
            *o += v * yi;
        }
    }
    out
}

/// The damped least-squares step δ = Jᵀ(JJᵀ + λI)⁻¹ e (the minimum-norm Gauss–Newton step
/// for λ = 0); `None` when the damped system is singular.
pub(super) fn damped_step<const N: usize, const M: usize>(
    j: &[[f64; N]; M],
    e: &[f64; M],
    lambda: f64,
) -> Option<[f64; N]> {
    damped_step_with(&gram(j), j, e, lambda)
}

/// [`damped_step`] with JJᵀ given (`jjt`, from [`gram`] or kept up to date by the caller).
pub(super) fn damped_step_with<const N: usize, const M: usize>(
    jjt: &[[f64; M]; M],
    j: &[[f64; N]; M],
    e: &[f64; M],
    lambda: f64,
) -> Option<[f64; N]> {
    let mut a = *jjt;
    for (i, row) in a.iter_mut().enumerate() {
        row[i] += lambda;
    }
    let y = solve_spd(&a, e)?;
    let delta = transpose_times(j, &y);
    delta.iter().all(|v| v.is_finite()).then_some(delta)
}

/// Broyden's rank-one update of a row of a Jacobian from a step s and the change y of the
/// function along it: row ← row + (y − row·s) sᵀ/(sᵀs), the least change (in the Euclidean
/// norm) that makes row·s = y. Leaves `row` as it is for s = 0.
pub(super) fn broyden<const N: usize>(row: &mut [f64; N], s: &[f64; N], y: f64) {
    let ss: f64 = s.iter().map(|v| v * v).sum();
    if ss > 0.0 {
        let predicted: f64 = row.iter().zip(s).map(|(a, b)| a * b).sum();
        let c = (y - predicted) / ss;
        for (a, b) in row.iter_mut().zip(s) {
            *a += c * b;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elimination_solves_and_gives_the_determinant() {
        // A permutation-needing matrix with a hand-computed determinant and solution.
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        // det = 0·(1·1 − 0·0) − 2·(1·1 − 0·3) + 1·(1·0 − 1·3) = −2 − 3 = −5.
        let x_true = [1.0, -2.0, 0.5];
        let b = [2.0 * x_true[1] + x_true[2], x_true[0] + x_true[1], 3.0 * x_true[0] + x_true[2]];
        let (x, det) = solve_square(&a, &b).unwrap();
        assert!((det + 5.0).abs() < 1e-14, "{det}");
        for (u, v) in x.iter().zip(&x_true) {
            assert!((u - v).abs() < 1e-14, "{x:?}");
        }
        assert!(solve_square(&[[1.0, 2.0], [2.0, 4.0]], &[1.0, 1.0]).is_none());
    }

    /// Cholesky agrees with elimination on an SPD matrix, and refuses an indefinite or
    /// semidefinite one.
    #[test]
    fn cholesky_solves_spd_systems_and_refuses_others() {
        let j = [[1.0, 2.0, 3.0], [0.0, 1.0, -1.0], [2.0, 0.5, 1.0]];
        let a = gram(&j);
        let b = [1.0, -2.0, 0.25];
        let x = solve_spd(&a, &b).unwrap();
        let (y, _) = solve_square(&a, &b).unwrap();
        for (u, v) in x.iter().zip(&y) {
            assert!((u - v).abs() < 1e-12 * v.abs().max(1.0), "{x:?} {y:?}");
        }
        assert!(solve_spd(&[[1.0, 2.0], [2.0, 1.0]], &[1.0, 1.0]).is_none());
        assert!(solve_spd(&[[1.0, 1.0], [1.0, 1.0]], &[1.0, 1.0]).is_none());
    }

    /// The updated row satisfies the secant condition row·s = y and is unchanged on every
    /// direction orthogonal to s.
    #[test]
    fn broydens_update_meets_the_secant_condition_and_changes_nothing_else() {
        let before = [0.5, -1.0, 2.0, 0.25];
        let s = [0.1, 0.3, -0.2, 0.05];
        let y = 0.7;
        let mut row = before;
        broyden(&mut row, &s, y);
        let dot = |a: &[f64; 4], b: &[f64; 4]| -> f64 { a.iter().zip(b).map(|(u, v)| u * v).sum() };
        assert!((dot(&row, &s) - y).abs() < 1e-15, "{row:?}");
        // u ⊥ s: (row − before)·u = 0.
        let u = [0.3, -0.1, 0.0, 0.0];
        assert!(dot(&u, &s).abs() < 1e-15);
        let change: [f64; 4] = std::array::from_fn(|i| row[i] - before[i]);
        assert!(dot(&change, &u).abs() < 1e-15, "{change:?}");
        let mut unchanged = before;
        broyden(&mut unchanged, &[0.0; 4], 3.0);
        assert_eq!(unchanged, before);
    }

    #[test]
    fn the_damped_step_is_the_minimum_norm_solution_at_zero_damping() {
        let j = [[1.0, 2.0, 3.0], [0.0, 1.0, -1.0]];
        let e = [1.0, 0.5];
        let d = damped_step(&j, &e, 0.0).unwrap();
        // J δ = e, and δ lies in the row space of J (orthogonal to the null vector J₁ × J₂).
        for (row, ei) in j.iter().zip(&e) {
            let v: f64 = row.iter().zip(&d).map(|(a, b)| a * b).sum();
            assert!((v - ei).abs() < 1e-14);
        }
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
        };
        let n = cross(j[0], j[1]);
        let dot: f64 = n.iter().zip(&d).map(|(a, b)| a * b).sum();
        assert!(dot.abs() < 1e-14, "{dot}");
    }
}
