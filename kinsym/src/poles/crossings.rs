//! The sixth pass: crossings of the branches of G = 0, where ∇G = 0 and J_e is singular
//! although the factor cancels from (5.4). On a relation (`--on "q3 = q2"`): which branch it
//! lies on, and the exact roots of the other branches restricted to it (q = π included) plus
//! its own singular points. Without one, when G depends on two angles: a grid search over the
//! torus refined by Newton's method.

use crate::expr::{Graph, SymbolId};
use crate::half_angle::{Form, HalfAngle, HalfAngleFn, Relation};
use crate::poly::{self, Poly};

use super::analysis::{Branch, Crossing, OnRelation};
use super::restrict::RelationSubst;
use super::zeros::form_roots;

/// The relation's branches and the crossings (on the relation, or over the torus without one).
pub(super) fn find(
    graph: &Graph,
    vars: &HalfAngle,
    joints: &[SymbolId],
    g_on_relation: &HalfAngleFn,
    branches: &[Branch],
    relation: Option<RelationSubst>,
    notes: &mut Vec<String>,
) -> (Option<OnRelation>, Vec<Crossing>) {
    let na = vars.n_angles();
    let Some(RelationSubst { text, target, value }) = relation else {
        let forms: Vec<(String, Form)> =
            branches.iter().map(|b| (b.name.clone(), b.info.factor.form(na))).collect();
        let crossings = match torus_crossings(graph, vars, joints, &forms) {
            Some(found) => found,
            None => {
                notes.push(
                    "crossings of branches are searched for when G depends on exactly two angles and no parameters"
                        .to_owned(),
                );
                Vec::new()
            }
        };
        return (None, crossings);
    };
    let mut crossings = Vec::new();
    let target_var = vars.angle_var(target);
    let linear = target_var.and_then(|t| Relation::from_expr(graph, vars, t, value));
    let on_g_zero = g_on_relation.is_zero();
    let mut on_branches = Vec::new();
    let mut multiple = Vec::new();
    match &linear {
        Some(rel) => {
            let mut others: Vec<(String, Form)> = Vec::new();
            for b in branches {
                let form = b.info.factor.form(na);
                match rel.restrict(&form) {
                    Some(f) if f.poly.is_zero() => {
                        on_branches.push((b.name.clone(), form));
                        if b.multiplicity > 1 {
                            multiple.push(b.name.clone());
                        }
                    }
                    Some(f) => others.push((b.name.clone(), f)),
                    None => notes.push(format!(
                        "crossings: the relation shifts half angles by a non-integer multiple of π/2; skipped ({})",
                        b.name
                    )),
                }
            }
            if on_g_zero && !on_branches.is_empty() {
                crossings =
                    branch_crossings(graph, vars, joints, rel, &on_branches, &others, notes);
            }
        }
        None => notes.push(
            "the relation is not an integer combination of angles; crossings were not computed"
                .to_owned(),
        ),
    }
    if !on_g_zero {
        notes.push(format!(
            "G does not vanish identically on {text}: the relation is not a branch of G = 0"
        ));
    }
    let on = OnRelation {
        text,
        target,
        value,
        linear,
        on_g_zero,
        branches: on_branches.into_iter().map(|(n, _)| n).collect(),
        multiple,
    };
    (Some(on), crossings)
}

