//! The workspace panel (planar 3-joint arms): the arm as complex link vectors, the fibre of each pixel, and the solutions of G = 0 on it.

use std::f64::consts::PI;

use rayon::prelude::*;

use crate::derivation::Derivation;
use crate::expr::Graph;
use crate::half_angle::Form;

use std::ops::{Add, Div, Mul, Sub};

use super::*;
use crate::angle::wrap;

/// Complex numbers for the planar fibre (nalgebra's re-export of num-complex); the arithmetic
/// is called as methods of the operator traits so that nested link expressions read left to
/// right.
pub(super) type C = nalgebra::Complex<f64>;

/// `e^{ia}`.
fn cis(a: f64) -> C {
    C::from_polar(1.0, a)
}

/// The planar arm as `d + e^{iq1}(a + e^{iq2}(b + e^{iq3}c))`.
pub(super) struct PlanarArm {
    pub(super) d: C,
    pub(super) a: C,
    pub(super) b: C,
    pub(super) c: C,
}

impl PlanarArm {
    pub(super) fn tip(&self, q: [f64; 3]) -> C {
        let inner = self.b.add(cis(q[2]).mul(self.c));
        self.d.add(cis(q[0]).mul(self.a.add(cis(q[1]).mul(inner))))
    }

    /// Recovers the link vectors from f and checks them at a few configurations.
    pub(super) fn from_numeric(f: &Numeric) -> Option<PlanarArm> {
        let (mut scratch, mut values) = (Vec::new(), Vec::new());
        let mut at = |q: [f64; 3]| {
            let mut out = [0.0; 2];
            f.eval(&q, &mut scratch, &mut values, &mut out);
            C::new(out[0], out[1])
        };
        let f0 = at([0.0, 0.0, 0.0]);
        let d = f0.add(at([PI, 0.0, 0.0])).scale(0.5);
        let c = f0.sub(at([0.0, 0.0, PI])).scale(0.5);
        let bc = f0.sub(at([0.0, PI, 0.0])).scale(0.5);
        let b = bc.sub(c);
        let a = f0.sub(d).sub(bc);
        let arm = PlanarArm { d, a, b, c };
        let scale = a.norm() + b.norm() + c.norm();
        let ok = [[0.3, -1.1, 2.0], [2.5, 0.4, -0.7], [-1.9, 2.2, 1.3]].iter().all(|&q| {
            let (x, y) = (at(q), arm.tip(q));
            x.sub(y).norm() <= 1e-9 * scale.max(1.0)
        });
        (ok && a.norm() > 1e-9 && b.norm() > 1e-9 && c.norm() > 1e-9).then_some(arm)
    }

    /// The configuration on the fibre of `x` with last-link orientation φ and elbow sign.
    pub(super) fn config(&self, x: C, phi: f64, elbow: f64) -> Option<[f64; 3]> {
        let p = x.sub(self.d).sub(cis(phi).mul(self.c));
        let (la, lb) = (self.a.norm(), self.b.norm());
        let kappa = (p.norm().powi(2) - la * la - lb * lb) / (2.0 * la * lb);
        if !(-1.0..=1.0).contains(&kappa) {
            return None;
        }
        // |p|² = |a|² + |b|² + 2|a||b| cos(q2 + arg b − arg a).
        let q2 = elbow * kappa.acos() - self.b.arg() + self.a.arg();
        let e1 = p.div(self.a.add(cis(q2).mul(self.b)));
        let q1 = e1.arg();
        // e^{i(q1+q2+q3)} c = e^{iφ}|c|·e^{i arg c}: the orientation of the last link.
        let q3 = phi - q1 - q2;
        Some([q1, q2, q3])
    }
}

pub(super) fn workspace_map(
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
    let (la, lb, lc) = (arm.a.norm(), arm.b.norm(), arm.c.norm());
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
            let y = arm.d.im - half_width + (row as f64 + 0.5) * 2.0 * half_width / n as f64;
            let cells = (0..n)
                .map(|col| {
                    let x =
                        arm.d.re - half_width + (col as f64 + 0.5) * 2.0 * half_width / n as f64;
                    let sols = fibre_solutions(&arm, C::new(x, y), k, &mut g_at);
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
        center: (arm.d.re, arm.d.im),
        half_width,
        reachable,
        counts,
        branches: masks,
        algorithmic,
        kinematic_radii: radii,
    }))
}

