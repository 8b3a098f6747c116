//! The bad-input matrix: the `kinsym` binary on malformed robots, objectives, paths, options and
//! output paths. Every row must fail with a non-zero exit and one readable line on stderr,
//! `error: …`, that names the problem (the row's expected text), with no panic, and must leave
//! no output file (nor a temporary one) behind.

use std::path::{Path, PathBuf};
use std::process::Command;

/// One row: a command line run in a fresh directory holding `files`, and what must hold.
struct Row {
    /// What the row is about, for failure messages.
    name: &'static str,
    /// The arguments; `{dir}` stands for the row's directory.
    args: &'static [&'static str],
    /// Input files written into the row's directory first: (name, contents).
    files: &'static [(&'static str, &'static str)],
    /// Text the error line must contain.
    expect: &'static str,
    /// Output files (relative to the directory) that must not exist afterwards.
    outputs: &'static [&'static str],
    /// Whether the line may be followed by the input and a caret under the offending text
    /// (objective syntax errors), which is the one documented two-line addition.
    caret: bool,
}

const fn row(
    name: &'static str,
    args: &'static [&'static str],
    files: &'static [(&'static str, &'static str)],
    expect: &'static str,
) -> Row {
    Row { name, args, files, expect, outputs: &[], caret: false }
}

const PLANAR_HEAD: &str = "convention = \"planar\"\n";

const UNKNOWN_KEY: &str = "convention = \"planar\"\ncolour = \"red\"\n[[joint]]\nlength = 1\n\
                           [[joint]]\nlength = 1\n[[joint]]\nlength = 1\n";
const UNKNOWN_JOINT_KEY: &str =
    "convention = \"planar\"\n[[joint]]\nlength = 1\nmass = 2\n[[joint]]\nlength = 1\n";
const NAN_LENGTH: &str =
    "convention = \"planar\"\n[[joint]]\nlength = 1\n[[joint]]\nlength = nan\n[[joint]]\nlength = 1\n";
const INF_LENGTH: &str =
    "convention = \"planar\"\n[[joint]]\nlength = 1\n[[joint]]\nlength = -inf\n[[joint]]\nlength = 1\n";
const NAN_STRING: &str =
    "convention = \"planar\"\n[[joint]]\nlength = 1\n[[joint]]\nlength = \"NaN\"\n[[joint]]\nlength = 1\n";
const ZERO_LENGTH: &str =
    "convention = \"planar\"\n[[joint]]\nlength = 1\n[[joint]]\nlength = 0.0\n[[joint]]\nlength = 1\n";
const ZERO_LAST: &str =
    "convention = \"planar\"\n[[joint]]\nlength = 1\n[[joint]]\nlength = 1\n[[joint]]\nlength = \"0\"\n";
const DUPLICATE_TOML: &str = "convention = \"planar\"\n[[joint]]\nname = \"a\"\nlength = 1\n\
                              [[joint]]\nname = \"a\"\nlength = 1\n[[joint]]\nlength = 1\n";
const NAN_DH: &str = "convention = \"dh\"\n[[joint]]\na = 1\n[[joint]]\nd = inf\n";

/// Three revolute joints about z, j2's origin `xyz` (a template: `XYZ` and `J2` replaced).
const URDF_TEMPLATE: &str = r#"<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
  <joint name="J2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="XYZ"/><axis xyz="0 0 1"/></joint>
  <joint name="j3" type="revolute"><parent link="c"/><child link="d"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint>
</robot>"#;

const URDF_CYCLE: &str = r#"<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="revolute"><parent link="c"/><child link="b"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/></joint>
</robot>"#;

const URDF_TWO_PARENTS: &str = r#"<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="revolute"><parent link="c"/><child link="b"/><axis xyz="0 0 1"/></joint>
  <joint name="j3" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/></joint>
</robot>"#;

const URDF_NEWLINE_NAMES: &str = r#"<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j&#10;1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
  <joint name="j&#10;1" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/></joint>
</robot>"#;

/// A valid planar 3R spec.
const PLANAR3: &str = "convention = \"planar\"\n[[joint]]\nlength = 1\n[[joint]]\nlength = 1\n[[joint]]\nlength = 1\n";
/// Two revolute joints, the second mimicking the first.
const URDF_MIMIC: &str = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/><mimic joint="j1" multiplier="2"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
/// A revolute joint whose limits are the wrong way round.
const URDF_INVERTED_LIMITS: &str = r#"<robot name="r"><link name="a"/><link name="b"/>
<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="1.0" upper="0.2" effort="1" velocity="1"/></joint></robot>"#;
/// A revolute joint with a NaN lower limit.
const URDF_NAN_LIMIT: &str = r#"<robot name="r"><link name="a"/><link name="b"/>
<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="nan" upper="0.2" effort="1" velocity="1"/></joint></robot>"#;
/// A revolute joint with two `<limit>` elements (urdf-rs: `duplicate field 'limit'`, no place).
const URDF_TWO_LIMITS: &str = r#"<robot name="r"><link name="a"/><link name="b"/>
<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
  <limit lower="-1" upper="1" effort="1" velocity="1"/>
  <limit lower="-2" upper="2" effort="1" velocity="1"/></joint></robot>"#;
