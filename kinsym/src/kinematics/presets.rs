//! Named robots: the paper's planar arms, a redundant spherical wrist and two real 7-joint arms.
//!
//! | preset | joints | task | r | source |
//! |---|---|---|---|---|
//! | `planar3r` | 3 R, unit links | planar-position | 1 | the paper's Fig. 3.1 |
//! | `planar:r1,r2,…` | one R per length | planar-position | n − 2 | lengths are numbers or symbols |
//! | `planar4r` | 4 R, unit links | planar-position | 2 | |
//! | `wrist4` | 4 R, axes through one point | orientation | 1 | DH below |
//! | `puma7` | turntable + PUMA 560 | pose | 1 | Corke's standard DH, below |
//! | `iiwa7` | KUKA LBR iiwa 14 R820 | pose | 1 | standard DH, below |
//!
//! `wrist4` is standard DH with a = d = 0 and twists α = π/2, −π/2, π/2, 0. Every axis passes
//! through the origin, so the tip only rotates. Joints 1–3 alone form a Z–Y–Z Euler wrist
//! (rotations about z, about the rotated −y, about the rotated z), which reaches every
//! orientation; the fourth joint, about the next rotated −y, makes every fibre a curve: m = 3,
//! n = 4, r = 1, and any orientation is reachable with a self-motion. The zero configuration is
//! singular: the axes are z, −y, z, −y, all in one plane.
//!
//! `puma7` is the PUMA 560 in the standard DH parameters of Corke's Robotics Toolbox
//! (`mdl_puma560`, after Corke and Armstrong-Hélouvry 1994), with that model's joint limits:
//!
//! | joint | d | a | α | limits (°) |
//! |---|---|---|---|---|
//! | 1 (turntable) | 0 | 0.5 | 0 | none |
//! | 2 (PUMA 1) | 0 | 0 | π/2 | ±160 |
//! | 3 (PUMA 2) | 0 | 0.4318 | 0 | −45 … 225 |
//! | 4 (PUMA 3) | 0.15005 | 0.0203 | −π/2 | −225 … 45 |
//! | 5 (PUMA 4) | 0.4318 | 0 | π/2 | −110 … 170 |
//! | 6 (PUMA 5) | 0 | 0 | −π/2 | ±100 |
//! | 7 (PUMA 6) | 0 | 0 | 0 | ±266 |
//!
//! The added joint comes first: a turntable about the base z axis that carries the PUMA's base
//! 0.5 m off its centre, as an arm mounted on a rotary positioner. Its axis is parallel to the
//! PUMA's waist axis but offset, so the two together move the shoulder in the plane and the
//! redundancy is genuine (adding a joint at the flange, about the last axis, would only repeat
//! joint 6).
//!
//! `iiwa7` is the KUKA LBR iiwa 14 R820 in standard DH, tool frame at the flange:
//!
//! | joint | d | a | α | limits (°) |
//! |---|---|---|---|---|
//! | 1 | 0.36 | 0 | −π/2 | ±170 |
//! | 2 | 0 | 0 | π/2 | ±120 |
//! | 3 | 0.42 | 0 | π/2 | ±170 |
//! | 4 | 0 | 0 | −π/2 | ±120 |
//! | 5 | 0.40 | 0 | −π/2 | ±170 |
//! | 6 | 0 | 0 | π/2 | ±120 |
//! | 7 | 0.126 | 0 | 0 | ±175 |
//!
//! All revolute joints have θ₀ = 0. Each preset has a spec file `robots/<preset>.toml` that
//! describes the same chain (a test checks it).

use super::dh::{DhConvention, DhRow};
use super::param;
use super::{Chain, KinematicsError, Task};
use crate::expr::{ExprId, Graph};

/// The presets, as listed in errors and help texts.
pub const PRESET_NAMES: [&str; 6] =
    ["planar3r", "planar4r", "planar:r1,r2,…", "wrist4", "puma7", "iiwa7"];

