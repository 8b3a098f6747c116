//! Singularity maps (`kinsym map`): where the extended Jacobian has solutions, and where it
//! fails, drawn as SVG.
//!
//! Two panels, each computed on a grid in parallel (rayon):
//! - **Workspace** (planar 3-joint arms with the position task): for every pixel x, the fibre
//!   {q : f(q) = x} is a closed curve, parametrised here by the orientation φ of the last link
//!   and the elbow sign of the first two (the arm is written as `d + e^{iq1}(a + e^{iq2}(b +
//!   e^{iq3}c))` with link vectors recovered from f and checked at random configurations). G is
//!   sampled along the fibre and its sign changes, refined by bisection, are the
//!   configurations the extended-Jacobian law can follow through x (Prop. 4.1). A pixel is
//!   coloured by how many there are; where that number changes between neighbouring pixels
//!   away from the kinematic circles, two solutions merge — det J_e = 0, an algorithmic
//!   singularity (Prop. 4.2). The kinematic singularities det JJᵀ = 0 are the circles of radius
//!   ||a| ± |b| ± |c|| about the base (all links aligned).
//! - **Joint slice** (every robot with r = 1): two joints on a grid over (−π, π]², the others
//!   fixed; the zero curves of each branch of G (each irreducible factor from
//!   [`crate::poles`], so crossing branches are told apart), of the algorithmic factors of
//!   det J_e and of the kinematic factors of det JJᵀ, traced by marching squares.
//!
//! Computation is value in, value out; only the binary writes the file. Progress is reported
//! through a callback (one call per grid row), so the binary decides whether to show a bar.

use std::f64::consts::PI;

use plotters::prelude::*;
use rayon::prelude::*;

use crate::angle::wrap;
use crate::derivation::Derivation;
use crate::eval::{Bindings, Tape};
use crate::expr::{ExprId, Graph, SymbolId};
use crate::kinematics::Task;
use crate::poles::{Analysis, Kind};
use crate::rational::Form;

/// Why a map could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MapError {
    /// The map needs r = 1.
    #[error("the singularity map needs r = 1, but the robot has r = {0}")]
    Redundancy(usize),
    /// A symbol has no value.
    #[error("the robot has symbolic parameters without values: {0}")]
    Unbound(String),
    /// The resolution is out of range.
    #[error("--resolution must be between 10 and 2000, got {0}")]
    Resolution(usize),
    /// Drawing failed.
    #[error("drawing the map failed: {0}")]
    Plot(String),
}

/// Options of [`compute`].
#[derive(Clone, Debug)]
pub struct MapOptions {
    /// Grid points per axis.
    pub resolution: usize,
    /// Values of the robot's symbolic parameters.
    pub params: Vec<(String, f64)>,
    /// Samples of the fibre per elbow branch (workspace panel).
    pub fibre_samples: usize,
}

impl Default for MapOptions {
    fn default() -> MapOptions {
        MapOptions { resolution: 200, params: Vec::new(), fibre_samples: 256 }
    }
}

/// The workspace panel.
#[derive(Clone, Debug)]
pub struct WorkspaceMap {
    /// Grid points per axis.
    pub n: usize,
    /// The base point (centre of the grid).
    pub center: (f64, f64),
    /// Half the side of the square grid.
    pub half_width: f64,
    /// Per pixel (row-major, y up from the bottom row): whether the fibre is non-empty.
    pub reachable: Vec<bool>,
    /// Per pixel: the number of solutions of G = 0 on the fibre.
    pub counts: Vec<u8>,
    /// Per pixel: bit j set when branch j of G has a solution there.
    pub branches: Vec<u32>,
    /// Per pixel: a neighbour has a different number of solutions, away from the kinematic
    /// circles (det J_e = 0 in between).
    pub algorithmic: Vec<bool>,
    /// Radii of the kinematic circles (det JJᵀ = 0).
    pub kinematic_radii: Vec<f64>,
}

/// What a curve of the joint slice is the zero set of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveKind {
    /// A branch of G = 0.
    Branch,
    /// A factor of det J_e that is a pole of (5.4): algorithmic singularity.
    Algorithmic,
    /// A factor of det J_e that cancels from (5.4).
    Cancelled,
    /// A factor of det JJᵀ: kinematic singularity.
    Kinematic,
}

/// One zero curve of the joint slice, as line segments in joint coordinates.
#[derive(Clone, Debug)]
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// What it is.
    pub kind: CurveKind,
    /// Segments `((qa, qb), (qa, qb))`.
    pub segments: Vec<((f64, f64), (f64, f64))>,
    /// Isolated zeros (for a factor that does not change sign, such as |n_J|²).
    pub points: Vec<(f64, f64)>,
}

/// The joint-slice panel.
#[derive(Clone, Debug)]
pub struct SliceMap {
    /// Grid points per axis.
    pub n: usize,
    /// The names of the two joints on the axes.
    pub joints: (String, String),
    /// The other joints and their fixed values.
    pub fixed: Vec<(String, f64)>,
    /// The zero curves.
    pub curves: Vec<Curve>,
}

/// A computed map.
#[derive(Clone, Debug)]
pub struct Map {
    /// Title line.
    pub title: String,
    /// Branch names (bit order of [`WorkspaceMap::branches`]).
    pub branch_names: Vec<String>,
    /// The workspace panel (planar 3-joint arms).
    pub workspace: Option<WorkspaceMap>,
    /// The joint-slice panel.
    pub slice: Option<SliceMap>,
}

/// The number of progress units [`compute`] reports (grid rows of both panels).
pub fn progress_units(d: &Derivation, options: &MapOptions) -> usize {
    let workspace = usize::from(is_planar3(d));
    options.resolution * (1 + workspace)
}