/// A `<limit>` without the velocity URDF 1.0 requires (urdf-rs: `missing field 'velocity'`).
const URDF_LIMIT_WITHOUT_VELOCITY: &str = r#"<robot name="r"><link name="a"/><link name="b"/>
<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1" effort="1"/></joint></robot>"#;
/// An origin that is not three numbers (urdf-rs: `Wrong vector element count`, no joint).
const URDF_BAD_ORIGIN: &str = r#"<robot name="r"><link name="a"/><link name="b"/>
<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="1 0,5 0"/></joint></robot>"#;
/// A limit that is not a number (urdf-rs: `invalid float literal`).
const URDF_BAD_LIMIT: &str = r#"<robot name="r"><link name="a"/><link name="b"/>
<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1 rad" effort="1" velocity="1"/></joint></robot>"#;
/// A URDF whose only joint is fixed.
const URDF_FIXED_ONLY: &str = r#"<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#;
/// The `urdf` fuzzer's find: an attribute `:y` under a default namespace (a panic in urdf-rs's
/// XML layer before kinsym screened names).
const URDF_EMPTY_PREFIX: &str = r#"<robot name="r"><link name="a"/><joint name="j" type="fixed" xmlns="x"><c :y="1"/></joint></robot>"#;
/// The URDF rows' documents, written by [`urdf`] (a `const` cannot call `replace`).
fn urdf(xyz: &str, j2: &str) -> String {
    URDF_TEMPLATE.replace("XYZ", xyz).replace("J2", j2)
}

const OBJ: &str = "sin_sq(2,3)";
const CIRCLE: &str = "circle:1.5,0,0.5";

