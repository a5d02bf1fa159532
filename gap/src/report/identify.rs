//! The report of `rigsim gap MEASURED --out DIR` (issue 19 §3): `DIR/report.html`, the
//! identification's verdict with the before/after comparison: per segment and channel before
//! and after; steering metrics measured, before and after; time traces with all three; the
//! candidate ranking with each candidate's held-out score; the residual checks. Pure: data in,
//! HTML out (the CLI writes it).

use super::html::{escape, page, table};
use super::plots::{self, PlotError, MEASURED, SIMULATED, SIMULATED_AFTER};
use crate::compare::Comparison;
use crate::identify::session::GAP_CHANNELS;
use crate::identify::Identification;
use crate::segment::Segment;
use rigsim_physics::channels::Channels;

/// What the identification report shows.
pub struct IdentifyReport<'a> {
    /// The measured session's name (its file).
    pub name: &'a str,
    pub measured: &'a Channels,
    pub segments: &'a [Segment],
    pub identification: &'a Identification,
    /// The comparison of the start model, and of the model with the effect (for `effect`).
    pub before: &'a Comparison,
    pub after: Option<&'a Comparison>,
    /// The options file written (for `effect`).
    pub updated_options: Option<&'a str>,
}

fn verdict_word(id: &Identification) -> String {
    serde_json::to_value(id.verdict)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default()
}

