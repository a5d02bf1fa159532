//! The report's plots, each an SVG string (plotters' SVG backend: no fonts or system libraries;
//! the browser lays the text out). Pure functions: data in, SVG out.

use crate::segment::{Kind, Segment};
use crate::track_map::TrackMap;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use rigsim_physics::metrics::Line;

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
type DrawResult = Result<(), DrawingAreaErrorKind<std::io::Error>>;

/// Tick labels with as many decimals as the axis span needs (about five ticks) and no "−0.0".
fn tick_format(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let step = ((hi - lo) / 5.0).abs().max(1e-12);
    let decimals = (-step.log10()).ceil().clamp(0.0, 6.0) as usize;
    move |v| {
        let v = if v.abs() < 1e-9 * step { 0.0 } else { *v };
        format!("{v:.decimals$}")
    }
}

/// Grid, tick labels and axis names (with units) in readable sizes.
fn mesh(chart: &mut Chart, x: (f64, f64), y: (f64, f64), x_desc: &str, y_desc: &str) -> DrawResult {
    let (fx, fy) = (tick_format(x.0, x.1), tick_format(y.0, y.1));
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
}

/// The legend box at `pos`.
fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, pos: SeriesLabelPosition) -> DrawResult {
    chart
        .configure_series_labels()
        .position(pos)
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.6))
        .border_style(BLACK)
        .draw()
}

/// Colour of the measured side in every plot.
pub const MEASURED: RGBColor = RGBColor(31, 119, 180);
/// Colour of the simulated side in every plot.
pub const SIMULATED: RGBColor = RGBColor(214, 39, 40);
/// Most points drawn per line: more than a plot's width in pixels gains nothing and makes a
/// 10-minute session's report tens of megabytes.
pub const MAX_POINTS: usize = 2000;

/// Why a plot could not be drawn (plotters' error, as text: its type depends on the backend).
#[derive(Debug, thiserror::Error)]
#[error("plot '{plot}': {message}")]
pub struct PlotError {
    pub plot: String,
    pub message: String,
}

fn err(plot: &str) -> impl Fn(&dyn std::fmt::Display) -> PlotError + '_ {
    move |e| PlotError {
        plot: plot.to_string(),
        message: e.to_string(),
    }
}

/// Colour of a segment kind on the track map (none is [`MEASURED`]'s or [`SIMULATED`]'s).
pub fn kind_colour(k: Kind) -> RGBColor {
    match k {
        Kind::HighSpeedCorner => RGBColor(227, 119, 194),
        Kind::LowSpeedCorner => RGBColor(255, 127, 14),
        Kind::Chicane => RGBColor(148, 103, 189),
        Kind::Weave => RGBColor(44, 160, 44),
        Kind::Braking => RGBColor(23, 190, 207),
        Kind::Straight => RGBColor(127, 127, 127),
    }
}

/// Indices of at most about [`MAX_POINTS`] samples of `y` that keep its shape: per bucket of
/// samples the minimum and the maximum, in time order.
pub fn decimate(y: &[f64]) -> Vec<usize> {
    let n = y.len();
    if n <= MAX_POINTS {
        return (0..n).collect();
    }
    let per = n.div_ceil(MAX_POINTS / 2);
    let mut out = Vec::with_capacity(MAX_POINTS + 2);
    for start in (0..n).step_by(per) {
        let end = (start + per).min(n);
        let (mut lo, mut hi) = (start, start);
        for i in start..end {
            if y[i] < y[lo] {
                lo = i;
            }
            if y[i] > y[hi] {
                hi = i;
            }
        }
        out.push(lo.min(hi));
        if lo != hi {
            out.push(lo.max(hi));
        }
    }
    out
}

/// At most [`MAX_POINTS`] of `n` sample indices spread evenly over the session, for scatters
/// (the extremes [`decimate`] keeps would misrepresent the cloud). Not every k-th sample: on a
/// periodic manoeuvre a fixed stride picks the same few phases of every cycle; the golden-ratio
/// sequence frac(k·φ) never repeats a phase.
pub fn thin(n: usize) -> Vec<usize> {
    if n <= MAX_POINTS {
        return (0..n).collect();
    }
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let mut idx: Vec<usize> = (0..MAX_POINTS)
        .map(|k| (((k as f64 * phi).fract()) * n as f64) as usize)
        .collect();
    idx.sort_unstable();
    idx.dedup();
    idx
}

