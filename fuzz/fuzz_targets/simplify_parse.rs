//! `simplify ∘ parse` on arbitrary text: no panic; where both the input and its normal form
//! evaluate to finite numbers, they agree within a forward error bound of the two evaluations;
//! and the normal form is deterministic and idempotent (the same text in a fresh graph, and the
//! printed normal form parsed again, give the same normal form).
#![no_main]

use kinsym::expr::{ExprId, Func, Graph, Node, SymbolId};
use kinsym::{parse, print, simplify};
use libfuzzer_sys::fuzz_target;

/// A bound on the relative rounding error of one floating-point operation or libm call.
const U: f64 = 2.0 * f64::EPSILON;

/// The term limit: larger expansions are an error value, which is fine, and slow to reach.
const TERMS: usize = 2_000;

/// A value of a symbol at sample `k`, from its name (so it does not depend on the graph).
fn value_of(name: &str, k: u64) -> f64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ k.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    for b in name.bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    // In (−3, 3), away from the special values 0 and ±π/2 with probability one.
    ((h >> 11) as f64 / (1u64 << 53) as f64) * 6.0 - 3.0
}

/// The value of `root` as the interpreter computes it (sums and products folded left), with a
/// first-order bound on its absolute rounding error; `None` when the bound is not finite.
fn eval(graph: &Graph, root: ExprId, k: u64) -> (f64, f64) {
    let order = graph.reachable(&[root]);
    let mut slot = vec![(f64::NAN, f64::INFINITY); root.index() + 1];
    for id in order {
        let at = |e: &ExprId| slot[e.index()];
        let ve = match graph.node(id) {
            Node::Const(c) => {
                let v = c.to_f64();
                (v, v.abs() * U)
            }
            Node::Sym(s) if *s == SymbolId::PI => (std::f64::consts::PI, U * 4.0),
            Node::Sym(s) => (value_of(graph.symbol_name(*s), k), 0.0),
            Node::Add(terms) => {
                let mut acc = at(&terms[0]);
                for t in &terms[1..] {
                    let (b, eb) = at(t);
                    let v = acc.0 + b;
                    acc = (v, acc.1 + eb + v.abs() * U);
                }
                acc
            }
            Node::Mul(factors) => {
                let mut acc = at(&factors[0]);
                for f in &factors[1..] {
                    let (b, eb) = at(f);
                    let (a, ea) = acc;
                    let v = a * b;
                    acc = (v, ea * b.abs() + eb * a.abs() + ea * eb + v.abs() * U);
                }
                acc
            }
            Node::Pow(base, n) => {
                let (a, ea) = at(base);
                let v = a.powi(*n);
                let (x, n_abs) = (a.abs(), f64::from(n.unsigned_abs()));
                let propagated = if *n > 0 {
                    (x + ea).powi(*n) - x.powi(*n)
                } else if ea < x {
                    (x - ea).powi(*n) - x.powi(*n)
                } else {
                    f64::INFINITY
                };
                (v, propagated + v.abs() * U * (n_abs + 1.0))
            }
            Node::Func(f, arg) => {
                let (a, ea) = at(arg);
                let v = f.apply(a);
                let e = match f {
                    Func::Sin | Func::Cos => ea.min(2.0) + U,
                    Func::Sqrt => {
                        let below = (a - ea).max(0.0);
                        let slope =
                            if below > 0.0 { ea / (2.0 * below.sqrt()) } else { f64::INFINITY };
                        ea.sqrt().min(slope) + v.abs() * U
                    }
                    Func::Exp => v.abs() * (ea.exp_m1() + U),
                    Func::Ln if ea < a.abs() => -(-ea / a.abs()).ln_1p() + (v.abs() + 1.0) * U,
                    Func::Ln => f64::INFINITY,
                    Func::Abs => ea,
                    Func::Sign if a.abs() <= ea => 2.0,
                    Func::Sign => 0.0,
                };
                (v, e)
            }
        };
        slot[id.index()] = ve;
    }
    slot[root.index()]
}

/// The number of nodes of `e` written out as a tree (what printing it costs), saturating at
/// `cap`: sharing makes small DAGs print as megabytes (`tan(tan(…))`), which is the printer's
/// nature, not a fault, so such expressions are not printed here.
fn tree_size(graph: &Graph, e: ExprId, cap: usize) -> usize {
    let mut size = vec![0usize; e.index() + 1];
    for id in graph.reachable(&[e]) {
        let children = graph.node(id).children();
        let s = children.iter().fold(1usize, |acc, c| acc.saturating_add(size[c.index()]));
        size[id.index()] = s.min(cap);
    }
    size[e.index()]
}

/// Expressions printed by the checks are at most this many tree nodes.
const PRINT_NODES: usize = 20_000;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut graph = Graph::new();
    let Ok(e) = parse::parse(&mut graph, text) else { return };
    let Ok(s) = simplify::simplify_with_limit(&mut graph, e, TERMS) else { return };
    for k in 0..3 {
        let (a, ea) = eval(&graph, e, k);
        let (b, eb) = eval(&graph, s, k);
        let bound = 8.0 * (ea + eb);
        if a.is_finite() && b.is_finite() && bound.is_finite() {
            assert!(
                (a - b).abs() <= bound + f64::MIN_POSITIVE,
                "{text:?}: input {a} ± {ea}, normal form {} = {b} ± {eb} at sample {k}",
                print::plain(&graph, s)
            );
        }
    }
    if tree_size(&graph, s, PRINT_NODES) >= PRINT_NODES {
        return;
    }
    // Deterministic: the same text in a fresh graph has the same normal form.
    let printed = print::plain(&graph, s);
    let mut fresh = Graph::new();
    let e2 = parse::parse(&mut fresh, text).expect("parsed once, parses again");
    if let Ok(s2) = simplify::simplify_with_limit(&mut fresh, e2, TERMS) {
        assert_eq!(print::plain(&fresh, s2), printed, "{text:?}: normal form depends on the graph");
    }
    // Idempotent: the printed normal form, read into a fresh graph, is its own normal form.
    let mut again = Graph::new();
    let Ok(p) = parse::parse(&mut again, &printed) else { return };
    if let Ok(s3) = simplify::simplify_with_limit(&mut again, p, TERMS) {
        assert_eq!(
            print::plain(&again, s3),
            printed,
            "{text:?}: the normal form is not idempotent"
        );
    }
});
