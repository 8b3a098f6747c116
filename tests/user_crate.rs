//! kinsym as a user's crate meets it: scratch crates written outside the workspace (their own
//! workspace, path dependencies on kinsym and kinsym-derive, no profile settings of ours),
//! built by cargo.
//!
//! - the largest solvers the tool accepts build in the default dev profile (rustc overflowed
//!   its stack on a planar 10R);
//! - the emitted module of every spec in `generated/robots/` passes `cargo clippy -- -D
//!   warnings` with no `allow` of ours, and the derive's output passes it with pedantic and
//!   nursery lints on, under its documented allows;
//! - a build script using `emit::write_solvers` reruns when a robot file a spec names changes.
//!
//! The crates share one target directory under cargo's `CARGO_TARGET_TMPDIR`, so kinsym is
//! compiled for them once. The cargo commands run one at a time (a file lock on that directory).

use std::path::{Path, PathBuf};
use std::process::Command;

fn workspace() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The `[package]` table of a scratch crate.
fn package(name: &str) -> String {
    format!(
        "[package]\nname = \"{name}\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n"
    )
}

/// The manifest of every scratch crate: the same dependencies everywhere, so that the shared
/// target directory holds one build of kinsym. The build-dependency takes kinsym's default
/// features, as a user's build script would.
fn manifest(name: &str) -> String {
    let kinsym = workspace().join("kinsym");
    let derive = workspace().join("kinsym-derive");
    format!(
        r#"{package}
[dependencies]
kinsym = {{ path = {kinsym:?}, default-features = false }}
kinsym-derive = {{ path = {derive:?} }}

[build-dependencies]
kinsym = {{ path = {kinsym:?} }}

# Its own workspace: none of this workspace's profiles or lints apply.
[workspace]
"#,
        package = package(name)
    )
}

/// The manifest of a `#![no_std]` firmware crate: `libm` and the derive (a proc-macro, built
/// for the host) only, so that `std` is nowhere in its target's crate graph; a static library
/// with `panic = "abort"`, so that building it links core, libm and the emitted code.
fn no_std_manifest(name: &str) -> String {
    let derive = workspace().join("kinsym-derive");
    format!(
        r#"{package}
[lib]
crate-type = ["staticlib", "rlib"]

[dependencies]
libm = "0.2"
kinsym-derive = {{ path = {derive:?} }}

[profile.dev]
panic = "abort"

[profile.release]
panic = "abort"

[workspace]
"#,
        package = package(name)
    )
}

