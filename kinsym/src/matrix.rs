//! Symbolic determinants and minors over the expression DAG.
//!
//! The extended-Jacobian derivation needs many determinants of one matrix: the maximal minors
//! of J (the null-space vector n_J, the basis Z, Cauchy–Binet for det JJᵀ) and det J_e of the
//! matrix J extended by more rows. [`Minors`] computes `det(rows 0..k, columns S)` by Laplace
//! expansion along row k−1, memoised per column set S, so all of these share one table: the
//! minors of J are the top-level entries of J_e's expansion. The DAG then has one sum per column
//! subset (O(n·2ⁿ) nodes for an n-column matrix) instead of one product per permutation; for
//! the at most 8 joints of the arms kinsym targets that is the smallest form. [`berkowitz_det`]
//! is the division-free O(n⁴) alternative for larger matrices.

use rustc_hash::FxHashMap;

use crate::expr::{ExprId, Graph};

/// Memoised minors of a matrix of expressions over its leading rows.
#[derive(Clone, Debug)]
pub struct Minors {
    rows: Vec<Vec<ExprId>>,
    memo: FxHashMap<u64, ExprId>,
}

impl Minors {
    /// A table for a matrix given as rows (all of the same length, at most 64 columns).
    pub fn new(rows: Vec<Vec<ExprId>>) -> Minors {
        debug_assert!(rows.iter().all(|r| r.len() == rows[0].len() && r.len() <= 64));
        Minors { rows, memo: FxHashMap::default() }
    }

    /// The matrix, as rows.
    pub fn rows(&self) -> &[Vec<ExprId>] {
        &self.rows
    }

    /// The number of columns.
    pub fn cols(&self) -> usize {
        self.rows.first().map_or(0, Vec::len)
    }

    /// The determinant of the leading `|cols|` rows restricted to the columns `cols` (in
    /// increasing order): the minor with those columns.
    pub fn minor(&mut self, graph: &mut Graph, cols: &[usize]) -> ExprId {
        let mask = cols.iter().fold(0u64, |m, &c| m | (1 << c));
        self.by_mask(graph, mask)
    }

    fn by_mask(&mut self, graph: &mut Graph, mask: u64) -> ExprId {
        if mask == 0 {
            return graph.int(1);
        }
        if let Some(&d) = self.memo.get(&mask) {
            return d;
        }
        let k = mask.count_ones() as usize;
        let row = k - 1;
        let cols: Vec<usize> = (0..64).filter(|c| mask & (1 << c) != 0).collect();
        let mut terms = Vec::with_capacity(k);
        for (pos, &c) in cols.iter().enumerate() {
            let sub = self.by_mask(graph, mask & !(1 << c));
            let t = graph.mul(&[self.rows[row][c], sub]);
            // Expansion along the last row of the k×k block: sign (−1)^(k−1+pos).
            terms.push(if (row + pos) % 2 == 0 { t } else { graph.neg(t) });
        }
        let d = graph.add(&terms);
        self.memo.insert(mask, d);
        d
    }

    /// The generalised cross product of the leading `cols.len() − 1` rows over the columns
    /// `cols`: component i is `(−1)^i · det(those rows, cols without cols[i])` (0-based i), the
    /// vector spanning the null space of that block (§4).
    pub fn cross(&mut self, graph: &mut Graph, cols: &[usize]) -> Vec<ExprId> {
        (0..cols.len())
            .map(|i| {
                let rest: Vec<usize> =
                    cols.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, &c)| c).collect();
                let m = self.minor(graph, &rest);
                if i % 2 == 0 {
                    m
                } else {
                    graph.neg(m)
                }
            })
            .collect()
    }
}

