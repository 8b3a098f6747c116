//! Rigid transforms with symbolic entries, and the one composition rule every chain uses.
//!
//! A [`Transform`] is a rotation (3×3) and a translation (3), each entry an [`ExprId`], acting
//! as `x ↦ R·x + t`. Planar segments, Denavit–Hartenberg rows, URDF origins and joint motions
//! all become transforms built by [`Transform::rotation_about`] and
//! [`Transform::translation`], and the forward kinematics is a left-to-right product by
//! [`Transform::then`]. Two details keep the DAG compact and readable:
//! - sines and cosines of constant angles that are whole quarter turns (`±π/2`, `π`) are exact
//!   `0` and `±1` ([`sin_cos`]), so the zeros of a DH twist fold away in the constructors;
//! - the product of two rotations about z is built as the rotation by the sum of their angles,
//!   so a planar chain's kinematics reads `cos(q1+q2)` rather than `c1 c2 − s1 s2`.
//!
//! Nothing here simplifies large expressions: products are built with the graph's constructors,
//! whose local folding (`0·x = 0`, `x + 0 = x`) is all that is needed.

use crate::expr::{ExprId, Func, Graph, Node, SymbolId};
use crate::simplify;

/// A vector of three expressions.
pub type Vec3 = [ExprId; 3];

/// A rigid transform `x ↦ R·x + t` with symbolic entries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Transform {
    /// The rotation R, by rows.
    pub rotation: [[ExprId; 3]; 3],
    /// The translation t.
    pub translation: Vec3,
}

/// `(sin a, cos a)`, exact (`0`, `±1`) when `a` is a constant whole number of quarter turns.
pub fn sin_cos(graph: &mut Graph, angle: ExprId) -> (ExprId, ExprId) {
    let s = graph.sin(angle);
    let c = graph.cos(angle);
    let constant = graph.free_symbols(&[angle]).iter().all(|&sym| sym == SymbolId::PI);
    if !constant {
        return (s, c);
    }
    // The normal form of sin/cos of a constant multiple of π/2 is an exact constant; any other
    // constant angle keeps its plain `sin a` node rather than whatever the normal form is.
    let exact = |graph: &mut Graph, e: ExprId| match simplify::simplify(graph, e) {
        Ok(n) if graph.as_const(n).is_some() => n,
        _ => e,
    };
    (exact(graph, s), exact(graph, c))
}

/// The unit vector along coordinate axis `index` (0 = x, 1 = y, 2 = z).
pub(crate) fn unit(graph: &mut Graph, index: usize) -> Vec3 {
    let one = graph.int(1);
    let zero = graph.int(0);
    let mut v = [zero; 3];
    v[index % 3] = one;
    v
}

/// `a × b`.
pub(crate) fn cross(graph: &mut Graph, a: &Vec3, b: &Vec3) -> Vec3 {
    let mut component = |i: usize, j: usize| {
        let p = graph.mul(&[a[i], b[j]]);
        let m = graph.mul(&[a[j], b[i]]);
        graph.sub(p, m)
    };
    [component(1, 2), component(2, 0), component(0, 1)]
}

/// `a − b`.
pub(crate) fn sub(graph: &mut Graph, a: &Vec3, b: &Vec3) -> Vec3 {
    [graph.sub(a[0], b[0]), graph.sub(a[1], b[1]), graph.sub(a[2], b[2])]
}

/// `c · v` for an expression `c`.
pub(crate) fn scale(graph: &mut Graph, c: ExprId, v: &Vec3) -> Vec3 {
    [graph.mul(&[c, v[0]]), graph.mul(&[c, v[1]]), graph.mul(&[c, v[2]])]
}

impl Transform {
    /// The identity.
    pub fn identity(graph: &mut Graph) -> Transform {
        let zero = graph.int(0);
        Transform::translation(graph, [zero; 3])
    }

    /// A pure translation by `t`.
    pub fn translation(graph: &mut Graph, t: Vec3) -> Transform {
        let rotation = [unit(graph, 0), unit(graph, 1), unit(graph, 2)];
        Transform { rotation, translation: t }
    }