/// Range of finite values, widened by 5 % (and to ±1 when flat) so lines do not sit on the frame.
fn padded(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
    (lo - pad, hi + pad)
}

/// Width of the track map's legend, right of the map [px].
const LEGEND_W: u32 = 170;

/// Segment numbers that would print on top of each other (a second lap over the first) joined
/// into one label, "1/18", at the first one's place: labels within `near` [m] of a kept one.
pub fn merged_labels(labels: Vec<(usize, f64, f64)>, near: f64) -> Vec<(String, f64, f64)> {
    let mut out: Vec<(String, f64, f64)> = Vec::new();
    for (n, x, y) in labels {
        match out.iter_mut().find(|(_, a, b)| (x - a).hypot(y - b) < near) {
            Some(l) => l.0.push_str(&format!("/{n}")),
            None => out.push((n.to_string(), x, y)),
        }
    }
    out
}

/// The track map: each segment's part of the path in its kind's colour, its number at its
/// middle; equal scales on both axes [m].
pub fn track_map(map: &TrackMap, segments: &[Segment]) -> Result<String, PlotError> {
    let (w, h) = (760u32, 620u32);
    let e = err("track map");
    let (mut x0, mut x1) = padded(map.x.iter().copied());
    let (mut y0, mut y1) = padded(map.y.iter().copied());
    // equal scales: widen the shorter span to the plot area's aspect (≈ (w−90)/(h−90))
    let aspect = (w as f64 - 90.0) / (h as f64 - 90.0);
    let (sx, sy) = (x1 - x0, y1 - y0);
    if sx / sy > aspect {
        let grow = (sx / aspect - sy) / 2.0;
        (y0, y1) = (y0 - grow, y1 + grow);
    } else {
        let grow = (sy * aspect - sx) / 2.0;
        (x0, x1) = (x0 - grow, x1 + grow);
    }
    let mut svg = String::new();
    {
        // the legend right of the map, where it hides no part of the track
        let root = SVGBackend::with_string(&mut svg, (w + LEGEND_W, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let (plot, side) = root.split_horizontally(w);
        let mut chart = ChartBuilder::on(&plot)
            .caption(
                "Track map from speed and yaw rate (segments numbered)",
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|x| e(&x))?;
        mesh(&mut chart, (x0, x1), (y0, y1), "x [m]", "y [m]").map_err(|x| e(&x))?;
        let mut kinds_drawn: Vec<Kind> = Vec::new();
        for s in segments {
            let last = s.last.min(map.x.len().saturating_sub(1));
            if s.first > last {
                continue;
            }
            let c = kind_colour(s.kind);
            let pts: Vec<(f64, f64)> = (s.first..=last).map(|i| (map.x[i], map.y[i])).collect();
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(3)))
                .map_err(|x| e(&x))?;
            if !kinds_drawn.contains(&s.kind) {
                kinds_drawn.push(s.kind);
            }
        }
        let near = 0.02 * (x1 - x0).max(y1 - y0);
        chart
            .draw_series(merged_labels(map.labels(segments), near).into_iter().map(
                |(text, x, y)| {
                    Text::new(text, (x, y), ("sans-serif", 16).into_font().color(&BLACK))
                },
            ))
            .map_err(|x| e(&x))?;
        for (i, k) in kinds_drawn.iter().enumerate() {
            let y = 60 + 26 * i as i32;
            side.draw(&PathElement::new(
                vec![(6, y), (36, y)],
                kind_colour(*k).stroke_width(3),
            ))
            .map_err(|x| e(&x))?;
            side.draw(&Text::new(k.name(), (44, y - 8), ("sans-serif", 15)))
                .map_err(|x| e(&x))?;
        }
        root.present().map_err(|x| e(&x))?;
    }
    Ok(svg)
}

/// Measured and simulated time traces of one channel, segment starts (indices into `t`) as thin
/// grey lines. `label` is the channel name with its unit, e.g. "steer_torque [Nm]".
pub fn trace(
    title: &str,
    label: &str,
    t: &[f64],
    measured: &[f64],
    simulated: &[f64],
    segments: &[Segment],
) -> Result<String, PlotError> {
    // measured wide underneath, simulated thin on top: both stay visible where they agree
    trace_lines(
        title,
        label,
        t,
        &[
            (measured, MEASURED, 3, "measured"),
            (simulated, SIMULATED, 1, "simulated"),
        ],
        segments,
    )
}

