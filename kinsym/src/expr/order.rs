//! A structural total order on expressions that does not depend on arena ids.
//!
//! Ids order nodes by creation, which depends on the history of the graph. Printers and the
//! normal form need an order that depends only on the expressions themselves, so that the same
//! input prints the same text whatever was built before it. Symbols compare by name with
//! natural numbering (`q2 < q10`); products compare by their non-constant factors first, so
//! terms of a sum come out in polynomial order (`r1 sin q2`, `r2 sin q3`, …).

use std::cmp::Ordering;

use rustc_hash::FxHashMap;

use super::{ExprId, Graph, Node};

/// Comparisons made before [`Comparison`] starts memoising: ordinary expressions compare in
/// far fewer, but a DAG with deep sharing compares the same pairs of subexpressions (and sorts
/// the same sums) exponentially often without a memo, which made the printer and the normal
/// form run for minutes on fuzzed input.
const UNMEMOISED_STEPS: usize = 4_096;

impl Graph {
    /// Compares two expressions structurally (independently of their ids).
    pub fn cmp_structural(&self, a: ExprId, b: ExprId) -> Ordering {
        Comparison::new(self).structural(a, b)
    }

    /// The position of the structurally first of `ids` (`None` for none), by one comparison
    /// that shares its memo across the candidates.
    pub fn first_structurally(&self, ids: &[ExprId]) -> Option<usize> {
        // Memoised from the start: every candidate is compared, so each product's factors
        // are sorted once instead of once per comparison.
        let mut cmp = Comparison { memo: Some(Memo::default()), ..Comparison::new(self) };
        let mut best: Option<usize> = None;
        for (i, &id) in ids.iter().enumerate() {
            if best.is_none_or(|b| cmp.structural(id, ids[b]) == Ordering::Less) {
                best = Some(i);
            }
        }
        best
    }

    /// `ids` sorted structurally (the order printers use for the terms of a sum).
    pub fn sorted_structurally(&self, ids: &[ExprId]) -> Vec<ExprId> {
        let mut cmp = Comparison::new(self);
        let mut v = ids.to_vec();
        v.sort_by(|&a, &b| cmp.structural(a, b));
        v
    }
}

/// One structural comparison (or one sort), memoised once it has taken many steps. The memo
/// only caches a pure function, so the order is the same with or without it.
struct Comparison<'g> {
    graph: &'g Graph,
    /// Comparisons made so far.
    steps: usize,
    /// After how many comparisons to start memoising.
    memo_after: usize,
    memo: Option<Memo>,
}

#[derive(Default)]
struct Memo {
    pairs: FxHashMap<(ExprId, ExprId), Ordering>,
    sorted_terms: FxHashMap<ExprId, Vec<ExprId>>,
    sorted_factors: FxHashMap<ExprId, Vec<ExprId>>,
}

impl<'g> Comparison<'g> {
    fn new(graph: &'g Graph) -> Self {
        Comparison { graph, steps: 0, memo_after: UNMEMOISED_STEPS, memo: None }
    }