    /// A pure rotation by `angle` about the unit vector `axis` (Rodrigues:
    /// `R = cos a·I + sin a·[k]× + (1 − cos a)·k kᵀ`). For a coordinate axis the zero
    /// components fold, leaving the familiar elementary rotation.
    pub fn rotation_about(graph: &mut Graph, axis: Vec3, angle: ExprId) -> Transform {
        let (s, c) = sin_cos(graph, angle);
        let one = graph.int(1);
        let one_minus_c = graph.sub(one, c);
        // [k]× by rows: [[0, −kz, ky], [kz, 0, −kx], [−ky, kx, 0]].
        let skew = |graph: &mut Graph, i: usize, j: usize| -> ExprId {
            match (i, j) {
                (0, 1) => graph.neg(axis[2]),
                (0, 2) => axis[1],
                (1, 0) => axis[2],
                (1, 2) => graph.neg(axis[0]),
                (2, 0) => graph.neg(axis[1]),
                (2, 1) => axis[0],
                _ => graph.int(0),
            }
        };
        let mut rotation = [[one; 3]; 3];
        for (i, row) in rotation.iter_mut().enumerate() {
            for (j, entry) in row.iter_mut().enumerate() {
                let diagonal = if i == j { c } else { graph.int(0) };
                let k = skew(graph, i, j);
                let sin_part = graph.mul(&[s, k]);
                let outer = graph.mul(&[one_minus_c, axis[i], axis[j]]);
                *entry = graph.add(&[diagonal, sin_part, outer]);
            }
        }
        let zero = graph.int(0);
        Transform { rotation, translation: [zero; 3] }
    }

    /// The rotation by `angle` about coordinate axis `index` (0 = x, 1 = y, 2 = z).
    pub fn rotation_axis(graph: &mut Graph, index: usize, angle: ExprId) -> Transform {
        let axis = unit(graph, index);
        Transform::rotation_about(graph, axis, angle)
    }

    /// The URDF origin `Trans(xyz) · Rz(yaw) · Ry(pitch) · Rx(roll)` for `rpy = [roll, pitch,
    /// yaw]` (fixed-axis roll, pitch, yaw).
    pub fn from_xyz_rpy(graph: &mut Graph, xyz: Vec3, rpy: Vec3) -> Transform {
        let rz = Transform::rotation_axis(graph, 2, rpy[2]);
        let ry = Transform::rotation_axis(graph, 1, rpy[1]);
        let rx = Transform::rotation_axis(graph, 0, rpy[0]);
        let rotation = rz.then(graph, &ry).then(graph, &rx);
        Transform::translation(graph, xyz).then(graph, &rotation)
    }

    /// The inverse `x ↦ Rᵀ·x − Rᵀ·t` (R is a rotation, so Rᵀ is its inverse).
    pub fn inverse(&self, graph: &mut Graph) -> Transform {
        let rotation = [0, 1, 2].map(|i| [0, 1, 2].map(|j| self.rotation[j][i]));
        let zero = graph.int(0);
        let transposed = Transform { rotation, translation: [zero; 3] };
        let moved = transposed.rotate(graph, &self.translation);
        Transform { rotation, translation: moved.map(|v| graph.neg(v)) }
    }

    /// `R·v`.
    pub fn rotate(&self, graph: &mut Graph, v: &Vec3) -> Vec3 {
        self.rotation.map(|row| {
            let terms = [
                graph.mul(&[row[0], v[0]]),
                graph.mul(&[row[1], v[1]]),
                graph.mul(&[row[2], v[2]]),
            ];
            graph.add(&terms)
        })
    }

    /// The composition `self · next`: first `next`, then `self` (the frame of `next` expressed
    /// in the frame of `self`'s parent).
    pub fn then(&self, graph: &mut Graph, next: &Transform) -> Transform {
        let rotated = self.rotate(graph, &next.translation);
        let translation = [0, 1, 2].map(|i| graph.add(&[rotated[i], self.translation[i]]));
        // Rotations about z add their angles, which keeps planar chains in angle sums.
        if let (Some(a), Some(b)) = (self.planar_angle(graph), next.planar_angle(graph)) {
            let angle = graph.add(&[a, b]);
            let rotation = Transform::rotation_axis(graph, 2, angle).rotation;
            return Transform { rotation, translation };
        }
        let mut rotation = self.rotation;
        for (i, row) in rotation.iter_mut().enumerate() {
            for (j, entry) in row.iter_mut().enumerate() {
                let terms =
                    [0, 1, 2].map(|k| graph.mul(&[self.rotation[i][k], next.rotation[k][j]]));
                *entry = graph.add(&terms);
            }
        }
        Transform { rotation, translation }
    }

