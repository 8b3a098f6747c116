//! The URDF loader on arbitrary text: a chain or an error naming the problem, never a panic
//! (also with the first and last links named as base and tip); a chain that loads gives a
//! task model (or an error) for every task.
#![no_main]

use kinsym::kinematics::{Chain, Task};
use kinsym::Graph;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut graph = Graph::new();
    let mut chains = Vec::new();
    chains.push(Chain::from_urdf_str(&mut graph, text, None, None));
    // Named ends, taken from the text so that the fuzzer controls them too.
    let names: Vec<&str> =
        text.split("link name=\"").skip(1).filter_map(|s| s.split('"').next()).collect();
    if let (Some(first), Some(last)) = (names.first(), names.last()) {
        chains.push(Chain::from_urdf_str(&mut graph, text, Some(first), Some(last)));
    }
    for chain in chains {
        let chain = match chain {
            Ok(chain) => chain,
            Err(e) => {
                let message = e.to_string();
                assert!(!message.contains('\n'), "a urdf error is one line: {message:?}");
                continue;
            }
        };
        if chain.dof() <= 8 {
            for task in Task::ALL {
                let _ = chain.model(&mut graph, task);
            }
        }
    }
});
