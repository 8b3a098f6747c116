//! Criterion benches of the symbolic core: building, differentiating and simplifying the planar
//! 3R quantities of the paper, and a stress case (the 6×6 minors of a symbolic 6×7 matrix of
//! trigonometric entries) that shows the DAG stays polynomial in size.

use std::hint::black_box;

use criterion::{criterion_main, Criterion};
use kinsym::expr::{ExprId, Graph};
use kinsym::simplify;

/// The planar 3R wrist point with symbolic lengths: returns (graph, J entries, n_J, G, ∂G/∂q).
fn planar3r(g: &mut Graph) -> (Vec<ExprId>, Vec<ExprId>, ExprId, Vec<ExprId>) {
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

/// The 6×6 minors of a 6×7 matrix with entries `r_ij cos(q_j + q_i)`-style trig expressions,
/// by Laplace expansion along rows with memoisation over column subsets.
pub fn minors_6x7(g: &mut Graph) -> Vec<ExprId> {
    let q: Vec<ExprId> = (1..=7).map(|i| g.symbol(&format!("q{i}"))).collect();
    let mut entry = vec![vec![g.int(0); 7]; 6];
    for (i, row) in entry.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            let r = g.symbol(&format!("a{i}{j}"));
            let angle = g.add(&[q[j], q[(j + i) % 7]]);
            let t = if (i + j) % 2 == 0 { g.cos(angle) } else { g.sin(angle) };
            *e = g.mul(&[r, t]);
        }
    }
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
        let cols: Vec<usize> = (0..7).filter(|c| mask & (1 << c) != 0).collect();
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
    (0..7).map(|skip| det(g, &entry, 0x7f & !(1 << skip), &mut memo)).collect()
}

fn bench(c: &mut Criterion) {
    c.bench_function("symbolic/planar3r/build_and_diff", |b| {
        b.iter(|| {
            let mut g = Graph::new();
            black_box(planar3r(&mut g));
        })
    });
    c.bench_function("symbolic/planar3r/simplify_all", |b| {
        b.iter(|| {
            let mut g = Graph::new();
            let (jac, nj, big_g, dg) = planar3r(&mut g);
            for e in jac.iter().chain(&nj).chain(std::iter::once(&big_g)).chain(&dg) {
                black_box(simplify::simplify(&mut g, *e).unwrap());
            }
        })
    });
    c.bench_function("symbolic/planar3r/display_all", |b| {
        b.iter(|| {
            let mut g = Graph::new();
            let (jac, nj, big_g, dg) = planar3r(&mut g);
            for e in jac.iter().chain(&nj).chain(std::iter::once(&big_g)).chain(&dg) {
                black_box(simplify::display(&mut g, *e).unwrap());
            }
        })
    });
    {
        let mut g = Graph::new();
        let minors = minors_6x7(&mut g);
        eprintln!("stress: 7 minors of a 6x7 trig matrix: DAG of {} nodes", g.dag_size(&minors));
    }
    c.bench_function("symbolic/stress/minors_6x7_build", |b| {
        b.iter(|| {
            let mut g = Graph::new();
            black_box(minors_6x7(&mut g));
        })
    });
}

// criterion_group! defines an undocumented function.
#[allow(missing_docs, reason = "generated by criterion_group!")]
mod group {
    criterion::criterion_group!(benches, super::bench);
}
use group::benches;
criterion_main!(benches);
