//! Criterion benches of the symbolic core.
fn main() {}
