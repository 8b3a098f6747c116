//! The robot, task and objective every subcommand starts from, and the argument parsers they
//! share.

use anyhow::{bail, Context as _, Result};
use clap::Args;
use kinsym::derivation::Derivation;
use kinsym::kinematics::Task;
use kinsym::number::Rational;
use kinsym::problem::{Loaded, ProblemSpec};
use kinsym::Graph;

/// What every subcommand needs: a robot, a task and an objective.
#[derive(Args)]
pub struct Problem {
    /// A preset (planar3r, planar:1,0.8,0.5, planar4r, wrist4, puma7, iiwa7), a .toml spec or a
    /// .urdf file.
    #[arg(long)]
    pub robot: String,
    /// The objective g: sin_sq(2,3), manipulability2, manipulability, joint_centering, or an
    /// expression in q1…qn; optionally prefixed max: or min:.
    #[arg(long, allow_hyphen_values = true)]
    pub objective: String,
    /// The task (default: the robot's own; pose for URDF).
    #[arg(long, value_parser = parse_task)]
    pub task: Option<Task>,
    /// URDF base link.
    #[arg(long)]
    pub base: Option<String>,
    /// URDF tip link.
    #[arg(long)]
    pub tip: Option<String>,
    /// Values of symbolic robot parameters, e.g. r1=1,r2=0.8 (derive prints the closed forms
    /// with them substituted; emit refuses them).
    #[arg(long, value_name = "NAME=VALUE,…")]
    pub param: Option<String>,
}

/// A task by its command-line name.
pub fn parse_task(text: &str) -> Result<Task, String> {
    Task::from_name(text).ok_or_else(|| {
        let names: Vec<&str> = Task::ALL.iter().map(|t| t.name()).collect();
        format!("unknown task '{text}'; known tasks: {}", names.join(", "))
    })
}

/// A comma-separated list of finite numbers.
pub fn parse_list(text: &str, what: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|s| {
            let s = s.trim();
            let v: f64 = s.parse().with_context(|| format!("{what}: '{s}' is not a number"))?;
            if !v.is_finite() {
                bail!("{what}: '{s}' is not finite");
            }
            Ok(v)
        })
        .collect()
}

/// The functional constraint's relations of `--constraint`: expressions separated by ';'.
pub fn parse_relations(graph: &mut Graph, text: &str) -> Result<Vec<kinsym::ExprId>> {
    text.split(';')
        .map(|r| {
            kinsym::parse::parse(graph, r.trim())
                .map_err(|e| anyhow::anyhow!("--constraint '{}': {e}", r.trim()))
        })
        .collect()
}

/// `NAME=VALUE,…` pairs.
/// Names are checked against the derivation: each must be a robot parameter (a symbol of the
/// kinematics or the objective other than a joint), named once.
pub fn parse_params(
    graph: &Graph,
    d: &Derivation,
    text: Option<&str>,
) -> Result<Vec<(String, f64)>> {
    let Some(text) = text else { return Ok(Vec::new()) };
    let params = parse_pairs(text)?;
    let mut roots: Vec<kinsym::ExprId> = d.model.jacobian.iter().flatten().copied().collect();
    roots.extend(d.model.position);
    roots.extend(d.model.rotation.iter().flatten());
    roots.push(d.g);
    let tape = kinsym::tape::Tape::new(graph, &roots);
    let known: Vec<&str> = tape
        .symbols()
        .iter()
        .filter(|&&s| s != kinsym::SymbolId::PI && !d.model.joints.contains(&s))
        .map(|&s| graph.symbol_name(s))
        .collect();
    for (name, _) in &params {
        let is_joint = d.model.joints.iter().any(|&s| graph.symbol_name(s) == name)
            || d.model.joint_names.iter().any(|j| j == name);
        if is_joint {
            bail!("--param {name}: is a joint; give joint values with --at (or --guess)");
        }
        if !known.contains(&name.as_str()) {
            let list = if known.is_empty() { "none".to_owned() } else { known.join(", ") };
            bail!("--param {name}: the robot has no parameter '{name}' (its parameters: {list})");
        }
    }
    Ok(params)
}

/// [`parse_params`] with each value as the exact decimal it was written as (`0.8` = 4/5), for
/// the symbolic views (`derive`, `poles`, `map`).
pub fn parse_exact_params(
    graph: &Graph,
    d: &Derivation,
    text: Option<&str>,
) -> Result<Vec<(String, Rational)>> {
    parse_params(graph, d, text)?
        .into_iter()
        .map(|(name, v)| {
            Rational::from_f64_decimal(v)
                .map(|r| (name.clone(), r))
                .with_context(|| format!("--param: {name} is not a finite number"))
        })
        .collect()
}

/// `NAME=VALUE,…` with finite values and distinct, non-empty names.
fn parse_pairs(text: &str) -> Result<Vec<(String, f64)>> {
    text.split(',')
        .map(|pair| {
            let (name, value) = pair
                .split_once('=')
                .with_context(|| format!("--param: expected NAME=VALUE, got '{pair}'"))?;
            let v: f64 = value
                .trim()
                .parse()
                .with_context(|| format!("--param: '{}' is not a number", value.trim()))?;
            if !v.is_finite() {
                bail!("--param: {} = {} is not finite", name.trim(), value.trim());
            }
            if name.trim().is_empty() {
                bail!("--param: a name is missing before '={}'", value.trim());
            }
            Ok((name.trim().to_owned(), v))
        })
        .collect::<Result<Vec<(String, f64)>>>()
        .and_then(|params| {
            for (i, (name, _)) in params.iter().enumerate() {
                if params[..i].iter().any(|(n, _)| n == name) {
                    bail!("--param: {name} is given twice");
                }
            }
            Ok(params)
        })
}

/// Loads the robot and derives everything for the objective. What the objective assumes on
/// the user's behalf (`joint_centering` on joints without limits) is a warning on stderr.
pub fn derive(graph: &mut Graph, p: &Problem) -> Result<Derivation> {
    Ok(derive_all(graph, p)?.derivation)
}

/// [`derive`], keeping the chain (for drawing the arm).
pub fn derive_all(graph: &mut Graph, p: &Problem) -> Result<Loaded> {
    let derived = p.spec().derive(graph)?;
    let d = &derived.derivation;
    if let Some(note) = d.objective.uncentred_note(&d.model) {
        eprintln!("warning: {note}");
    }
    Ok(derived)
}

impl Problem {
    /// The problem as the library states it.
    pub fn spec(&self) -> ProblemSpec {
        ProblemSpec {
            robot: self.robot.clone(),
            base: self.base.clone(),
            tip: self.tip.clone(),
            task: self.task,
            objective: self.objective.clone(),
        }
    }
}