/// A scratch crate in a fresh directory under the system's temporary directory.
struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    /// Writes the crate `name` with the given files (paths relative to the crate root).
    fn new(name: &str, files: &[(&str, &str)]) -> Scratch {
        Scratch::with_manifest(name, &manifest(name), files)
    }

    /// [`Scratch::new`] with a manifest of its own.
    fn with_manifest(name: &str, manifest: &str, files: &[(&str, &str)]) -> Scratch {
        let dir = std::env::temp_dir().join(format!("kinsym-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("src")).unwrap();
        std::fs::write(dir.join("Cargo.toml"), manifest).unwrap();
        // The workspace's lock file: the same dependency versions, no registry look-up.
        std::fs::copy(workspace().join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
        let scratch = Scratch { dir };
        for (path, text) in files {
            scratch.write(path, text);
        }
        scratch
    }

    fn write(&self, path: &str, text: &str) {
        let path = self.dir.join(path);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }

    /// Runs `cargo <command> <args>` in the crate and returns stdout; panics with stderr on
    /// failure.
    fn cargo(&self, command: &str, args: &[&str]) -> String {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let target = Path::new(env!("CARGO_TARGET_TMPDIR")).join("user-crate");
        let mut cmd = Command::new(cargo);
        cmd.arg(command).arg("--offline");
        // `cargo tree` builds nothing and takes no target directory.
        if command != "tree" {
            cmd.arg("--target-dir").arg(&target);
        }
        let out = cmd
            .args(args)
            .current_dir(&self.dir)
            // Flags meant for this workspace's build are not the user's.
            .env_remove("RUSTFLAGS")
            .env_remove("CARGO_ENCODED_RUSTFLAGS")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success(),
            "cargo {command} {args:?} in {} failed:\n{stderr}",
            self.dir.display()
        );
        String::from_utf8(out.stdout).unwrap()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        // Kept after a failure, for a look at what failed.
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// `planar:1,…,1` with n links and g = Σ sin²qᵢ, i = 2…n.
fn planar_derive(name: &str, n: usize) -> String {
    let links = vec!["1"; n].join(",");
    let joints: Vec<String> = (2..=n).map(|i| i.to_string()).collect();
    format!(
        "/// A planar {n}R.\n#[derive(kinsym_derive::Solver)]\n\
         #[kinsym(robot = \"planar:{links}\", objective = \"sin_sq({})\")]\npub struct {name};\n",
        joints.join(",")
    )
}

/// The largest solvers `emit` accepts build with a plain `cargo build` (dev profile, debug
/// info): at r > 1 the planar 12R (a planar 13R is refused, see `codegen`), whose q̇ has about
/// 136,000 operations, and at r = 1 (never refused for its size) a 7-joint pose task with the
/// largest preset objective. A planar 10R overflowed rustc's stack here before the values were
/// declared in groups.
#[test]
fn dev_profile_builds_the_largest_derives() {
    assert!(kinsym::emit::check_size(12, 2).is_ok() && kinsym::emit::check_size(13, 2).is_err());
    let lib = format!(
        "//! The largest derives.\n{}\n\
         /// The largest r = 1 solver of the presets.\n#[derive(kinsym_derive::Solver)]\n\
         #[kinsym(robot = \"iiwa7\", objective = \"manipulability2\")]\npub struct Iiwa7;\n",
        planar_derive("Planar12r", 12)
    );
    let scratch = Scratch::new("largest-derive", &[("src/lib.rs", &lib)]);
    scratch.cargo("build", &["--lib"]);
}

/// The emitted module of every preset spec, as `kinsym emit` writes it, is a module file of a
/// user's crate that passes clippy with warnings denied and nothing allowed. The derive's
/// output, in a module with pedantic and nursery lints on, passes too: it allows only the
/// lints it documents (`kinsym_derive`'s crate docs).
#[test]
fn emitted_code_passes_clippy() {
    let dir = workspace().join("generated/robots");
    let mut specs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    specs.sort();
    assert!(specs.len() >= 9, "{specs:?}");
    let mut files = Vec::new();
    let mut lib = String::from("//! Emitted modules under clippy.\n");
    for path in &specs {
        let spec = kinsym::emit::parse_spec(&std::fs::read_to_string(path).unwrap()).unwrap();
        let mut graph = kinsym::Graph::new();
        let d = kinsym::emit::derive_spec(&mut graph, &spec, &dir).unwrap();
        let source = format!("robots/{}", path.file_name().unwrap().to_string_lossy());
        let (text, _) =
            kinsym::emit::emit_rust_for(&mut graph, &d, &spec.name, &source, spec.target())
                .unwrap();
        lib += &format!("/// `{source}`.\npub mod {};\n", spec.name);
        files.push((format!("src/{}.rs", spec.name), text));
    }
    lib += "/// Derived solvers, with pedantic and nursery lints on.\n\
            #[warn(clippy::pedantic, clippy::nursery)]\npub mod derived {\n";
    lib += &planar_derive("Planar3r", 3);
    lib += "/// A pose task.\n#[derive(kinsym_derive::Solver)]\n\
            #[kinsym(robot = \"iiwa7\", objective = \"joint_centering\")]\npub struct Iiwa7;\n}\n";
    files.push(("src/lib.rs".to_owned(), lib));
    let files: Vec<(&str, &str)> = files.iter().map(|(p, t)| (p.as_str(), t.as_str())).collect();
    let scratch = Scratch::new("clippy-emitted", &files);
    scratch.cargo("clippy", &["--lib", "--", "-D", "warnings"]);
}

/// `no_std` kernels (issue 18) in a `#![no_std]` static library that depends on `libm` and
/// nothing of std: modules from `kinsym emit --no-std` in f64 and f32 (a planar 3R and the
/// iiwa7 pose task) and derives with `no_std` (and `float = "f32"`), called from `extern "C"`
/// functions a firmware's C code could link. It builds and passes clippy with warnings denied;
/// std is not in its crate graph (cargo tree), so a use of it could not compile.
#[test]
fn no_std_kernels_build_in_a_no_std_static_library() {
    let emit = |robot: &str, objective: &str, name: &str, float: kinsym::emit::Float| {
        let spec = kinsym::problem::ProblemSpec {
            robot: robot.into(),
            objective: objective.into(),
            ..Default::default()
        };
        let mut graph = kinsym::Graph::new();
        let d = spec.derive(&mut graph).unwrap().derivation;
        let target = kinsym::emit::Target { float, no_std: true };
        kinsym::emit::emit_rust_for(&mut graph, &d, name, "no_std test", target).unwrap().0
    };
    let p3 = emit("planar3r", "sin_sq(2,3)", "p3", kinsym::emit::Float::F64);
    let p3_single = emit("planar3r", "sin_sq(2,3)", "p3_single", kinsym::emit::Float::F32);
    let iiwa = emit("iiwa7", "joint_centering", "iiwa7_single", kinsym::emit::Float::F32);
    let lib = r#"//! Firmware: emitted no_std kernels behind a C ABI.
#![no_std]

/// `kinsym emit --robot planar3r --objective 'sin_sq(2,3)' --no-std`.
pub mod p3;
/// The same in f32.
pub mod p3_single;
/// The iiwa7 pose task in f32.
pub mod iiwa7_single;

/// A derived no_std solver.
#[derive(kinsym_derive::Solver)]
#[kinsym(robot = "planar:1,1,1", objective = "sin(q2)^2 + sin(q3)^2", no_std)]
pub struct Planar3r;

/// A derived no_std solver in f32.
#[derive(kinsym_derive::Solver)]
#[kinsym(robot = "planar:1,1,1", objective = "sin(q2)^2 + sin(q3)^2", no_std, float = "f32")]
pub struct Planar3rSingle;

/// q̇ of the iiwa7 in f32, or 0 where the guard refuses (thresholds 1e-4).
///
/// # Safety
/// `q` points to 7 floats, `xdot` to 6, `qdot` to 7 writable floats.
#[no_mangle]
pub unsafe extern "C" fn iiwa7_qdot_f32(q: *const [f32; 7], xdot: *const [f32; 6], qdot: *mut [f32; 7]) -> i32 {
    let (qd, _, [num, den, inverse]) = iiwa7_single::qdot_guarded(&*q, &*xdot);
    let accepted = num >= 1e-8 * den && inverse * 1e-8 <= 1.0;
    *qdot = qd;
    i32::from(accepted)
}

/// The planar 3R's kernels, each once, so that all are linked.
///
/// # Safety
/// `q` points to 3 doubles, `out` to 4 writable doubles.
#[no_mangle]
pub unsafe extern "C" fn planar3r_all(q: *const [f64; 3], out: *mut [f64; 4]) {
    let q = &*q;
    let (qd, det) = p3::qdot(q, &[0.1, 0.2]);
    let [mu_k, _] = p3::singularity_distance(q);
    let f = Planar3r::forward(q);
    let single = Planar3rSingle::qdot(&q.map(|v| v as f32), &[0.1, 0.2]).0;
    *out = [qd[0] + f64::from(single[0]), det, mu_k, f[0] + f64::from(p3_single::objective(&[0.0; 3]))];
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
"#;
    let files = [
        ("src/lib.rs", lib),
        ("src/p3.rs", p3.as_str()),
        ("src/p3_single.rs", p3_single.as_str()),
        ("src/iiwa7_single.rs", iiwa.as_str()),
    ];
    let scratch = Scratch::with_manifest("no-std", &no_std_manifest("kinsym_no_std"), &files);
    scratch.cargo("build", &["--lib"]);
    scratch.cargo("clippy", &["--lib", "--", "-D", "warnings"]);
    // The crates linked into the library (the derive runs on the host and links nothing).
    let tree = scratch.cargo("tree", &["--edges", "normal,no-proc-macro", "--prefix", "none"]);
    let crates: Vec<&str> = tree.lines().filter_map(|l| l.split_whitespace().next()).collect();
    assert_eq!(crates, ["kinsym_no_std", "libm"], "{tree}");
}

/// A build script that calls `write_solvers` on a spec naming a robot file (and tracks only
/// itself otherwise, as build scripts often do) reruns when the robot file changes: the module
/// in OUT_DIR follows the new link length.
#[test]
fn editing_a_robot_file_rebuilds_its_solver() {
    let robot = |length: &str| {
        format!("convention = \"planar\"\n{}", format!("[[joint]]\nlength = {length}\n").repeat(3))
    };
    let scratch = Scratch::new(
        "rerun-robot",
        &[
            (
                "build.rs",
                "fn main() {\n    println!(\"cargo:rerun-if-changed=build.rs\");\n    \
                 let out = std::env::var_os(\"OUT_DIR\").unwrap();\n    \
                 kinsym::emit::write_solvers(\"specs\".as_ref(), out.as_ref()).unwrap();\n}\n",
            ),
            (
                "specs/my_arm.toml",
                "name = \"my_arm\"\nrobot = \"../robots/arm.toml\"\nobjective = \"sin_sq(2,3)\"\n",
            ),
            ("robots/arm.toml", &robot("0.37")),
            (
                "src/lib.rs",
                "//! A solver from a build script.\n/// The arm.\npub mod my_arm {\n    \
                 include!(concat!(env!(\"OUT_DIR\"), \"/my_arm.rs\"));\n}\n",
            ),
        ],
    );
    let out_dir = build_script_out_dir(&scratch.cargo("build", &["--message-format=json"]));
    let module = || std::fs::read_to_string(out_dir.join("my_arm.rs")).unwrap();
    let before = module();
    assert!(before.contains("0.37") && !before.contains("0.59"), "{before}");
    scratch.write("robots/arm.toml", &robot("0.59"));
    scratch.cargo("build", &[]);
    let after = module();
    assert!(before != after, "editing robots/arm.toml left the solver unchanged");
    assert!(after.contains("0.59"), "{after}");
}

/// The OUT_DIR of the scratch crate's build script, from cargo's JSON messages.
fn build_script_out_dir(messages: &str) -> PathBuf {
    messages
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .find(|m| {
            m["reason"] == "build-script-executed"
                && m["package_id"].as_str().is_some_and(|p| p.contains("rerun-robot"))
        })
        .and_then(|m| m["out_dir"].as_str().map(PathBuf::from))
        .unwrap()
}
