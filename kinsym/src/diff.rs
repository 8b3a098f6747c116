//! Symbolic partial derivatives on the DAG.
//!
//! `diff` walks the nodes reachable from the expression once, children first, so the derivative
//! of a node shared by many parents is computed once. Results are memoised in the graph per
//! (expression, variable), so differentiating every entry of a Jacobian row, or the same
//! expression twice, reuses earlier work. The output is built with the graph's smart
//! constructors and is not simplified; [`crate::simplify`] brings it to normal form.

use crate::expr::{ExprId, Func, Graph, Node, SymbolId};
use crate::number::Rational;

/// `∂e/∂wrt`.
#[must_use]
pub fn diff(graph: &mut Graph, e: ExprId, wrt: SymbolId) -> ExprId {
    if let Some(&d) = graph.diff_memo.get(&(e, wrt)) {
        return d;
    }
    let zero = graph.int(0);
    for id in graph.reachable(&[e]) {
        if graph.diff_memo.contains_key(&(id, wrt)) {
            continue;
        }
        let d = derivative_of_node(graph, id, wrt, zero);
        graph.diff_memo.insert((id, wrt), d);
    }
    graph.diff_memo[&(e, wrt)]
}

/// The derivative of one node, its children's derivatives being memoised already.
fn derivative_of_node(graph: &mut Graph, id: ExprId, wrt: SymbolId, zero: ExprId) -> ExprId {
    let d = |graph: &Graph, c: ExprId| graph.diff_memo[&(c, wrt)];
    match graph.node(id).clone() {
        Node::Const(_) => zero,
        Node::Sym(s) => graph.int(i64::from(s == wrt)),
        Node::Add(terms) => {
            let ds: Vec<ExprId> =
                terms.iter().map(|&t| d(graph, t)).filter(|&x| x != zero).collect();
            graph.add(&ds)
        }
        Node::Mul(factors) => {
            // Product rule: Σᵢ ∂fᵢ · Πⱼ≠ᵢ fⱼ, over the factors that depend on `wrt`.
            let mut terms = Vec::new();
            for (i, &f) in factors.iter().enumerate() {
                let df = d(graph, f);
                if df == zero {
                    continue;
                }
                let mut rest: Vec<ExprId> =
                    factors.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, &x)| x).collect();
                rest.push(df);
                terms.push(graph.mul(&rest));
            }
            graph.add(&terms)
        }
        Node::Pow(base, n) => {
            let db = d(graph, base);
            if db == zero {
                return zero;
            }
            // The base of a Pow node is never a constant, so base^(n−1) cannot fail.
            let lower = graph.pow(base, n - 1).unwrap_or(zero);
            let k = graph.int(i64::from(n));
            graph.mul(&[k, lower, db])
        }
        Node::Func(f, u) => {
            let du = d(graph, u);
            if du == zero {
                return zero;
            }
            let outer = match f {
                Func::Sin => graph.cos(u),
                Func::Cos => {
                    let s = graph.sin(u);
                    graph.neg(s)
                }
                Func::Sqrt => {
                    // d√u = du / (2√u); √u is a Func node, never a constant zero.
                    let root = graph.sqrt(u);
                    let inv = graph.pow(root, -1).unwrap_or(zero);
                    graph.scale_by(Rational::new(1, 2).unwrap_or(Rational::ONE), inv)
                }
                Func::Exp => graph.func(Func::Exp, u),
                Func::Ln => graph.pow(u, -1).unwrap_or(zero),
                Func::Abs => graph.func(Func::Sign, u),
                Func::Sign => return zero,
            };
            graph.mul(&[outer, du])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_of_elementary_functions() {
        let mut g = Graph::new();
        let x = g.symbol("x");
        let xs = g.symbol_id("x");
        let s = g.sin(x);
        let c = g.cos(x);
        assert_eq!(diff(&mut g, s, xs), c);
        let x3 = g.pow(x, 3).unwrap();
        let d = diff(&mut g, x3, xs);
        let x2 = g.pow(x, 2).unwrap();
        let three = g.int(3);
        assert_eq!(d, g.mul(&[three, x2]));
        let y = g.symbol_id("y");
        assert_eq!(diff(&mut g, x3, y), g.int(0));
    }
}