fn is_planar3(d: &Derivation) -> bool {
    d.model.task == Task::PlanarPosition && d.model.dof() == 3 && d.model.f.is_some()
}

/// Numeric evaluation of the derived quantities at joint values.
struct Numeric {
    tape: Tape,
    values: Vec<f64>,
    joints: Vec<SymbolId>,
}

impl Numeric {
    fn new(
        graph: &Graph,
        roots: &[ExprId],
        d: &Derivation,
        params: &[(String, f64)],
    ) -> Result<Numeric, MapError> {
        let tape = Tape::new(graph, roots);
        let mut bindings = Bindings::new(graph);
        for (name, v) in params {
            if let Some(s) = graph.find_symbol(name) {
                bindings.set(s, *v);
            }
        }
        for &s in tape.symbols() {
            if s != SymbolId::PI && !d.model.joints.contains(&s) && bindings.get(s).is_nan() {
                return Err(MapError::Unbound(graph.symbol_name(s).to_owned()));
            }
        }
        Ok(Numeric { tape, values: bindings.values().to_vec(), joints: d.model.joints.clone() })
    }

    fn eval(&self, q: &[f64], scratch: &mut Vec<f64>, values: &mut Vec<f64>, out: &mut [f64]) {
        values.clone_from(&self.values);
        for (s, &x) in self.joints.iter().zip(q) {
            if s.index() >= values.len() {
                values.resize(s.index() + 1, f64::NAN);
            }
            values[s.index()] = x;
        }
        self.tape.eval_into(values, scratch, out);
    }
}

/// Computes the map. `analysis` (unrestricted, from [`crate::poles::analyse`]) supplies the
/// branches of G and the factors of the determinants; without it the slice contours G and
/// det J_e directly. `progress` is called once per finished grid row.
pub fn compute(
    graph: &Graph,
    d: &Derivation,
    analysis: Option<&Analysis>,
    title: &str,
    options: &MapOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Map, MapError> {
    let r = d.redundancy();
    if r != 1 {
        return Err(MapError::Redundancy(r));
    }
    if !(10..=2000).contains(&options.resolution) {
        return Err(MapError::Resolution(options.resolution));
    }
    let branch_forms: Vec<(String, Form)> =
        analysis.map(Analysis::branch_forms).unwrap_or_default();
    let branch_names: Vec<String> = branch_forms.iter().map(|(n, _)| n.clone()).collect();
    let workspace = if is_planar3(d) {
        workspace_map(graph, d, &branch_forms, options, progress)?
    } else {
        None
    };
    let slice = Some(slice_map(graph, d, analysis, options, progress)?);
    Ok(Map { title: title.to_owned(), branch_names, workspace, slice })
}

/// `(re, im)` arithmetic for the planar fibre.
#[derive(Clone, Copy, Debug)]
struct C(f64, f64);

impl C {
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: C) -> C {
        let n = o.0 * o.0 + o.1 * o.1;
        C((self.0 * o.0 + self.1 * o.1) / n, (self.1 * o.0 - self.0 * o.1) / n)
    }
    fn scale(self, k: f64) -> C {
        C(self.0 * k, self.1 * k)
    }
    fn abs(self) -> f64 {
        self.0.hypot(self.1)
    }
    fn arg(self) -> f64 {
        self.1.atan2(self.0)
    }
    fn cis(a: f64) -> C {
        C(a.cos(), a.sin())
    }
}

/// The planar arm as `d + e^{iq1}(a + e^{iq2}(b + e^{iq3}c))`.
struct PlanarArm {
    d: C,
    a: C,
    b: C,
    c: C,
}

impl PlanarArm {
    fn tip(&self, q: [f64; 3]) -> C {
        let inner = self.b.add(C::cis(q[2]).mul(self.c));
        self.d.add(C::cis(q[0]).mul(self.a.add(C::cis(q[1]).mul(inner))))
    }

    /// Recovers the link vectors from f and checks them at a few configurations.
    fn from_numeric(f: &Numeric) -> Option<PlanarArm> {
        let (mut scratch, mut values) = (Vec::new(), Vec::new());
        let mut at = |q: [f64; 3]| {
            let mut out = [0.0; 2];
            f.eval(&q, &mut scratch, &mut values, &mut out);
            C(out[0], out[1])
        };
        let f0 = at([0.0, 0.0, 0.0]);
        let d = f0.add(at([PI, 0.0, 0.0])).scale(0.5);
        let c = f0.sub(at([0.0, 0.0, PI])).scale(0.5);
        let bc = f0.sub(at([0.0, PI, 0.0])).scale(0.5);
        let b = bc.sub(c);
        let a = f0.sub(d).sub(bc);
        let arm = PlanarArm { d, a, b, c };
        let scale = a.abs() + b.abs() + c.abs();
        let ok = [[0.3, -1.1, 2.0], [2.5, 0.4, -0.7], [-1.9, 2.2, 1.3]].iter().all(|&q| {
            let (x, y) = (at(q), arm.tip(q));
            x.sub(y).abs() <= 1e-9 * scale.max(1.0)
        });
        (ok && a.abs() > 1e-9 && b.abs() > 1e-9 && c.abs() > 1e-9).then_some(arm)
    }

