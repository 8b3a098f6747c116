//! Small SVG charts for reports: panels of line, marker and scatter series on a grid, rendered
//! to a string with plotters' SVG backend (value in, value out; the caller writes the file).
//!
//! One generic shape serves every figure: a [`Chart`] is a titled panel of [`Series`], each a
//! list of (x, y) points drawn as a line, a line with markers (an arm drawn through its joint
//! positions) or points (a scatter of singular configurations). `equal_aspect` gives both axes
//! the same scale, for drawings in the workspace plane. [`render`] lays charts out in columns.
//! Text needs no font files: the SVG backend writes `<text>` elements and plotters estimates
//! their extents.

use plotters::prelude::*;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// A polyline through the points.
    Line,
    /// A polyline with a marker at each point.
    LineWithMarkers,
    /// Markers only.
    Points,
}

/// One series of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The legend entry (empty: none).
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// How to draw them.
    pub style: Style,
    /// An explicit colour as RGB (otherwise the palette colour of the series' index).
    pub color: Option<(u8, u8, u8)>,
}

impl Series {
    /// A series drawn as a line in the palette colour.
    pub fn line(label: &str, points: Vec<(f64, f64)>) -> Series {
        Series { label: label.to_owned(), points, style: Style::Line, color: None }
    }

    /// The same series drawn with `style`.
    #[must_use]
    pub fn with_style(mut self, style: Style) -> Series {
        self.style = style;
        self
    }

    /// The same series in colour `rgb`.
    #[must_use]
    pub fn with_color(mut self, rgb: (u8, u8, u8)) -> Series {
        self.color = Some(rgb);
        self
    }
}

/// A titled panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Chart {
    /// The title.
    pub title: String,
    /// The x-axis label.
    pub x_label: String,
    /// The y-axis label.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Same scale on both axes.
    pub equal_aspect: bool,
    /// A logarithmic y axis (points with y ≤ 0 are skipped).
    pub log_y: bool,
    /// The legend in the upper left corner instead of the upper right (for rising data).
    pub legend_left: bool,
}

impl Chart {
    /// An empty chart.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Chart {
        Chart {
            title: title.to_owned(),
            x_label: x_label.to_owned(),
            y_label: y_label.to_owned(),
            series: Vec::new(),
            equal_aspect: false,
            log_y: false,
            legend_left: false,
        }
    }

    /// Adds a series.
    #[must_use]
    pub fn with_series(mut self, series: Series) -> Chart {
        self.series.push(series);
        self
    }

    /// Draws the y axis logarithmically: for quantities that grow by factors (times, counts).
    #[must_use]
    pub fn with_log_y(mut self) -> Chart {
        self.log_y = true;
        self
    }

    /// Puts the legend in the upper left corner, clear of data that rises to the right.
    #[must_use]
    pub fn with_legend_left(mut self) -> Chart {
        self.legend_left = true;
        self
    }

    /// Gives both axes the same scale.
    #[must_use]
    pub fn with_equal_aspect(mut self) -> Chart {
        self.equal_aspect = true;
        self
    }
}

/// Why a figure could not be drawn.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The backend failed.
    #[error("cannot draw the figure: {0}")]
    Draw(String),
    /// Nothing to draw.
    #[error("the figure has no charts")]
    Empty,
}

/// The Tableau 10 palette: distinguishable, and readable on white.
const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// The palette colour of series `index`.
pub fn palette(index: usize) -> (u8, u8, u8) {
    PALETTE[index % PALETTE.len()]
}

fn draw_error<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// The data range of the chart's finite points, padded by 5 % (a unit range around a single
/// value), and made equally scaled for a panel of `width`×`height` pixels if asked.
fn ranges(chart: &Chart, width: u32, height: u32) -> ((f64, f64), (f64, f64)) {
    let points = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in points {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let pad = |lo: f64, hi: f64| {
        if !lo.is_finite() {
            (0.0, 1.0)
        } else if hi - lo <= 1e-12 * lo.abs().max(1.0) {
            (lo - 0.5, hi + 0.5)
        } else {
            let p = 0.05 * (hi - lo);
            (lo - p, hi + p)
        }
    };
    let (mut xr, mut yr) = (pad(x0, x1), pad(y0, y1));
    if !chart.equal_aspect && chart.series.iter().any(|s| !s.label.is_empty()) {
        // Room for the legend on its side.
        if chart.legend_left {
            xr.0 -= 0.15 * (xr.1 - xr.0);
        } else {
            xr.1 += 0.15 * (xr.1 - xr.0);
        }
    }
    if chart.equal_aspect {
        // Plot area ≈ the panel minus the label areas.
        let (w, h) = (
            f64::from(width.saturating_sub(70).max(1)),
            f64::from(height.saturating_sub(70).max(1)),
        );
        let scale = ((xr.1 - xr.0) / w).max((yr.1 - yr.0) / h);
        let (cx, cy) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
        xr = (cx - 0.5 * scale * w, cx + 0.5 * scale * w);
        yr = (cy - 0.5 * scale * h, cy + 0.5 * scale * h);
    }
    (xr, yr)
}

/// Renders `charts` as one SVG document, `columns` panels per row, each `panel` = (width,
/// height) pixels. Non-finite points are skipped.
pub fn render(charts: &[Chart], columns: usize, panel: (u32, u32)) -> Result<String, PlotError> {
    if charts.is_empty() {
        return Err(PlotError::Empty);
    }
    let columns = columns.clamp(1, charts.len());
    let rows = charts.len().div_ceil(columns);
    let size = (panel.0 * columns as u32, panel.1 * rows as u32);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let areas = root.split_evenly((rows, columns));
        for (chart, area) in charts.iter().zip(areas.iter()) {
            draw_chart(chart, area, panel)?;
        }
        root.present().map_err(draw_error)?;
    }
    Ok(svg)
}

