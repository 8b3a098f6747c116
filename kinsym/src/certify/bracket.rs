//! Lie brackets of a law's columns and their component off the distribution, as expressions,
//! and the normal-form decision.
//!
//! With aᵢ = Nᵢ/d, ∂aⱼ/∂q = (∂Nⱼ/∂q)/d − Nⱼ·(∇d)ᵀ/d², so
//!
//! ```text
//! [aᵢ, aⱼ] = (∂aⱼ/∂q)·aᵢ − (∂aᵢ/∂q)·aⱼ
//!          = [Nᵢ, Nⱼ]/d² − (Nⱼ·(∇d·Nᵢ) − Nᵢ·(∇d·Nⱼ))/d³.
//! ```
//!
//! The second term is a combination of the columns, so it lies in D. A covector ν with
//! ν·Nₖ ≡ 0 for every k therefore sees only the first: ν·[aᵢ, aⱼ] = ν·[Nᵢ, Nⱼ]/d². The
//! component off D is decided on the numerators alone, Fₖᵢⱼ = νₖ·[Nᵢ, Nⱼ], with
//! [Nᵢ, Nⱼ] = (∂Nⱼ/∂q)·Nᵢ − (∂Nᵢ/∂q)·Nⱼ — a trigonometric polynomial whenever the Nᵢ and ν are,
//! so its normal form is exact, and no denominator is ever divided. Where d ≠ 0 and the
//! covectors ν₁ … ν_r are independent, D = ker C, so [aᵢ, aⱼ] ∈ D for every pair exactly when
//! every Fₖᵢⱼ vanishes there. The covectors are independent wherever d ≠ 0 (E = [J; C] is
//! regular) except for the pseudoinverse with r > 1, whose minor basis Z also degenerates where
//! det J_a = 0; that set has no interior, and D and the brackets are continuous wherever J has
//! full rank, so Fₖᵢⱼ ≡ 0 proves [aᵢ, aⱼ] ∈ D on the whole domain d ≠ 0. Conversely Fₖᵢⱼ ≠ 0 at
//! a point with d ≠ 0 puts [aᵢ, aⱼ] outside ker C ⊇ D there. The identity ν·Nₖ ≡ 0 that the
//! reduction rests on is checked by the normal form too.

use crate::expr::{ExprId, Graph, SymbolId};
use crate::simplify;

use super::columns::Columns;

/// The brackets of one law as expressions.
#[derive(Clone, Debug)]
pub(super) struct Brackets {
    /// The pairs (i, j), 0-based, i < j, in order.
    pub(super) pairs: Vec<(usize, usize)>,
    /// For each pair, Fₖ = νₖ·[Nᵢ, Nⱼ] for k = 1 … r.
    pub(super) off: Vec<Vec<ExprId>>,
    /// For each pair, [aᵢ, aⱼ] itself (n entries, with the denominators).
    pub(super) full: Vec<Vec<ExprId>>,
    /// νₖ·Nᵢ for every k and i: identically zero for a law whose columns lie in D.
    pub(super) annihilated: Vec<ExprId>,
}

/// [x, y] = (∂y/∂q)·x − (∂x/∂q)·y.
fn lie(graph: &mut Graph, joints: &[SymbolId], x: &[ExprId], y: &[ExprId]) -> Vec<ExprId> {
    (0..x.len())
        .map(|l| {
            let mut terms = Vec::with_capacity(2 * joints.len());
            for (p, &q) in joints.iter().enumerate() {
                let dy = crate::diff(graph, y[l], q);
                let dx = crate::diff(graph, x[l], q);
                let plus = graph.mul(&[dy, x[p]]);
                let minus = graph.mul(&[dx, y[p]]);
                terms.push(plus);
                terms.push(graph.neg(minus));
            }
            graph.add(&terms)
        })
        .collect()
}

/// Builds the brackets of every pair of columns; `None` if the denominator is the constant 0.
pub(super) fn brackets(
    graph: &mut Graph,
    joints: &[SymbolId],
    columns: &Columns,
) -> Option<Brackets> {
    let d = columns.denominator;
    let n_cols = columns.numerators.len();
    let inv2 = graph.pow(d, -2).ok()?;
    let inv3 = graph.pow(d, -3).ok()?;
    let grad_d: Vec<ExprId> = joints.iter().map(|&q| crate::diff(graph, d, q)).collect();
    let along: Vec<ExprId> =
        columns.numerators.iter().map(|ni| crate::matrix::dot(graph, &grad_d, ni)).collect();
    let mut out =
        Brackets { pairs: Vec::new(), off: Vec::new(), full: Vec::new(), annihilated: Vec::new() };
    for nu in &columns.covectors {
        for ni in &columns.numerators {
            let v = crate::matrix::dot(graph, nu, ni);
            out.annihilated.push(v);
        }
    }
    for i in 0..n_cols {
        for j in i + 1..n_cols {
            let (ni, nj) = (&columns.numerators[i], &columns.numerators[j]);
            let b = lie(graph, joints, ni, nj);
            let off: Vec<ExprId> =
                columns.covectors.iter().map(|nu| crate::matrix::dot(graph, nu, &b)).collect();
            let full: Vec<ExprId> = (0..b.len())
                .map(|l| {
                    let first = graph.mul(&[b[l], inv2]);
                    let a = graph.mul(&[nj[l], along[i]]);
                    let c = graph.mul(&[ni[l], along[j]]);
                    let diff = graph.sub(a, c);
                    let second = graph.mul(&[diff, inv3]);
                    graph.sub(first, second)
                })
                .collect();
            out.pairs.push((i, j));
            out.off.push(off);
            out.full.push(full);
        }
    }
    Some(out)
}

/// What the normal form says of a list of expressions.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum ZeroTest {
    /// Every one is identically zero; the largest normal form met had this many terms (0).
    AllZero,
    /// The expression at this index is not identically zero; its normal form has `terms`
    /// terms.
    NonZero {
        /// The index.
        index: usize,
        /// The terms of its normal form.
        terms: usize,
    },
    /// The normal form of the expression at this index exceeds the budget.
    TooLarge {
        /// The index.
        index: usize,
    },
}

/// Decides, expression by expression and within `budget` (charged for the work), whether
/// `exprs` all vanish identically.
pub(super) fn zero_test(
    graph: &mut Graph,
    exprs: &[ExprId],
    budget: &mut simplify::Budget,
) -> ZeroTest {
    let zero = graph.int(0);
    for (index, &e) in exprs.iter().enumerate() {
        if e == zero {
            continue;
        }
        match simplify::simplify_with_budget(graph, e, budget) {
            Ok(s) if s == zero => {}
            Ok(s) => {
                let terms = match graph.node(s) {
                    crate::expr::Node::Add(t) => t.len(),
                    _ => 1,
                };
                return ZeroTest::NonZero { index, terms };
            }
            // Too large, or a division by an expression that simplifies to zero: no answer.
            Err(_) => return ZeroTest::TooLarge { index },
        }
    }
    ZeroTest::AllZero
}
