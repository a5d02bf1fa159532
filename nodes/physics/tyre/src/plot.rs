//! SVG plot of Fy–alpha, Fx–kappa and Mz–alpha curves: three panels with axes, units and a
//! title each, one line per load and a legend naming the loads.
//!
//! SVG (plotters' SVG backend), not PNG: plotters draws text into a bitmap only with a font
//! library (`ttf`: fontconfig and system fonts) or a registered font (`ab_glyph`), and either
//! feature would also change how the workspace's other plotters users (the gap report) lay text
//! out. In SVG the text is `<text>` elements that the viewer (any browser) draws.

use plotters::prelude::*;

/// Colour of the n-th load's line, in order (repeats after the last).
pub const LOAD_COLOURS: &[(&str, RGBColor)] = &[
    ("red", RGBColor(220, 30, 30)),
    ("blue", RGBColor(30, 60, 220)),
    ("green", RGBColor(20, 150, 40)),
    ("black", RGBColor(0, 0, 0)),
    ("magenta", RGBColor(200, 0, 200)),
    ("orange", RGBColor(240, 140, 0)),
];

/// One panel: a list of (load index, points).
pub type Panel = Vec<(usize, Vec<(f64, f64)>)>;

/// Titles, axis labels (with units) and legend corners (where the curves are not) of the three
/// panels.
const PANELS: [(&str, &str, &str, SeriesLabelPosition); 3] = [
    (
        "Lateral force",
        "slip angle alpha [rad]",
        "Fy [N]",
        SeriesLabelPosition::UpperRight,
    ),
    (
        "Longitudinal force",
        "slip ratio kappa [-]",
        "Fx [N]",
        SeriesLabelPosition::LowerRight,
    ),
    (
        "Aligning moment",
        "slip angle alpha [rad]",
        "Mz [N·m]",
        SeriesLabelPosition::LowerLeft,
    ),
];

/// A tick label with `decimals` decimals, without "-0.0".
fn tick(v: f64, decimals: usize) -> String {
    let v = if v.abs() < 1e-9 { 0.0 } else { v };
    format!("{v:.decimals$}")
}

/// Size of the picture [px].
pub const SIZE: (u32, u32) = (1500, 560);

fn e(x: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("plot: {x}")
}

/// The three panels side by side as an SVG document. `title` goes above them; `loads_n` [N]
/// names the lines in the legends (line i is load i). Axes cross at zero.
pub fn curves_svg(title: &str, panels: &[Panel; 3], loads_n: &[f64]) -> anyhow::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(e)?;
        let areas = root.split_evenly((1, 3));
        for ((area, panel), (name, x_desc, y_desc, corner)) in areas.iter().zip(panels).zip(PANELS)
        {
            let pts = panel.iter().flat_map(|(_, p)| p.iter());
            let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
            for &(x, y) in pts {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
            #[allow(clippy::neg_cmp_op_on_partial_ord)] // also skips NaN ranges
            let empty = !(x0 < x1) || !(y0 <= y1);
            if empty {
                continue;
            }
            let pad = 0.05 * (y1 - y0).max(1e-9);
            let mut chart = ChartBuilder::on(area)
                .caption(name, ("sans-serif", 17))
                .margin(12)
                .x_label_area_size(42)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc(x_desc)
                .y_desc(y_desc)
                .x_label_formatter(&|v| tick(*v, 2))
                .y_label_formatter(&|v| tick(*v, 0))
                .label_style(("sans-serif", 13))
                .axis_desc_style(("sans-serif", 15))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(e)?;
            let grey = RGBColor(150, 150, 150);
            chart
                .draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], &grey))
                .map_err(e)?;
            chart
                .draw_series(LineSeries::new([(0.0, y0 - pad), (0.0, y1 + pad)], &grey))
                .map_err(e)?;
            for (i, p) in panel {
                let c = LOAD_COLOURS[i % LOAD_COLOURS.len()].1;
                let label = loads_n
                    .get(*i)
                    .map_or(String::new(), |f| format!("Fz = {f} N"));
                chart
                    .draw_series(LineSeries::new(p.iter().cloned(), c.stroke_width(2)))
                    .map_err(e)?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .position(corner)
                .label_font(("sans-serif", 14))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(e)?;
        }
        root.present().map_err(e)?;
    }
    Ok(svg)
}
