//! The joint-slice panel: two joints on a grid, the zero curves of the branches of G and of the factors of det J_e and det JJᵀ.

use std::f64::consts::PI;

use rayon::prelude::*;

use crate::derivation::Derivation;
use crate::expr::Graph;
use crate::half_angle::Form;
use crate::poles::{Analysis, Kind};

use super::*;

/// The two joints of the slice: the first two that G depends on (tested numerically, since
/// a joint can occur in the DAG and still cancel), else the first two joints.
pub(super) fn slice_joints(g: &Numeric, dof: usize) -> (usize, usize) {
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

/// A function the slice contours: a factor of the pole analysis (its form and the joint of each
/// of its angle variables) or an output of the numeric tapes (0: G, 1: det J_e).
enum Source<'a> {
    Form(&'a Form, &'a [usize]),
    Tape(usize),
}

/// The joint-slice panel: the zero curves of the analysis' branches of G and factors of the
/// denominators (or, without an analysis, of G and det J_e) over two joints, the others fixed.
pub(super) fn slice_map(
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
    let (owned_forms, angle_joint) = match analysis {
        Some(a) => analysis_forms(a, d),
        None => (Vec::new(), Vec::new()),
    };
    // Functions to contour: (label, kind, evaluator over the full joint vector).
    let funcs: Vec<(String, CurveKind, Source)> = if analysis.is_some() {
        owned_forms
            .iter()
            .map(|(label, kind, form)| (label.clone(), *kind, Source::Form(form, &angle_joint)))
            .collect()
    } else {
        vec![
            ("G = 0".to_owned(), CurveKind::Branch, Source::Tape(0)),
            ("det J_e = 0".to_owned(), CurveKind::Algorithmic, Source::Tape(1)),
        ]
    };
    let coord = |i: usize| -PI + 2.0 * PI * i as f64 / n as f64;
    let at = |col: usize, row: usize| {
        let mut q = vec![fixed_value; dof];
        q[ja] = coord(col);
        q[jb] = coord(row);
        q
    };
    let grid = grid_values(n, &at, &funcs, &tapes, progress);
    let curves = funcs
        .iter()
        .enumerate()
        .map(|(fi, (label, kind, _))| curve(n, &grid, fi, label, *kind, &coord))
        .filter(|c| !c.segments.is_empty() || !c.points.is_empty())
        .collect();
    let fixed =
        (0..dof).filter(|&i| i != ja && i != jb).map(|i| (names[i].clone(), fixed_value)).collect();
    Ok(SliceMap { n, joints: (names[ja].clone(), names[jb].clone()), fixed, curves })
}

/// The curves an analysis names, as forms over its angle variables: the branches of G, the
/// factors of the denominators and the cancelled factors (those at q = π have no curve here);
/// with the joint index of each angle variable.
fn analysis_forms(a: &Analysis, d: &Derivation) -> (Vec<(String, CurveKind, Form)>, Vec<usize>) {
    let mut forms = Vec::new();
    for (name, form) in a.branch_forms() {
        forms.push((format!("G = 0: branch {name}"), CurveKind::Branch, form));
    }
    for (f, (form, _)) in a.denominator.iter().zip(a.denominator_forms()) {
        let kind = match f.kind {
            Kind::Kinematic => CurveKind::Kinematic,
            Kind::Algorithmic => CurveKind::Algorithmic,
        };
        forms.push((format!("{}: {}", kind_label(kind), short(&f.info.trig)), kind, form));
    }
    for f in &a.cancelled {
        let form = match &f.info.factor {
            crate::poles::FactorPoly::Poly(p) => Form::of(p.clone(), a.vars.n_angles()),
            crate::poles::FactorPoly::AtPi(_) => continue,
        };
        let kind =
            if f.kind == Kind::Kinematic { CurveKind::Kinematic } else { CurveKind::Cancelled };
        forms.push((format!("{}: {}", kind_label(kind), short(&f.info.trig)), kind, form));
    }
    // Map the analysis' angle variables to joint indices.
    let angle_joint = a
        .vars
        .angles
        .iter()
        .map(|s| d.model.joints.iter().position(|j| j == s).unwrap_or(0))
        .collect();
    (forms, angle_joint)
}

/// The value of every function at the (n+1)² grid nodes (`at(col, row)` is the joint vector of a
/// node), indexed `[row][col][function]`, row by row in parallel; `progress` ticks once a row.
fn grid_values(
    n: usize,
    at: &(dyn Fn(usize, usize) -> Vec<f64> + Sync),
    funcs: &[(String, CurveKind, Source)],
    tapes: &Numeric,
    progress: &(dyn Fn() + Sync),
) -> Vec<Vec<Vec<f64>>> {
    (0..=n)
        .into_par_iter()
        .map(|row| {
            let (mut scratch, mut values) = (Vec::new(), Vec::new());
            let mut out = [0.0; 2];
            let vals = (0..=n)
                .map(|col| {
                    let q = at(col, row);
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
        .collect()
}

/// The zero set of function `fi` on the grid: contour segments, or isolated points for a factor
/// that keeps its sign up to rounding (a sum of squares such as |n_J|² vanishes at points, not
/// along curves).
fn curve(
    n: usize,
    grid: &[Vec<Vec<f64>>],
    fi: usize,
    label: &str,
    kind: CurveKind,
    coord: &dyn Fn(usize) -> f64,
) -> Curve {
    let v = |r: usize, c: usize| grid[r][c][fi];
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for row in grid {
        for x in row.iter().map(|node| node[fi]).filter(|x| x.is_finite()) {
            lo = lo.min(x);
            hi = hi.max(x);
        }
    }
    let definite = lo >= -1e-9 * hi || hi <= -1e-9 * lo;
    let (segments, points) = if definite {
        (Vec::new(), isolated_zeros(n, &v, coord))
    } else {
        (marching_squares(n, &v, coord), Vec::new())
    };
    Curve { label: label.to_owned(), kind, segments, points }
}

/// A factor's formula, cut for a legend line.
pub(super) fn short(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    if chars.len() <= 56 {
        text.to_owned()
    } else {
        format!("{}…", chars[..55].iter().collect::<String>())
    }
}

pub(super) fn kind_label(kind: CurveKind) -> &'static str {
    match kind {
        CurveKind::Branch => "G = 0",
        CurveKind::Algorithmic => "det J_e = 0, pole of (5.4)",
        CurveKind::Cancelled => "det J_e = 0, cancels from (5.4)",
        CurveKind::Kinematic => "det JJᵀ = 0",
    }
}