/// The branch whose form is relatively smallest at q.
pub(super) fn attribute(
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
///
/// The fibre is sampled at `k` values of the end-effector angle φ on both elbows; G is followed
/// around each closed loop of samples ([`fibre_loops`]) and every sign change is bisected,
/// between neighbouring samples of one elbow or across the fold where the elbows meet.
pub(super) fn fibre_solutions(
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
    let reach: Vec<bool> = configs.iter().map(|c| c[0].is_some()).collect();
    let mut out = Vec::new();
    for lp in &fibre_loops(&reach) {
        let m = lp.len();
        for j in 0..m {
            let (s0, e0) = lp[j];
            let (s1, e1) = lp[(j + 1) % m];
            let (g0, g1) = (g[s0][e0], g[s1][e1]);
            if !(g0.is_finite() && g1.is_finite()) || (g0 > 0.0) == (g1 > 0.0) {
                continue;
            }
            let start = configs[s0][e0];
            let found = if e0 == e1 && (s1 == (s0 + 1) % k || s0 == (s1 + 1) % k) {
                // Bisect in φ on one elbow.
                let elbow = if e0 == 0 { 1.0 } else { -1.0 };
                let lo = s0 as f64 * step;
                let hi = lo + if s1 == (s0 + 1) % k { step } else { -step };
                bisect_sign_change(lo, hi, g0, 30, start, |phi| arm.config(x, phi, elbow), g_at)
            } else if s0 == s1 {
                // Across the fold where the elbows meet, beyond the end of a run: the fold
                // angle φ_b lies towards the unreachable neighbour; bisect G along the arc
                // (φ, +) → (φ_b, fold) → (φ, −).
                let phi0 = s0 as f64 * step;
                let dir = if e0 == 0 { step } else { -step };
                let reach_b = fold_fraction(arm, x, phi0, dir);
                let arc = |s: f64| {
                    // s ∈ [0, 2]: out on the first elbow, back on the other.
                    let (t, first) = if s <= 1.0 { (s, true) } else { (2.0 - s, false) };
                    let on_plus = first == (e0 == 0);
                    arm.config(x, phi0 + t * reach_b * dir, if on_plus { 1.0 } else { -1.0 })
                };
                bisect_sign_change(0.0, 2.0, g0, 40, start, arc, g_at)
            } else {
                None
            };
            if let Some(q) = found {
                out.push(q.map(wrap));
            }
        }
    }
    (true, out)
}

/// Closed loops of (sample, elbow) over a fibre whose samples are reachable where `reach`
/// says: the whole circle per elbow when every sample is reachable, otherwise each run of
/// reachable samples (in cyclic order) out on one elbow and back on the other.
fn fibre_loops(reach: &[bool]) -> Vec<Vec<(usize, usize)>> {
    let k = reach.len();
    if reach.iter().all(|&r| r) {
        return vec![(0..k).map(|i| (i, 0)).collect(), (0..k).map(|i| (i, 1)).collect()];
    }
    let mut loops = Vec::new();
    // Runs in cyclic order, starting after an unreachable sample.
    let start = (0..k).find(|&i| !reach[i]).unwrap_or(0);
    let mut i = 0;
    while i < k {
        if !reach[(start + i) % k] {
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
    loops
}

/// How far, as a fraction of `dir`, the fibre reaches from the end-effector angle `phi0`
/// before x leaves the workspace (the fold where the elbows meet), to 40 bisection steps.
fn fold_fraction(arm: &PlanarArm, x: C, phi0: f64, dir: f64) -> f64 {
    let (mut inside, mut outside) = (0.0, 1.0);
    for _ in 0..40 {
        let mid = 0.5 * (inside + outside);
        if arm.config(x, phi0 + mid * dir, 1.0).is_some() {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    inside
}

/// Bisects the sign change of G along `point(s)` for s between `lo` (where G = `g_lo`) and
/// `hi`, `steps` times; the last configuration evaluated (`start` if none), or `start` when
/// the path leaves the workspace at the first midpoint.
fn bisect_sign_change(
    mut lo: f64,
    mut hi: f64,
    mut g_lo: f64,
    steps: usize,
    start: Option<[f64; 3]>,
    point: impl Fn(f64) -> Option<[f64; 3]>,
    g_at: &mut impl FnMut([f64; 3]) -> f64,
) -> Option<[f64; 3]> {
    let mut best = start;
    for _ in 0..steps {
        let mid = 0.5 * (lo + hi);
        let Some(q) = point(mid) else { break };
        let g_mid = g_at(q);
        best = Some(q);
        if (g_mid > 0.0) == (g_lo > 0.0) {
            lo = mid;
            g_lo = g_mid;
        } else {
            hi = mid;
        }
    }
    best
}
