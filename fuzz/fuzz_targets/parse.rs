//! The expression parser on arbitrary text: it is total (an expression or a located error,
//! never a panic), its error carets render for any span, and what it parses prints as plain
//! ASCII that parses back to the same expression.
#![no_main]

use kinsym::{parse, print, Graph};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut graph = Graph::new();
    match parse::parse(&mut graph, text) {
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