    fn structural(&mut self, a: ExprId, b: ExprId) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        self.steps += 1;
        if self.memo.is_none() && self.steps > self.memo_after {
            self.memo = Some(Memo::default());
        }
        if let Some(&o) = self.memo.as_ref().and_then(|m| m.pairs.get(&(a, b))) {
            return o;
        }
        let o = self.structural_uncached(a, b);
        if let Some(m) = &mut self.memo {
            m.pairs.insert((a, b), o);
        }
        o
    }

    fn structural_uncached(&mut self, a: ExprId, b: ExprId) -> Ordering {
        let (fa, ca) = self.term_parts(a);
        let (fb, cb) = self.term_parts(b);
        self.cmp_factor_lists(&fa, &fb).then_with(|| match (ca, cb) {
            (Some(x), Some(y)) => x.cmp(y),
            (None, Some(y)) => crate::number::Rational::ONE.cmp(y),
            (Some(x), None) => x.cmp(&crate::number::Rational::ONE),
            (None, None) => Ordering::Equal,
        })
    }

    /// The non-constant factors of a term, structurally sorted, and its constant coefficient.
    fn term_parts(&mut self, id: ExprId) -> (Vec<ExprId>, Option<&'g crate::number::Rational>) {
        let graph = self.graph;
        match graph.node(id) {
            Node::Mul(factors) => {
                let (coef, rest) = match graph.node(factors[0]) {
                    Node::Const(c) => (Some(c), &factors[1..]),
                    _ => (None, &factors[..]),
                };
                if let Some(sorted) = self.memo.as_ref().and_then(|m| m.sorted_factors.get(&id)) {
                    return (sorted.clone(), coef);
                }
                let mut rest = rest.to_vec();
                rest.sort_by(|&x, &y| self.cmp_factor(x, y));
                if let Some(m) = &mut self.memo {
                    m.sorted_factors.insert(id, rest.clone());
                }
                (rest, coef)
            }
            Node::Const(c) => (Vec::new(), Some(c)),
            _ => (vec![id], None),
        }
    }

    fn cmp_factor_lists(&mut self, a: &[ExprId], b: &[ExprId]) -> Ordering {
        for (&x, &y) in a.iter().zip(b) {
            let o = self.cmp_factor(x, y);
            if o != Ordering::Equal {
                return o;
            }
        }
        a.len().cmp(&b.len())
    }

    /// Order of single factors: a power compares by its base first, then its exponent.
    fn cmp_factor(&mut self, a: ExprId, b: ExprId) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let graph = self.graph;
        let split = |id: ExprId| match graph.node(id) {
            Node::Pow(base, e) => (*base, *e),
            _ => (id, 1),
        };
        let ((ba, ea), (bb, eb)) = (split(a), split(b));
        self.cmp_atom(ba, bb).then(ea.cmp(&eb))
    }

    /// The terms of a sum, structurally sorted.
    fn sorted_terms(&mut self, id: ExprId, terms: &[ExprId]) -> Vec<ExprId> {
        if let Some(sorted) = self.memo.as_ref().and_then(|m| m.sorted_terms.get(&id)) {
            return sorted.clone();
        }
        let mut v = terms.to_vec();
        v.sort_by(|&p, &q| self.structural(p, q));
        if let Some(m) = &mut self.memo {
            m.sorted_terms.insert(id, v.clone());
        }
        v
    }

    /// Order of bases: constants, symbols, functions, sums.
    fn cmp_atom(&mut self, a: ExprId, b: ExprId) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let graph = self.graph;
        let rank = |n: &Node| match n {
            Node::Const(_) => 0,
            Node::Sym(_) => 1,
            Node::Func(..) => 2,
            Node::Pow(..) => 3,
            Node::Mul(_) => 4,
            Node::Add(_) => 5,
        };
        let (na, nb) = (graph.node(a), graph.node(b));
        rank(na).cmp(&rank(nb)).then_with(|| match (na, nb) {
            (Node::Const(x), Node::Const(y)) => x.cmp(y),
            (Node::Sym(x), Node::Sym(y)) => {
                natural_cmp(graph.symbol_name(*x), graph.symbol_name(*y))
            }
            (Node::Func(f, x), Node::Func(g, y)) => self.structural(*x, *y).then(f.cmp(g)),
            (Node::Add(x), Node::Add(y)) => {
                let x = self.sorted_terms(a, x);
                let y = self.sorted_terms(b, y);
                for (&p, &q) in x.iter().zip(&y) {
                    let o = self.structural(p, q);
                    if o != Ordering::Equal {
                        return o;
                    }
                }
                x.len().cmp(&y.len())
            }
            _ => self.structural(a, b),
        })
    }
}