/// The crossings on the chosen branch: roots of the other branches restricted to the relation,
/// and singular points of the chosen branch itself.
fn branch_crossings(
    graph: &Graph,
    vars: &HalfAngle,
    joints: &[SymbolId],
    rel: &Relation,
    on: &[(String, Form)],
    others: &[(String, Form)],
    notes: &mut Vec<String>,
) -> Vec<Crossing> {
    let mut points: Vec<(f64, Vec<String>)> = Vec::new();
    let on_names: Vec<String> = on.iter().map(|(n, _)| n.clone()).collect();
    let mut add =
        |q: f64, names: Vec<String>| match points.iter_mut().find(|(p, _)| (p - q).abs() < 1e-9) {
            Some((_, list)) => {
                for n in names {
                    if !list.contains(&n) {
                        list.push(n);
                    }
                }
            }
            None => points.push((q, names)),
        };
    let mut free_var = None;
    for (name, f) in others {
        let vs: Vec<u32> = f.poly.variables();
        let active: Vec<u32> =
            (0..vars.n_angles() as u32).filter(|&v| f.degrees[v as usize] > 0).collect();
        if vs.iter().any(|&v| !vars.is_angle(v)) || active.len() > 1 {
            notes.push(format!("the branch {name} meets the relation along a curve or with parameters; its crossing points were not isolated"));
            continue;
        }
        let Some(&v) = active.first() else { continue };
        free_var = Some(v);
        for q in form_roots(f, v) {
            let mut names = on_names.clone();
            names.push(name.clone());
            add(q, names);
        }
    }
    // Singular points of the chosen branch on the relation: all partials vanish.
    for (name, form) in on {
        let mut partials: Vec<Form> = Vec::new();
        for v in 0..vars.n_angles() as u32 {
            if form.degrees[v as usize] == 0 {
                continue;
            }
            for d in [form.d_sin(v), form.d_cos(v)] {
                if let Some(r) = rel.restrict(&d) {
                    partials.push(r);
                }
            }
        }
        let nonzero: Vec<&Form> = partials.iter().filter(|f| !f.poly.is_zero()).collect();
        let Some(first) = nonzero.first() else { continue };
        let active: Vec<u32> =
            (0..vars.n_angles() as u32).filter(|&v| first.degrees[v as usize] > 0).collect();
        if active.len() != 1 {
            continue;
        }
        let v = active[0];
        free_var = free_var.or(Some(v));
        let g = nonzero.iter().fold(Poly::zero(), |acc, f| poly::gcd(&acc, &f.poly));
        let at_pi = nonzero.iter().all(|f| f.order_at_pi(v) > 0);
        let mut qs = Vec::new();
        if g.as_constant().is_none() {
            qs.extend(form_roots(&Form { poly: g, degrees: vec![0; vars.n_angles()] }, v));
            qs.retain(|q| *q < std::f64::consts::PI);
        }
        if at_pi {
            qs.push(std::f64::consts::PI);
        }
        for q in qs {
            add(q, vec![name.clone(), format!("{name} (singular point)")]);
        }
    }
    let Some(free) = free_var else { return Vec::new() };
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Angles of G at each point: the free angle, the target from the relation.
    points
        .into_iter()
        .map(|(q, branches)| {
            let mut qv = vec![0.0; vars.n_angles()];
            qv[free as usize] = q;
            rel.complete(&mut qv);
            let wrap = |x: f64| crate::angle::wrap_past_seam(x, 1e-12);
            let mut idx = [(free, q), (rel.target, wrap(qv[rel.target as usize]))];
            idx.sort_by_key(|p| p.0);
            let named: Vec<(String, f64)> = idx
                .iter()
                .map(|&(v, x)| (graph.symbol_name(vars.angles[v as usize]).to_owned(), x))
                .collect();
            let joints = idx.iter().map(|&(v, _)| joint_index(joints, vars, v)).collect();
            Crossing { q: named, joints, branches, exact: true }
        })
        .collect()
}

