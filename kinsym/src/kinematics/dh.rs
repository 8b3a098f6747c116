//! Denavit–Hartenberg tables, standard and modified (Craig), as chains.
//!
//! A row holds the four parameters of one joint. The joint's own parameter (θ for a revolute
//! joint, d for a prismatic one) is its offset at q = 0: θ = q + θ₀ or d = q + d₀. Each row
//! becomes a joint about (or along) the z axis of the current frame between fixed transforms,
//! so the rotation `Rz(q + θ₀)` stays one joint motion and the constant parts fold together:
//! - standard: `T = Rz(θ) · Tz(d) · Tx(a) · Rx(α)`;
//! - modified: `T = Rx(α_{i−1}) · Tx(a_{i−1}) · Rz(θ_i) · Tz(d_i)`, where a row holds
//!   `α_{i−1}`, `a_{i−1}`, `θ_i`, `d_i` as Craig's tables list them.

use super::chain::{ChainBuilder, Joint};
use super::param;
use super::transform::{self, Transform};
use super::{Chain, JointKind, KinematicsError};
use crate::expr::{ExprId, Graph};

/// Which Denavit–Hartenberg convention a table uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DhConvention {
    /// Standard (distal) DH: `T = Rz(θ) · Tz(d) · Tx(a) · Rx(α)`.
    Standard,
    /// Modified (proximal, Craig) DH: `T = Rx(α_{i−1}) · Tx(a_{i−1}) · Rz(θ_i) · Tz(d_i)`.
    Modified,
}

impl DhConvention {
    /// The name used in specs: `dh` or `modified-dh`.
    pub fn name(self) -> &'static str {
        match self {
            DhConvention::Standard => "dh",
            DhConvention::Modified => "modified-dh",
        }
    }
}

/// One row of a DH table.
#[derive(Clone, Debug, PartialEq)]
pub struct DhRow {
    /// Revolute (θ is the joint coordinate) or prismatic (d is).
    pub kind: JointKind,
    /// Link offset d; for a prismatic joint, the offset d₀ in d = q + d₀.
    pub d: ExprId,
    /// Link length a (a_{i−1} in the modified convention).
    pub a: ExprId,
    /// Link twist α (α_{i−1} in the modified convention).
    pub alpha: ExprId,
    /// Joint angle θ; for a revolute joint, the offset θ₀ in θ = q + θ₀.
    pub theta: ExprId,
    /// The joint's name; `qN` when `None`.
    pub name: Option<String>,
    /// Position limits (lower, upper) where known.
    pub limits: Option<(f64, f64)>,
    /// The same limits as exact constant expressions (see [`Joint::exact_limits`]).
    pub exact_limits: Option<(ExprId, ExprId)>,
}

impl DhRow {
    /// A revolute row without offset, name or limits.
    pub fn revolute(graph: &mut Graph, d: ExprId, a: ExprId, alpha: ExprId) -> DhRow {
        let theta = graph.int(0);
        DhRow {
            kind: JointKind::Revolute,
            d,
            a,
            alpha,
            theta,
            name: None,
            limits: None,
            exact_limits: None,
        }
    }

    /// The row with limits `[lower, upper]`, constant expressions kept exact beside their
    /// values; an error message unless both are finite constants with `lower < upper`.
    pub fn with_limits(
        mut self,
        graph: &Graph,
        lower: ExprId,
        upper: ExprId,
    ) -> Result<DhRow, String> {
        self.limits = Some(param::limits(graph, lower, upper)?);
        self.exact_limits = Some((lower, upper));
        Ok(self)
    }
}

