//! The TOML robot spec loader on arbitrary text: a chain or a located error, never a panic;
//! a chain that loads gives a task model (or an error) for every task.
#![no_main]

use kinsym::kinematics::{Chain, Task};
use kinsym::Graph;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut graph = Graph::new();
    match Chain::from_toml_str(&mut graph, text, "fuzz.toml") {
        Ok(chain) => {
            // Symbolic forward kinematics grows with the chain; long ones add nothing new.
            if chain.dof() <= 8 {
                for task in Task::ALL {
                    let _ = chain.model(&mut graph, task);
                }
            }
        }
        Err(e) => {
            let message = e.to_string();
            assert!(!message.contains('\n'), "a spec error is one line: {message:?}");
        }
    }
});
