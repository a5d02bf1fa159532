//! The report of `rigsim gap compare` (issue 18 §5): one self-contained HTML page (inline SVG
//! plots, inline style, no scripts, nothing fetched), made from the comparison's data by pure
//! functions: [`render`] takes the data and returns the page. The CLI writes it.
//!
//! Contents, in order: the summary; the track map with the segments numbered; the per-segment
//! table; the steering metrics per class, measured and simulated, with their scatters and fits
//! (as the thesis's figure 3.7 and tables 6.1–6.6); the disagreement map; the per-class
//! statistics; measured against simulated time traces per response channel; the spectra.

pub mod html;
pub mod identify;
pub mod plots;

use crate::compare::Comparison;
use crate::segment::Segment;
use crate::steering::samples;
use crate::track_map::TrackMap;
use html::escape;
use plots::{PlotError, ScatterSide};
use rigsim_physics::channels::Channels;

/// What the report shows.
pub struct ReportInput<'a> {
    /// The measured session's name (its file).
    pub name: &'a str,
    pub measured: &'a Channels,
    /// The replay's output as the sensors would log it, on the measured grid.
    pub simulated: &'a Channels,
    pub segments: &'a [Segment],
    pub comparison: &'a Comparison,
    /// `None` when the session lacks what the map needs (speed and yaw rate or ay).
    pub map: Option<&'a TrackMap>,
    /// The replay's speed tracking error [km/h].
    pub speed_rms_kmh: f64,
}

/// The report page.
pub fn render(r: &ReportInput) -> Result<String, PlotError> {
    let unit = |c: &str| r.measured.unit(c).unwrap_or("").to_string();
    let cmp = r.comparison;
    let mut sections = Vec::new();
    let t = r.measured.column("t").unwrap_or(&[]);
    let span = t.last().zip(t.first()).map_or(0.0, |(b, a)| b - a);
    sections.push((
        "Summary".to_string(),
        format!(
            "<p>{} samples over {span:.1} s, {} segments, replayed per segment through the \
             model and its measurement chain; speed tracking error {:.2} km/h RMS. \
             <span style=\"color:#1f77b4\">Measured</span> in blue, \
             <span style=\"color:#d62728\">simulated</span> in red throughout.</p>\n",
            r.measured.len(),
            r.segments.len(),
            r.speed_rms_kmh
        ),
    ));
    sections.push((
        "Track map".to_string(),
        match r.map {
            Some(m) => format!("<figure>{}</figure>\n", plots::track_map(m, r.segments)?),
            None => "<p>No track map: the session has no speed with yaw rate or ay.</p>\n".into(),
        },
    ));
    sections.push(("Segments".to_string(), html::segment_table(r.segments, cmp)));
    sections.push((
        "Steering metrics per class".to_string(),
        steering_section(r)?,
    ));
    sections.push((
        "Disagreement map (largest first)".to_string(),
        format!(
            "<p class=\"note\">Size: the disagreement per unit of the channel's scale (its RMS \
             about the session mean, at least its floor), comparable across channels.</p>\n{}",
            html::disagreement_table(&cmp.signatures, unit)
        ),
    ));
    sections.push((
        "Per class statistics".to_string(),
        html::class_table(&cmp.classes, unit),
    ));
    let mut traces = String::new();
    for (c, _) in &cmp.scales {
        let (Some(m), Some(s)) = (r.measured.column(c), r.simulated.column(c)) else {
            continue;
        };
        let label = format!("{c} [{}]", unit(c));
        traces.push_str(&format!(
            "<figure>{}</figure>\n",
            plots::trace(&label, &label, t, m, s, r.segments)?
        ));
    }
    sections.push(("Time traces, measured and simulated".to_string(), traces));
    sections.push((
        "A closer look: the worst segment of the largest disagreements".to_string(),
        closer_look(r)?,
    ));
    sections.push((
        "Coherence and phase per segment (simulated → measured)".to_string(),
        format!(
            "<p class=\"note\">Welch cross spectra (2 s Hann windows, 50 % overlap) of segments \
             of 4 s or more; phase negative = measured late.</p>\n<details><summary>{} rows\
             </summary>\n{}</details>\n",
            cmp.segments
                .iter()
                .map(|s| s.spectra.iter().map(|(_, b)| b.len()).sum::<usize>())
                .sum::<usize>(),
            html::spectrum_table(cmp)
        ),
    ));
    Ok(html::page(
        &format!("rigsim gap compare: {}", r.name),
        &sections,
    ))
}