/// The rows whose files are fixed text.
fn rows() -> Vec<Row> {
    // A planar preset of 21 unit links, one past what a derivation handles.
    let many: &'static str =
        Box::leak(format!("planar:{}", vec!["1"; 21].join(",")).into_boxed_str());
    let many_args: &'static [&'static str] =
        Box::leak(vec!["derive", "--robot", many, "--objective", "q2^2"].into_boxed_slice());
    vec![
        row("21 joints", many_args, &[], "the robot has 21 joints; kinsym derives solvers for at most 20"),
        // Robot specs.
        row("empty spec", &["derive", "--robot", "empty.toml", "--objective", OBJ], &[("empty.toml", "")], "empty.toml:1:1: the spec is empty"),
        row("comment-only spec", &["derive", "--robot", "c.toml", "--objective", OBJ], &[("c.toml", "# nothing\n\n")], "the spec is empty"),
        row("spec without joints", &["derive", "--robot", "h.toml", "--objective", OBJ], &[("h.toml", PLANAR_HEAD)], "missing field 'joint'"),
        row("unknown key", &["derive", "--robot", "u.toml", "--objective", OBJ], &[("u.toml", UNKNOWN_KEY)], "u.toml:2:1: unknown field 'colour'"),
        row("unknown joint key", &["derive", "--robot", "u.toml", "--objective", OBJ], &[("u.toml", UNKNOWN_JOINT_KEY)], "u.toml:4:1: unknown field 'mass'"),
        row("NaN link length", &["derive", "--robot", "n.toml", "--objective", OBJ], &[("n.toml", NAN_LENGTH)], "n.toml:5:10: length must be finite, found NaN"),
        row("infinite link length", &["derive", "--robot", "i.toml", "--objective", OBJ], &[("i.toml", INF_LENGTH)], "i.toml:5:10: length must be finite, found -inf"),
        row("NaN length as text", &["derive", "--robot", "s.toml", "--objective", OBJ], &[("s.toml", NAN_STRING)], "a robot parameter must be finite, found 'NaN'"),
        row("infinite DH offset", &["derive", "--robot", "d.toml", "--objective", "q1^2"], &[("d.toml", NAN_DH)], "d must be finite, found inf"),
        row("NaN preset length", &["derive", "--robot", "planar:1,nan,1", "--objective", OBJ], &[], "a robot parameter must be finite, found 'nan'"),
        row("infinite preset length", &["derive", "--robot", "planar:1,1,-inf", "--objective", OBJ], &[], "a robot parameter must be finite, found 'inf'"),
        row("zero-length link", &["derive", "--robot", "z.toml", "--objective", OBJ], &[("z.toml", ZERO_LENGTH)], "z.toml:5:10: link 2 has zero length: joints 'q2' and 'q3' would coincide"),
        row("zero-length last link", &["derive", "--robot", "z.toml", "--objective", OBJ], &[("z.toml", ZERO_LAST)], "link 3 has zero length: joint 'q3' would not move the tip"),
        row("link length overflowing f64", &["derive", "--robot", "planar:1e400,1,1", "--objective", OBJ], &[], "1e400 is not finite as a 64-bit float (inf)"),
        row("link length underflowing f64", &["derive", "--robot", "planar:1,1e-400,1", "--objective", OBJ], &[], "1e-400 underflows to 0 as a 64-bit float"),
        row("zero-length preset link", &["derive", "--robot", "planar:1,0,1", "--objective", OBJ], &[], "link 2 has zero length"),
        row("duplicate joint names in a spec", &["derive", "--robot", "dup.toml", "--objective", OBJ], &[("dup.toml", DUPLICATE_TOML)], "duplicate joint name 'a'"),
        row("empty joint name in a spec", &["derive", "--robot", "e.toml", "--objective", OBJ], &[("e.toml", "convention = \"planar\"\n[[joint]]\nname = \"\"\nlength = 1\n")], "e.toml:3:8: a joint name is empty"),
        row("limits without range in a spec", &["derive", "--robot", "l.toml", "--objective", OBJ], &[("l.toml", "convention = \"planar\"\n[[joint]]\nlength = 1\nlimits = [1, 1]\n")], "l.toml:4:10: limits [1, 1] leave the joint no range"),
        row("spec that is not UTF-8 text", &["derive", "--robot", "bin.toml", "--objective", OBJ], &[("bin.toml", "\u{0}\u{1}convention")], "bin.toml"),
        row("missing spec file", &["derive", "--robot", "absent.toml", "--objective", OBJ], &[], "absent.toml"),
        row("spec path is a directory", &["derive", "--robot", "{dir}/dir.toml", "--objective", OBJ], &[("dir.toml/keep", "")], "dir.toml"),
        row("unknown preset", &["derive", "--robot", "scara", "--objective", OBJ], &[], "unknown robot 'scara'"),
        // URDF documents.
        row("cyclic URDF", &["derive", "--robot", "cycle.urdf", "--base", "a", "--tip", "b", "--objective", OBJ], &[("cycle.urdf", URDF_CYCLE)], "cycle through link 'b'"),
        row("URDF link with two parents", &["derive", "--robot", "two.urdf", "--objective", OBJ], &[("two.urdf", URDF_TWO_PARENTS)], "link 'b' has two parent joints"),
        row("malformed URDF", &["derive", "--robot", "bad.urdf", "--objective", OBJ], &[("bad.urdf", "<robot name=\"r\"><link name=\"a\"></robot>")], "invalid urdf"),
        row("URDF without links", &["derive", "--robot", "e.urdf", "--objective", OBJ], &[("e.urdf", "<robot name=\"r\"/>")], "the urdf defines no links"),
        row("URDF without joints", &["derive", "--robot", "one.urdf", "--objective", OBJ], &[("one.urdf", "<robot name=\"r\"><link name=\"a\"/></robot>")], "link 'a' is the parent of no joint, so no tip link hangs below it"),
        row("URDF with fixed joints only", &["derive", "--robot", "f.urdf", "--objective", OBJ], &[("f.urdf", URDF_FIXED_ONLY)], "the chain has no revolute or prismatic joints"),
        row("URDF attribute with an empty namespace prefix", &["derive", "--robot", "ns.urdf", "--objective", OBJ], &[("ns.urdf", URDF_EMPTY_PREFIX)], "line 1, column 72: attribute ':y' of <c> has an empty namespace prefix"),
        row("URDF mimic joint", &["derive", "--robot", "m.urdf", "--objective", OBJ], &[("m.urdf", URDF_MIMIC)], "joint 'j2' mimics joint 'j1': coupled (mimic) joints are not supported"),
        row("URDF limits lower above upper", &["derive", "--robot", "l.urdf", "--objective", OBJ], &[("l.urdf", URDF_INVERTED_LIMITS)], "joint 'j1': lower limit 1 is above upper limit 0.2"),
        row("URDF NaN limit", &["derive", "--robot", "l.urdf", "--objective", OBJ], &[("l.urdf", URDF_NAN_LIMIT)], "lower limit of joint 'j1' must be finite, found NaN"),
        row("URDF joint with two limits", &["derive", "--robot", "l.urdf", "--objective", OBJ], &[("l.urdf", URDF_TWO_LIMITS)], "invalid urdf: line 4, column 3: joint 'j1' has a second <limit> (the first at line 3, column 3)"),
        row("URDF limit without velocity", &["derive", "--robot", "l.urdf", "--objective", OBJ], &[("l.urdf", URDF_LIMIT_WITHOUT_VELOCITY)], "invalid urdf: line 2, column 69: <limit> of joint 'j1' has no velocity attribute"),
        row("URDF origin that is not three numbers", &["derive", "--robot", "o.urdf", "--objective", OBJ], &[("o.urdf", URDF_BAD_ORIGIN)], "invalid urdf: line 2, column 69: <origin> of joint 'j1': xyz = '1 0,5 0' is not 3 numbers (found 2)"),
        row("URDF limit that is not a number", &["derive", "--robot", "l.urdf", "--objective", OBJ], &[("l.urdf", URDF_BAD_LIMIT)], "invalid urdf: line 2, column 69: <limit> of joint 'j1': upper = '1 rad' is not a number"),
        row("URDF base and tip on a preset", &["derive", "--robot", "planar3r", "--base", "a", "--objective", OBJ], &[], "apply only to urdf robots"),
        // Objectives.
        Row { caret: true, ..row("objective divides by a literal zero", &["derive", "--robot", "planar3r", "--objective", "q2/(q3 - q3)"], &[], "division by zero") },
        row("objective divides by an identity", &["derive", "--robot", "planar3r", "--objective", "q2 + 1/(sin(q1)^2 + cos(q1)^2 - 1)"], &[], "divides by zero: its denominator −1 + sin²q1 + cos²q1 simplifies to 0"),
        row("constant objective", &["derive", "--robot", "planar3r", "--objective", "5"], &[], "does not depend on the joint angles"),
        row("objective constant by an identity", &["eval", "--robot", "planar3r", "--objective", "sin(q1)^2 + cos(q1)^2", "--at", "0.1,0.2,0.3"], &[], "does not depend on the joint angles"),
        row("objective of the task coordinates only (G ≡ 0)", &["derive", "--robot", "planar3r", "--objective", "cos(q1) + cos(q1+q2) + cos(q1+q2+q3)"], &[], "gives G ≡ 0"),
        row("objective |x|² (G ≡ 0)", &["simulate", "--robot", "planar:1,0.8,0.5", "--objective", "(cos(q1) + 0.8*cos(q1+q2) + 0.5*cos(q1+q2+q3))^2 + (sin(q1) + 0.8*sin(q1+q2) + 0.5*sin(q1+q2+q3))^2", "--path", CIRCLE], &[], "gives G ≡ 0"),
        row("r = 2 objective with G₁ ≡ 0", &["derive", "--robot", "planar4r", "--objective", "sin(q1) + sin(q1+q2) + sin(q1+q2+q3) + sin(q1+q2+q3+q4)"], &[], "gives G1 ≡ 0"),
        Row { caret: true, ..row("objective with an unknown name", &["derive", "--robot", "planar3r", "--objective", "r1*q1"], &[], "unknown name 'r1'") },
        Row { caret: true, ..row("objective syntax", &["derive", "--robot", "planar3r", "--objective", "sin(q1"], &[], "unbalanced parenthesis") },
        Row { caret: true, ..row("objective exponent overflow", &["derive", "--robot", "planar3r", "--objective", "q1^99999999999"], &[], "out of range") },
        Row { caret: true, ..row("objective power too large for expansion", &["derive", "--robot", "planar3r", "--objective", "sin(q2)^2147483647"], &[], "exponent out of range (at most ±4096 on a non-constant base)") },
        Row { caret: true, ..row("objective exponent i32::MIN", &["derive", "--robot", "planar3r", "--objective", "q2^-2147483648"], &[], "exponent out of range") },
        row("task with dependent coordinates", &["derive", "--robot", "planar4r", "--task", "position", "--objective", OBJ], &[], "the task's 3 coordinates are not independent for this robot"),
        row("emit with --param", &["emit", "--robot", "planar:r1,1,1", "--objective", OBJ, "--param", "r1=1"], &[], "emit: --param is not applied to generated code"),
        row("emit --lang unknown (clap, one line)", &["emit", "--robot", "planar3r", "--objective", OBJ, "--lang", "fortran"], &[], "invalid value 'fortran' for '--lang <LANG>'; possible values: rust, c"),
        row("emit --float unknown (clap, one line)", &["emit", "--robot", "planar3r", "--objective", OBJ, "--float", "f16"], &[], "invalid value 'f16' for '--float <FLOAT>'; possible values: f64, f32"),
        row("emit --no-std with --lang c", &["emit", "--robot", "planar3r", "--objective", OBJ, "--no-std", "--lang", "c"], &[], "emit: --no-std applies to Rust only"),
        row("emit --lang c with a prefix that is not a C identifier", &["emit", "--robot", "planar3r", "--objective", OBJ, "--lang", "c", "--name", "3arm"], &[], "C prefix '3arm' is not a C identifier"),
        row("option given twice (clap, one line)", &["derive", "--robot", "planar3r", "--robot", "planar4r", "--objective", OBJ], &[], "the argument '--robot <ROBOT>' cannot be used multiple times (see kinsym --help)"),
        row("negative --cycles (clap, one line)", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", CIRCLE, "--cycles", "-1"], &[], "unexpected argument '-1' found"),
        row("--cycles beyond the bound", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", CIRCLE, "--cycles", "18446744073709551615"], &[], "--cycles 18446744073709551615: at most 1000000 cycles"),
        Row { caret: true, ..row("objective with an undefined constant", &["derive", "--robot", "planar3r", "--objective", "q1*sqrt(-1)"], &[], "'sqrt(-1)' has no finite real value at column 4") },
        row("link length without a real value", &["derive", "--robot", "planar:ln(0),1,1", "--objective", OBJ], &[], "'ln(0)' has no finite real value"),
        row("no redundancy", &["derive", "--robot", "planar3r", "--task", "planar-pose", "--objective", OBJ], &[], "no redundancy"),
        // Numbers on the command line.
        row("eval where the objective leaves its domain", &["eval", "--robot", "planar3r", "--objective", "sqrt(q3)", "--at", "0.3,0.7,-0.4"], &[], "is not finite there (NaN or ±inf"),
        // Angles of any size are valid (reduced before use, issue #14), so overflow comes from lengths.
        row("eval where the kinematics overflow", &["eval", "--robot", "planar:1e308,1e308,1e308", "--objective", OBJ, "--at", "0.1,0.2,0.3"], &[], "--at 0.1,0.2,0.3: "),
        row("NaN joint value", &["eval", "--robot", "planar3r", "--objective", OBJ, "--at", "0.1,NaN,0.3"], &[], "--at: 'NaN' is not finite"),
        row("infinite task velocity", &["eval", "--robot", "planar3r", "--objective", OBJ, "--at", "0.1,0.2,0.3", "--xdot", "inf,0"], &[], "--xdot: 'inf' is not finite"),
        row("wrong joint count", &["eval", "--robot", "planar3r", "--objective", OBJ, "--at", "0.1,0.2"], &[], "the robot has 3 joints, got 2 values"),
        row("NaN parameter", &["eval", "--robot", "planar:r1,1,1", "--objective", OBJ, "--at", "0.1,0.2,0.3", "--param", "r1=nan"], &[], "--param: r1 = nan is not finite"),
        row("malformed parameter", &["eval", "--robot", "planar:r1,1,1", "--objective", OBJ, "--at", "0.1,0.2,0.3", "--param", "r1"], &[], "expected NAME=VALUE"),
        row("unbound parameter", &["eval", "--robot", "planar:r1,1,1", "--objective", OBJ, "--at", "0.1,0.2,0.3"], &[], "--param"),
        // Line breaks in quoted input stay escaped on the one line.
        row("line break in a constant objective", &["derive", "--robot", "planar3r", "--objective", "5 +\n 1"], &[], "the objective '5 +\\n 1' does not depend"),
        row("line break in a joint value", &["eval", "--robot", "planar3r", "--objective", OBJ, "--at", "0.1,0.2\nx,0.3"], &[], "--at: '0.2\\nx' is not a number"),
        row("line break in a URDF joint name", &["derive", "--robot", "nl.urdf", "--objective", OBJ], &[("nl.urdf", URDF_NEWLINE_NAMES)], "duplicate joint name 'j\\n1'"),
        // Paths and simulation options.
        row("path outside the workspace", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", "circle:5,0,0.5"], &[], "the start of the path is not reached"),
        row("path leaving the workspace", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", "line:1.5,0,4,0"], &[], "--path line:1.5,0,4,0: the path leaves the workspace at t = 3.8"),
        row("--cycles 0", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", CIRCLE, "--cycles", "0"], &[], "--cycles must be at least 1"),
        row("--period 0", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", CIRCLE, "--period", "0"], &[], "--period must be finite and positive"),
        row("--tolerance NaN", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", CIRCLE, "--tolerance", "NaN"], &[], "--tolerance must be finite and positive"),
        row("negative damping", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", CIRCLE, "--law", "dls", "--damping", "-1"], &[], "invalid parameter lambda = -1"),
        row("negative CLIK gain", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", CIRCLE, "--clik", "-1"], &[], "--clik must be finite and ≥ 0, got -1"),
        row("RK4 step of 1e-300", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", CIRCLE, "--integrator", "rk4", "--step", "1e-300"], &[], "--step must be finite, positive and at least 1e-9 of the period"),
        row("unknown law", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", CIRCLE, "--law", "magic"], &[], "unknown law 'magic'"),
        // certify: laws, configurations and loops.
        row("certify: unknown law", &["certify", "--robot", "planar3r", "--objective", OBJ, "--law", "pseudoinverse,magic"], &[], "--law: unknown law 'magic'; known: extended_jacobian,"),
        row("certify: the null-space law asked for", &["certify", "--robot", "planar3r", "--objective", OBJ, "--law", "null_space"], &[], "--law null_space: not analysed: the law is not linear in ẋ"),
        row("certify: DLS asked for", &["certify", "--robot", "planar3r", "--objective", OBJ, "--law", "extended_jacobian,dls"], &[], "--law dls: not analysed: damped least squares does not track the task"),
        row("certify: the numeric extended Jacobian asked for", &["certify", "--robot", "planar3r", "--objective", OBJ, "--law", "extended_jacobian_numeric"], &[], "--law extended_jacobian_numeric: not analysed: ∂G/∂q by finite differences"),
        row("certify: --at with too few joints", &["certify", "--robot", "planar3r", "--objective", OBJ, "--at", "0.1,0.2"], &[], "--at: the robot has 3 joints, got 2 values"),
        row("certify: --at with too many joints", &["certify", "--robot", "wrist4", "--objective", "manipulability2", "--at", "0.1,0.2,0.3,0.4,0.5"], &[], "--at: the robot has 4 joints, got 5 values"),
        row("certify: NaN in --at", &["certify", "--robot", "planar3r", "--objective", OBJ, "--at", "0.1,nan,0.3"], &[], "--at: 'nan' is not finite"),
        row("certify: --at at a kinematic singularity", &["certify", "--robot", "planar3r", "--objective", OBJ, "--law", "pseudoinverse", "--at", "0.3,0,0"], &[], "--at 0.3,0,0: pseudoinverse is singular at q = (0.3, 0, 0): kinematic singularity: J has nearly lost rank: μ_K = "),
        row("certify: --at at an algorithmic singularity", &["certify", "--robot", "planar3r", "--objective", OBJ, "--law", "extended_jacobian", "--at", "0.1,2.0943951023931953,2.0943951023931953"], &[], "extended_jacobian is singular at q = (0.1, 2.0943951023931953, 2.0943951023931953): algorithmic singularity: J is regular but J_e is not: μ_E = "),
        row("certify: --loop without --at", &["certify", "--robot", "planar3r", "--objective", OBJ, "--loop", "circle:0,0,0.01"], &[], "--loop needs --at: the configuration the loop starts from"),
        row("certify: malformed --loop", &["certify", "--robot", "planar3r", "--objective", OBJ, "--at", "0,1,1", "--loop", "circle:0,0"], &[], "--loop circle: expected 2 centre coordinates and a radius, got 2 numbers"),
        row("certify: symbolic lengths without values at --at", &["certify", "--robot", "planar:r1,r2,r3", "--objective", OBJ, "--law", "pseudoinverse", "--at", "0,1,1"], &[], "--at 0,1,1: the robot has symbolic parameters (r1, r2, r3): give their values (--param)"),
        row("certify: two relations for r = 1", &["certify", "--robot", "planar3r", "--objective", OBJ, "--law", "functional", "--constraint", "q2;q3"], &[], "functional: the functional constraint needs r = 1 relations, got 2"),
        row("certify: open --loop", &["certify", "--robot", "planar3r", "--objective", OBJ, "--at", "0,1,1", "--loop", "line:0,0,0.01,0"], &[], "the loop is open: a drift is predicted for closed loops"),
        row("malformed path", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", "circle:1,2"], &[], "--path circle: expected 2 centre coordinates and a radius, got 2 numbers"),
        row("negative radius", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", "circle:1.5,0,-0.5"], &[], "radius"),
        row("open path run twice", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", "line:1.5,0,1.6,0", "--cycles", "2"], &[], "is open and runs once"),
        row("degenerate ellipse", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", "ellipse:1.5,0,0.5,0"], &[], "the second semi-axis must be finite and positive, got 0"),
        row("unknown parameter", &["eval", "--robot", "planar:r1,1,1", "--objective", OBJ, "--at", "0.1,0.2,0.3", "--param", "r1=1,r9=2"], &[], "--param r9: the robot has no parameter 'r9' (its parameters: r1)"),
        row("joint given as parameter", &["eval", "--robot", "planar:r1,1,1", "--objective", OBJ, "--at", "0.1,0.2,0.3", "--param", "r1=1,q1=2"], &[], "--param q1: is a joint; give joint values with --at"),
        row("derive with an unknown parameter", &["derive", "--robot", "planar3r", "--objective", OBJ, "--param", "zz=2"], &[], "--param zz: the robot has no parameter 'zz' (its parameters: none)"),
        row("derive with a joint as parameter", &["derive", "--robot", "planar:r1,1,1", "--objective", OBJ, "--param", "q2=1"], &[], "--param q2: is a joint; give joint values with --at"),
        row("parameter given twice", &["eval", "--robot", "planar:r1,1,1", "--objective", OBJ, "--at", "0.1,0.2,0.3", "--param", "r1=1,r1=2"], &[], "--param: r1 is given twice"),
        row("parameter without a name", &["eval", "--robot", "planar:r1,1,1", "--objective", OBJ, "--at", "0.1,0.2,0.3", "--param", "=1"], &[], "--param: a name is missing before '=1'"),
        row("orientation path on a position task", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", "cone:0.3"], &[], "--path cone: an orientation path, but this task has 2 coordinates, not an orientation"),
        row("NaN in a path", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", "circle:1.5,nan,0.5"], &[], "'nan' is not finite"),
        // Output paths: checked before any work, and nothing left behind.
        Row { outputs: &["missing/map.svg"], ..row("map into a missing directory", &["map", "--robot", "planar3r", "--objective", OBJ, "--resolution", "10", "--out", "missing/map.svg"], &[], "--out missing/map.svg: the directory missing does not exist") },
        Row { outputs: &["file.txt/map.svg"], ..row("map into a file", &["map", "--robot", "planar3r", "--objective", OBJ, "--resolution", "10", "--out", "file.txt/map.svg"], &[("file.txt", "x")], "file.txt is not a directory") },
        row("map onto its own robot spec", &["map", "--robot", "spec.toml", "--objective", OBJ, "--resolution", "10", "--out", "spec.toml"], &[("spec.toml", PLANAR3)], "--out spec.toml: is the input spec.toml; choose another file"),
        row("simulate plot onto a special file", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", CIRCLE, "--plot", "/dev/null"], &[], "--plot /dev/null: it exists and is a special file (a device, FIFO or socket); kinsym replaces only regular files"),
        row("map to standard output", &["map", "--robot", "planar3r", "--objective", OBJ, "--resolution", "10", "--out", "-"], &[], "--out -: output goes to a named file, not to standard output"),
        row("map onto a directory", &["map", "--robot", "planar3r", "--objective", OBJ, "--resolution", "10", "--out", "{dir}"], &[], "is a directory, expected a file name"),
        Row { outputs: &["map.svg"], ..row("map resolution out of range", &["map", "--robot", "planar3r", "--objective", OBJ, "--resolution", "5", "--out", "map.svg"], &[], "--resolution must be between 10 and 2000") },
        Row { outputs: &["none/plot.svg"], ..row("simulate plot into a missing directory", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", CIRCLE, "--law", "pseudoinverse", "--plot", "none/plot.svg"], &[], "--plot none/plot.svg: the directory none does not exist") },
        Row { outputs: &["plot.svg"], ..row("simulate that fails before plotting", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", "circle:5,0,0.5", "--plot", "plot.svg"], &[], "not reached") },
        Row { outputs: &["map.png"], ..row("map into a PNG file", &["map", "--robot", "planar3r", "--objective", OBJ, "--resolution", "10", "--out", "map.png"], &[], "--out map.png: kinsym draws figures as SVG only, so the file name must end in .svg (it has '.png'); write map.svg") },
        Row { outputs: &["map"], ..row("map into a file without extension", &["map", "--robot", "planar3r", "--objective", OBJ, "--resolution", "10", "--out", "map"], &[], "--out map: kinsym draws figures as SVG only, so the file name must end in .svg (it has no extension)") },
        Row { outputs: &["plot.PNG"], ..row("simulate plot into a PNG file", &["simulate", "--robot", "planar3r", "--objective", OBJ, "--path", CIRCLE, "--plot", "plot.PNG"], &[], "--plot plot.PNG: kinsym draws figures as SVG only, so the file name must end in .svg (it has '.PNG'); write plot.svg") },
        Row { outputs: &["f/report", "f/report/report.md"], ..row("paper into a file", &["paper", "--out", "f/report"], &[("f", "x")], "--out f/report: f is not a directory") },
        row("ik target out of reach", &["ik", "--robot", "planar3r", "--objective", OBJ, "--target", "4,0"], &[], "ik: unreachable: the best configuration found is 1.000e0 m"),
        row("ik NaN target", &["ik", "--robot", "planar3r", "--objective", OBJ, "--target", "nan,0"], &[], "--target: 'nan' is not finite"),
        row("ik NaN seed", &["ik", "--robot", "planar3r", "--objective", OBJ, "--target", "1,1", "--seed", "0,NaN,0"], &[], "--seed: 'NaN' is not finite"),
        row("ik seed outside the limits", &["ik", "--robot", "iiwa7", "--objective", "joint_centering", "--target-q", "0,0,0,0,0,0,0", "--seed", "0,3,0,0,0,0,0"], &[], "ik: the seed's joint 2 = 3 lies outside its limits [-2.0943951023931953, 2.0943951023931953]"),
        row("ik non-rigid target", &["ik", "--robot", "iiwa7", "--objective", "joint_centering", "--target", "1,0.1,0,0.3,0,1,0,0,0,0,1,0.5"], &[], "ik: the target is not a rigid transform: the orthonormality of the rotation is off by 1e-1"),
        row("ik reflected target", &["ik", "--robot", "iiwa7", "--objective", "joint_centering", "--target", "1,0,0,0.3,0,1,0,0,0,0,-1,0.5"], &[], "the determinant of the rotation is off by 2e0"),
        row("ik target of the wrong size", &["ik", "--robot", "planar3r", "--objective", OBJ, "--target", "1,1,1"], &[], "ik: the target has 3 numbers; 2 expected"),
        row("ik seed of the wrong size", &["ik", "--robot", "planar3r", "--objective", OBJ, "--target", "1,1", "--seed", "0,1"], &[], "ik: the seed has 2 numbers; one per joint expected"),
        row("ik without a target", &["ik", "--robot", "planar3r", "--objective", OBJ], &[], "give the target: --target NUMBERS, --target-q Q1,… or --targets FILE.json"),
        row("ik batch that is not JSON", &["ik", "--robot", "planar3r", "--objective", OBJ, "--targets", "t.json"], &[("t.json", "[[1, 1], ")], "--targets t.json: not JSON"),
        row("ik batch with a bad target", &["ik", "--robot", "planar3r", "--objective", OBJ, "--targets", "t.json"], &[("t.json", "[[1, 1], [1, 2, 3]]")], "--targets: target 2: the target has 3 numbers; 2 expected"),
        row("ik zero time limit", &["ik", "--robot", "planar3r", "--objective", OBJ, "--target", "1,1", "--time-limit-ms", "0"], &[], "--time-limit-ms must be finite and positive, got 0"),
    ]
}

/// Rows whose files are built at run time.
fn urdf_rows() -> Vec<(Row, Vec<(&'static str, String)>)> {
    let urdf_row = |name, expect, xyz: &str, j2: &str| {
        let mut r = row(
            name,
            &["derive", "--robot", "arm.urdf", "--task", "planar-position", "--objective", OBJ],
            &[],
            expect,
        );
        r.outputs = &[];
        (r, vec![("arm.urdf", urdf(xyz, j2))])
    };
    vec![
        urdf_row(
            "NaN URDF origin",
            "origin xyz of joint 'j2' must be finite, found NaN",
            "NaN 0 0",
            "j2",
        ),
        urdf_row(
            "infinite URDF origin",
            "origin xyz of joint 'j2' must be finite, found inf",
            "1 inf 0",
            "j2",
        ),
        urdf_row("duplicate joint names in URDF", "duplicate joint name 'j1'", "1 0 0", "j1"),
        urdf_row("empty joint name in URDF", "a joint name is empty", "1 0 0", ""),
    ]
}

/// A fresh directory for one row.
fn row_dir(index: usize) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("kinsym-bad-input-{}-{index}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    dir
}

/// The names in `dir`, recursively, relative to it.
fn listing(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let path = entry.path();
            out.push(path.strip_prefix(dir).unwrap_or(&path).display().to_string());
            if path.is_dir() {
                stack.push(path);
            }
        }
    }
    out.sort();
    out
}

/// Runs one row and returns what is wrong with it, if anything.
fn check(index: usize, row: &Row, files: &[(&str, String)]) -> Option<String> {
    let dir = row_dir(index);
    for (name, text) in files {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).expect("a directory for an input file");
        }
        std::fs::write(&path, text).expect("an input file");
    }
    let before = listing(&dir);
    let dir_text = dir.display().to_string();
    let args: Vec<String> = row.args.iter().map(|a| a.replace("{dir}", &dir_text)).collect();
    let out = Command::new(env!("CARGO_BIN_EXE_kinsym"))
        .args(&args)
        .current_dir(&dir)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("the kinsym binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let after = listing(&dir);
    let _ = std::fs::remove_dir_all(&dir);
    let problem = |what: String| {
        Some(format!("{}: {what}\n  args: {args:?}\n  stderr: {stderr:?}", row.name))
    };
    if out.status.success() {
        return problem("exited successfully".into());
    }
    if out.status.code().is_none() {
        return problem("killed by a signal".into());
    }
    if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") {
        return problem("panicked".into());
    }
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    let Some(first) = lines.first() else { return problem("nothing on stderr".into()) };
    if !first.starts_with("error: ") {
        return problem("the first line is not 'error: …'".into());
    }
    if !first.contains(row.expect) {
        return problem(format!("the error line lacks {:?}", row.expect));
    }
    let extra_ok = row.caret
        && lines.len() == 3
        && lines[2].trim_start().starts_with('^')
        && lines[2].trim().chars().all(|c| c == '^');
    if lines.len() != 1 && !extra_ok {
        return problem(format!("{} lines on stderr, expected one", lines.len()));
    }
    for output in row.outputs {
        if after.iter().any(|p| p == output) {
            return problem(format!("left {output} behind"));
        }
    }
    if after != before {
        return problem(format!("the directory changed: {before:?} → {after:?}"));
    }
    None
}

#[test]
fn every_bad_input_fails_with_one_clear_line_and_no_output() {
    let mut rows: Vec<(Row, Vec<(&str, String)>)> = rows()
        .into_iter()
        .map(|r| {
            let files = r.files.iter().map(|&(n, t)| (n, t.to_owned())).collect();
            (r, files)
        })
        .collect();
    rows.extend(urdf_rows());
    eprintln!("{} rows", rows.len());
    let failures: Vec<String> =
        rows.iter().enumerate().filter_map(|(i, (row, files))| check(i, row, files)).collect();
    assert!(
        failures.is_empty(),
        "{} of {} rows failed:\n{}",
        failures.len(),
        rows.len(),
        failures.join("\n")
    );
}

#[test]
fn the_matrix_detects_what_it_checks() {
    // A row that succeeds, one whose text is wrong and one that writes output must be flagged,
    // or the matrix above could pass vacuously.
    let ok = row("succeeds", &["derive", "--robot", "planar3r", "--objective", OBJ], &[], "x");
    assert!(check(1000, &ok, &[]).is_some_and(|p| p.contains("exited successfully")));
    let wrong =
        row("wrong text", &["derive", "--robot", "scara", "--objective", OBJ], &[], "no such text");
    assert!(check(1001, &wrong, &[]).is_some_and(|p| p.contains("lacks")));
    let mut writes = row(
        "writes",
        &[
            "simulate",
            "--robot",
            "planar3r",
            "--objective",
            OBJ,
            "--path",
            "line:1.5,0,1.5,0.2",
            "--law",
            "extended_jacobian,nosuch",
            "--plot",
            "p.svg",
        ],
        &[],
        "unknown law",
    );
    writes.outputs = &["p.svg"];
    // Fails on the law before writing anything: the check passes…
    assert_eq!(check(1002, &writes, &[]), None);
    // …while a run that writes its plot and then fails is caught.
    let mut late = row(
        "late",
        &[
            "simulate",
            "--robot",
            "planar3r",
            "--objective",
            OBJ,
            "--path",
            "line:1.2,0.3,-1.2,-0.3",
            "--guess",
            "0.3,1.4,1.4",
            "--law",
            "extended_jacobian",
            "--plot",
            "p.svg",
        ],
        &[],
        "algorithmic singularity",
    );
    late.outputs = &["p.svg"];
    assert!(
        check(1003, &late, &[]).is_some_and(|p| p.contains("left p.svg behind")),
        "the origin line stops after plotting"
    );
}

/// `kinsym eval` on pseudo-random objective text (tokens of the syntax, valid and not, from a
/// fixed-seed generator): it may fail, but only with exit status 1 and an `error:` line, never
/// a panic (status 101) or a signal.
#[test]
fn eval_never_panics_on_random_objectives() {
    const TOKENS: [&str; 30] = [
        "q1",
        "q2",
        "q3",
        "θ3",
        "sin",
        "cos",
        "sqrt",
        "ln",
        "exp",
        "abs",
        "(",
        ")",
        "+",
        "-",
        "*",
        "/",
        "^",
        "2",
        "0",
        "0.5",
        "1e300",
        "pi",
        "manipulability2",
        "manipulability",
        "joint_centering",
        "sin_sq(2,3)",
        "max:",
        ",",
        " ",
        "^-",
    ];
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = |k: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % k as u64) as usize
    };
    let mut outcomes = [0usize; 2];
    for case in 0..48 {
        let len = 1 + next(10);
        let text: String = (0..len).map(|_| TOKENS[next(TOKENS.len())]).collect();
        let out = Command::new(env!("CARGO_BIN_EXE_kinsym"))
            .args(["eval", "--robot", "planar3r", "--objective", &text, "--at", "0.3,1.2,-0.7"])
            .env_remove("RUST_BACKTRACE")
            .output()
            .expect("the kinsym binary runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        let code = out.status.code();
        assert!(
            matches!(code, Some(0 | 1)) && !stderr.contains("panicked"),
            "case {case}: {text:?} exited with {code:?}: {stderr}"
        );
        outcomes[usize::from(code == Some(0))] += 1;
        if code == Some(1) {
            assert!(stderr.starts_with("error: "), "case {case}: {text:?}: {stderr}");
        } else {
            let v: serde_json::Value =
                serde_json::from_slice(&out.stdout).expect("JSON on success");
            assert!(v["qdot"].is_object(), "case {case}: {text:?}");
        }
    }
    // The fixed seed exercises both outcomes.
    eprintln!("failures, successes: {outcomes:?}");
    assert!(outcomes[0] > 0 && outcomes[1] > 0, "{outcomes:?}");
}
