//! Expressions shared by the symbolic benches and the tests that check them: the planar 3R
//! quantities of the paper and a stress family of symbolic determinants.

use kinsym::expr::{ExprId, Graph};
use kinsym::matrix::{berkowitz_det, Minors};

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

/// All maximal minors of [`trig_matrix`] by kinsym's memoised Laplace expansion
/// ([`kinsym::matrix::Minors`]): O(n·2ⁿ) nodes against the n!·n of a tree.
pub fn minors(g: &mut Graph, rows: usize) -> Vec<ExprId> {
    let entry = trig_matrix(g, rows);
    let mut table = Minors::new(entry);
    (0..=rows)
        .map(|skip| {
            let cols: Vec<usize> = (0..=rows).filter(|&c| c != skip).collect();
            table.minor(g, &cols)
        })
        .collect()
}

/// All maximal minors of [`trig_matrix`] by Berkowitz's division-free algorithm
/// ([`kinsym::matrix::berkowitz_det`]), O(n⁴) nodes per determinant.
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