    /// The configuration on the fibre of `x` with last-link orientation φ and elbow sign.
    fn config(&self, x: C, phi: f64, elbow: f64) -> Option<[f64; 3]> {
        let p = x.sub(self.d).sub(C::cis(phi).mul(self.c));
        let (la, lb) = (self.a.abs(), self.b.abs());
        let kappa = (p.abs().powi(2) - la * la - lb * lb) / (2.0 * la * lb);
        if !(-1.0..=1.0).contains(&kappa) {
            return None;
        }
        // |p|² = |a|² + |b|² + 2|a||b| cos(q2 + arg b − arg a).
        let q2 = elbow * kappa.acos() - self.b.arg() + self.a.arg();
        let e1 = p.div(self.a.add(C::cis(q2).mul(self.b)));
        let q1 = e1.arg();
        // e^{i(q1+q2+q3)} c = e^{iφ}|c|·e^{i arg c}: the orientation of the last link.
        let q3 = phi - q1 - q2;
        Some([q1, q2, q3])
    }
}

fn workspace_map(
    graph: &Graph,
    d: &Derivation,
    branches: &[(String, Form)],
    options: &MapOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Option<WorkspaceMap>, MapError> {
    let Some(f) = &d.model.f else { return Ok(None) };
    let fnum = Numeric::new(graph, f, d, &options.params)?;
    let Some(arm) = PlanarArm::from_numeric(&fnum) else { return Ok(None) };
    let gnum = Numeric::new(graph, &[d.extension.constraint[0]], d, &options.params)?;
    let (la, lb, lc) = (arm.a.abs(), arm.b.abs(), arm.c.abs());
    let reach = la + lb + lc;
    let half_width = reach * 1.05;
    let n = options.resolution;
    let k = options.fibre_samples.max(16);
    let mut radii: Vec<f64> = [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .iter()
        .map(|(sb, sc)| (la + sb * lb + sc * lc).abs())
        .filter(|r| *r > 1e-9)
        .collect();
    radii.sort_by(f64::total_cmp);
    radii.dedup_by(|x, y| (*x - *y).abs() < 1e-12);
    // Typical magnitude of each branch form, for attributing a solution to a branch.
    let scales: Vec<f64> = branches
        .iter()
        .map(|(_, form)| {
            let s: f64 = (0..16)
                .map(|i| {
                    let q = [0.7 * i as f64, 1.3 * i as f64 + 0.2, -0.9 * i as f64 + 0.5];
                    form.eval(&q, &[]).abs()
                })
                .sum::<f64>()
                / 16.0;
            s.max(1e-300)
        })
        .collect();
    // The analysis substitutes parameter values exactly, so its forms have no parameters.
    let params: Vec<f64> = Vec::new();
    let rows: Vec<Vec<(bool, u8, u32)>> = (0..n)
        .into_par_iter()
        .map(|row| {
            let (mut scratch, mut values) = (Vec::new(), Vec::new());
            let mut out = [0.0];
            let mut g_at = |q: [f64; 3]| {
                gnum.eval(&q, &mut scratch, &mut values, &mut out);
                out[0]
            };
            let y = arm.d.1 - half_width + (row as f64 + 0.5) * 2.0 * half_width / n as f64;
            let cells = (0..n)
                .map(|col| {
                    let x = arm.d.0 - half_width + (col as f64 + 0.5) * 2.0 * half_width / n as f64;
                    let sols = fibre_solutions(&arm, C(x, y), k, &mut g_at);
                    let reachable = sols.0;
                    let mut mask = 0u32;
                    for q in &sols.1 {
                        if let Some(j) = attribute(branches, &scales, q, &params) {
                            mask |= 1 << j.min(31);
                        }
                    }
                    (reachable, sols.1.len().min(255) as u8, mask)
                })
                .collect();
            progress();
            cells
        })
        .collect();
    let reachable: Vec<bool> = rows.iter().flatten().map(|c| c.0).collect();
    let counts: Vec<u8> = rows.iter().flatten().map(|c| c.1).collect();
    let masks: Vec<u32> = rows.iter().flatten().map(|c| c.2).collect();
    let pixel = 2.0 * half_width / n as f64;
    let mut algorithmic = vec![false; n * n];
    for row in 0..n {
        for col in 0..n {
            let i = row * n + col;
            if !reachable[i] {
                continue;
            }
            let x = -half_width + (col as f64 + 0.5) * pixel;
            let y = -half_width + (row as f64 + 0.5) * pixel;
            let rho = x.hypot(y);
            if radii.iter().any(|r| (rho - r).abs() < 1.5 * pixel) {
                continue;
            }
            let neighbours = [(row + 1 < n).then(|| i + n), (col + 1 < n).then(|| i + 1)];
            for j in neighbours.into_iter().flatten() {
                if reachable[j] && counts[j] != counts[i] {
                    algorithmic[i] = true;
                }
            }
        }
    }
    Ok(Some(WorkspaceMap {
        n,
        center: (arm.d.0, arm.d.1),
        half_width,
        reachable,
        counts,
        branches: masks,
        algorithmic,
        kinematic_radii: radii,
    }))
}

/// The branch whose form is relatively smallest at q.
fn attribute(
    branches: &[(String, Form)],
    scales: &[f64],
    q: &[f64; 3],
    params: &[f64],
) -> Option<usize> {
    branches
        .iter()
        .zip(scales)
        .enumerate()
        .map(|(j, ((_, form), s))| (j, form.eval(q, params).abs() / s))
        .filter(|(_, v)| v.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(j, _)| j)
}

/// Whether the fibre of x is non-empty, and the configurations on it where G = 0.
fn fibre_solutions(
    arm: &PlanarArm,
    x: C,
    k: usize,
    g_at: &mut impl FnMut([f64; 3]) -> f64,
) -> (bool, Vec<[f64; 3]>) {
    let step = 2.0 * PI / k as f64;
    let configs: Vec<[Option<[f64; 3]>; 2]> = (0..k)
        .map(|i| {
            let phi = i as f64 * step;
            [arm.config(x, phi, 1.0), arm.config(x, phi, -1.0)]
        })
        .collect();
    if configs.iter().all(|c| c[0].is_none()) {
        return (false, Vec::new());
    }
    let g: Vec<[f64; 2]> = configs
        .iter()
        .map(|c| [c[0].map_or(f64::NAN, &mut *g_at), c[1].map_or(f64::NAN, &mut *g_at)])
        .collect();
    // Closed loops of (sample, elbow): the whole circle per elbow, or each reachable run out
    // on one elbow and back on the other.
    let mut loops: Vec<Vec<(usize, usize)>> = Vec::new();
    let reach: Vec<bool> = configs.iter().map(|c| c[0].is_some()).collect();
    if reach.iter().all(|&r| r) {
        loops.push((0..k).map(|i| (i, 0)).collect());
        loops.push((0..k).map(|i| (i, 1)).collect());
    } else {
        // Runs in cyclic order, starting after an unreachable sample.
        let start = (0..k).find(|&i| !reach[i]).unwrap_or(0);
        let mut i = 0;
        while i < k {
            let idx = (start + i) % k;
            if !reach[idx] {
                i += 1;
                continue;
            }
            let mut run = Vec::new();
            while i < k && reach[(start + i) % k] {
                run.push((start + i) % k);
                i += 1;
            }
            let mut lp: Vec<(usize, usize)> = run.iter().map(|&s| (s, 0)).collect();
            lp.extend(run.iter().rev().map(|&s| (s, 1)));
            loops.push(lp);
        }
    }
    let mut out = Vec::new();
    for lp in &loops {
        let m = lp.len();
        for j in 0..m {
            let (s0, e0) = lp[j];
            let (s1, e1) = lp[(j + 1) % m];
            let (g0, g1) = (g[s0][e0], g[s1][e1]);
            if !(g0.is_finite() && g1.is_finite()) || (g0 > 0.0) == (g1 > 0.0) {
                continue;
            }
            if e0 == e1 && (s1 == (s0 + 1) % k || s0 == (s1 + 1) % k) {
                // Bisect in φ on one elbow.
                let elbow = if e0 == 0 { 1.0 } else { -1.0 };
                let (mut lo, mut hi) = (
                    s0 as f64 * step,
                    s0 as f64 * step + if s1 == (s0 + 1) % k { step } else { -step },
                );
                let mut glo = g0;
                let mut best = configs[s0][e0];
                for _ in 0..30 {
                    let mid = 0.5 * (lo + hi);
                    let Some(q) = arm.config(x, mid, elbow) else { break };
                    let gm = g_at(q);
                    best = Some(q);
                    if (gm > 0.0) == (glo > 0.0) {
                        lo = mid;
                        glo = gm;
                    } else {
                        hi = mid;
                    }
                }
                if let Some(q) = best {
                    out.push(q.map(wrap));
                }
            } else if s0 == s1 {
                // Across the fold where the elbows meet, beyond the end of a run: the fold
                // angle φ_b lies towards the unreachable neighbour; bisect G along the arc
                // (φ, +) → (φ_b, fold) → (φ, −).
                let phi0 = s0 as f64 * step;
                let dir = if e0 == 0 { step } else { -step };
                let (mut inside, mut outside) = (0.0, 1.0);
                for _ in 0..40 {
                    let mid = 0.5 * (inside + outside);
                    if arm.config(x, phi0 + mid * dir, 1.0).is_some() {
                        inside = mid;
                    } else {
                        outside = mid;
                    }
                }
                let reach_b = inside;
                let arc = |s: f64| {
                    // s ∈ [0, 2]: out on the first elbow, back on the other.
                    let (t, first) = if s <= 1.0 { (s, true) } else { (2.0 - s, false) };
                    let on_plus = first == (e0 == 0);
                    arm.config(x, phi0 + t * reach_b * dir, if on_plus { 1.0 } else { -1.0 })
                };
                let (mut lo, mut hi, mut glo) = (0.0, 2.0, g0);
                let mut best = configs[s0][e0];
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    let Some(q) = arc(mid) else { break };
                    let gm = g_at(q);
                    best = Some(q);
                    if (gm > 0.0) == (glo > 0.0) {
                        lo = mid;
                        glo = gm;
                    } else {
                        hi = mid;
                    }
                }
                if let Some(q) = best {
                    out.push(q.map(wrap));
                }
            }
        }
    }
    (true, out)
}

/// The two joints of the slice: the first two that G depends on (tested numerically, since
/// a joint can occur in the DAG and still cancel), else the first two joints.
fn slice_joints(g: &Numeric, dof: usize) -> (usize, usize) {
    let (mut scratch, mut values) = (Vec::new(), Vec::new());
    let mut out = [0.0; 2];
    let mut at = |q: &[f64]| {
        g.eval(q, &mut scratch, &mut values, &mut out);
        out[0]
    };
    let bases: [Vec<f64>; 2] = [
        (0..dof).map(|i| 0.37 + 0.71 * i as f64).collect(),
        (0..dof).map(|i| -1.13 + 0.53 * i as f64).collect(),
    ];
    let used: Vec<usize> = (0..dof)
        .filter(|&i| {
            bases.iter().any(|base| {
                let mut moved = base.clone();
                moved[i] += 1.0;
                let (a, b) = (at(base), at(&moved));
                (a - b).abs() > 1e-9 * (1.0 + a.abs() + b.abs())
            })
        })
        .collect();
    match used.as_slice() {
        [a, b, ..] => (*a, *b),
        [a] => (*a, if *a == 0 { 1 } else { 0 }),
        [] => (0, 1.min(dof.saturating_sub(1))),
    }
}

fn slice_map(
    graph: &Graph,
    d: &Derivation,
    analysis: Option<&Analysis>,
    options: &MapOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<SliceMap, MapError> {
    let n = options.resolution;
    let dof = d.model.dof();
    let tapes =
        Numeric::new(graph, &[d.extension.constraint[0], d.extension.det], d, &options.params)?;
    let (ja, jb) = slice_joints(&tapes, dof);
    let fixed_value = 0.3;
    let names: Vec<String> =
        d.model.joints.iter().map(|&s| graph.symbol_name(s).to_owned()).collect();
    // Functions to contour: (label, kind, evaluator over the full joint vector).
    enum Source<'a> {
        Form(&'a Form, Vec<usize>),
        Tape(usize),
    }
    let mut funcs: Vec<(String, CurveKind, Source)> = Vec::new();
    let mut owned_forms: Vec<(String, CurveKind, Form)> = Vec::new();
    if let Some(a) = analysis {
        for (name, form) in a.branch_forms() {
            owned_forms.push((format!("G = 0: branch {name}"), CurveKind::Branch, form));
        }
        for (f, (form, _)) in a.denominator.iter().zip(a.denominator_forms()) {
            let kind = match f.kind {
                Kind::Kinematic => CurveKind::Kinematic,
                Kind::Algorithmic => CurveKind::Algorithmic,
            };
            owned_forms.push((
                format!("{}: {}", kind_label(kind), short(&f.info.trig)),
                kind,
                form,
            ));
        }
        for f in &a.cancelled {
            let form = match &f.info.factor {
                crate::poles::FactorPoly::Poly(p) => Form::of(p.clone(), a.vars.n_angles()),
                crate::poles::FactorPoly::AtPi(_) => continue,
            };
            let kind =
                if f.kind == Kind::Kinematic { CurveKind::Kinematic } else { CurveKind::Cancelled };
            owned_forms.push((
                format!("{}: {}", kind_label(kind), short(&f.info.trig)),
                kind,
                form,
            ));
        }
        // Map the analysis' angle variables to joint indices.
        let angle_joint: Vec<usize> = a
            .vars
            .angles
            .iter()
            .map(|s| d.model.joints.iter().position(|j| j == s).unwrap_or(0))
            .collect();
        for (label, kind, form) in &owned_forms {
            funcs.push((label.clone(), *kind, Source::Form(form, angle_joint.clone())));
        }
    } else {
        funcs.push(("G = 0".to_owned(), CurveKind::Branch, Source::Tape(0)));
        funcs.push(("det J_e = 0".to_owned(), CurveKind::Algorithmic, Source::Tape(1)));
    }
    let coord = |i: usize| -PI + 2.0 * PI * i as f64 / n as f64;
    // Values on the (n+1)² nodes, row by row in parallel.
    let grid: Vec<Vec<Vec<f64>>> = (0..=n)
        .into_par_iter()
        .map(|row| {
            let (mut scratch, mut values) = (Vec::new(), Vec::new());
            let mut out = [0.0; 2];
            let vals = (0..=n)
                .map(|col| {
                    let mut q = vec![fixed_value; dof];
                    q[ja] = coord(col);
                    q[jb] = coord(row);
                    let mut tape_done = false;
                    funcs
                        .iter()
                        .map(|(_, _, src)| match src {
                            Source::Form(form, angle_joint) => {
                                let qa: Vec<f64> = angle_joint.iter().map(|&j| q[j]).collect();
                                form.eval(&qa, &[])
                            }
                            Source::Tape(k) => {
                                if !tape_done {
                                    tapes.eval(&q, &mut scratch, &mut values, &mut out);
                                    tape_done = true;
                                }
                                out[*k]
                            }
                        })
                        .collect()
                })
                .collect();
            if row < n {
                progress();
            }
            vals
        })
        .collect();
    let curves = funcs
        .iter()
        .enumerate()
        .map(|(fi, (label, kind, _))| {
            let v = |r: usize, c: usize| grid[r][c][fi];
            // A factor that keeps its sign up to rounding (a sum of squares such as |n_J|²)
            // vanishes at isolated points, not along curves.
            let (mut lo, mut hi) = (0.0f64, 0.0f64);
            for row in &grid {
                let x = row.iter().map(|node| node[fi]).filter(|x| x.is_finite());
                for x in x {
                    lo = lo.min(x);
                    hi = hi.max(x);
                }
            }
            let definite = lo >= -1e-9 * hi || hi <= -1e-9 * lo;
            let (segments, points) = if definite {
                (Vec::new(), isolated_zeros(n, &v, &coord))
            } else {
                (marching_squares(n, &v, &coord), Vec::new())
            };
            Curve { label: label.clone(), kind: *kind, segments, points }
        })
        .filter(|c| !c.segments.is_empty() || !c.points.is_empty())
        .collect();
    let fixed =
        (0..dof).filter(|&i| i != ja && i != jb).map(|i| (names[i].clone(), fixed_value)).collect();
    Ok(SliceMap { n, joints: (names[ja].clone(), names[jb].clone()), fixed, curves })
}

/// A factor's formula, cut for a legend line.
fn short(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    if chars.len() <= 56 {
        text.to_owned()
    } else {
        format!("{}…", chars[..55].iter().collect::<String>())
    }
}

fn kind_label(kind: CurveKind) -> &'static str {
    match kind {
        CurveKind::Branch => "G = 0",
        CurveKind::Algorithmic => "det J_e = 0, pole of (5.4)",
        CurveKind::Cancelled => "det J_e = 0, cancels from (5.4)",
        CurveKind::Kinematic => "det JJᵀ = 0",
    }
}

/// Zero-crossing segments of a function sampled on the nodes of an n×n cell grid.
fn marching_squares(
    n: usize,
    v: &dyn Fn(usize, usize) -> f64,
    coord: &dyn Fn(usize) -> f64,
) -> Vec<((f64, f64), (f64, f64))> {
    let mut out = Vec::new();
    for r in 0..n {
        for c in 0..n {
            let corners = [(r, c), (r, c + 1), (r + 1, c + 1), (r + 1, c)];
            let vals: Vec<f64> = corners.iter().map(|&(a, b)| v(a, b)).collect();
            if vals.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let mut pts = Vec::new();
            for e in 0..4 {
                let (a, b) = (e, (e + 1) % 4);
                let (va, vb) = (vals[a], vals[b]);
                if (va > 0.0) != (vb > 0.0) {
                    let t = va / (va - vb);
                    let (ra, ca) = corners[a];
                    let (rb, cb) = corners[b];
                    let x = coord(ca) + t * (coord(cb) - coord(ca));
                    let y = coord(ra) + t * (coord(rb) - coord(ra));
                    pts.push((x, y));
                }
            }
            if pts.len() == 2 {
                out.push((pts[0], pts[1]));
            } else if pts.len() == 4 {
                // Saddle: pair the crossings by the sign at the centre.
                let centre = vals.iter().sum::<f64>() / 4.0;
                if (centre > 0.0) == (vals[0] > 0.0) {
                    out.push((pts[0], pts[3]));
                    out.push((pts[1], pts[2]));
                } else {
                    out.push((pts[0], pts[1]));
                    out.push((pts[2], pts[3]));
                }
            }
        }
    }
    out
}

/// Grid nodes where a function that keeps its sign has a strict local minimum of |v| far
/// below its typical size: the isolated real zeros of a sum of squares, to grid accuracy.
fn isolated_zeros(
    n: usize,
    v: &dyn Fn(usize, usize) -> f64,
    coord: &dyn Fn(usize) -> f64,
) -> Vec<(f64, f64)> {
    let max = (0..=n)
        .flat_map(|r| (0..=n).map(move |c| (r, c)))
        .map(|(r, c)| v(r, c).abs())
        .fold(0.0, f64::max);
    let mut out = Vec::new();
    for r in 0..=n {
        for c in 0..=n {
            let x = v(r, c).abs();
            if x.is_nan() || x >= 1e-2 * max {
                continue;
            }
            let mut minimal = true;
            for (dr, dc) in
                [(-1i64, -1i64), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]
            {
                let (rr, cc) = (r as i64 + dr, c as i64 + dc);
                if rr < 0 || cc < 0 || rr > n as i64 || cc > n as i64 {
                    continue;
                }
                if v(rr as usize, cc as usize).abs() < x {
                    minimal = false;
                }
            }
            if minimal {
                out.push((coord(c), coord(r)));
            }
        }
    }
    out
}

fn plot_err<E: std::fmt::Display>(e: E) -> MapError {
    MapError::Plot(e.to_string())
}

/// Colours of the solution counts 0, 1, 2, … in the workspace panel (a light sequential
/// scale, so that the red and black marks stay visible).
fn count_colour(k: u8) -> RGBColor {
    const COLOURS: [RGBColor; 13] = [
        RGBColor(230, 230, 230),
        RGBColor(255, 247, 188),
        RGBColor(254, 227, 145),
        RGBColor(199, 233, 180),
        RGBColor(127, 205, 187),
        RGBColor(65, 182, 196),
        RGBColor(158, 202, 225),
        RGBColor(107, 174, 214),
        RGBColor(188, 189, 220),
        RGBColor(158, 154, 200),
        RGBColor(218, 218, 235),
        RGBColor(252, 197, 192),
        RGBColor(250, 159, 181),
    ];
    COLOURS[(k as usize).min(COLOURS.len() - 1)]
}

fn curve_colour(kind: CurveKind, index: usize) -> RGBColor {
    match kind {
        CurveKind::Branch => {
            const B: [RGBColor; 10] = [
                RGBColor(31, 120, 180),
                RGBColor(51, 160, 44),
                RGBColor(106, 61, 154),
                RGBColor(255, 127, 0),
                RGBColor(177, 89, 40),
                RGBColor(0, 150, 150),
                RGBColor(240, 2, 127),
                RGBColor(102, 102, 102),
                RGBColor(166, 118, 29),
                RGBColor(27, 158, 119),
            ];
            B[index % B.len()]
        }
        CurveKind::Algorithmic => RGBColor(220, 20, 30),
        CurveKind::Cancelled => RGBColor(250, 150, 160),
        CurveKind::Kinematic => RGBColor(0, 0, 0),
    }
}

/// One legend line: a filled box or a line sample, and its text.
struct LegendEntry {
    colour: RGBColor,
    filled: bool,
    text: String,
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// Draws legend entries in two columns.
fn draw_legend(area: &Area<'_>, entries: &[LegendEntry]) -> Result<(), MapError> {
    let (w, _) = area.dim_in_pixel();
    let long = entries.iter().any(|e| e.text.chars().count() > 42);
    let columns = if long { 1 } else { 2 };
    let col_width = (w as i32 - 40) / columns;
    let rows = entries.len().div_ceil(columns as usize);
    for (i, e) in entries.iter().enumerate() {
        let (col, row) = ((i / rows.max(1)) as i32, (i % rows.max(1)) as i32);
        let (x, y) = (20 + col * col_width, 8 + row * 18);
        if e.filled {
            area.draw(&Rectangle::new([(x, y), (x + 14, y + 10)], e.colour.filled()))
                .map_err(plot_err)?;
        } else {
            area.draw(&PathElement::new(
                vec![(x, y + 5), (x + 14, y + 5)],
                e.colour.stroke_width(2),
            ))
            .map_err(plot_err)?;
        }
        area.draw(&Text::new(e.text.clone(), (x + 20, y), ("sans-serif", 12))).map_err(plot_err)?;
    }
    Ok(())
}

/// Renders the map as an SVG document: one panel per computed part, legends underneath.
pub fn render_svg(map: &Map) -> Result<String, MapError> {
    let panels = usize::from(map.workspace.is_some()) + usize::from(map.slice.is_some());
    let width = 640 * panels.max(1) as u32;
    // Room for the longest legend: 18 px per line, one or two columns.
    let legend_lines = |texts: Vec<String>| {
        let long = texts.iter().any(|t| t.chars().count() > 42);
        if long {
            texts.len()
        } else {
            texts.len().div_ceil(2)
        }
    };
    // One legend line per solution count present, plus the algorithmic and kinematic marks.
    let ws_lines = map.workspace.as_ref().map_or(0, |ws| {
        let mut counts: Vec<u8> =
            ws.counts.iter().zip(&ws.reachable).filter(|(_, &r)| r).map(|(&c, _)| c).collect();
        counts.sort_unstable();
        counts.dedup();
        counts.len() + 2
    });
    let slice_lines = map
        .slice
        .as_ref()
        .map_or(0, |s| legend_lines(s.curves.iter().map(|c| c.label.clone()).collect()));
    let legend_height = 24 + 18 * ws_lines.max(slice_lines) as u32;
    let mut svg = String::new();
    {
        let root =
            SVGBackend::with_string(&mut svg, (width, 620 + legend_height)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root.titled(&map.title, ("sans-serif", 16)).map_err(plot_err)?;
        let areas = if panels == 2 { root.split_evenly((1, 2)) } else { vec![root] };
        let mut next = 0;
        if let Some(ws) = &map.workspace {
            let (plot, legend) = areas[next].split_vertically(590);
            let entries = draw_workspace(&plot, ws, &map.branch_names)?;
            draw_legend(&legend, &entries)?;
            next += 1;
        }
        if let Some(slice) = &map.slice {
            let (plot, legend) = areas[next].split_vertically(590);
            let entries = draw_slice(&plot, slice)?;
            draw_legend(&legend, &entries)?;
        }
        areas[0].present().map_err(plot_err)?;
    }
    Ok(svg)
}

fn draw_workspace(
    area: &Area<'_>,
    ws: &WorkspaceMap,
    branch_names: &[String],
) -> Result<Vec<LegendEntry>, MapError> {
    let (cx, cy, h) = (ws.center.0, ws.center.1, ws.half_width);
    let mut chart = ChartBuilder::on(area)
        .caption("workspace: solutions of G = 0 on the fibre of x", ("sans-serif", 15))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(44)
        .build_cartesian_2d((cx - h)..(cx + h), (cy - h)..(cy + h))
        .map_err(plot_err)?;
    chart.configure_mesh().x_desc("x").y_desc("y").disable_mesh().draw().map_err(plot_err)?;
    let mut legend = Vec::new();
    let n = ws.n;
    let px = 2.0 * h / n as f64;
    let max_count = ws
        .counts
        .iter()
        .zip(&ws.reachable)
        .filter(|(_, r)| **r)
        .map(|(c, _)| *c)
        .max()
        .unwrap_or(0);
    // One series per count value, rows as horizontal runs of equal colour.
    for k in 0..=max_count {
        let mut rects = Vec::new();
        for row in 0..n {
            let mut col = 0;
            while col < n {
                let i = row * n + col;
                if ws.reachable[i] && ws.counts[i] == k {
                    let start = col;
                    while col < n && ws.reachable[row * n + col] && ws.counts[row * n + col] == k {
                        col += 1;
                    }
                    let (x0, x1) = (cx - h + start as f64 * px, cx - h + col as f64 * px);
                    let (y0, y1) = (cy - h + row as f64 * px, cy - h + (row + 1) as f64 * px);
                    rects.push(Rectangle::new([(x0, y0), (x1, y1)], count_colour(k).filled()));
                } else {
                    col += 1;
                }
            }
        }
        if rects.is_empty() {
            continue;
        }
        chart.draw_series(rects).map_err(plot_err)?;
        let text = match k {
            0 => "reachable, no solution of G = 0".to_owned(),
            1 => "1 solution of G = 0 on the fibre".to_owned(),
            k => format!("{k} solutions of G = 0 on the fibre"),
        };
        legend.push(LegendEntry { colour: count_colour(k), filled: true, text });
    }
    let red = RGBColor(220, 20, 30);
    let marks: Vec<Rectangle<(f64, f64)>> = (0..n * n)
        .filter(|&i| ws.algorithmic[i])
        .map(|i| {
            let (row, col) = (i / n, i % n);
            let (x0, y0) = (cx - h + col as f64 * px, cy - h + row as f64 * px);
            Rectangle::new([(x0, y0), (x0 + px, y0 + px)], red.filled())
        })
        .collect();
    if !marks.is_empty() {
        chart.draw_series(marks).map_err(plot_err)?;
        legend.push(LegendEntry {
            colour: red,
            filled: true,
            text: "det J_e = 0: algorithmic (solutions merge)".to_owned(),
        });
    }
    for r in &ws.kinematic_radii {
        let circle = (0..=360).map(|t| {
            let a = (t as f64).to_radians();
            (cx + r * a.cos(), cy + r * a.sin())
        });
        chart.draw_series(LineSeries::new(circle, BLACK.stroke_width(2))).map_err(plot_err)?;
    }
    if !ws.kinematic_radii.is_empty() {
        legend.push(LegendEntry {
            colour: BLACK,
            filled: false,
            text: "det JJᵀ = 0: kinematic".to_owned(),
        });
    }
    let present: Vec<&str> = branch_names
        .iter()
        .enumerate()
        .filter(|(j, _)| ws.branches.iter().any(|m| m & (1 << (*j).min(31)) != 0))
        .map(|(_, n)| n.as_str())
        .collect();
    if !present.is_empty() {
        legend.push(LegendEntry {
            colour: WHITE,
            filled: true,
            text: format!("branches met: {}", present.join(", ")),
        });
    }
    Ok(legend)
}

fn draw_slice(area: &Area<'_>, slice: &SliceMap) -> Result<Vec<LegendEntry>, MapError> {
    let fixed: Vec<String> = slice.fixed.iter().map(|(n, v)| format!("{n} = {v}")).collect();
    let caption = if fixed.is_empty() {
        format!("joint space ({}, {})", slice.joints.0, slice.joints.1)
    } else {
        format!("joint slice ({}, {}), {}", slice.joints.0, slice.joints.1, fixed.join(", "))
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 15))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(44)
        .build_cartesian_2d(-PI..PI, -PI..PI)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc(format!("{} (rad)", slice.joints.0))
        .y_desc(format!("{} (rad)", slice.joints.1))
        .disable_mesh()
        .draw()
        .map_err(plot_err)?;
    let mut legend = Vec::new();
    let mut branch_index = 0;
    for curve in &slice.curves {
        let colour = curve_colour(curve.kind, branch_index);
        if curve.kind == CurveKind::Branch {
            branch_index += 1;
        }
        let width = if curve.kind == CurveKind::Branch { 2 } else { 1 };
        let style = colour.stroke_width(width);
        chart
            .draw_series(curve.segments.iter().map(|&(a, b)| PathElement::new(vec![a, b], style)))
            .map_err(plot_err)?;
        chart
            .draw_series(curve.points.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            .map_err(plot_err)?;
        let text = if curve.segments.is_empty() {
            format!("{} (isolated points)", curve.label)
        } else {
            curve.label.clone()
        };
        legend.push(LegendEntry { colour, filled: !curve.points.is_empty(), text });
    }
    Ok(legend)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::Chain;
    use crate::objective::Objective;

    fn planar(lengths: &str) -> (Graph, Derivation) {
        let mut g = Graph::new();
        let (chain, task) = Chain::load(&mut g, lengths, None, None).unwrap();
        let model = chain.model(&mut g, task).unwrap();
        let d = Derivation::new(&mut g, model, Objective::parse("sin_sq(2,3)").unwrap()).unwrap();
        (g, d)
    }

    #[test]
    fn planar_arm_is_recovered_and_its_fibre_solves_f() {
        let (g, d) = planar("planar:1,0.8,0.5");
        let f = Numeric::new(&g, d.model.f.as_ref().unwrap(), &d, &[]).unwrap();
        let arm = PlanarArm::from_numeric(&f).unwrap();
        assert!((arm.a.abs() - 1.0).abs() < 1e-12 && (arm.c.abs() - 0.5).abs() < 1e-12);
        let x = C(0.9, 0.6);
        for phi in [0.0, 1.0, 2.5, 4.0] {
            for elbow in [1.0, -1.0] {
                if let Some(q) = arm.config(x, phi, elbow) {
                    assert!(arm.tip(q).sub(x).abs() < 1e-12, "config on the fibre");
                }
            }
        }
    }

    #[test]
    fn fibre_solutions_are_zeros_of_g() {
        let (g, d) = planar("planar3r");
        let f = Numeric::new(&g, d.model.f.as_ref().unwrap(), &d, &[]).unwrap();
        let gn = Numeric::new(&g, &[d.extension.constraint[0]], &d, &[]).unwrap();
        let arm = PlanarArm::from_numeric(&f).unwrap();
        let (mut s, mut v) = (Vec::new(), Vec::new());
        let mut out = [0.0];
        let mut g_at = |q: [f64; 3]| {
            gn.eval(&q, &mut s, &mut v, &mut out);
            out[0]
        };
        // On q2 = q3 (a branch for unit links) the wrist distance is 1 + 2 cos t (DESIGN §1).
        let t: f64 = 0.9;
        let rho = 1.0 + 2.0 * t.cos();
        let (reachable, sols) = fibre_solutions(&arm, C(rho, 0.0), 256, &mut g_at);
        assert!(reachable && !sols.is_empty());
        assert!(
            sols.iter().any(|q| (q[1] - t).abs() < 1e-6 && (q[2] - t).abs() < 1e-6),
            "{sols:?}"
        );
        for q in &sols {
            assert!(g_at(*q).abs() < 1e-6, "G = {} at {q:?}", g_at(*q));
        }
        let far = fibre_solutions(&arm, C(3.5, 0.0), 64, &mut g_at);
        assert!(!far.0, "beyond the reach");
    }

    #[test]
    fn marching_squares_traces_a_circle() {
        let n = 40;
        let coord = |i: usize| -2.0 + 4.0 * i as f64 / n as f64;
        let v = |r: usize, c: usize| coord(c).powi(2) + coord(r).powi(2) - 1.0;
        let segs = marching_squares(n, &v, &coord);
        assert!(segs.len() > 20);
        for (a, b) in segs {
            for p in [a, b] {
                assert!((p.0.hypot(p.1) - 1.0).abs() < 0.02);
            }
        }
    }
}