/// det(A Aᵀ) for a k×n matrix A (k ≤ n) by Cauchy–Binet: the sum of the squares of its k×k
/// minors. Unlike the determinant of the product, whose entries have squared A's condition
/// number before the cancellation, a sum of squares of minors keeps its relative accuracy
/// near a rank loss (each minor cancels only at the size of its own products).
pub fn gram_det(graph: &mut Graph, a: &[Vec<ExprId>]) -> ExprId {
    let k = a.len();
    if k == 0 {
        return graph.int(1);
    }
    let n = a[0].len();
    let mut minors = Minors::new(a.to_vec());
    let mut squares = Vec::new();
    // Every k-subset of the n columns, as a bit mask, in increasing order.
    for mask in 0u64..(1u64 << n) {
        if mask.count_ones() as usize == k {
            let cols: Vec<usize> = (0..n).filter(|c| mask & (1 << c) != 0).collect();
            let m = minors.minor(graph, &cols);
            squares.push(graph.pow(m, 2).unwrap_or(m));
        }
    }
    graph.add(&squares)
}

/// The determinant of a square matrix of expressions by memoised Laplace expansion.
pub fn det(graph: &mut Graph, rows: &[Vec<ExprId>]) -> ExprId {
    let n = rows.len();
    let cols: Vec<usize> = (0..n).collect();
    Minors::new(rows.to_vec()).minor(graph, &cols)
}

/// det A for a square matrix without division (Berkowitz 1984): the characteristic polynomial
/// of A = [[a, R], [C, A₁]] is T(A)·p(A₁), T(A) being the lower-triangular Toeplitz matrix with
/// first column (1, −a, −R C, −R A₁ C, −R A₁² C, …). O(n⁴) nodes.
pub fn berkowitz_det(graph: &mut Graph, a: &[Vec<ExprId>]) -> ExprId {
    let n = a.len();
    if n == 0 {
        return graph.int(1);
    }
    // p holds the coefficients of det(xI − M) for the trailing principal block M, highest first.
    let last = a[n - 1][n - 1];
    let mut p = vec![graph.int(1), graph.neg(last)];
    for k in (0..n - 1).rev() {
        let m = n - 1 - k; // size of the trailing block A₁
        let row: Vec<ExprId> = (k + 1..n).map(|j| a[k][j]).collect();
        let mut v: Vec<ExprId> = (k + 1..n).map(|i| a[i][k]).collect();
        let mut column = vec![graph.int(1), graph.neg(a[k][k])];
        for j in 0..m {
            let dot: Vec<ExprId> = row.iter().zip(&v).map(|(&r, &c)| graph.mul(&[r, c])).collect();
            let dot = graph.add(&dot);
            column.push(graph.neg(dot));
            if j + 1 < m {
                v = (0..m)
                    .map(|i| {
                        let t: Vec<ExprId> =
                            (0..m).map(|l| graph.mul(&[a[k + 1 + i][k + 1 + l], v[l]])).collect();
                        graph.add(&t)
                    })
                    .collect();
            }
        }
        // p ← T·p, T being (m+2)×(m+1) lower-triangular Toeplitz.
        p = (0..m + 2)
            .map(|i| {
                let t: Vec<ExprId> =
                    (0..=i.min(m)).map(|l| graph.mul(&[column[i - l], p[l]])).collect();
                graph.add(&t)
            })
            .collect();
    }
    // det(xI − A) at x = 0 is (−1)ⁿ det A.
    if n % 2 == 0 {
        p[n]
    } else {
        graph.neg(p[n])
    }
}

/// The product of two matrices of expressions (rows of `a` times columns of `b`).
pub fn mat_mul(graph: &mut Graph, a: &[Vec<ExprId>], b: &[Vec<ExprId>]) -> Vec<Vec<ExprId>> {
    let inner = b.len();
    let cols = b.first().map_or(0, Vec::len);
    a.iter()
        .map(|row| {
            (0..cols)
                .map(|j| {
                    let t: Vec<ExprId> =
                        (0..inner).map(|k| graph.mul(&[row[k], b[k][j]])).collect();
                    graph.add(&t)
                })
                .collect()
        })
        .collect()
}

