//! HTML pieces of the report: escaping, tables, the page around them. No scripts and no
//! external resources, so the page opens offline and has nothing to fail in a console.

use crate::compare::{ChannelStats, Comparison, Signature, SignatureKind};
use crate::segment::Segment;
use rigsim_physics::metrics::SteeringMetrics;

/// `s` with the five HTML special characters escaped.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

/// A table: header cells and rows of cells (cells are escaped here).
pub fn table(class: &str, header: &[String], rows: &[Vec<String>]) -> String {
    let mut h = format!("<table class=\"{}\">\n<thead><tr>", escape(class));
    for c in header {
        h.push_str(&format!("<th>{}</th>", escape(c)));
    }
    h.push_str("</tr></thead>\n<tbody>\n");
    for r in rows {
        h.push_str("<tr>");
        for c in r {
            // words left, numbers right
            let words = c.chars().next().is_some_and(|ch| ch.is_alphabetic());
            let class = if words { " class=\"t\"" } else { "" };
            h.push_str(&format!("<td{class}>{}</td>", escape(c)));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</tbody></table>\n");
    h
}

/// The per-segment table: what each segment is, and each channel's normalised RMS error.
pub fn segment_table(segments: &[Segment], cmp: &Comparison) -> String {
    let channels: Vec<String> = cmp
        .segments
        .first()
        .map(|s| s.channels.iter().map(|(c, _)| c.clone()).collect())
        .unwrap_or_default();
    let mut header: Vec<String> = [
        "#",
        "kind",
        "start [s]",
        "end [s]",
        "mean [km/h]",
        "min [km/h]",
        "peak |ay| [g]",
        "radius [m]",
        "direction",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    header.extend(channels.iter().map(|c| format!("NRMSE {c}")));
    let rows: Vec<Vec<String>> = segments
        .iter()
        .zip(&cmp.segments)
        .map(|(g, c)| {
            let mut r = vec![
                g.number.to_string(),
                g.kind.name().to_string(),
                format!("{:.2}", g.start_s),
                format!("{:.2}", g.end_s),
                format!("{:.1}", g.mean_speed_kmh),
                format!("{:.1}", g.min_speed_kmh),
                format!("{:.2}", g.peak_abs_ay_g),
                g.radius_m.map_or("–".into(), |r| format!("{r:.0}")),
                match (g.direction, g.lobes) {
                    (Some(d), l) if l > 1 => format!("{} first, {l} lobes", d.name()),
                    (Some(d), _) => d.name().to_string(),
                    (None, _) => "–".into(),
                },
            ];
            r.extend(c.channels.iter().map(|(_, s)| format!("{:.3}", s.nrmse)));
            r
        })
        .collect();
    table("segments", &header, &rows)
}

/// The per-class statistics: (class, channel, stats) with the channel's unit.
pub fn class_table(
    classes: &[(String, String, ChannelStats)],
    unit: impl Fn(&str) -> String,
) -> String {
    let header: Vec<String> = [
        "class",
        "channel",
        "samples",
        "RMS error",
        "NRMSE",
        "bias",
        "gain",
        "lag [ms]",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let rows: Vec<Vec<String>> = classes
        .iter()
        .map(|(class, c, s)| {
            let u = unit(c);
            vec![
                class.clone(),
                c.clone(),
                s.samples.to_string(),
                format!("{:.4} {u}", s.rms_error),
                format!("{:.3}", s.nrmse),
                format!("{:+.4} {u}", s.bias),
                format!("{:.3}", s.gain),
                format!("{:+.1}", s.lag_s * 1e3),
            ]
        })
        .collect();
    table("classes", &header, &rows)
}

fn pct(m: f64, s: f64) -> String {
    if s.abs() > 1e-12 {
        format!("{:+.1} %", (m / s - 1.0) * 100.0)
    } else {
        "–".into()
    }
}

/// The steering metrics, measured and simulated side by side per class (the thesis's tables
/// 6.1–6.6): gradients and the measured one's difference from the simulated one.
pub fn steering_table(
    rows: &[(String, Option<SteeringMetrics>, Option<SteeringMetrics>)],
) -> String {
    let header: Vec<String> = [
        "class",
        "steering sensitivity measured [deg/g]",
        "simulated [deg/g]",
        "measured vs simulated",
        "torque gradient measured [Nm/g]",
        "simulated [Nm/g]",
        "measured vs simulated",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let f = |m: Option<f64>| m.map_or("–".into(), |v| format!("{v:.2}"));
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|(class, m, s)| {
            let ms = m.map(|m| m.steering_sensitivity.gradient);
            let ss = s.map(|s| s.steering_sensitivity.gradient);
            let mt = m.map(|m| m.steering_torque_gradient.gradient);
            let st = s.map(|s| s.steering_torque_gradient.gradient);
            vec![
                class.clone(),
                f(ms),
                f(ss),
                ms.zip(ss).map_or("–".into(), |(a, b)| pct(a, b)),
                f(mt),
                f(st),
                mt.zip(st).map_or("–".into(), |(a, b)| pct(a, b)),
            ]
        })
        .collect();
    table("steering", &header, &body)
}

/// A signature's value in words with its unit.
pub fn signature_value(g: &Signature, unit: &str) -> String {
    match g.kind {
        SignatureKind::Offset => format!("{:+.4} {unit}", g.value),
        SignatureKind::Gain => format!("gain {:.3} ({:+.1} %)", 1.0 + g.value, g.value * 100.0),
        SignatureKind::Lag => format!("{:+.1} ms", g.value * 1e3),
        SignatureKind::Phase => format!("{:+.1} deg beyond the lag", g.value),
        SignatureKind::Speed => format!("k = {:+.4} per (100 km/h)²", g.value),
        SignatureKind::Load => format!("k = {:+.4} per g", g.value),
        SignatureKind::Saturation => format!("measured peak {:.3} {unit}", g.value),
    }
}

/// The name of a signature kind as in summary.json (its serde name).
pub fn kind_name(k: SignatureKind) -> String {
    serde_json::to_value(k)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// The disagreement map: the signatures ranked, largest first.
pub fn disagreement_table(signatures: &[Signature], unit: impl Fn(&str) -> String) -> String {
    if signatures.is_empty() {
        return "<p>Nothing above the reporting threshold.</p>\n".into();
    }
    let header: Vec<String> = ["rank", "channel", "class", "kind", "size", "estimate"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let rows: Vec<Vec<String>> = signatures
        .iter()
        .enumerate()
        .map(|(i, g)| {
            vec![
                (i + 1).to_string(),
                g.channel.clone(),
                g.class.to_string(),
                kind_name(g.kind),
                format!("{:.3}", g.size),
                signature_value(g, &unit(&g.channel)),
            ]
        })
        .collect();
    table("map", &header, &rows)
}

/// The per-segment spectra: coherence and phase per band, one row per segment and channel.
pub fn spectrum_table(cmp: &Comparison) -> String {
    let header: Vec<String> = [
        "#",
        "channel",
        "band [Hz]",
        "coherence",
        "phase [deg]",
        "gain",
        "power share",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut rows = Vec::new();
    for s in &cmp.segments {
        for (c, bands) in &s.spectra {
            for b in bands {
                rows.push(vec![
                    s.number.to_string(),
                    c.clone(),
                    format!("{:.2}–{:.2}", b.f_lo_hz, b.f_hi_hz),
                    format!("{:.3}", b.coherence),
                    format!("{:+.1}", b.phase_deg),
                    format!("{:.3}", b.gain),
                    format!("{:.2}", b.power_share),
                ]);
            }
        }
    }
    if rows.is_empty() {
        return "<p>No segment is long enough for a spectrum.</p>\n".into();
    }
    table("spectra", &header, &rows)
}

/// The page: title, the sections in order (heading, HTML body).
pub fn page(title: &str, sections: &[(String, String)]) -> String {
    let mut h =
        String::from("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str(&format!("<title>{}</title>\n", escape(title)));
    h.push_str(STYLE);
    h.push_str("</head>\n<body>\n");
    h.push_str(&format!("<h1>{}</h1>\n", escape(title)));
    for (heading, body) in sections {
        h.push_str(&format!(
            "<section>\n<h2>{}</h2>\n{body}</section>\n",
            escape(heading)
        ));
    }
    h.push_str("</body>\n</html>\n");
    h
}

const STYLE: &str = "<style>
body { font-family: sans-serif; margin: 1.5em; color: #222; max-width: 1250px; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0 1em; }
th, td { border: 1px solid #ccc; padding: 2px 6px; text-align: right; }
th { background: #f0f0f0; } td.t { text-align: left; }
figure { margin: 0.5em 0; display: inline-block; vertical-align: top; }
.note { color: #555; font-size: 0.9em; }
</style>
";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_in_titles_and_cells() {
        assert_eq!(
            escape(r#"a<b & "c" 'd'>"#),
            "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;"
        );
        let p = page("run <1>.csv", &[("A & B".into(), String::new())]);
        assert!(p.contains("<title>run &lt;1&gt;.csv</title>") && p.contains("<h2>A &amp; B</h2>"));
        let t = table(
            "x",
            &["h<".into()],
            &[vec!["straight".into()], vec!["1.5".into()]],
        );
        // words left-aligned, numbers not
        assert!(t.contains("<th>h&lt;</th>") && t.contains("<td class=\"t\">straight</td>"));
        assert!(t.contains("<td>1.5</td>"));
    }
}
