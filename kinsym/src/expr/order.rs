//! A structural total order on expressions that does not depend on arena ids.
//!
//! Ids order nodes by creation, which depends on the history of the graph. Printers and the
//! normal form need an order that depends only on the expressions themselves, so that the same
//! input prints the same text whatever was built before it. Symbols compare by name with
//! natural numbering (`q2 < q10`); products compare by their non-constant factors first, so
//! terms of a sum come out in polynomial order (`r1 sin q2`, `r2 sin q3`, …).

use std::cmp::Ordering;

use super::{ExprId, Graph, Node};

impl Graph {
    /// Compares two expressions structurally (independently of their ids).
    pub fn cmp_structural(&self, a: ExprId, b: ExprId) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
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
    fn term_parts(&self, id: ExprId) -> (Vec<ExprId>, Option<&crate::number::Rational>) {
        match self.node(id) {
            Node::Mul(factors) => {
                let (coef, rest) = match self.node(factors[0]) {
                    Node::Const(c) => (Some(c), &factors[1..]),
                    _ => (None, &factors[..]),
                };
                let mut rest = rest.to_vec();
                rest.sort_by(|&x, &y| self.cmp_factor(x, y));
                (rest, coef)
            }
            Node::Const(c) => (Vec::new(), Some(c)),
            _ => (vec![id], None),
        }
    }

    fn cmp_factor_lists(&self, a: &[ExprId], b: &[ExprId]) -> Ordering {
        for (&x, &y) in a.iter().zip(b) {
            let o = self.cmp_factor(x, y);
            if o != Ordering::Equal {
                return o;
            }
        }
        a.len().cmp(&b.len())
    }

    /// Order of single factors: a power compares by its base first, then its exponent.
    fn cmp_factor(&self, a: ExprId, b: ExprId) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let split = |id: ExprId| match self.node(id) {
            Node::Pow(base, e) => (*base, *e),
            _ => (id, 1),
        };
        let ((ba, ea), (bb, eb)) = (split(a), split(b));
        self.cmp_atom(ba, bb).then(ea.cmp(&eb))
    }

    /// Order of bases: constants, symbols, functions, sums.
    fn cmp_atom(&self, a: ExprId, b: ExprId) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let rank = |n: &Node| match n {
            Node::Const(_) => 0,
            Node::Sym(_) => 1,
            Node::Func(..) => 2,
            Node::Pow(..) => 3,
            Node::Mul(_) => 4,
            Node::Add(_) => 5,
        };
        let (na, nb) = (self.node(a), self.node(b));
        rank(na).cmp(&rank(nb)).then_with(|| match (na, nb) {
            (Node::Const(x), Node::Const(y)) => x.cmp(y),
            (Node::Sym(x), Node::Sym(y)) => natural_cmp(self.symbol_name(*x), self.symbol_name(*y)),
            (Node::Func(f, x), Node::Func(g, y)) => self.cmp_structural(*x, *y).then(f.cmp(g)),
            (Node::Add(x), Node::Add(y)) => {
                let mut x = x.to_vec();
                let mut y = y.to_vec();
                x.sort_by(|&p, &q| self.cmp_structural(p, q));
                y.sort_by(|&p, &q| self.cmp_structural(p, q));
                for (&p, &q) in x.iter().zip(&y) {
                    let o = self.cmp_structural(p, q);
                    if o != Ordering::Equal {
                        return o;
                    }
                }
                x.len().cmp(&y.len())
            }
            _ => self.cmp_structural(a, b),
        })
    }

    /// `ids` sorted structurally (the order printers use for the terms of a sum).
    pub fn sorted_structurally(&self, ids: &[ExprId]) -> Vec<ExprId> {
        let mut v = ids.to_vec();
        v.sort_by(|&a, &b| self.cmp_structural(a, b));
        v
    }
}

/// Compares names so that embedded numbers order by value: `q2 < q10`, `r1 < r2 < s1`.
pub fn natural_cmp(a: &str, b: &str) -> Ordering {
    let split = |s: &str| {
        let digits_at = s.trim_end_matches(|c: char| c.is_ascii_digit()).len();
        let (head, tail) = s.split_at(digits_at);
        (head.to_owned(), tail.parse::<u128>().ok(), s.to_owned())
    };
    let (ha, na, sa) = split(a);
    let (hb, nb, sb) = split(b);
    ha.cmp(&hb).then(na.cmp(&nb)).then(sa.cmp(&sb))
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
}