/// The transpose of a matrix of expressions.
pub fn transpose(a: &[Vec<ExprId>]) -> Vec<Vec<ExprId>> {
    let cols = a.first().map_or(0, Vec::len);
    (0..cols).map(|j| a.iter().map(|row| row[j]).collect()).collect()
}

/// The dot product of two vectors of expressions.
pub fn dot(graph: &mut Graph, a: &[ExprId], b: &[ExprId]) -> ExprId {
    let t: Vec<ExprId> = a.iter().zip(b).map(|(&x, &y)| graph.mul(&[x, y])).collect();
    graph.add(&t)
}

/// The numerators of Cramer's rule for `A x = [b; 0]`, the right-hand side zero past its first
/// `b.len()` entries: N_i = Σ_{j<k} b_j·C_ji, where C_ji = (−1)^(i+j)·M_ji is the cofactor of
/// `A` for row j and column i; then x_i = N_i / det A (N is adj(A)·[b; 0]). Each cofactor
/// table is one [`Minors`] over `A` without row j.
pub fn cramer_numerators(graph: &mut Graph, a: &[Vec<ExprId>], b: &[ExprId]) -> Vec<ExprId> {
    let n = a.len();
    let mut terms: Vec<Vec<ExprId>> = vec![Vec::new(); n];
    for (j, &bj) in b.iter().enumerate() {
        let rows: Vec<Vec<ExprId>> =
            a.iter().enumerate().filter(|&(k, _)| k != j).map(|(_, r)| r.clone()).collect();
        let mut minors = Minors::new(rows);
        for (i, t) in terms.iter_mut().enumerate() {
            let cols: Vec<usize> = (0..n).filter(|&c| c != i).collect();
            let m = minors.minor(graph, &cols);
            let signed = if (i + j) % 2 == 0 { m } else { graph.neg(m) };
            t.push(graph.mul(&[bj, signed]));
        }
    }
    terms.iter().map(|t| graph.add(t)).collect()
}

/// Hadamard's bound on |det A|: the product of the rows' Euclidean norms √(Σ aᵢⱼ²), the scale
/// that makes a determinant relative.
pub fn hadamard_bound(graph: &mut Graph, a: &[Vec<ExprId>]) -> ExprId {
    let norms: Vec<ExprId> = a
        .iter()
        .map(|row| {
            let sq = dot(graph, row, row);
            graph.sqrt(sq)
        })
        .collect();
    graph.mul(&norms)
}

/// `1 / e` (`e` itself in the degenerate case that the power cannot be formed).
fn recip(graph: &mut Graph, e: ExprId) -> ExprId {
    graph.pow(e, -1).unwrap_or(e)
}

/// Solves `A x = b` for a small square `A` by Cramer's rule, without branches:
/// x_i = det(A with column i replaced by b) / det A, each determinant by [`det`].
pub fn solve_cramer(graph: &mut Graph, a: &[Vec<ExprId>], b: &[ExprId]) -> Vec<ExprId> {
    let det_a = det(graph, a);
    let inv = recip(graph, det_a);
    (0..a.len())
        .map(|i| {
            let replaced: Vec<Vec<ExprId>> = a
                .iter()
                .zip(b)
                .map(|(row, &bi)| {
                    let mut r = row.clone();
                    r[i] = bi;
                    r
                })
                .collect();
            let num = det(graph, &replaced);
            graph.mul(&[num, inv])
        })
        .collect()
}

