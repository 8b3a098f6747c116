//! SVG figures of the report, drawn with plotters' SVG backend into strings.

use plotters::prelude::*;

/// Why a figure could not be drawn.
pub type FigureError = String;

fn err<E: std::fmt::Display>(e: E) -> FigureError {
    e.to_string()
}

/// The planar arm in the configurations `poses` (joint positions from base to tip), each
/// drawn in its own colour, with labelled axes in metres and equal scales.
pub fn planar_arm(
    title: &str,
    poses: &[(String, Vec<(f64, f64)>)],
    reach: f64,
) -> Result<String, FigureError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (560, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let r = reach * 1.1;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(-r..r, -r..r)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(err)?;
        // The reachable workspace boundary.
        chart
            .draw_series(LineSeries::new(
                (0..=360).map(|i| {
                    let a = (i as f64).to_radians();
                    (reach * a.cos(), reach * a.sin())
                }),
                BLACK.mix(0.25),
            ))
            .map_err(err)?
            .label("workspace boundary")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.mix(0.25)));
        for (i, (label, pts)) in poses.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(3)))
                .map_err(err)?
                .label(label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(3))
                });
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(err)?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Joint positions of a planar chain with link lengths `lengths` at `q` (base first).
pub fn planar_points(lengths: &[f64], q: &[f64]) -> Vec<(f64, f64)> {
    let mut pts = vec![(0.0, 0.0)];
    let (mut x, mut y, mut a) = (0.0, 0.0, 0.0);
    for (l, qi) in lengths.iter().zip(q) {
        a += qi;
        x += l * a.cos();
        y += l * a.sin();
        pts.push((x, y));
    }
    pts
}
