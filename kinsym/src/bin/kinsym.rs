//! The `kinsym` command-line tool.
fn main() {
    println!("kinsym {}", env!("CARGO_PKG_VERSION"));
}
