//! The runtime-only build, `kinsym = { default-features = false }`: what a user's crate links
//! when it only runs generated solvers. It must hold every item generated code names, and none
//! of the symbolic engine's dependencies (which only the derive macro and build scripts need, on
//! the host).
//!
//! Both tests run cargo itself, offline, on the versions of the workspace's lock file.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use kinsym::derivation::Derivation;
use kinsym::kinematics::{Chain, Task};
use kinsym::objective::Objective;

/// The workspace root (this crate's parent directory).
fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn cargo() -> Command {
    Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
}

fn run(command: &mut Command) -> Output {
    let output = command.output().unwrap();
    assert!(
        output.status.success(),
        "{command:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// The packages of the runtime build's normal (linked) dependency tree.
fn runtime_packages() -> Vec<String> {
    let output = run(cargo().current_dir(workspace()).args([
        "tree",
        "--offline",
        "-p",
        "kinsym",
        "--no-default-features",
        "-e",
        "normal",
        "--prefix",
        "none",
        "--format",
        "{p}",
    ]));
    let mut names: Vec<String> = String::from_utf8_lossy(&output.stdout)
        .lines()
        .filter_map(|line| line.split_whitespace().next())
        .map(str::to_owned)
        .collect();
    names.sort();
    names.dedup();
    names
}

#[test]
fn the_runtime_build_leaves_out_the_symbolic_engine() {
    let packages = runtime_packages();
    assert!(packages.iter().any(|p| p == "kinsym"), "{packages:?}");
    assert!(packages.iter().any(|p| p == "nalgebra"), "{packages:?}");
    // The loaders (toml, urdf-rs, quick-xml, serde), hashing of the DAG (rustc-hash), code
    // generation (syn's printer prettyplease), the CLI (clap), and nalgebra's `matrix!` macros,
    // which the runtime does not use. (num-bigint stays, see kinsym's Cargo.toml.)
    let symbolic = [
        "toml",
        "urdf-rs",
        "quick-xml",
        "serde",
        "serde_json",
        "rustc-hash",
        "prettyplease",
        "clap",
        "nalgebra-macros",
    ];
    let found: Vec<&String> = packages.iter().filter(|p| symbolic.contains(&p.as_str())).collect();
    assert!(found.is_empty(), "the runtime build links {found:?}; all: {packages:?}");
}

/// The emitted module of `robot` under its default task (or `task`) and `objective`.
fn emitted(robot: &str, task: Option<Task>, objective: &str, name: &str) -> String {
    let mut g = kinsym::Graph::new();
    let (chain, default_task) = Chain::load(&mut g, robot, None, None).unwrap();
    let model = chain.model(&mut g, task.unwrap_or(default_task)).unwrap();
    let d = Derivation::new(&mut g, model, Objective::parse(objective).unwrap()).unwrap();
    kinsym::emit::emit_rust(&mut g, &d, name, robot).unwrap().0
}

#[test]
fn generated_code_compiles_against_the_runtime_only() {
    // A crate of its own (outside the workspace), depending on kinsym without default
    // features, holding two emitted solvers and code that uses them as a user would.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("runtime-user");
    std::fs::create_dir_all(dir.join("src")).unwrap();
    let kinsym = Path::new(env!("CARGO_MANIFEST_DIR")).display().to_string();
    let manifest = format!(
        "[package]\nname = \"runtime-user\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\
         publish = false\n\n[dependencies]\nkinsym = {{ path = {kinsym:?}, default-features = false }}\n\n\
         [workspace]\n"
    );
    std::fs::write(dir.join("Cargo.toml"), manifest).unwrap();
    std::fs::copy(workspace().join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    let planar = emitted("planar3r", None, "sin_sq(2,3)", "planar3r");
    let pose = emitted("planar:1,1,1,1", Some(Task::PlanarPose), "sin_sq(2,3,4)", "planar4r");
    std::fs::write(dir.join("src/planar3r.rs"), planar).unwrap();
    std::fs::write(dir.join("src/planar4r.rs"), pose).unwrap();
    let lib = r#"
//! Generated solvers used through kinsym's runtime only.
pub mod planar3r;
pub mod planar4r;

use kinsym::nalgebra::{SVector, U3, U2};
use kinsym::solve::{SolveError, VelocitySolver};

/// One step of a generic controller, through the shared trait.
pub fn step<S: VelocitySolver<U3, U2>>(law: &S, q: &SVector<f64, 3>) -> Result<SVector<f64, 3>, SolveError> {
    law.qdot(q, &SVector::<f64, 2>::new(0.1, -0.2))
}

/// The safe solvers by their own names.
pub fn solvers() -> (planar3r::Solver, planar4r::Solver) {
    (planar3r::Solver::default(), planar4r::Solver::default())
}
"#;
    std::fs::write(dir.join("src/lib.rs"), lib).unwrap();
    run(cargo()
        .current_dir(&dir)
        .args(["check", "--offline", "--quiet", "--target-dir"])
        .arg(dir.join("target")));
}