/// Colour of the simulated side after an identified effect was added (the identification's
/// before/after traces; before is [`SIMULATED`]).
pub const SIMULATED_AFTER: RGBColor = RGBColor(44, 160, 44);

/// Time traces of one channel: each line (values, colour, stroke width, legend name) drawn in
/// order over `t`, segment starts as thin grey lines.
pub fn trace_lines(
    title: &str,
    label: &str,
    t: &[f64],
    lines: &[(&[f64], RGBColor, u32, &str)],
    segments: &[Segment],
) -> Result<String, PlotError> {
    let e = err(label);
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(1.0),
    );
    let (y0, y1) = padded(lines.iter().flat_map(|l| l.0.iter()).copied());
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 320)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 17))
            .margin(10)
            .x_label_area_size(38)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1.max(t0 + 1e-9), y0..y1)
            .map_err(|x| e(&x))?;
        mesh(&mut chart, (t0, t1), (y0, y1), "t [s]", label).map_err(|x| e(&x))?;
        chart
            .draw_series(segments.iter().skip(1).filter_map(|s| {
                t.get(s.first)
                    .map(|&ts| PathElement::new(vec![(ts, y0), (ts, y1)], RGBColor(190, 190, 190)))
            }))
            .map_err(|x| e(&x))?;
        for &(y, c, w, name) in lines {
            let pts: Vec<(f64, f64)> = decimate(y).into_iter().map(|i| (t[i], y[i])).collect();
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(w)))
                .map_err(|x| e(&x))?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(w))
                });
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(|x| e(&x))?;
        root.present().map_err(|x| e(&x))?;
    }
    Ok(svg)
}

/// One side of a steering-metric scatter: its points (ay [g], y) and its fitted line.
pub struct ScatterSide<'a> {
    pub ay_g: &'a [f64],
    pub y: &'a [f64],
    pub fit: Option<Line>,
}

/// A steering-metric scatter as the thesis's figure 3.7: `y` (steer torque [Nm] or steer angle
/// [deg]) against lateral acceleration [g], measured and simulated points with both robust
/// fits, the fitted gradients in the legend. `unit` is the gradient's unit ("Nm/g", "deg/g").
pub fn steering_scatter(
    title: &str,
    y_label: &str,
    unit: &str,
    measured: &ScatterSide,
    simulated: &ScatterSide,
) -> Result<String, PlotError> {
    steering_scatter_series(
        title,
        y_label,
        unit,
        &[
            ("measured", MEASURED, measured),
            ("simulated", SIMULATED, simulated),
        ],
    )
}

/// As [`steering_scatter`] with any number of named, coloured sides (`rigsim study`: one per
/// model variant), drawn in order.
pub fn steering_scatter_series(
    title: &str,
    y_label: &str,
    unit: &str,
    series: &[(&str, RGBColor, &ScatterSide)],
) -> Result<String, PlotError> {
    let e = err(title);
    let (x0, x1) = padded(series.iter().flat_map(|s| s.2.ay_g.iter()).copied());
    let (y0, y1) = padded(series.iter().flat_map(|s| s.2.y.iter()).copied());
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (590, 430)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|x| e(&x))?;
        mesh(&mut chart, (x0, x1), (y0, y1), "ay [g]", y_label).map_err(|x| e(&x))?;
        for &(name, c, side) in series {
            let n = side.y.len().min(side.ay_g.len());
            chart
                .draw_series(
                    thin(n)
                        .into_iter()
                        .map(|i| Circle::new((side.ay_g[i], side.y[i]), 2, c.mix(0.35).filled())),
                )
                .map_err(|x| e(&x))?;
            if let Some(f) = side.fit {
                let line = vec![
                    (x0, f.offset + f.gradient * x0),
                    (x1, f.offset + f.gradient * x1),
                ];
                chart
                    .draw_series(LineSeries::new(line, c.stroke_width(2)))
                    .map_err(|x| e(&x))?
                    .label(format!("{name}: {:.2} {unit}", f.gradient))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft).map_err(|x| e(&x))?;
        root.present().map_err(|x| e(&x))?;
    }
    Ok(svg)
}
