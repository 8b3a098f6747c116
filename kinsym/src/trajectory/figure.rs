//! Figures of simulation runs: for each law, the joint angles over the cycles and the arm at
//! the start of each cycle (and where it stopped). Shared by `kinsym simulate --plot` and the
//! `kinsym paper` report.

use crate::expr::{ExprId, Graph, SymbolId};
use crate::kinematics::{Chain, Element};
use crate::plot::{self, Chart, PlotError, Series, Style};
use crate::solve::{TapeFunction, TaskPoint};
use crate::trajectory::{Path, Run};

/// The joint origins and the tip of the chain as expressions, for drawing the arm.
pub fn arm_points(graph: &mut Graph, chain: &Chain, joints: &[SymbolId]) -> Vec<ExprId> {
    let mut frame = crate::kinematics::Transform::identity(graph);
    let mut out = Vec::new();
    let mut q = joints.iter();
    for element in chain.elements() {
        match element {
            Element::Fixed(t) => frame = frame.then(graph, t),
            Element::Joint(joint) => {
                out.extend(frame.translation);
                let qi = match q.next() {
                    Some(&s) => graph.sym(s),
                    None => graph.int(0),
                };
                let motion = joint.motion(graph, qi);
                frame = frame.then(graph, &motion);
            }
        }
    }
    out.extend(frame.translation);
    // A stub along the tip's z axis, so that orientations show (the wrist has no links).
    out.extend([frame.rotation[0][2], frame.rotation[1][2], frame.rotation[2][2]]);
    out
}

/// The figure: for each law, the joint angles over the cycles and the arm at each cycle start.
pub fn figure(
    runs: &[(&str, Result<&Run, &str>)],
    arm: &TapeFunction,
    planar: bool,
    path: &dyn Path,
) -> Result<String, PlotError> {
    let mut charts = Vec::new();
    let period = path.period();
    // The path in the drawing plane (for vector tasks with ≥ 2 coordinates and poses).
    let trace: Vec<(f64, f64)> = (0..=200)
        .map(|i| path.sample(period * i as f64 / 200.0).0)
        .filter_map(|x| match x {
            TaskPoint::Vector(v) if v.len() >= 2 && planar => Some((v[0], v[1])),
            TaskPoint::Vector(v) if v.len() >= 3 => Some((v[0], v[2])),
            TaskPoint::Pose { position, .. } => Some((position.x, position.z)),
            _ => None,
        })
        .collect();
    let (ax, ay) = if planar { ("x", "y") } else { ("x", "z") };
    for &(law, run) in runs {
        let Ok(run) = run else { continue };
        let n = run.samples.first().map_or(0, |s| s.q.len());
        let mut angles = Chart::new(&format!("{}: joint angles", law), "t / T (cycles)", "q (rad)");
        // At most ~2000 points per curve: the figure stays small and looks the same.
        let stride = run.samples.len().div_ceil(2000).max(1);
        for i in 0..n {
            let points = run
                .samples
                .iter()
                .enumerate()
                .filter(|(k, _)| k % stride == 0 || k + 1 == run.samples.len())
                .map(|(_, s)| (s.t / period, s.q[i]))
                .collect();
            angles = angles.with_series(Series::line(&format!("q{}", i + 1), points));
        }
        let mut drawing =
            Chart::new(&format!("{}: arm at each cycle start", law), ax, ay).with_equal_aspect();
        if !trace.is_empty() {
            drawing = drawing
                .with_series(Series::line("path", trace.clone()).with_color((170, 170, 170)));
        }
        let count = run.cycle_starts.len();
        for (k, q) in run.cycle_starts.iter().enumerate() {
            let Ok(values) = arm.eval(q.as_slice()) else { continue };
            let (a, b) = if planar { (0, 1) } else { (0, 2) };
            let mut pts: Vec<(f64, f64)> = values.chunks(3).map(|p| (p[a], p[b])).collect();
            // The last chunk is the tip's z axis: draw it as a short stub from the tip.
            if let (Some(axis), Some(&tip)) = (pts.pop(), pts.last()) {
                if !planar {
                    let reach = pts.iter().fold(0.0f64, |r, p| r.max(p.0.hypot(p.1))).max(0.5);
                    pts.push((tip.0 + 0.2 * reach * axis.0, tip.1 + 0.2 * reach * axis.1));
                }
            }
            // Light to dark over the cycles.
            let shade = if count > 1 { k as f64 / (count - 1) as f64 } else { 1.0 };
            let c = |lo: f64, hi: f64| (lo + (hi - lo) * shade) as u8;
            let label = if k == 0 || k + 1 == count { format!("k = {k}") } else { String::new() };
            drawing = drawing.with_series(
                Series::line(&label, pts).with_style(Style::LineWithMarkers).with_color((
                    c(160.0, 20.0),
                    c(190.0, 60.0),
                    c(230.0, 140.0),
                )),
            );
        }
        if run.stopped.is_some() {
            if let Ok(values) = arm.eval(run.q_final().as_slice()) {
                let (a, b) = if planar { (0, 1) } else { (0, 2) };
                let mut pts: Vec<(f64, f64)> = values.chunks(3).map(|p| (p[a], p[b])).collect();
                pts.pop();
                drawing = drawing.with_series(
                    Series::line("where it stopped", pts)
                        .with_style(Style::LineWithMarkers)
                        .with_color((214, 39, 40)),
                );
            }
        }
        charts.push(angles);
        charts.push(drawing);
    }
    if charts.is_empty() {
        return Err(PlotError::Empty);
    }
    plot::render(&charts, 2, (560, 330))
}