/// Compares names so that embedded numbers order by value: `q2 < q10`, `r1 < r2 < s1`.
pub(crate) fn natural_cmp(a: &str, b: &str) -> Ordering {
    // Without allocating: printers and normal forms compare names very often.
    fn split(s: &str) -> (&str, &str) {
        let digits_at = s.bytes().rposition(|b| !b.is_ascii_digit()).map_or(0, |i| i + 1);
        s.split_at(digits_at)
    }
    let number = |tail: &str| tail.parse::<u128>().ok();
    let (ha, ta) = split(a);
    let (hb, tb) = split(b);
    ha.cmp(hb).then_with(|| number(ta).cmp(&number(tb))).then_with(|| a.cmp(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_independent_of_creation_history() {
        let build = |reverse: bool| {
            let mut g = Graph::new();
            let names = if reverse { ["q10", "q2", "r1"] } else { ["r1", "q2", "q10"] };
            for n in names {
                let _ = g.symbol(n);
            }
            let q2 = g.symbol("q2");
            let q10 = g.symbol("q10");
            let r1 = g.symbol("r1");
            let s = g.sin(q2);
            let t = g.mul(&[r1, s]);
            let mut v = vec![t, q10, q2];
            v = g.sorted_structurally(&v);
            v.iter().map(|&id| format!("{:?}", g.node(id)).len()).collect::<Vec<_>>()
        };
        assert_eq!(build(false), build(true));
        assert_eq!(natural_cmp("q2", "q10"), Ordering::Less);
        assert_eq!(natural_cmp("q", "q1"), Ordering::Less);
    }

    #[test]
    fn comparisons_of_deeply_shared_dags_are_memoised() {
        // Sums of products of the sums one level down, four levels deep: without a memo the
        // comparison re-sorts the same factor lists and sums at every visit, exponentially in
        // the depth (here 45k comparisons, 810k at five levels; a fuzzed input took 38 s);
        // with it, each pair and each list once (73).
        let mut g = Graph::new();
        let mut level: Vec<ExprId> = (0..4).map(|i| g.symbol(&format!("x{i}"))).collect();
        for _ in 0..4 {
            level = (0..4)
                .map(|i| {
                    let terms: Vec<ExprId> = (0..3)
                        .map(|j| g.mul(&[level[(i + j) % 4], level[(i + j + 1) % 4]]))
                        .collect();
                    g.add(&terms)
                })
                .collect();
        }
        let count = |memo_after: usize| {
            let mut cmp = Comparison { memo_after, ..Comparison::new(&g) };
            let order = cmp.structural(level[0], level[1]);
            (order, cmp.steps)
        };
        let (memoised, memo_steps) = count(0);
        let (plain, plain_steps) = count(usize::MAX);
        assert_eq!(memoised, plain, "the memo changes the cost, not the order");
        assert!(memo_steps < 500, "{memo_steps} comparisons with the memo");
        assert!(plain_steps > 100 * memo_steps, "{plain_steps} vs {memo_steps}");
        // The default switches the memo on after UNMEMOISED_STEPS.
        let (default, default_steps) = count(UNMEMOISED_STEPS);
        assert_eq!(default, plain);
        assert!(default_steps < UNMEMOISED_STEPS + 500, "{default_steps}");
    }

    #[test]
    fn memoised_sorting_agrees_with_pairwise_comparison() {
        // 400 products of pseudo-random symbols: sorting them takes far more than
        // UNMEMOISED_STEPS comparisons, so the memo is used; each pairwise comparison is short
        // and is not memoised.
        let mut g = Graph::new();
        let mut state: u64 = 7;
        let mut next = |k: u64| {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            (state >> 33) % k
        };
        let terms: Vec<ExprId> = (0..400)
            .map(|_| {
                let factors: Vec<ExprId> = (0..1 + next(6))
                    .map(|_| {
                        let s = g.symbol(&format!("x{}", next(12)));
                        if next(3) == 0 {
                            g.sin(s)
                        } else {
                            s
                        }
                    })
                    .collect();
                g.mul(&factors)
            })
            .collect();
        let sorted = g.sorted_structurally(&terms);
        let mut pairwise = terms.clone();
        pairwise.sort_by(|&a, &b| g.cmp_structural(a, b));
        assert_eq!(sorted, pairwise);
        let first = g.first_structurally(&terms).map(|i| terms[i]);
        assert_eq!(first, sorted.first().copied());
    }
}
