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
            let lower = graph.pow(base, n.saturating_sub(1)).unwrap_or(zero);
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
    fn second_sweep_through_lets_gives_second_derivatives() {
        let mut g = Graph::new();
        let e = crate::parse::parse(&mut g, "sin(x*y)^2*cos(x+y) + x^3*y").unwrap();
        let vars: Vec<SymbolId> = ["x", "y"].iter().map(|n| g.symbol_id(n)).collect();
        let first = gradient_shared(&mut g, e, &vars);
        // ∂²e/∂x∂y from a sweep over the shared ∂e/∂y, against forward mode twice.
        let second = gradient_through_lets(&mut g, first.entries[1], &vars, &first.lets);
        let mut lets = first.lets.clone();
        lets.extend(second.lets.iter().copied());
        let mut entry = second.entries[0];
        for _ in 0..lets.len() + 1 {
            entry = g.substitute(entry, &lets);
        }
        let dy = diff(&mut g, e, vars[1]);
        let dxdy = diff(&mut g, dy, vars[0]);
        let at = [("x", 0.4), ("y", -1.3)];
        let (a, b) = (
            crate::tape::evaluate(&g, entry, &at).unwrap(),
            crate::tape::evaluate(&g, dxdy, &at).unwrap(),
        );
        assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()), "{a} vs {b}");
    }

    #[test]
    fn reverse_mode_gradient_equals_forward_derivatives() {
        let mut g = Graph::new();
        let e =
            crate::parse::parse(&mut g, "sin(x*y)^2*cos(x+z) + sqrt(1 + x^2*y^2)*exp(z) - x*y*z")
                .unwrap();
        let vars: Vec<SymbolId> = ["x", "y", "z"].iter().map(|n| g.symbol_id(n)).collect();
        let shared = gradient_shared(&mut g, e, &vars);
        // Substitute the bound adjoints back (later lets may use earlier ones) and compare.
        for (i, &v) in vars.iter().enumerate() {
            let mut entry = shared.entries[i];
            for _ in 0..shared.lets.len() + 1 {
                entry = g.substitute(entry, &shared.lets);
            }
            let forward = diff(&mut g, e, v);
            let program_free =
                crate::tape::evaluate(&g, entry, &[("x", 0.3), ("y", -0.7), ("z", 1.1)]);
            let reference =
                crate::tape::evaluate(&g, forward, &[("x", 0.3), ("y", -0.7), ("z", 1.1)]);
            let (a, b) = (program_free.unwrap(), reference.unwrap());
            assert!((a - b).abs() < 1e-13 * (1.0 + b.abs()), "∂/∂{i}: {a} vs {b}");
        }
    }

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

/// A reverse-mode gradient: the entries and the `let` bindings they refer to.
#[derive(Clone, Debug)]
pub struct SharedGradient {
    /// ∂e/∂vᵢ for each variable, in terms of the bound symbols.
    pub entries: Vec<ExprId>,
    /// Symbols standing for adjoints, each with its expression (possibly using earlier ones).
    pub lets: Vec<(SymbolId, ExprId)>,
}

/// All partial derivatives of `e` at once, by reverse accumulation (the adjoint method): the
/// cost is a small multiple of the size of `e`, whatever the number of variables, where
/// [`diff`] costs about that size per variable. Each adjoint is bound to a fresh symbol
/// (`__adj…`) so that every term it feeds shares it; lower the result with
/// [`crate::lower::lower_with_lets`]. For any other use, [`diff`] gives plain expressions.
pub fn gradient_shared(graph: &mut Graph, e: ExprId, vars: &[SymbolId]) -> SharedGradient {
    gradient_through_lets(graph, e, vars, &[])
}

