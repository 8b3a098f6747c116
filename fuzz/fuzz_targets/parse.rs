//! The expression parser on arbitrary text: it is total (an expression or a located error,
//! never a panic), its error carets render for any span, and what it parses prints as plain
//! ASCII that parses back to the same expression.
#![no_main]

use kinsym::expr::ExprId;
use kinsym::{parse, print, Graph};
use libfuzzer_sys::fuzz_target;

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
    match parse::parse(&mut graph, text) {
        Ok(e) if tree_size(&graph, e, PRINT_NODES) >= PRINT_NODES => {}
        Ok(e) => {
            let _ = print::unicode(&graph, e);
            let _ = print::latex(&graph, e);
            let plain = print::plain(&graph, e);
            match parse::parse(&mut graph, &plain) {
                Ok(back) => {
                    assert_eq!(back, e, "{text:?} printed as {plain:?} reads back differently")
                }
                Err(err) => panic!("{text:?} printed as {plain:?}, which does not parse: {err}"),
            }
        }
        Err(err) => {
            let _ = err.render(text);
            let _ = err.column(text);
        }
    }
});
