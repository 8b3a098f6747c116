//! Drawing the map as SVG (plotters): panels, colours, legends. The only file of the map that touches plotters.

use std::f64::consts::PI;

use plotters::prelude::*;

use super::*;

pub(super) fn plot_err<E: std::fmt::Display>(e: E) -> MapError {
    MapError::Plot(e.to_string())
}

/// Colours of the solution counts 0, 1, 2, … in the workspace panel (a light sequential
/// scale, so that the red and black marks stay visible).
pub(super) fn count_colour(k: u8) -> RGBColor {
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

pub(super) fn curve_colour(kind: CurveKind, index: usize) -> RGBColor {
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
pub(super) struct LegendEntry {
    colour: RGBColor,
    filled: bool,
    text: String,
}

pub(super) type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// Draws legend entries in two columns.
pub(super) fn draw_legend(area: &Area<'_>, entries: &[LegendEntry]) -> Result<(), MapError> {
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

pub(super) fn draw_workspace(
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

pub(super) fn draw_slice(area: &Area<'_>, slice: &SliceMap) -> Result<Vec<LegendEntry>, MapError> {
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
