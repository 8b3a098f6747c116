//! Expressions shared by the symbolic benches and the tests that check them: the planar 3R
//! quantities of the paper and a stress family of symbolic determinants.

use kinsym::expr::{ExprId, Graph};

/// The planar 3R wrist point with symbolic lengths: returns (graph, J entries, n_J, G, ∂G/∂q).
pub fn planar3r(g: &mut Graph) -> (Vec<ExprId>, Vec<ExprId>, ExprId, Vec<ExprId>) {
    let q: Vec<ExprId> = (1..=3).map(|i| g.symbol(&format!("q{i}"))).collect();
    let qs: Vec<_> = (1..=3).map(|i| g.symbol_id(&format!("q{i}"))).collect();
    let r: Vec<ExprId> = (1..=3).map(|i| g.symbol(&format!("r{i}"))).collect();
    let mut angle = g.int(0);
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for i in 0..3 {
        angle = g.add(&[angle, q[i]]);
        let (c, s) = (g.cos(angle), g.sin(angle));
        x.push(g.mul(&[r[i], c]));
        y.push(g.mul(&[r[i], s]));
    }
    let (fx, fy) = (g.add(&x), g.add(&y));
    let mut jac = Vec::new();
    for f in [fx, fy] {
        for &s in &qs {
            jac.push(kinsym::diff(g, f, s));
        }
    }
    let minor = |g: &mut Graph, a: usize, b: usize| {
        let p = g.mul(&[jac[a], jac[3 + b]]);
        let m = g.mul(&[jac[b], jac[3 + a]]);
        g.sub(p, m)
    };
    let n0 = minor(g, 1, 2);
    let n1 = minor(g, 0, 2);
    let n1 = g.neg(n1);
    let n2 = minor(g, 0, 1);
    let nj = vec![n0, n1, n2];
    // g = sin²q2 + sin²q3, G = ∇g · n_J.
    let s2 = g.sin(q[1]);
    let s3 = g.sin(q[2]);
    let obj = {
        let a = g.pow(s2, 2).unwrap();
        let b = g.pow(s3, 2).unwrap();
        g.add(&[a, b])
    };
    let grad: Vec<ExprId> = qs.iter().map(|&s| kinsym::diff(g, obj, s)).collect();
    let terms: Vec<ExprId> = (0..3).map(|i| g.mul(&[grad[i], nj[i]])).collect();
    let big_g = g.add(&terms);
    let dg: Vec<ExprId> = qs.iter().map(|&s| kinsym::diff(g, big_g, s)).collect();
    (jac, nj, big_g, dg)
}

/// The symbolic `rows`×(`rows`+1) test matrix: entry (i, j) is `a_ij cos(q_j + q_k)` or
/// `a_ij sin(…)` with `k = (i + j) mod (rows + 1)`.
pub fn trig_matrix(g: &mut Graph, rows: usize) -> Vec<Vec<ExprId>> {
    let cols = rows + 1;
    let q: Vec<ExprId> = (1..=cols).map(|i| g.symbol(&format!("q{i}"))).collect();
    let mut entry = vec![vec![g.int(0); cols]; rows];
    for (i, row) in entry.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            let r = g.symbol(&format!("a{i}{j}"));
            let angle = g.add(&[q[j], q[(j + i) % cols]]);
            let t = if (i + j) % 2 == 0 { g.cos(angle) } else { g.sin(angle) };
            *e = g.mul(&[r, t]);
        }
    }
    entry
}