fn params(p: &[(String, f64)]) -> String {
    p.iter()
        .map(|(k, v)| format!("{k} = {v:.4}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The page.
pub fn render(r: &IdentifyReport) -> Result<String, PlotError> {
    let id = r.identification;
    let mut sections = Vec::new();
    let mut summary = format!(
        "<p><b>Verdict: {}</b>. Held-out gap {:.4} before",
        escape(&verdict_word(id)),
        id.gap_before
    );
    match &id.effect {
        Some(e) => summary.push_str(&format!(
            ", {:.4} after adding <b>{}</b> ({}): {:.0} % shrink.",
            id.gap_after,
            escape(e),
            escape(&params(&id.parameters)),
            100.0 * id.gap_shrink
        )),
        None => summary.push('.'),
    }
    summary.push_str("</p>\n");
    if !id.alternatives.is_empty() {
        summary.push_str(&format!(
            "<p>Alternatives that explain it about equally: {}.</p>\n",
            escape(&id.alternatives.join(", "))
        ));
    }
    if let Some(s) = &id.separate_by {
        summary.push_str(&format!("<p>{}</p>\n", escape(s)));
    }
    for w in &id.unexplained_where {
        summary.push_str(&format!("<p>Unexplained: {}.</p>\n", escape(&w.describe())));
    }
    if let Some(c) = &id.closest {
        if let Some(s) = id.candidates.iter().find(|s| &s.name == c) {
            summary.push_str(&format!(
                "<p>Closest candidate, not named: {} ({}), held-out gap {:.4}, {:.0} % \
                 shrink.</p>\n",
                escape(c),
                escape(&params(&s.parameters)),
                s.heldout_gap,
                100.0 * s.shrink
            ));
        }
    }
    if let Some(p) = &id.pedals {
        summary.push_str(&format!(
            "<p>Pedals: to hold the measured speed the model needed {:+.2} % throttle \
             (± {:.2} %, bound {:.2} %) on {} held-out pieces ({:.0} s off the brake): {}.</p>\n",
            p.trim_pct,
            p.se_pct,
            p.bound_pct,
            p.pieces,
            p.seconds,
            if p.consistent {
                "consistent"
            } else {
                "inconsistent"
            }
        ));
    }
    if let Some(p) = r.updated_options {
        summary.push_str(&format!(
            "<p>Fitted options: <code>{}</code> (the vehicle's own only when copied over its \
             options.toml).</p>\n",
            escape(p)
        ));
    }
    summary.push_str(&format!(
        "<p class=\"note\">{} training / {} held-out pieces ({:.0} s / {:.0} s), {} replays. \
         Gap: per channel the RMS residual beyond the sensor noise over its scale, RMS over \
         steer_torque, ay and yaw_rate, on the held-out pieces (gap/README.md). \
         <span style=\"color:#1f77b4\">Measured</span> blue, \
         <span style=\"color:#d62728\">before</span> red, \
         <span style=\"color:#2ca02c\">after</span> green.</p>\n",
        id.pieces[0], id.pieces[1], id.seconds[0], id.seconds[1], id.replays
    ));
    sections.push(("Verdict".to_string(), summary));
    sections.push((
        "Candidates, ranked by the criterion".to_string(),
        ranking(id),
    ));
    sections.push(("Held-out gap per channel".to_string(), channel_gaps(id)));
    sections.push((
        "Per segment: normalised RMS error before and after".to_string(),
        segment_rows(r),
    ));
    sections.push((
        "Steering metrics per class: measured, before, after".to_string(),
        steering_rows(r),
    ));
    sections.push(("Time traces".to_string(), traces(r)?));
    sections.push(("Residual checks".to_string(), residual_rows(id)));
    Ok(page(&format!("rigsim gap: {}", r.name), &sections))
}

fn ranking(id: &Identification) -> String {
    let header: Vec<String> = [
        "rank",
        "candidate",
        "screening",
        "fitted",
        "held-out gap",
        "shrink",
        "criterion",
        "parameters",
    ]
    .map(String::from)
    .to_vec();
    let rows: Vec<Vec<String>> = id
        .candidates
        .iter()
        .enumerate()
        .map(|(i, c)| {
            vec![
                format!("{}", i + 1),
                c.name.clone(),
                format!("{:.3}", c.screening),
                if c.fitted { "yes" } else { "no" }.into(),
                format!("{:.4}", c.heldout_gap),
                format!("{:.0} %", 100.0 * c.shrink),
                format!("{:.1}", c.criterion),
                params(&c.parameters),
            ]
        })
        .collect();
    table("ranking", &header, &rows)
}

fn channel_gaps(id: &Identification) -> String {
    let after = id
        .effect
        .as_ref()
        .and_then(|e| id.candidates.iter().find(|c| &c.name == e));
    let header: Vec<String> = ["channel", "before", "after"].map(String::from).to_vec();
    let rows: Vec<Vec<String>> = id
        .channel_gaps_before
        .iter()
        .map(|(c, b)| {
            let a = after
                .and_then(|s| s.channel_gaps.iter().find(|(n, _)| n == c))
                .map_or("-".to_string(), |(_, v)| format!("{v:.4}"));
            vec![c.clone(), format!("{b:.4}"), a]
        })
        .collect();
    table("gaps", &header, &rows)
}

fn segment_rows(r: &IdentifyReport) -> String {
    let channels: Vec<&str> = GAP_CHANNELS
        .iter()
        .copied()
        .filter(|c| {
            r.before
                .segments
                .first()
                .is_some_and(|s| s.channels.iter().any(|(n, _)| n == c))
        })
        .collect();
    let mut header: Vec<String> = ["#", "kind", "start [s]", "end [s]"]
        .map(String::from)
        .to_vec();
    for c in &channels {
        header.push(format!("{c} before"));
        header.push(format!("{c} after"));
    }
    let nrmse = |cmp: &Comparison, k: usize, c: &str| {
        cmp.segments
            .get(k)
            .and_then(|s| s.channels.iter().find(|(n, _)| n == c))
            .map_or("-".to_string(), |(_, st)| format!("{:.3}", st.nrmse))
    };
    let rows: Vec<Vec<String>> = r
        .segments
        .iter()
        .enumerate()
        .map(|(k, g)| {
            let mut row = vec![
                format!("{}", g.number),
                g.kind.name().to_string(),
                format!("{:.2}", g.start_s),
                format!("{:.2}", g.end_s),
            ];
            for c in &channels {
                row.push(nrmse(r.before, k, c));
                row.push(r.after.map_or("-".to_string(), |a| nrmse(a, k, c)));
            }
            row
        })
        .collect();
    table("segments", &header, &rows)
}

fn steering_rows(r: &IdentifyReport) -> String {
    let header: Vec<String> = [
        "class",
        "sensitivity measured [deg/g]",
        "before",
        "after",
        "torque gradient measured [Nm/g]",
        "before",
        "after",
    ]
    .map(String::from)
    .to_vec();
    let f = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3}"));
    let rows: Vec<Vec<String>> = r
        .before
        .steering
        .iter()
        .map(|b| {
            let a = r
                .after
                .and_then(|a| a.steering.iter().find(|x| x.class == b.class));
            let sens = |m: Option<&rigsim_physics::metrics::SteeringMetrics>| {
                m.map(|m| m.steering_sensitivity.gradient)
            };
            let grad = |m: Option<&rigsim_physics::metrics::SteeringMetrics>| {
                m.map(|m| m.steering_torque_gradient.gradient)
            };
            vec![
                b.class.clone(),
                f(sens(b.measured.as_ref())),
                f(sens(b.simulated.as_ref())),
                f(a.and_then(|a| sens(a.simulated.as_ref()))),
                f(grad(b.measured.as_ref())),
                f(grad(b.simulated.as_ref())),
                f(a.and_then(|a| grad(a.simulated.as_ref()))),
            ]
        })
        .collect();
    if rows.is_empty() {
        return "<p>No cornering segments.</p>\n".into();
    }
    table("steering", &header, &rows)
}

fn traces(r: &IdentifyReport) -> Result<String, PlotError> {
    let id = r.identification;
    let t = r.measured.column("t").unwrap_or(&[]);
    let mut h = String::new();
    // with a pedal check, the throttle too: the simulated one is what the model needed to hold
    // the measured speed (the measured throttle plus the replay's trim)
    let pedals = id.pedals.is_some().then_some("throttle");
    for c in GAP_CHANNELS.iter().copied().chain(pedals) {
        let (Some(m), Some(b)) = (r.measured.column(c), id.simulated_before.column(c)) else {
            continue;
        };
        let label = format!("{c} [{}]", r.measured.unit(c).unwrap_or(""));
        let mut lines: Vec<(&[f64], _, u32, &str)> =
            vec![(m, MEASURED, 3, "measured"), (b, SIMULATED, 1, "before")];
        if let Some(a) = id.simulated_after.as_ref().and_then(|a| a.column(c)) {
            lines.push((a, SIMULATED_AFTER, 1, "after"));
        }
        h.push_str(&format!(
            "<figure>{}</figure>\n",
            plots::trace_lines(&label, &label, t, &lines, r.segments)?
        ));
    }
    Ok(h)
}

fn residual_rows(id: &Identification) -> String {
    let header: Vec<String> = [
        "channel",
        "autocorrelation lags outside",
        "input cross-correlation lags outside",
        "99 % band",
        "white",
        "independent",
    ]
    .map(String::from)
    .to_vec();
    let rows: Vec<Vec<String>> = id
        .residual_checks
        .iter()
        .map(|c| {
            vec![
                c.channel.clone(),
                format!("{} of 20", c.autocorrelation_outside),
                format!("{} of 41", c.cross_correlation_outside),
                format!("±{:.4}", c.band),
                if c.white { "yes" } else { "no" }.into(),
                if c.independent { "yes" } else { "no" }.into(),
            ]
        })
        .collect();
    table("residuals", &header, &rows)
        + "<p class=\"note\">Of the chosen model (the start model when nothing was added or \
           a candidate was rejected), on \
           the held-out pieces, lags 50 ms apart (gap/src/identify/residual_tests.rs).</p>\n"
}