/// Longest stretch of a segment shown in a closer look [s].
pub const CLOSER_LOOK_S: f64 = 20.0;

/// For the first [`CLOSER_LOOK_CHANNELS`] channels of the disagreement map: the segment of the
/// signature's class where the channel's normalised RMS error is largest, its first
/// [`CLOSER_LOOK_S`] traced (a whole session's trace of a long run shows only an envelope).
fn closer_look(r: &ReportInput) -> Result<String, PlotError> {
    let cmp = r.comparison;
    let t = r.measured.column("t").unwrap_or(&[]);
    let mut channels: Vec<(&str, &str)> = Vec::new();
    for g in &cmp.signatures {
        if channels.len() < CLOSER_LOOK_CHANNELS && !channels.iter().any(|(c, _)| *c == g.channel) {
            channels.push((&g.channel, g.class));
        }
    }
    if channels.is_empty() {
        return Ok("<p>Nothing above the reporting threshold.</p>\n".into());
    }
    let mut h = String::new();
    for (c, class) in channels {
        let nrmse = |s: &crate::compare::SegmentComparison| {
            s.channels
                .iter()
                .find(|(n, _)| n == c)
                .map_or(0.0, |(_, st)| st.nrmse)
        };
        let worst = cmp
            .segments
            .iter()
            .zip(r.segments)
            .filter(|(_, g)| g.kind.name() == class)
            .max_by(|a, b| nrmse(a.0).total_cmp(&nrmse(b.0)));
        let (Some((sc, g)), Some(m), Some(s)) =
            (worst, r.measured.column(c), r.simulated.column(c))
        else {
            continue;
        };
        let last = t
            .partition_point(|&x| x <= g.start_s + CLOSER_LOOK_S)
            .saturating_sub(1);
        let last = last.min(g.last).min(t.len().saturating_sub(1));
        if g.first >= last {
            continue;
        }
        let w = g.first..=last;
        let label = format!("{c} [{}]", r.measured.unit(c).unwrap_or(""));
        let title = format!(
            "{label}: segment {} ({}), {:.1}–{:.1} s, NRMSE {:.3}",
            g.number,
            class,
            t[g.first],
            t[last],
            nrmse(sc)
        );
        let svg = plots::trace(&title, &label, &t[w.clone()], &m[w.clone()], &s[w], &[])?;
        h.push_str(&format!("<figure>{svg}</figure>\n"));
    }
    Ok(h)
}

/// How many channels get a closer look.
pub const CLOSER_LOOK_CHANNELS: usize = 3;

/// The steering-metrics table and, per class, torque and steer angle against ay with both fits.
fn steering_section(r: &ReportInput) -> Result<String, PlotError> {
    let cmp = r.comparison;
    if cmp.steering.is_empty() {
        return Ok("<p>No cornering segments.</p>\n".into());
    }
    let rows: Vec<_> = cmp
        .steering
        .iter()
        .map(|c| (c.class.clone(), c.measured, c.simulated))
        .collect();
    let mut h = html::steering_table(&rows);
    for c in &cmp.steering {
        let segs: Vec<&Segment> = r
            .segments
            .iter()
            .filter(|s| s.kind.name() == c.class)
            .collect();
        let (Some(m), Some(s)) = (samples(r.measured, &segs), samples(r.simulated, &segs)) else {
            continue;
        };
        for (what, col, y_label, unit, pick) in [
            (
                "steer torque",
                3,
                "steer torque [Nm]",
                "Nm/g",
                (|x: &rigsim_physics::metrics::SteeringMetrics| x.steering_torque_gradient)
                    as fn(&_) -> _,
            ),
            (
                "steer angle",
                2,
                "steer angle [deg]",
                "deg/g",
                |x: &rigsim_physics::metrics::SteeringMetrics| x.steering_sensitivity,
            ),
        ] {
            let svg = plots::steering_scatter(
                &format!("{}: {what} against ay", c.class),
                y_label,
                unit,
                &ScatterSide {
                    ay_g: &m[1],
                    y: &m[col],
                    fit: c.measured.as_ref().map(pick),
                },
                &ScatterSide {
                    ay_g: &s[1],
                    y: &s[col],
                    fit: c.simulated.as_ref().map(pick),
                },
            )?;
            h.push_str(&format!("<figure>{svg}</figure>\n"));
        }
    }
    Ok(h + &format!(
        "<p class=\"note\">{}</p>\n",
        escape(
            "Robust bisquare fits of all samples of the class's segments (as rigsim metrics); \
         steering sensitivity is steer angle per g (the thesis's inverse sensitivity).",
        )
    ))
}
