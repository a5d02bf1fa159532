//! The sweep's plot (SVG, plotters' SVG backend: no fonts or system libraries): the largest
//! |body sideslip| of every run, coloured by outcome, with the spin threshold — how close each
//! setup came to spinning (a spun run stops just past the threshold); for a lap sweep also the
//! distance each run covered.

use crate::table::Table;
use plotters::prelude::*;

const SUCCESS: RGBColor = RGBColor(44, 160, 44);
const FAILED: RGBColor = RGBColor(214, 39, 40);

/// One bar per run at `(run, value, completed)`, green when the run completed and red when it
/// did not, optionally with a horizontal threshold line `(value, label)`.
fn bars_svg(
    t: &Table,
    caption: String,
    y_desc: &str,
    bars: &[(f64, f64, bool)],
    threshold: Option<(f64, String)>,
) -> Result<String, String> {
    let e = |x: &dyn std::fmt::Display| format!("{y_desc} plot: {x}");
    let n = t.rows.len().max(1) as f64;
    let floor = threshold.as_ref().map_or(1e-9, |l| l.0);
    let top = bars.iter().map(|b| b.1).fold(floor, f64::max) * 1.15;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.5..n + 0.5, 0.0..top)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc("run")
            .y_desc(y_desc)
            .x_labels(t.rows.len().clamp(2, 30))
            .x_label_formatter(&|v| format!("{v:.0}"))
            .draw()
            .map_err(|x| e(&x))?;
        chart
            .draw_series(bars.iter().map(|&(x, b, ok)| {
                let c = if ok { SUCCESS } else { FAILED };
                Rectangle::new([(x - 0.3, 0.0), (x + 0.3, b)], c.filled())
            }))
            .map_err(|x| e(&x))?;
        if let Some((thr, label)) = threshold {
            chart
                .draw_series(LineSeries::new(
                    [(0.5, thr), (n + 0.5, thr)],
                    BLACK.stroke_width(1),
                ))
                .map_err(|x| e(&x))?
                .label(label)
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
            chart
                .configure_series_labels()
                .border_style(BLACK)
                .background_style(WHITE.mix(0.8))
                .draw()
                .map_err(|x| e(&x))?;
        }
        root.present().map_err(|x| e(&x))?;
    }
    Ok(svg)
}

/// SVG text of the plot: the largest |body sideslip| of every run [deg] with the spin
/// threshold.
pub fn sideslip_svg(t: &Table) -> Result<String, String> {
    let beta: Vec<(f64, f64, bool)> = t
        .rows
        .iter()
        .filter_map(|r| {
            r.max_abs_sideslip_deg
                .map(|b| (r.run as f64, b, r.solution == "Yes"))
        })
        .collect();
    let thr = t.spin_sideslip_deg;
    bars_svg(
        t,
        format!("{}: largest |body sideslip| per run ({})", t.sweep, t.run),
        "max |beta| [deg]",
        &beta,
        Some((thr, format!("spin threshold {thr:.1} deg"))),
    )
}

/// SVG text of a lap sweep's second plot: the distance each run covered along the centreline
/// [m], coloured by outcome (green: stayed on the road without spinning for the whole run).
pub fn distance_svg(t: &Table) -> Result<String, String> {
    let d: Vec<(f64, f64, bool)> = t
        .rows
        .iter()
        .filter_map(|r| r.distance_m.map(|m| (r.run as f64, m, r.solution == "Yes")))
        .collect();
    bars_svg(
        t,
        format!("{}: distance covered per run ({})", t.sweep, t.run),
        "distance [m]",
        &d,
        None,
    )
}