/// Crossings of distinct branches over the whole torus of two angles: cells of a grid where
/// two branch forms both change sign seed Newton's method on the pair; converged points are
/// wrapped into (−π, π]² and merged. `None` unless the branches depend on exactly two angles
/// and no parameters. (Tangential contacts without a sign change are not found.)
fn torus_crossings(
    graph: &Graph,
    vars: &HalfAngle,
    joints: &[SymbolId],
    forms: &[(String, Form)],
) -> Option<Vec<Crossing>> {
    use std::f64::consts::PI;
    let na = vars.n_angles();
    if forms.iter().any(|(_, f)| f.poly.variables().iter().any(|&v| !vars.is_angle(v))) {
        return None;
    }
    let active: Vec<usize> =
        (0..na).filter(|&i| forms.iter().any(|(_, f)| f.degrees[i] > 0)).collect();
    let [a, b] = active.as_slice() else { return None };
    let (a, b) = (*a, *b);
    let eval = |f: &Form, x: f64, y: f64| {
        let mut q = vec![0.0; na];
        q[a] = x;
        q[b] = y;
        f.eval(&q, &[])
    };
    // One extra cell beyond ±π so that crossings on the seam are seeded too.
    let n = 160;
    let h = 2.0 * PI / n as f64;
    let coord = |i: usize| -PI + (i as f64 - 1.0) * h;
    let grid: Vec<Vec<Vec<f64>>> = forms
        .iter()
        .map(|(_, f)| {
            (0..=n + 2)
                .map(|r| (0..=n + 2).map(|c| eval(f, coord(c), coord(r))).collect())
                .collect()
        })
        .collect();
    let changes = |k: usize, r: usize, c: usize| {
        let v = [grid[k][r][c], grid[k][r][c + 1], grid[k][r + 1][c], grid[k][r + 1][c + 1]];
        v.iter().any(|x| *x > 0.0) && v.iter().any(|x| *x <= 0.0)
    };
    let wrap = |x: f64| crate::angle::wrap_past_seam(x, 1e-12);
    let mut points: Vec<((f64, f64), Vec<String>)> = Vec::new();
    for i in 0..forms.len() {
        for j in i + 1..forms.len() {
            let (fi, fj) = (&forms[i].1, &forms[j].1);
            for r in 0..=n + 1 {
                for c in 0..=n + 1 {
                    if !(changes(i, r, c) && changes(j, r, c)) {
                        continue;
                    }
                    let seed = (coord(c) + 0.5 * h, coord(r) + 0.5 * h);
                    let Some((x, y)) = newton_pair(|x, y| (eval(fi, x, y), eval(fj, x, y)), seed)
                    else {
                        continue;
                    };
                    let near_cell = (x - coord(c) - 0.5 * h).abs() < 2.0 * h
                        && (y - coord(r) - 0.5 * h).abs() < 2.0 * h;
                    if !near_cell || eval(fi, x, y).abs() > 1e-10 || eval(fj, x, y).abs() > 1e-10 {
                        continue;
                    }
                    let p = (wrap(x), wrap(y));
                    let names = [forms[i].0.clone(), forms[j].0.clone()];
                    let same = |q: &(f64, f64)| {
                        use crate::angle::distance;
                        distance(q.0, p.0) < 1e-7 && distance(q.1, p.1) < 1e-7
                    };
                    match points.iter_mut().find(|(q, _)| same(q)) {
                        Some((_, list)) => {
                            for nm in names {
                                if !list.contains(&nm) {
                                    list.push(nm);
                                }
                            }
                        }
                        None => points.push((p, names.to_vec())),
                    }
                }
            }
        }
    }
    points.sort_by(|p, q| p.0 .0.total_cmp(&q.0 .0).then(p.0 .1.total_cmp(&q.0 .1)));
    let (na_name, nb_name) = (
        graph.symbol_name(vars.angles[a]).to_owned(),
        graph.symbol_name(vars.angles[b]).to_owned(),
    );
    Some(
        points
            .into_iter()
            .map(|((x, y), branches)| Crossing {
                q: vec![(na_name.clone(), x), (nb_name.clone(), y)],
                joints: vec![
                    joint_index(joints, vars, a as u32),
                    joint_index(joints, vars, b as u32),
                ],
                branches,
                exact: false,
            })
            .collect(),
    )
}

/// Newton's method on two functions of two angles from `seed`, with central-difference
/// derivatives: the point where both vanish, or `None` when the Jacobian is singular or 40
/// steps do not converge.
fn newton_pair(f: impl Fn(f64, f64) -> (f64, f64), seed: (f64, f64)) -> Option<(f64, f64)> {
    let (mut x, mut y) = seed;
    let d = 1e-7;
    for _ in 0..40 {
        let (u, v) = f(x, y);
        let ((u_px, v_px), (u_mx, v_mx)) = (f(x + d, y), f(x - d, y));
        let ((u_py, v_py), (u_my, v_my)) = (f(x, y + d), f(x, y - d));
        let (ux, vx) = ((u_px - u_mx) / (2.0 * d), (v_px - v_mx) / (2.0 * d));
        let (uy, vy) = ((u_py - u_my) / (2.0 * d), (v_py - v_my) / (2.0 * d));
        let det = ux * vy - uy * vx;
        if det.abs() < 1e-300 {
            return None;
        }
        let (dx, dy) = ((u * vy - v * uy) / det, (v * ux - u * vx) / det);
        x -= dx;
        y -= dy;
        if dx.abs() + dy.abs() < 1e-14 {
            return Some((x, y));
        }
    }
    None
}

/// The joint (index into the derivation's joints) of half-angle variable `v`.
fn joint_index(joints: &[SymbolId], vars: &HalfAngle, v: u32) -> usize {
    let s = vars.angles[v as usize];
    // The angles are drawn from the joints (`restrict`), so the search always succeeds.
    joints.iter().position(|&j| j == s).unwrap_or(usize::MAX)
}