/// Solves `A x = b` for a small symmetric positive-definite `A` without branches: by
/// [`solve_cramer`] for m ≤ 2, by Cholesky otherwise (no pivoting needed for SPD): A = L Lᵀ,
/// then L u = b and Lᵀ x = u, with the reciprocals of L's diagonal formed once.
pub fn solve_spd(graph: &mut Graph, a: &[Vec<ExprId>], b: &[ExprId]) -> Vec<ExprId> {
    let m = a.len();
    if m <= 2 {
        return solve_cramer(graph, a, b);
    }
    let (l, inv_diag) = cholesky(graph, a);
    // L u = b, then Lᵀ x = u.
    let mut u = vec![graph.int(0); m];
    for i in 0..m {
        let dot: Vec<ExprId> = (0..i).map(|k| graph.mul(&[l[i][k], u[k]])).collect();
        let dot = graph.add(&dot);
        let num = graph.sub(b[i], dot);
        u[i] = graph.mul(&[num, inv_diag[i]]);
    }
    let mut x = vec![graph.int(0); m];
    for i in (0..m).rev() {
        let dot: Vec<ExprId> = (i + 1..m).map(|k| graph.mul(&[l[k][i], x[k]])).collect();
        let dot = graph.add(&dot);
        let num = graph.sub(u[i], dot);
        x[i] = graph.mul(&[num, inv_diag[i]]);
    }
    x
}

/// The diagonal of A⁻¹ for a small symmetric positive-definite `A`, without branches: for
/// m ≤ 2 from the adjugate (A⁻¹ᵢᵢ = cofactor / det A), otherwise from the Cholesky factor,
/// A⁻¹ᵢᵢ = ‖L⁻¹eᵢ‖² (one forward substitution per column: A⁻¹ = L⁻ᵀL⁻¹).
pub fn spd_inverse_diagonal(graph: &mut Graph, a: &[Vec<ExprId>]) -> Vec<ExprId> {
    let m = a.len();
    if m <= 2 {
        let det_a = det(graph, a);
        let inv = recip(graph, det_a);
        return match m {
            0 => Vec::new(),
            1 => vec![inv],
            _ => vec![graph.mul(&[a[1][1], inv]), graph.mul(&[a[0][0], inv])],
        };
    }
    let (l, inv_diag) = cholesky(graph, a);
    (0..m)
        .map(|i| {
            // u = L⁻¹eᵢ: zero above i, u_i = 1/L_ii, then forward substitution.
            let mut u = vec![graph.int(0); m];
            u[i] = inv_diag[i];
            for k in i + 1..m {
                let dot: Vec<ExprId> = (i..k).map(|t| graph.mul(&[l[k][t], u[t]])).collect();
                let dot = graph.add(&dot);
                let neg = graph.neg(dot);
                u[k] = graph.mul(&[neg, inv_diag[k]]);
            }
            dot(graph, &u[i..], &u[i..])
        })
        .collect()
}

