//! PNG plot of Fy–alpha, Fx–kappa and Mz–alpha curves (three panels, one line per load).
//! Built with plotters' bitmap backend and line series only: no font support, so the picture
//! has no text; [`LOAD_COLOURS`] names the colour of each load in order.

use plotters::prelude::*;
use std::path::Path;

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

/// Draw three panels side by side into `path` (PNG, 1500×500 px). Axes cross at zero.
pub fn plot_curves(path: &Path, panels: &[Panel; 3]) -> anyhow::Result<()> {
    let root = BitMapBackend::new(path, (1500, 500)).into_drawing_area();
    root.fill(&WHITE)
        .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    let areas = root.split_evenly((1, 3));
    for (area, panel) in areas.iter().zip(panels.iter()) {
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
            .margin(15)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        let grey = RGBColor(170, 170, 170);
        chart
            .draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], &grey))
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        chart
            .draw_series(LineSeries::new([(0.0, y0 - pad), (0.0, y1 + pad)], &grey))
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        for (i, p) in panel {
            let c = LOAD_COLOURS[i % LOAD_COLOURS.len()].1;
            chart
                .draw_series(LineSeries::new(p.iter().cloned(), c.stroke_width(2)))
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        }
    }
    root.present()
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", path.display()))?;
    Ok(())
}
