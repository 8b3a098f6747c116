//! Solver spec files: [`SolverSpec`] (a TOML file of `generated/robots/`), [`parse_spec`], and
//! the spec as a [`ProblemSpec`], derived through the one problem path ([`derive_spec`]).

use std::path::{Path, PathBuf};

use crate::derivation::Derivation;
use crate::expr::Graph;
use crate::kinematics::Task;
use crate::problem::ProblemSpec;

use super::target::{Float, Lang, Target};
use super::EmitError;

/// What to generate: a robot, a task, an objective and the solver's name.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// The module / type name of the solver (a Rust identifier).
    pub name: String,
    /// A preset name, a `.toml` spec or a `.urdf` file (relative to the spec's directory).
    pub robot: String,
    /// The task; the robot's own when absent.
    #[serde(default, deserialize_with = "task_from_name")]
    pub task: Option<Task>,
    /// The objective (see [`crate::objective::Objective::parse`]).
    pub objective: String,
    /// URDF base link.
    #[serde(default)]
    pub base: Option<String>,
    /// URDF tip link.
    #[serde(default)]
    pub tip: Option<String>,
    /// The languages to write (`lang = ["rust", "c"]`): `NAME.rs` and/or `NAME.h` (functions
    /// prefixed `NAME_`); Rust alone when absent.
    #[serde(default = "rust_only", deserialize_with = "langs_from_names")]
    pub lang: Vec<Lang>,
    /// The float type, `"f64"` (default) or `"f32"`, for every language written.
    #[serde(default, deserialize_with = "float_from_name")]
    pub float: Float,
    /// `no_std = true`: the Rust module uses only `core` and `libm` (see [`Target`]).
    #[serde(default)]
    pub no_std: bool,
}

impl SolverSpec {
    /// The form of the Rust module this spec asks for.
    #[must_use]
    pub fn target(&self) -> Target {
        Target { float: self.float, no_std: self.no_std }
    }
}

fn rust_only() -> Vec<Lang> {
    vec![Lang::Rust]
}

fn langs_from_names<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<Lang>, D::Error> {
    let names: Vec<String> = serde::Deserialize::deserialize(d)?;
    if names.is_empty() {
        return Err(serde::de::Error::custom("lang is empty; give \"rust\", \"c\" or both"));
    }
    let mut langs = Vec::new();
    for n in names {
        let lang = Lang::from_name(&n).ok_or_else(|| {
            serde::de::Error::custom(format!("unknown language '{n}'; known: rust, c"))
        })?;
        if !langs.contains(&lang) {
            langs.push(lang);
        }
    }
    Ok(langs)
}

fn float_from_name<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Float, D::Error> {
    let name: String = serde::Deserialize::deserialize(d)?;
    Float::from_name(&name).ok_or_else(|| {
        serde::de::Error::custom(format!("unknown float type '{name}'; known: f64, f32"))
    })
}

fn task_from_name<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<Task>, D::Error> {
    let name: Option<String> = serde::Deserialize::deserialize(d)?;
    match name {
        None => Ok(None),
        Some(n) => Task::from_name(&n)
            .map(Some)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown task '{n}'"))),
    }
}

/// The problem a spec states (robot, links, task, objective), robot paths as written: the one
/// conversion from a spec file to the problem path.
impl From<&SolverSpec> for ProblemSpec {
    fn from(spec: &SolverSpec) -> ProblemSpec {
        ProblemSpec {
            robot: spec.robot.clone(),
            base: spec.base.clone(),
            tip: spec.tip.clone(),
            task: spec.task,
            objective: spec.objective.clone(),
        }
    }
}

/// Reads a solver spec from TOML text (see [`SolverSpec`]); the message has line and column.
pub fn parse_spec(text: &str) -> Result<SolverSpec, String> {
    let spec: SolverSpec = toml::from_str(text)
        .map_err(|e| e.message().to_owned() + &super::location(text, e.span()))?;
    if spec.no_std && !spec.lang.contains(&Lang::Rust) {
        return Err("no_std = true applies to the Rust module only, and lang has no \"rust\": a C header needs only <math.h> already".into());
    }
    Ok(spec)
}

/// The robot file a spec names (`.toml` or `.urdf`, any case, as [`crate::kinematics::Chain::load`] tells
/// them from presets), relative to the spec's directory `dir`; `None` for a preset.
pub fn robot_file(spec: &SolverSpec, dir: &Path) -> Option<PathBuf> {
    ProblemSpec::from(spec).relative_to(dir).robot_file().map(Path::to_owned)
}

/// Loads the robot of a spec (paths relative to `dir`) and derives everything, through the
/// one problem path ([`ProblemSpec::derive`]).
pub fn derive_spec(
    graph: &mut Graph,
    spec: &SolverSpec,
    dir: &Path,
) -> Result<Derivation, EmitError> {
    Ok(ProblemSpec::from(spec).relative_to(dir).derive(graph)?.derivation)
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "name = \"arm\"\nrobot = \"planar3r\"\nobjective = \"sin_sq(2,3)\"\n";

    /// `lang`, `float` and `no_std` read as documented; a wrong value is an error naming it,
    /// with its line and column.
    #[test]
    fn languages_float_and_no_std_parse_and_bad_values_are_located() {
        let spec = parse_spec(HEAD).unwrap();
        assert_eq!(
            (spec.lang.as_slice(), spec.float, spec.no_std),
            (&[Lang::Rust][..], Float::F64, false)
        );
        let spec = parse_spec(&format!(
            "{HEAD}lang = [\"rust\", \"c\"]\nfloat = \"f32\"\nno_std = true\n"
        ))
        .unwrap();
        assert_eq!(spec.lang, [Lang::Rust, Lang::C]);
        assert_eq!(spec.target(), Target { float: Float::F32, no_std: true });
        let err = parse_spec(&format!("{HEAD}lang = [\"rust\", \"fortran\"]\n")).unwrap_err();
        assert!(err.contains("unknown language 'fortran'; known: rust, c at line 4"), "{err}");
        let err = parse_spec(&format!("{HEAD}float = \"f16\"\n")).unwrap_err();
        assert!(
            err.contains("unknown float type 'f16'; known: f64, f32 at line 4, column 9"),
            "{err}"
        );
        let err = parse_spec(&format!("{HEAD}lang = []\n")).unwrap_err();
        assert!(err.contains("lang is empty"), "{err}");
        let err = parse_spec(&format!("{HEAD}lang = [\"c\"]\nno_std = true\n")).unwrap_err();
        assert!(err.contains("no_std = true applies to the Rust module only"), "{err}");
    }
}