/// All maximal minors of [`trig_matrix`] by Laplace expansion along rows, memoised over column
/// subsets: one node per subset instead of one per permutation (O(n·2ⁿ) nodes against the
/// n!·n of a tree).
pub fn minors(g: &mut Graph, rows: usize) -> Vec<ExprId> {
    let entry = trig_matrix(g, rows);
    let cols = rows + 1;
    // det of rows 0..k over column subset `mask` (k = popcount), memoised.
    let mut memo = std::collections::BTreeMap::<u32, ExprId>::new();
    fn det(
        g: &mut Graph,
        entry: &[Vec<ExprId>],
        mask: u32,
        memo: &mut std::collections::BTreeMap<u32, ExprId>,
    ) -> ExprId {
        if mask == 0 {
            return g.int(1);
        }
        if let Some(&d) = memo.get(&mask) {
            return d;
        }
        let row = mask.count_ones() as usize - 1;
        let mut terms = Vec::new();
        let cols: Vec<usize> = (0..32).filter(|c| mask & (1 << c) != 0).collect();
        for (pos, &c) in cols.iter().enumerate() {
            let sub = det(g, entry, mask & !(1 << c), memo);
            let t = g.mul(&[entry[row][c], sub]);
            // Expansion along the last row k−1 of the k×k block: sign (−1)^(k−1+pos).
            let t = if (pos + cols.len() - 1) % 2 == 0 { t } else { g.neg(t) };
            terms.push(t);
        }
        let d = g.add(&terms);
        memo.insert(mask, d);
        d
    }
    let all = (1u32 << cols) - 1;
    (0..cols).map(|skip| det(g, &entry, all & !(1 << skip), &mut memo)).collect()
}

/// All maximal minors of [`trig_matrix`] by Berkowitz's division-free algorithm, O(n⁴) nodes
/// per determinant: polynomial growth, at the price of more nodes than Laplace for small n.
pub fn minors_berkowitz(g: &mut Graph, rows: usize) -> Vec<ExprId> {
    let entry = trig_matrix(g, rows);
    (0..=rows)
        .map(|skip| {
            let square: Vec<Vec<ExprId>> = entry
                .iter()
                .map(|row| {
                    row.iter().enumerate().filter(|&(j, _)| j != skip).map(|(_, &e)| e).collect()
                })
                .collect();
            berkowitz_det(g, &square)
        })
        .collect()
}

/// det A for a square matrix of expressions, without division (Berkowitz 1984): the
/// characteristic polynomial of A is T(A)·p(A₁), where A = [[a, R], [C, A₁]] and T(A) is the
/// lower-triangular Toeplitz matrix with first column (1, −a, −R C, −R A₁ C, −R A₁² C, …).
pub fn berkowitz_det(g: &mut Graph, a: &[Vec<ExprId>]) -> ExprId {
    let n = a.len();
    // p holds the coefficients of det(xI − M) for the trailing principal block M, highest first.
    let last = a[n - 1][n - 1];
    let mut p = vec![g.int(1), g.neg(last)];
    for k in (0..n - 1).rev() {
        let m = n - 1 - k; // size of the trailing block A₁
        let row: Vec<ExprId> = (k + 1..n).map(|j| a[k][j]).collect();
        let mut v: Vec<ExprId> = (k + 1..n).map(|i| a[i][k]).collect();
        // First column of T: 1, −a, then −R A₁^j C for j = 0..m−1.
        let mut column = vec![g.int(1), g.neg(a[k][k])];
        for j in 0..m {
            let dot: Vec<ExprId> = row.iter().zip(&v).map(|(&r, &c)| g.mul(&[r, c])).collect();
            let dot = g.add(&dot);
            column.push(g.neg(dot));
            if j + 1 < m {
                v = (0..m)
                    .map(|i| {
                        let t: Vec<ExprId> =
                            (0..m).map(|l| g.mul(&[a[k + 1 + i][k + 1 + l], v[l]])).collect();
                        g.add(&t)
                    })
                    .collect();
            }
        }
        // p ← T·p, T being (m+2)×(m+1) lower-triangular Toeplitz.
        p = (0..m + 2)
            .map(|i| {
                let t: Vec<ExprId> =
                    (0..=i.min(m)).map(|l| g.mul(&[column[i - l], p[l]])).collect();
                g.add(&t)
            })
            .collect();
    }
    // det(xI − A) at x = 0 is (−1)ⁿ det A.
    if n % 2 == 0 {
        p[n]
    } else {
        g.neg(p[n])
    }
}