/// A DH row of a preset table: d, a, α as expression text, and limits in degrees.
type Row = (&'static str, &'static str, &'static str, Option<(i32, i32)>);

#[rustfmt::skip]
const WRIST4: [Row; 4] = [
    ("0", "0", "pi/2",  None),
    ("0", "0", "-pi/2", None),
    ("0", "0", "pi/2",  None),
    ("0", "0", "0",     None),
];

#[rustfmt::skip]
const PUMA7: [Row; 7] = [
    ("0",       "0.5",    "0",     None),
    ("0",       "0",      "pi/2",  Some((-160, 160))),
    ("0",       "0.4318", "0",     Some((-45, 225))),
    ("0.15005", "0.0203", "-pi/2", Some((-225, 45))),
    ("0.4318",  "0",      "pi/2",  Some((-110, 170))),
    ("0",       "0",      "-pi/2", Some((-100, 100))),
    ("0",       "0",      "0",     Some((-266, 266))),
];

#[rustfmt::skip]
const IIWA7: [Row; 7] = [
    ("0.36",  "0", "-pi/2", Some((-170, 170))),
    ("0",     "0", "pi/2",  Some((-120, 120))),
    ("0.42",  "0", "pi/2",  Some((-170, 170))),
    ("0",     "0", "-pi/2", Some((-120, 120))),
    ("0.40",  "0", "-pi/2", Some((-170, 170))),
    ("0",     "0", "pi/2",  Some((-120, 120))),
    ("0.126", "0", "0",     Some((-175, 175))),
];

impl Chain {
    /// A named robot and its default task; see the table in this module's documentation.
    pub fn preset(graph: &mut Graph, name: &str) -> Result<(Chain, Task), KinematicsError> {
        let (chain, task) = match name {
            "planar3r" => (unit_planar(graph, 3)?, Task::PlanarPosition),
            "planar4r" => (unit_planar(graph, 4)?, Task::PlanarPosition),
            "wrist4" => (dh_table(graph, &WRIST4)?, Task::Orientation),
            "puma7" => (dh_table(graph, &PUMA7)?, Task::Pose),
            "iiwa7" => (dh_table(graph, &IIWA7)?, Task::Pose),
            _ => match name.strip_prefix("planar:") {
                Some(lengths) => (planar_lengths(graph, name, lengths)?, Task::PlanarPosition),
                None => {
                    return Err(KinematicsError::UnknownPreset {
                        name: name.to_owned(),
                        known: PRESET_NAMES.join(", "),
                    })
                }
            },
        };
        Ok((chain.with_name(name).with_default_task(Some(task)), task))
    }
}

/// `n` unit links.
fn unit_planar(graph: &mut Graph, n: usize) -> Result<Chain, KinematicsError> {
    let one = graph.int(1);
    Chain::planar(graph, &vec![one; n])
}

/// `planar:1,0.8,r3`: one link per comma-separated number or expression.
fn planar_lengths(graph: &mut Graph, name: &str, list: &str) -> Result<Chain, KinematicsError> {
    let lengths = list
        .split(',')
        .enumerate()
        .map(|(i, text)| {
            param::parse_parameter(graph, text.trim()).map_err(|e| KinematicsError::BadParameter {
                what: format!("length {} of preset '{name}'", i + 1),
                text: text.trim().to_owned(),
                message: e.to_string(),
            })
        })
        .collect::<Result<Vec<ExprId>, _>>()?;
    Chain::planar(graph, &lengths)
}

/// A standard DH chain from a preset table.
fn dh_table(graph: &mut Graph, table: &[Row]) -> Result<Chain, KinematicsError> {
    let mut rows = Vec::with_capacity(table.len());
    for &(d, a, alpha, limits) in table {
        let (d, a, alpha) = (expr(graph, d)?, expr(graph, a)?, expr(graph, alpha)?);
        // Limits go through the same text as a spec's `"-170*pi/180"`, so they are the same
        // floats bit for bit.
        let mut row = DhRow::revolute(graph, d, a, alpha);
        if let Some((lo, hi)) = limits {
            let lo = expr(graph, &format!("{lo}*pi/180"))?;
            let hi = expr(graph, &format!("{hi}*pi/180"))?;
            row = row.with_limits(graph, lo, hi).map_err(|message| {
                KinematicsError::BadParameter {
                    what: "limits".into(),
                    text: String::new(),
                    message,
                }
            })?;
        }
        rows.push(row);
    }
    Chain::dh(graph, &rows, DhConvention::Standard)
}

/// A parameter of a preset table.
fn expr(graph: &mut Graph, text: &str) -> Result<ExprId, KinematicsError> {
    param::parse_parameter(graph, text).map_err(|e| KinematicsError::BadParameter {
        what: "preset parameter".into(),
        text: text.to_owned(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::testkit::{check_jacobian, dh_numeric, pose, Rng};

    /// Each preset's J agrees with finite differences of its own f or pose at 100 random
    /// configurations, for its default task and for every spatial task.
    #[test]
    fn jacobians_agree_with_finite_differences() {
        for name in ["planar3r", "planar4r", "planar:1,0.8,0.5", "wrist4", "puma7", "iiwa7"] {
            let mut g = Graph::new();
            let (chain, task) = Chain::preset(&mut g, name).unwrap();
            for task in [task, Task::Position, Task::Orientation, Task::Pose] {
                let model = chain.model(&mut g, task).unwrap();
                check_jacobian(&g, &model, &[], 100);
            }
        }
        let mut g = Graph::new();
        let (chain, task) = Chain::preset(&mut g, "planar:r1,r2,r3").unwrap();
        let model = chain.model(&mut g, task).unwrap();
        check_jacobian(&g, &model, &[("r1", 1.3), ("r2", 0.7), ("r3", 0.4)], 100);
    }

    #[test]
    fn dimensions_and_redundancy() {
        let cases = [
            ("planar3r", 3, 2, 1),
            ("planar4r", 4, 2, 2),
            ("planar:1,0.8,0.5", 3, 2, 1),
            ("wrist4", 4, 3, 1),
            ("puma7", 7, 6, 1),
            ("iiwa7", 7, 6, 1),
        ];
        for (name, n, m, r) in cases {
            let mut g = Graph::new();
            let (chain, task) = Chain::preset(&mut g, name).unwrap();
            let model = chain.model(&mut g, task).unwrap();
            assert_eq!((model.dof(), model.task_dim(), model.redundancy()), (n, m, r), "{name}");
            assert_eq!(chain.name(), name);
        }
    }

    /// An independent FK: the DH product in nalgebra `Matrix4`s, from the tables as floats.
    #[test]
    fn real_arms_agree_with_a_numeric_dh_product() {
        use std::f64::consts::FRAC_PI_2 as H;
        #[rustfmt::skip]
        let iiwa = [
            (false, 0.36, 0.0, -H, 0.0), (false, 0.0, 0.0, H, 0.0), (false, 0.42, 0.0, H, 0.0),
            (false, 0.0, 0.0, -H, 0.0), (false, 0.40, 0.0, -H, 0.0), (false, 0.0, 0.0, H, 0.0),
            (false, 0.126, 0.0, 0.0, 0.0),
        ];
        #[rustfmt::skip]
        let puma = [
            (false, 0.0, 0.5, 0.0, 0.0), (false, 0.0, 0.0, H, 0.0),
            (false, 0.0, 0.4318, 0.0, 0.0), (false, 0.15005, 0.0203, -H, 0.0),
            (false, 0.4318, 0.0, H, 0.0), (false, 0.0, 0.0, -H, 0.0), (false, 0.0, 0.0, 0.0, 0.0),
        ];
        for (name, table) in [("iiwa7", iiwa), ("puma7", puma)] {
            let mut g = Graph::new();
            let (chain, task) = Chain::preset(&mut g, name).unwrap();
            let model = chain.model(&mut g, task).unwrap();
            let mut rng = Rng::new(5);
            for _ in 0..100 {
                let q = rng.config(7);
                let (p, r) = pose(&g, &model, &q, &[]);
                let t = dh_numeric(&table, &q, false);
                for i in 0..3 {
                    assert!((p[i] - t[(i, 3)]).abs() < 1e-12, "{name} p at {q:?}");
                    for j in 0..3 {
                        assert!((r[i][j] - t[(i, j)]).abs() < 1e-12, "{name} R at {q:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn wrist4_is_singular_at_zero_only_in_rank() {
        let mut g = Graph::new();
        let (chain, task) = Chain::preset(&mut g, "wrist4").unwrap();
        let model = chain.model(&mut g, task).unwrap();
        // At q = 0 every axis lies in the y–z plane: the x row of J vanishes.
        let j = crate::kinematics::testkit::jacobian(&g, &model, &[0.0; 4], &[]);
        assert!(j[0].iter().all(|x| x.abs() < 1e-15), "{j:?}");
        // Elsewhere J has full rank 3.
        let q = [0.3, 0.7, -1.1, 0.4];
        let j = crate::kinematics::testkit::jacobian(&g, &model, &q, &[]);
        let m = nalgebra::DMatrix::from_fn(3, 4, |r, c| j[r][c]);
        assert_eq!(m.rank(1e-9), 3);
    }

    #[test]
    fn limits_are_kept_in_radians() {
        let mut g = Graph::new();
        let (chain, task) = Chain::preset(&mut g, "iiwa7").unwrap();
        let model = chain.model(&mut g, task).unwrap();
        let degrees: Vec<f64> = model.limits.iter().map(|l| l.unwrap().1.to_degrees()).collect();
        for (d, e) in degrees.iter().zip([170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0]) {
            assert!((d - e).abs() < 1e-9, "{degrees:?}");
        }
        let (puma, _) = Chain::preset(&mut g, "puma7").unwrap();
        assert_eq!(puma.joints().next().unwrap().limits, None);
    }

    #[test]
    fn planar_lengths_are_exact_or_symbolic() {
        let mut g = Graph::new();
        let (chain, _) = Chain::preset(&mut g, "planar:1, 0.8 ,r3").unwrap();
        let model = chain.model(&mut g, Task::PlanarPosition).unwrap();
        let f = model.f.unwrap();
        insta::assert_snapshot!(crate::print::unicode(&g, f[0]), @"r3 cos(q1+q2+q3) + cos q1 + 4 cos(q1+q2)/5");
    }

    #[test]
    fn unknown_and_malformed_presets() {
        let mut g = Graph::new();
        let err = Chain::preset(&mut g, "scara").unwrap_err();
        insta::assert_snapshot!(err, @"unknown robot 'scara'; known presets: planar3r, planar4r, planar:r1,r2,…, wrist4, puma7, iiwa7");
        let err = Chain::preset(&mut g, "planar:1,,2").unwrap_err();
        insta::assert_snapshot!(err, @"invalid length 2 of preset 'planar:1,,2' '': empty expression at column 1");
        let err = Chain::preset(&mut g, "planar:1,q1").unwrap_err();
        insta::assert_snapshot!(err, @"invalid length 2 of preset 'planar:1,q1' 'q1': joint angle 'q1' cannot appear in a robot parameter at column 1");
    }
}