/// [`gradient_shared`] of an expression that itself uses let-bound symbols (such as a
/// gradient from an earlier sweep): each bound symbol is differentiated through its
/// expression, so second derivatives stay shared too. The returned `lets` are only the new
/// bindings; the caller keeps the old ones.
pub fn gradient_through_lets(
    graph: &mut Graph,
    e: ExprId,
    vars: &[SymbolId],
    bound: &[(SymbolId, ExprId)],
) -> SharedGradient {
    let bound: rustc_hash::FxHashMap<SymbolId, ExprId> = bound.iter().copied().collect();
    let bound_expr =
        |graph: &Graph, id: ExprId| graph.as_sym(id).and_then(|s| bound.get(&s).copied());
    // The nodes below e, following bound symbols into their expressions; a bound expression
    // was built before its symbol, so ids still order children first.
    let mut seen = rustc_hash::FxHashSet::default();
    let mut stack = vec![e];
    while let Some(id) = stack.pop() {
        if !seen.insert(id) {
            continue;
        }
        match bound_expr(graph, id) {
            Some(x) => stack.push(x),
            None => stack.extend(graph.node(id).children()),
        }
    }
    let mut order: Vec<ExprId> = seen.into_iter().collect();
    order.sort_unstable();
    // Which nodes depend on a variable at all: only those receive adjoint contributions.
    let mut depends = rustc_hash::FxHashSet::default();
    for &id in &order {
        let d = match (graph.node(id), bound_expr(graph, id)) {
            (_, Some(x)) => depends.contains(&x),
            (Node::Sym(s), None) => vars.contains(s),
            (n, None) => n.children().iter().any(|c| depends.contains(c)),
        };
        if d {
            depends.insert(id);
        }
    }
    let one = graph.int(1);
    let mut contributions: rustc_hash::FxHashMap<ExprId, Vec<ExprId>> = Default::default();
    contributions.insert(e, vec![one]);
    let mut adjoint_of_symbol: rustc_hash::FxHashMap<SymbolId, ExprId> = Default::default();
    let mut lets = Vec::new();
    for &id in order.iter().rev() {
        let Some(parts) = contributions.remove(&id) else { continue };
        let sum = graph.add(&parts);
        let node = graph.node(id).clone();
        // Bind non-trivial adjoints that feed several children, so they are computed once.
        let feeds = node.children().iter().filter(|c| depends.contains(c)).count();
        let adj = if feeds > 1 && !matches!(graph.node(sum), Node::Const(_) | Node::Sym(_)) {
            // A fresh name for every binding: several sweeps over shared nodes must not collide.
            let s = graph.symbol_id(&format!("__adj{}", graph.symbol_count()));
            lets.push((s, sum));
            graph.sym(s)
        } else {
            sum
        };
        let mut push = |graph: &mut Graph, child: ExprId, factors: &[ExprId]| {
            if depends.contains(&child) {
                let mut all = vec![adj];
                all.extend_from_slice(factors);
                let c = graph.mul(&all);
                contributions.entry(child).or_default().push(c);
            }
        };
        if let Some(x) = bound_expr(graph, id) {
            push(graph, x, &[]);
            continue;
        }
        match node {
            Node::Const(_) => {}
            Node::Sym(s) => {
                adjoint_of_symbol.insert(s, adj);
            }
            Node::Add(terms) => {
                for &t in terms.iter() {
                    push(graph, t, &[]);
                }
            }
            Node::Mul(factors) => {
                for (i, &f) in factors.iter().enumerate() {
                    let others: Vec<ExprId> = factors
                        .iter()
                        .enumerate()
                        .filter(|&(j, _)| j != i)
                        .map(|(_, &x)| x)
                        .collect();
                    push(graph, f, &others);
                }
            }
            Node::Pow(base, n) => {
                let lower = graph.pow(base, n - 1).unwrap_or(base);
                let k = graph.int(i64::from(n));
                push(graph, base, &[k, lower]);
            }
            Node::Func(f, u) => {
                let outer = match f {
                    Func::Sin => graph.cos(u),
                    Func::Cos => {
                        let s = graph.sin(u);
                        graph.neg(s)
                    }
                    Func::Sqrt => {
                        let root = graph.sqrt(u);
                        let inv = graph.pow(root, -1).unwrap_or(root);
                        graph.scale_by(Rational::new(1, 2).unwrap_or(Rational::ONE), inv)
                    }
                    Func::Exp => graph.func(Func::Exp, u),
                    Func::Ln => graph.pow(u, -1).unwrap_or(u),
                    Func::Abs => graph.func(Func::Sign, u),
                    Func::Sign => continue,
                };
                push(graph, u, &[outer]);
            }
        }
    }
    let zero = graph.int(0);
    let entries = vars.iter().map(|v| adjoint_of_symbol.get(v).copied().unwrap_or(zero)).collect();
    SharedGradient { entries, lets }
}