/// The Cholesky factor L (lower-triangular, A = L Lᵀ) of a symmetric positive-definite `A`,
/// and the reciprocals of its diagonal.
fn cholesky(graph: &mut Graph, a: &[Vec<ExprId>]) -> (Vec<Vec<ExprId>>, Vec<ExprId>) {
    let m = a.len();
    let mut l = vec![vec![graph.int(0); m]; m];
    let mut inv_diag = vec![graph.int(0); m];
    for j in 0..m {
        let sq: Vec<ExprId> = (0..j).map(|k| graph.pow(l[j][k], 2).unwrap_or(l[j][k])).collect();
        let sq = graph.add(&sq);
        let d = graph.sub(a[j][j], sq);
        l[j][j] = graph.sqrt(d);
        inv_diag[j] = recip(graph, l[j][j]);
        for i in j + 1..m {
            let dot: Vec<ExprId> = (0..j).map(|k| graph.mul(&[l[i][k], l[j][k]])).collect();
            let dot = graph.add(&dot);
            let num = graph.sub(a[i][j], dot);
            l[i][j] = graph.mul(&[num, inv_diag[j]]);
        }
    }
    (l, inv_diag)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tape::{Bindings, Tape};

    fn symbolic_matrix(g: &mut Graph, n: usize, m: usize) -> Vec<Vec<ExprId>> {
        (0..n).map(|i| (0..m).map(|j| g.symbol(&format!("a{i}_{j}"))).collect()).collect()
    }

    #[test]
    fn the_gram_determinant_is_det_of_a_times_its_transpose() {
        for k in 1..=3 {
            let mut g = Graph::new();
            let a = symbolic_matrix(&mut g, k, 4);
            let d = gram_det(&mut g, &a);
            let values =
                nalgebra::DMatrix::from_fn(k, 4, |i, j| ((i * 5 + j * 3) % 7) as f64 - 2.5);
            let expected = (&values * values.transpose()).determinant();
            assert_evaluates_to(
                &mut g,
                &[d],
                &values,
                &[],
                &nalgebra::DVector::from_element(1, expected),
            );
        }
    }

    #[test]
    fn the_inverse_diagonal_of_an_spd_matrix_matches_nalgebra() {
        // A = B Bᵀ + I for a fixed B, for sizes 1…5, evaluated against nalgebra's inverse.
        for m in 1..=5 {
            let mut g = Graph::new();
            let syms = symbolic_matrix(&mut g, m, m);
            let diag = spd_inverse_diagonal(&mut g, &syms);
            let b = nalgebra::DMatrix::from_fn(m, m, |i, j| ((i * 7 + j * 3) % 5) as f64 - 1.7);
            let a = &b * b.transpose() + nalgebra::DMatrix::identity(m, m);
            let inv = a.clone().try_inverse().unwrap();
            let expected = nalgebra::DVector::from_fn(m, |i, _| inv[(i, i)]);
            assert_evaluates_to(&mut g, &diag, &a, &[], &expected);
        }
    }

    #[test]
    fn laplace_and_berkowitz_agree_with_leibniz_for_3x3() {
        let mut g = Graph::new();
        let a = symbolic_matrix(&mut g, 3, 3);
        // Leibniz by hand.
        let t = |g: &mut Graph, i: [usize; 3], s: i64| {
            let p = g.mul(&[a[0][i[0]], a[1][i[1]], a[2][i[2]]]);
            g.scale_by(crate::number::Rational::int(s), p)
        };
        let terms = vec![
            t(&mut g, [0, 1, 2], 1),
            t(&mut g, [1, 2, 0], 1),
            t(&mut g, [2, 0, 1], 1),
            t(&mut g, [2, 1, 0], -1),
            t(&mut g, [0, 2, 1], -1),
            t(&mut g, [1, 0, 2], -1),
        ];
        let leibniz = g.add(&terms);
        let l = det(&mut g, &a);
        let b = berkowitz_det(&mut g, &a);
        assert!(crate::simplify::equivalent(&mut g, l, leibniz).unwrap());
        assert!(crate::simplify::equivalent(&mut g, b, leibniz).unwrap());
    }

    /// Binds `a{i}_{j}` to `values[i][j]` and `b{i}` to `rhs[i]`.
    fn bind(g: &mut Graph, values: &nalgebra::DMatrix<f64>, rhs: &[f64]) -> Bindings {
        let mut b = Bindings::new(g);
        for i in 0..values.nrows() {
            for j in 0..values.ncols() {
                let s = g.symbol_id(&format!("a{i}_{j}"));
                b.set(s, values[(i, j)]);
            }
        }
        for (i, &v) in rhs.iter().enumerate() {
            let s = g.symbol_id(&format!("b{i}"));
            b.set(s, v);
        }
        b
    }

    fn symbolic_vector(g: &mut Graph, n: usize) -> Vec<ExprId> {
        (0..n).map(|i| g.symbol(&format!("b{i}"))).collect()
    }

    /// A well-conditioned test matrix with entries from a fixed sequence.
    fn numeric_matrix(n: usize, seed: f64) -> nalgebra::DMatrix<f64> {
        nalgebra::DMatrix::from_fn(n, n, |i, j| {
            let x = ((i * n + j) as f64 * 0.913 + seed).sin();
            if i == j {
                x + 3.0
            } else {
                x
            }
        })
    }

    /// `exprs` evaluated at A = `values`, b = `rhs` equal `expected` to 1e-12 relative to its
    /// largest entry.
    #[track_caller]
    fn assert_evaluates_to(
        g: &mut Graph,
        exprs: &[ExprId],
        values: &nalgebra::DMatrix<f64>,
        rhs: &[f64],
        expected: &nalgebra::DVector<f64>,
    ) {
        let got = Tape::new(g, exprs).eval(&bind(g, values, rhs));
        let scale = expected.iter().fold(1e-300f64, |s, v| s.max(v.abs()));
        let error = got.iter().zip(expected.iter()).fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
        assert!(error <= 1e-12 * scale, "{got:?} vs {expected:?}");
    }

    #[test]
    fn cramer_and_cholesky_solves_agree_with_lu() {
        for n in 1..=4 {
            let mut g = Graph::new();
            let a = symbolic_matrix(&mut g, n, n);
            let b = symbolic_vector(&mut g, n);
            let general = solve_cramer(&mut g, &a, &b);
            let spd = solve_spd(&mut g, &a, &b);
            let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 1.7).cos()).collect();
            let rhs_v = nalgebra::DVector::from_column_slice(&rhs);
            // A general matrix for Cramer's rule, M Mᵀ + I (symmetric positive definite) for
            // Cholesky; the reference is nalgebra's LU with partial pivoting.
            let m = numeric_matrix(n, 0.3);
            let expected = m.clone().lu().solve(&rhs_v).unwrap();
            assert_evaluates_to(&mut g, &general, &m, &rhs, &expected);
            let s = &m * m.transpose() + nalgebra::DMatrix::identity(n, n);
            let expected = s.clone().lu().solve(&rhs_v).unwrap();
            assert_evaluates_to(&mut g, &spd, &s, &rhs, &expected);
        }
    }

    #[test]
    fn cramer_numerators_are_the_adjugate_times_the_padded_rhs() {
        let n = 4;
        let mut g = Graph::new();
        let a = symbolic_matrix(&mut g, n, n);
        for k in 1..n {
            let b = symbolic_vector(&mut g, k);
            let numerators = cramer_numerators(&mut g, &a, &b);
            let m = numeric_matrix(n, 1.1);
            let rhs: Vec<f64> = (0..k).map(|i| 0.5 - i as f64).collect();
            let mut padded = nalgebra::DVector::zeros(n);
            padded.rows_mut(0, k).copy_from_slice(&rhs);
            // adj(A)·v = det A · A⁻¹ v.
            let expected = m.clone().lu().solve(&padded).unwrap() * m.determinant();
            assert_evaluates_to(&mut g, &numerators, &m, &rhs, &expected);
        }
    }

    #[test]
    fn hadamard_bound_is_the_product_of_row_norms() {
        let n = 3;
        let mut g = Graph::new();
        let a = symbolic_matrix(&mut g, n, n);
        let bound = hadamard_bound(&mut g, &a);
        let m = numeric_matrix(n, -0.4);
        let got = Tape::new(&g, &[bound]).eval(&bind(&mut g, &m, &[]))[0];
        let expected: f64 = m.row_iter().map(|r| r.norm()).product();
        assert!((got - expected).abs() <= 1e-12 * expected, "{got} vs {expected}");
        assert!(m.determinant().abs() <= got);
    }

    #[test]
    fn cross_product_is_in_the_null_space() {
        let mut g = Graph::new();
        let a = symbolic_matrix(&mut g, 3, 4);
        let mut minors = Minors::new(a.clone());
        let n = minors.cross(&mut g, &[0, 1, 2, 3]);
        let mut b = Bindings::new(&g);
        for i in 0..3 {
            for j in 0..4 {
                let s = g.symbol_id(&format!("a{i}_{j}"));
                b.set(s, ((i * 4 + j) as f64 * 0.77).sin() + 0.1);
            }
        }
        for row in &a {
            let d = dot(&mut g, row, &n);
            let v = Tape::new(&g, &[d]).eval(&b)[0];
            assert!(v.abs() < 1e-12, "A·n = {v}");
        }
        let nv = Tape::new(&g, &n).eval(&b);
        assert!(nv.iter().any(|x| x.abs() > 1e-3), "n is not zero");
    }
}
