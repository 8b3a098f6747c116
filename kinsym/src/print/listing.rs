//! The let-form listing: a big DAG printed so that its sharing stays visible.
//!
//! Printing a DAG as a tree repeats every shared subexpression at each use, which hides the
//! structure and can grow exponentially. The listing instead names each node that has more than
//! one parent (or whose inline text would be big) as a temporary `tN = …`, defined before its
//! first use, and prints the outputs in terms of them. Numbers come from a depth-first walk of
//! the outputs in the order given, children in structural order and before their parents, so the
//! text depends only on the expressions, never on ids or on a hash map's iteration order.

use std::fmt::Write;

use super::{unicode, Printer};
use crate::expr::{ExprId, Graph, Node};

/// A node whose inline tree, counting temporaries as one node, has more nodes than this gets a
/// temporary even when it has a single parent, so that no line of a listing grows without bound.
const BIG: usize = 40;

/// Prints `outputs` as a let-form listing in the Unicode notation, one definition a line:
/// temporaries `t1 = …`, `t2 = …` for the shared (or big) subexpressions, children first, then
/// `name = …` for each output in order.
///
/// Constants and symbols are never temporaries. An output that is itself shared prints as its
/// temporary (`n1 = t3`). Temporaries are named `tN` whatever the symbols are called, so a
/// symbol named like one makes the listing ambiguous.
///
/// # Example
/// ```
/// use kinsym::{print, Graph};
/// let mut g = Graph::new();
/// let (q2, r1, r2) = (g.symbol("q2"), g.symbol("r1"), g.symbol("r2"));
/// let s2 = g.sin(q2);
/// let (a, b) = (g.mul(&[r1, s2]), g.mul(&[r2, s2]));
/// let text = print::listing(&g, &[("a", a), ("b", b)]);
/// assert_eq!(text, "t1 = sin q2\na = r1 t1\nb = r2 t1\n");
/// ```
pub fn listing(graph: &Graph, outputs: &[(&str, ExprId)]) -> String {
    let roots: Vec<ExprId> = outputs.iter().map(|&(_, id)| id).collect();
    let mut numbering = Numbering {
        graph,
        uses: vec![0; graph.len()],
        size: vec![0; graph.len()],
        visited: vec![false; graph.len()],
        names: vec![None; graph.len()],
        order: Vec::new(),
    };
    for id in graph.reachable(&roots) {
        for &child in graph.node(id).children() {
            numbering.uses[child.index()] += 1;
        }
    }
    for &root in &roots {
        numbering.uses[root.index()] += 1;
    }
    for &root in &roots {
        numbering.visit(root, true);
    }
    let printer = Printer { names: &numbering.names, ..Printer::new(graph, &unicode::STYLE) };
    let mut out = String::new();
    for (k, &id) in numbering.order.iter().enumerate() {
        let definition = Printer { expand: Some(id), ..printer }.expr(id);
        let _ = writeln!(out, "t{} = {definition}", k + 1);
    }
    for &(name, id) in outputs {
        let _ = writeln!(out, "{name} = {}", printer.expr(id));
    }
    out
}

/// The state of the walk that picks and numbers the temporaries; every table is indexed by id.
struct Numbering<'a> {
    graph: &'a Graph,
    /// How many parents (plus output slots) use each node.
    uses: Vec<u32>,
    /// The inline size of each visited node, 1 for a temporary.
    size: Vec<usize>,
    visited: Vec<bool>,
    /// The temporary number of each node, from 1.
    names: Vec<Option<u32>>,
    /// The temporaries in definition order.
    order: Vec<ExprId>,
}

impl Numbering<'_> {
    fn visit(&mut self, id: ExprId, is_output: bool) {
        if std::mem::replace(&mut self.visited[id.index()], true) {
            return;
        }
        let node = self.graph.node(id);
        if matches!(node, Node::Const(_) | Node::Sym(_)) {
            self.size[id.index()] = 1;
            return;
        }
        let children = self.graph.sorted_structurally(node.children());
        for &child in &children {
            self.visit(child, false);
        }
        let size = 1 + children.iter().map(|c| self.size[c.index()]).sum::<usize>();
        // An output gets its own line anyway, so only sharing makes it a temporary.
        if self.uses[id.index()] > 1 || (!is_output && size > BIG) {
            self.order.push(id);
            self.names[id.index()] = Some(self.order.len() as u32);
            self.size[id.index()] = 1;
        } else {
            self.size[id.index()] = size;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures;
    use super::*;

    #[test]
    fn shared_factors_of_the_planar_3r_null_space() {
        let mut g = Graph::new();
        let n_j = fixtures::planar_3r_n_j(&mut g);
        let outputs: Vec<(&str, ExprId)> = ["n1", "n2", "n3"].into_iter().zip(n_j).collect();
        insta::assert_snapshot!(listing(&g, &outputs), @r"
        t1 = sin q3
        t2 = sin(q2+q3)
        n1 = r2 r3 t1
        n2 = −r3 (r1 t2 + r2 t1)
        n3 = r1 (r2 sin q2 + r3 t2)
        ");
    }

    /// An output that another output uses, and an output listed twice, print as temporaries.
    #[test]
    fn shared_outputs_become_temporaries() {
        let mut g = Graph::new();
        let (x, y) = (g.symbol("x"), g.symbol("y"));
        let sum = g.add(&[x, y]);
        let square = g.pow(sum, 2).unwrap();
        let text = listing(&g, &[("s", sum), ("p", square), ("again", square)]);
        insta::assert_snapshot!(text, @r"
        t1 = x + y
        t2 = t1²
        s = t1
        p = t2
        again = t2
        ");
    }

    /// A long chain that shares nothing is cut into temporaries of bounded size, and nothing
    /// is lost on the way.
    #[test]
    fn big_subtrees_get_temporaries() {
        let mut g = Graph::new();
        let q = g.symbol("q");
        let mut e = q;
        for _ in 0..30 {
            let s = g.sin(e);
            e = g.add(&[s, q]);
        }
        let text = listing(&g, &[("e", e)]);
        let sines_per_line: Vec<usize> = text.lines().map(|l| l.matches("sin").count()).collect();
        assert_eq!(sines_per_line, [14, 13, 3], "{text}");
        assert!(sines_per_line.iter().all(|&n| 2 * n <= BIG), "{text}");
    }

    /// Numbering follows the structure: the same outputs built in another order, with
    /// unrelated nodes in between, give the same text.
    #[test]
    fn numbering_does_not_depend_on_construction_history() {
        let build = |reverse: bool| {
            let mut g = Graph::new();
            if reverse {
                let z = g.symbol("z");
                let _ = g.cos(z);
            }
            let (q1, q2) = (g.symbol("q1"), g.symbol("q2"));
            let (s1, s2) = if reverse {
                let s2 = g.sin(q2);
                (g.sin(q1), s2)
            } else {
                (g.sin(q1), g.sin(q2))
            };
            let (a, b) = (g.mul(&[s1, s2]), g.add(&[s1, s2]));
            let c = g.mul(&[a, b]);
            listing(&g, &[("a", a), ("c", c)])
        };
        assert_eq!(build(false), build(true));
        insta::assert_snapshot!(build(false), @r"
        t1 = sin q1
        t2 = sin q2
        a = t1 t2
        c = t1 t2 (t1 + t2)
        ");
    }
}
