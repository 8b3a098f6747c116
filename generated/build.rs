//! Build script: turns every solver spec in `robots/` into a module in `$OUT_DIR`.
#![deny(clippy::unwrap_used, clippy::expect_used)]

fn main() {
    println!("cargo:rerun-if-changed=robots");
    let Some(out_dir) = std::env::var_os("OUT_DIR") else {
        eprintln!("error: OUT_DIR is not set (run through cargo)");
        std::process::exit(1);
    };
    if let Err(err) = kinsym::emit::write_solvers("robots".as_ref(), out_dir.as_ref()) {
        eprintln!("error: {err}");
        std::process::exit(1);
    }
}