fn draw_chart(
    chart: &Chart,
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    panel: (u32, u32),
) -> Result<(), PlotError> {
    // A log axis is a linear axis in log₁₀ y, labelled with the values themselves.
    let logged;
    let chart = if chart.log_y {
        let mut c = chart.clone();
        for s in &mut c.series {
            s.points = s
                .points
                .iter()
                .map(|&(x, y)| (x, if y > 0.0 { y.log10() } else { f64::NAN }))
                .collect();
        }
        logged = c;
        &logged
    } else {
        chart
    };
    let ((x0, x1), (y0, y1)) = ranges(chart, panel.0, panel.1);
    // Only the decades are labelled: the mesh's ticks fall at arbitrary logarithms.
    let log_label = |v: &f64| {
        if (v - v.round()).abs() > 1e-9 {
            return String::new();
        }
        let value = 10f64.powi(v.round() as i32);
        if (1e-2..1e4).contains(&value) {
            format!("{value}")
        } else {
            format!("{value:.0e}")
        }
    };
    let mut ctx = ChartBuilder::on(area)
        .caption(&chart.title, ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(34)
        .y_label_area_size(50)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_error)?;
    let mut mesh = ctx.configure_mesh();
    mesh.x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .light_line_style(RGBColor(235, 235, 235));
    if chart.log_y {
        mesh.y_label_formatter(&log_label);
    }
    mesh.draw().map_err(draw_error)?;
    let mut labelled = false;
    for (i, series) in chart.series.iter().enumerate() {
        let (r, g, b) = series.color.unwrap_or_else(|| palette(i));
        let color = RGBColor(r, g, b);
        let finite: Vec<(f64, f64)> =
            series.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
        let annotation = match series.style {
            Style::Line => ctx
                .draw_series(LineSeries::new(finite, color.stroke_width(2)))
                .map_err(draw_error)?,
            Style::LineWithMarkers => {
                ctx.draw_series(LineSeries::new(finite.clone(), color.stroke_width(2)))
                    .map_err(draw_error)?;
                ctx.draw_series(finite.into_iter().map(|p| Circle::new(p, 3, color.filled())))
                    .map_err(draw_error)?
            }
            Style::Points => ctx
                .draw_series(finite.into_iter().map(|p| Circle::new(p, 2, color.filled())))
                .map_err(draw_error)?,
        };
        if !series.label.is_empty() {
            labelled = true;
            annotation.label(series.label.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
            });
        }
    }
    if labelled {
        ctx.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .position(if chart.legend_left {
                SeriesLabelPosition::UpperLeft
            } else {
                SeriesLabelPosition::UpperRight
            })
            .draw()
            .map_err(draw_error)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_panels_with_text() {
        let line = Chart::new("joint angles", "t / T", "q (rad)")
            .with_series(Series::line("q1", vec![(0.0, 0.0), (1.0, 0.5), (2.0, 0.2)]))
            .with_series(Series::line("q2", vec![(0.0, 1.0), (1.0, f64::NAN), (2.0, 1.2)]));
        let arm = Chart::new("arm", "x", "y")
            .with_series(
                Series::line("", vec![(0.0, 0.0), (1.0, 0.0), (1.5, 0.8)])
                    .with_style(Style::LineWithMarkers),
            )
            .with_equal_aspect();
        let svg = render(&[line, arm], 2, (400, 300)).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("joint angles") && svg.contains("q2"));
        assert!(svg.contains("width=\"800\""));
        assert_eq!(render(&[], 1, (10, 10)), Err(PlotError::Empty));
    }

    #[test]
    fn log_axis_labels_the_values() {
        let chart = Chart::new("growth", "n", "time (ns)")
            .with_series(Series::line(
                "t",
                vec![(5.0, 10.0), (6.0, 100.0), (7.0, 1000.0), (8.0, 0.0)],
            ))
            .with_log_y();
        let svg = render(&[chart], 1, (400, 300)).unwrap();
        // Decades are labelled with values (100, 1000), not with their logarithms (2, 3).
        let labels: Vec<&str> = svg.lines().map(str::trim).collect();
        assert!(labels.contains(&"100") && labels.contains(&"1000"), "{svg}");
        assert!(!labels.contains(&"2.0") && !labels.contains(&"3.0"), "{svg}");
    }

    #[test]
    fn equal_aspect_scales_both_axes_alike() {
        let chart = Chart::new("", "", "")
            .with_series(Series::line("", vec![(0.0, 0.0), (4.0, 1.0)]))
            .with_equal_aspect();
        let ((x0, x1), (y0, y1)) = ranges(&chart, 470, 370);
        assert!(((x1 - x0) / 400.0 - (y1 - y0) / 300.0).abs() < 1e-12);
    }
}