impl Chain {
    /// The chain of a DH table.
    pub fn dh(
        graph: &mut Graph,
        rows: &[DhRow],
        convention: DhConvention,
    ) -> Result<Chain, KinematicsError> {
        let mut builder = ChainBuilder::default();
        let zero = graph.int(0);
        for (i, row) in rows.iter().enumerate() {
            if convention == DhConvention::Modified {
                let twist = Transform::rotation_axis(graph, 0, row.alpha);
                let length = Transform::translation(graph, [row.a, zero, zero]);
                let t = twist.then(graph, &length);
                builder.fixed(graph, t);
            }
            // Rz(θ)·Tz(d) with the joint's own coordinate as the motion: Rz(q + θ₀)·Tz(d) for
            // a revolute joint, Rz(θ)·Tz(q + d₀) for a prismatic one.
            let (offset, before, after) = match row.kind {
                JointKind::Revolute => (row.theta, zero, row.d),
                JointKind::Prismatic => (row.d, row.theta, zero),
            };
            let rz = Transform::rotation_axis(graph, 2, before);
            builder.fixed(graph, rz);
            builder.joint(Joint {
                name: row.name.clone().unwrap_or_else(|| format!("q{}", i + 1)),
                kind: row.kind,
                axis: transform::unit(graph, 2),
                offset,
                limits: row.limits,
                exact_limits: row.exact_limits,
            });
            let tz = Transform::translation(graph, [zero, zero, after]);
            builder.fixed(graph, tz);
            if convention == DhConvention::Standard {
                let length = Transform::translation(graph, [row.a, zero, zero]);
                let twist = Transform::rotation_axis(graph, 0, row.alpha);
                let t = length.then(graph, &twist);
                builder.fixed(graph, t);
            }
        }
        builder.finish(convention.name(), None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::testkit::{dh_numeric, Rng};
    use crate::kinematics::Task;
    use crate::parse::parse;

    /// A table mixing symbolic, constant and offset parameters and a prismatic joint.
    fn table(g: &mut Graph) -> Vec<DhRow> {
        let mut p = |s: &str| parse(g, s).unwrap();
        let rows = [
            (JointKind::Revolute, "0.3", "0.1", "pi/2", "0.2"),
            (JointKind::Prismatic, "0.25", "0.4", "-pi/2", "0.7"),
            (JointKind::Revolute, "0", "0.5", "0.3", "-pi/2"),
            (JointKind::Revolute, "0.1", "0", "0", "0"),
        ];
        rows.iter()
            .map(|&(kind, d, a, alpha, theta)| DhRow {
                kind,
                d: p(d),
                a: p(a),
                alpha: p(alpha),
                theta: p(theta),
                name: None,
                limits: None,
                exact_limits: None,
            })
            .collect()
    }

    /// The numeric parameters of `table`, as (kind is prismatic, d, a, α, θ).
    const NUMERIC: [(bool, f64, f64, f64, f64); 4] = [
        (false, 0.3, 0.1, std::f64::consts::FRAC_PI_2, 0.2),
        (true, 0.25, 0.4, -std::f64::consts::FRAC_PI_2, 0.7),
        (false, 0.0, 0.5, 0.3, -std::f64::consts::FRAC_PI_2),
        (false, 0.1, 0.0, 0.0, 0.0),
    ];

    #[test]
    fn both_conventions_agree_with_a_numeric_product() {
        for (convention, modified) in
            [(DhConvention::Standard, false), (DhConvention::Modified, true)]
        {
            let mut g = Graph::new();
            let rows = table(&mut g);
            let chain = Chain::dh(&mut g, &rows, convention).unwrap();
            let model = chain.model(&mut g, Task::Position).unwrap();
            let mut rng = Rng::new(7);
            for _ in 0..100 {
                let q = rng.config(4);
                let (p, r) = crate::kinematics::testkit::pose(&g, &model, &q, &[]);
                let expected = dh_numeric(&NUMERIC, &q, modified);
                for i in 0..3 {
                    assert!((p[i] - expected[(i, 3)]).abs() < 1e-12, "{convention:?} p at {q:?}");
                    for j in 0..3 {
                        assert!((r[i][j] - expected[(i, j)]).abs() < 1e-12, "{convention:?} R");
                    }
                }
            }
        }
    }

    /// Zero twists and offsets fold away: a DH table with α = 0 and a = 1 is element for element
    /// the planar chain with unit links, so planar tasks work on it unchanged.
    #[test]
    fn planar_dh_tables_are_planar_chains() {
        let mut g = Graph::new();
        let (zero, one) = (g.int(0), g.int(1));
        let rows: Vec<DhRow> = (0..3).map(|_| DhRow::revolute(&mut g, zero, one, zero)).collect();
        let dh = Chain::dh(&mut g, &rows, DhConvention::Standard).unwrap();
        let planar = Chain::planar(&mut g, &[one; 3]).unwrap();
        assert_eq!(dh.elements(), planar.elements());
        assert!(dh.model(&mut g, Task::PlanarPose).is_ok());
    }

    #[test]
    fn constant_twists_give_exact_entries() {
        let mut g = Graph::new();
        let zero = g.int(0);
        let half_pi = parse(&mut g, "pi/2").unwrap();
        let row = DhRow::revolute(&mut g, zero, zero, half_pi);
        let chain = Chain::dh(&mut g, &[row], DhConvention::Standard).unwrap();
        let model = chain.model(&mut g, Task::Orientation).unwrap();
        // Rz(q1)·Rx(π/2) has exact zeros in its last row and column.
        let r = model.rotation;
        let one = g.int(1);
        assert_eq!([r[2][0], r[2][1], r[2][2]], [zero, one, zero]);
        assert_eq!(g.free_symbols(&[r[0][1]]), Vec::new());
    }
}