    /// Whether this is exactly the identity.
    pub fn is_identity(&self, graph: &Graph) -> bool {
        let is = |e: ExprId, v: i64| graph.as_const(e).and_then(|c| c.to_i64()) == Some(v);
        (0..3).all(|i| {
            is(self.translation[i], 0) && (0..3).all(|j| is(self.rotation[i][j], i64::from(i == j)))
        })
    }

    /// Whether the rotation is about the z axis (z maps to z exactly), by its constant entries.
    pub fn keeps_z(&self, graph: &Graph) -> bool {
        let is = |e: ExprId, v: i64| graph.as_const(e).and_then(|c| c.to_i64()) == Some(v);
        let r = &self.rotation;
        is(r[0][2], 0) && is(r[1][2], 0) && is(r[2][0], 0) && is(r[2][1], 0) && is(r[2][2], 1)
    }

    /// The angle β if the rotation is recognisably `Rz(β)`: entries `cos β`, `sin β` of one
    /// argument, or the constants of a whole number of quarter turns.
    pub fn planar_angle(&self, graph: &mut Graph) -> Option<ExprId> {
        if !self.keeps_z(graph) {
            return None;
        }
        let r = &self.rotation;
        if r[1][1] != r[0][0] || r[0][1] != graph.neg(r[1][0]) {
            return None;
        }
        let quarter = |graph: &Graph, e: ExprId| graph.as_const(e).and_then(|c| c.to_i64());
        match (quarter(graph, r[0][0]), quarter(graph, r[1][0])) {
            (Some(1), Some(0)) => return Some(graph.int(0)),
            (Some(0), Some(s)) if s.abs() == 1 => {
                let half = crate::number::Rational::new(s, 2)?;
                let pi = graph.pi();
                return Some(graph.scale_by(half, pi));
            }
            (Some(-1), Some(0)) => return Some(graph.pi()),
            _ => {}
        }
        match (graph.node(r[0][0]), graph.node(r[1][0])) {
            (Node::Func(Func::Cos, a), Node::Func(Func::Sin, b)) if a == b => Some(*a),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse::parse;

    #[test]
    fn quarter_turns_are_exact() {
        let mut g = Graph::new();
        for (text, s, c) in [("pi/2", 1, 0), ("-pi/2", -1, 0), ("pi", 0, -1), ("3*pi/2", -1, 0)] {
            let angle = parse(&mut g, text).unwrap();
            let (sin, cos) = sin_cos(&mut g, angle);
            assert_eq!((sin, cos), (g.int(s), g.int(c)), "{text}");
        }
        let angle = parse(&mut g, "3/10").unwrap();
        let (sin, _) = sin_cos(&mut g, angle);
        assert_eq!(sin, g.sin(angle));
    }

    #[test]
    fn elementary_rotations_fold_to_the_textbook_form() {
        let mut g = Graph::new();
        let q = g.symbol("q");
        let rx = Transform::rotation_axis(&mut g, 0, q);
        let (s, c) = (g.sin(q), g.cos(q));
        let (zero, one, ms) = (g.int(0), g.int(1), g.neg(s));
        assert_eq!(rx.rotation, [[one, zero, zero], [zero, c, ms], [zero, s, c]]);
        let half_pi = parse(&mut g, "pi/2").unwrap();
        let quarter = Transform::rotation_axis(&mut g, 0, half_pi);
        let minus_one = g.int(-1);
        assert_eq!(
            quarter.rotation,
            [[one, zero, zero], [zero, zero, minus_one], [zero, one, zero]]
        );
    }

    #[test]
    fn rotations_about_z_add_angles() {
        let mut g = Graph::new();
        let (a, b) = (g.symbol("a"), g.symbol("b"));
        let ra = Transform::rotation_axis(&mut g, 2, a);
        let rb = Transform::rotation_axis(&mut g, 2, b);
        let sum = g.add(&[a, b]);
        assert_eq!(ra.then(&mut g, &rb), Transform::rotation_axis(&mut g, 2, sum));
        assert_eq!(ra.then(&mut g, &rb).planar_angle(&mut g), Some(sum));
        let id = Transform::identity(&mut g);
        assert!(id.is_identity(&g));
        assert_eq!(id.planar_angle(&mut g), Some(g.int(0)));
    }
}
