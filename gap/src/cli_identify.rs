//! `rigsim gap MEASURED`: name the missing effect (issue 19 §2–3). Thin: import, identify,
//! print (text or one JSON object), write `DIR/identify.json` and, for an `effect` verdict,
//! `DIR/options.toml` (the input options with the effect on and fitted, each key with its
//! provenance). The fitted options become the vehicle's own only by an explicit copy, which
//! the output names.

use crate::cli::VehicleArgs;
use crate::identify::options_file::write_options;
use crate::identify::{identify, Identification, IdentifyOptions, Scored};
use crate::import::{import, ImportOptions};
use anyhow::Context;
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, clap::Args)]
pub struct IdentifyArgs {
    /// The measured session: a standard-channels CSV, a logger .mcap, or a foreign CSV export
    /// (with --channel-map).
    pub file: Option<PathBuf>,
    /// Channel map (TOML) of a foreign CSV export: see gap/README.md.
    #[arg(long)]
    pub channel_map: Option<PathBuf>,
    /// Grid rate [Hz]; default: the file's median sample rate.
    #[arg(long)]
    pub rate: Option<f64>,
    #[command(flatten)]
    pub model: VehicleArgs,
    /// Output directory: identify.json, report.html, and options.toml when an effect is found.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Consider only these candidates (comma separated names; default: the whole library).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Fit to measured steering metrics instead of a session: a targets file (TOML; e.g.
    /// targets/thesis-f312.toml), each case's manoeuvre and measured values.
    #[arg(long, conflicts_with_all = ["file", "channel_map", "rate"])]
    pub targets: Option<PathBuf>,
}

fn params_map(p: &[(String, f64)]) -> Value {
    Value::Object(
        p.iter()
            .map(|(k, v)| (k.clone(), json!(v)))
            .collect::<Map<_, _>>(),
    )
}

fn candidate_json(s: &Scored) -> Value {
    json!({
        "name": s.name,
        "parameters": params_map(&s.parameters),
        "heldout_gap": s.heldout_gap,
        "criterion": s.criterion,
        "shrink": s.shrink,
        "screening": s.screening,
        "fitted": s.fitted,
        "evaluations": s.evaluations,
        "channel_gaps": params_map(&s.channel_gaps),
    })
}

/// The `--json` object (README: "rigsim gap --json").
pub fn to_json(id: &Identification, updated_options: Option<&Path>) -> Value {
    json!({
        "verdict": id.verdict,
        "effect": id.effect,
        "parameters": params_map(&id.parameters),
        "alternatives": id.alternatives,
        "gap_before": id.gap_before,
        "gap_after": id.gap_after,
        "gap_shrink": id.gap_shrink,
        "channel_gaps_before": params_map(&id.channel_gaps_before),
        "candidates": id.candidates.iter().map(candidate_json).collect::<Vec<_>>(),
        "updated_options": updated_options.map(|p| p.display().to_string()),
        "separate_by": id.separate_by,
        "unexplained_where": id.unexplained_where,
        "residual_checks": id.residual_checks,
        "pedals": id.pedals,
        "closest": id.closest,
        "pieces": { "train": id.pieces[0], "heldout": id.pieces[1] },
        "seconds": { "train": id.seconds[0], "heldout": id.seconds[1] },
        "replays": id.replays,
    })
}

pub fn run(a: &IdentifyArgs) -> anyhow::Result<()> {
    if let Some(t) = &a.targets {
        return crate::cli_targets::run(t, a);
    }
    let file = a.file.as_ref().context(
        "give a measured session (rigsim gap MEASURED …) or a subcommand (rigsim gap --help)",
    )?;
    let measured = import(
        file,
        a.channel_map.as_deref(),
        &ImportOptions { rate_hz: a.rate },
    )?;
    let options_in = a.model.options_path();
    let setup = a.model.setup()?;
    let wall = std::time::Instant::now();
    let bar = progress_bar();
    let b = bar.clone();
    let o = IdentifyOptions {
        only: a.only.clone(),
        progress: Some(std::sync::Arc::new(move |done, total| {
            b.set_length(total as u64);
            b.set_position(done as u64);
        })),
        ..IdentifyOptions::default()
    };
    let id = identify(&measured, &setup, &o)?;
    bar.finish_and_clear();
    let wall = wall.elapsed().as_secs_f64();
    let mut updated = None;
    if let Some(dir) = &a.out {
        // everything is built before anything is written; the options file (checked by the
        // model's loader) goes first, so a refused one leaves nothing behind
        let best = id
            .effect
            .as_ref()
            .and_then(|e| id.candidates.iter().find(|c| &c.name == e));
        let options_out = best.map(|_| dir.join("options.toml"));
        let j = serde_json::to_string_pretty(&to_json(&id, options_out.as_deref()))?;
        let html = report_html(&measured, &id, file, options_out.as_deref())?;
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        if let (Some(best), Some(path)) = (best, &options_out) {
            let date = date_utc();
            let source = format!(
                "fitted by rigsim gap on {date}: effect {} from {} ({} / {} training / held-out pieces); held-out gap {:.4} -> {:.4} ({:.0} % shrink)",
                best.name,
                file.display(),
                id.pieces[0],
                id.pieces[1],
                id.gap_before,
                id.gap_after,
                100.0 * id.gap_shrink
            );
            let header = format!(
                "Written by `rigsim gap {}` on {date}: the options of {} with the effect\n\
                 '{}' switched on and fitted ({}). Review it, then make it the vehicle's own\n\
                 by copying it over the vehicle's options.toml (rigsim never does that itself).\n",
                file.display(),
                options_in.display(),
                best.name,
                best.parameters
                    .iter()
                    .map(|(k, v)| format!("{k} = {v:.4}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            write_options(&options_in, path, &best.settings, &source, &header)?;
            updated = Some(path.clone());
        }
        for (name, body) in [
            ("identify.json", j.as_str()),
            ("report.html", html.as_str()),
        ] {
            let tmp = dir.join(format!("{name}.tmp"));
            std::fs::write(&tmp, body).with_context(|| format!("writing {}", tmp.display()))?;
            std::fs::rename(&tmp, dir.join(name))?;
        }
    }
    if a.json {
        println!("{}", to_json(&id, updated.as_deref()));
        return Ok(());
    }
    print_text(&id, file, wall, updated.as_deref(), &a.model);
    Ok(())
}

/// A bar on stderr while candidates are fitted, hidden when stderr is not a terminal.
pub(crate) fn progress_bar() -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(0);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "screening and fitting: {pos}/{len} candidates {wide_bar} {elapsed}",
    ) {
        bar.set_style(style);
    }
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

/// `DIR/report.html`: the verdict with the comparison before and after.
fn report_html(
    measured: &rigsim_physics::channels::Channels,
    id: &Identification,
    file: &Path,
    updated: Option<&Path>,
) -> anyhow::Result<String> {
    use crate::compare::{compare, CompareOptions};
    let segs = crate::segment::segment(measured, &crate::segment::SegmentOptions::default())?;
    let o = CompareOptions::default();
    let before = compare(measured, &id.simulated_before, &segs, &o);
    let after = id
        .simulated_after
        .as_ref()
        .map(|a| compare(measured, a, &segs, &o));
    let name = file.display().to_string();
    let path = updated.map(|p| p.display().to_string());
    Ok(crate::report::identify::render(
        &crate::report::identify::IdentifyReport {
            name: &name,
            measured,
            segments: &segs,
            identification: id,
            before: &before,
            after: after.as_ref(),
            updated_options: path.as_deref(),
        },
    )?)
}

/// Today's date (UTC) as YYYY-MM-DD, for provenance notes.
pub(crate) fn date_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    // civil-from-days (H. Hinnant's algorithm)
    let z = secs.div_euclid(86_400) + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

fn print_text(
    id: &Identification,
    file: &Path,
    wall: f64,
    updated: Option<&Path>,
    model: &VehicleArgs,
) {
    println!(
        "{}: {} training / {} held-out pieces ({:.0} s / {:.0} s), {} replays in {wall:.1} s",
        file.display(),
        id.pieces[0],
        id.pieces[1],
        id.seconds[0],
        id.seconds[1],
        id.replays
    );
    println!(
        "gap (held-out, beyond the sensor noise): {:.4}  per channel: {}",
        id.gap_before,
        id.channel_gaps_before
            .iter()
            .map(|(c, g)| format!("{c} {g:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "{:<40} {:>10} {:>10} {:>8} {:>12}  parameters",
        "candidate", "screening", "held-out", "shrink", "criterion"
    );
    for c in &id.candidates {
        println!(
            "{:<40} {:>10.3} {:>10.4} {:>7.0}% {:>12.1}  {}",
            c.name,
            c.screening,
            c.heldout_gap,
            100.0 * c.shrink,
            c.criterion,
            c.parameters
                .iter()
                .map(|(k, v)| format!("{k} = {v:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let verdict = serde_json::to_value(id.verdict)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default();
    println!("verdict: {verdict}");
    match id.effect.as_deref() {
        Some(e) => println!(
            "  effect {e}: {}; held-out gap {:.4} -> {:.4} ({:.0} % shrink)",
            id.parameters
                .iter()
                .map(|(k, v)| format!("{k} = {v:.4}"))
                .collect::<Vec<_>>()
                .join(", "),
            id.gap_before,
            id.gap_after,
            100.0 * id.gap_shrink
        ),
        None if !id.alternatives.is_empty() => {
            println!("  alternatives: {}", id.alternatives.join(", "));
        }
        None => {}
    }
    if let Some(s) = &id.separate_by {
        println!("  {s}");
    }
    for w in &id.unexplained_where {
        println!("  unexplained: {}", w.describe());
    }
    if let Some(c) = &id.closest {
        if let Some(s) = id.candidates.iter().find(|s| &s.name == c) {
            println!(
                "  closest candidate: {c} (held-out gap {:.4}, {:.0} % shrink), not named",
                s.heldout_gap,
                100.0 * s.shrink
            );
        }
    }
    if let Some(p) = &id.pedals {
        println!(
            "  pedals: the model needed {:+.2} % throttle (± {:.2} %, bound {:.2} %) on {} held-out pieces: {}",
            p.trim_pct,
            p.se_pct,
            p.bound_pct,
            p.pieces,
            if p.consistent { "consistent" } else { "inconsistent" }
        );
    }
    for c in &id.residual_checks {
        println!(
            "  residual {}: {} of 20 autocorrelation lags and {} of 41 input cross-correlation lags outside ±{:.4} (99 %)",
            c.channel, c.autocorrelation_outside, c.cross_correlation_outside, c.band
        );
    }
    if let Some(p) = updated {
        println!(
            "wrote {}; to make it the vehicle's own: cp {} {}",
            p.display(),
            p.display(),
            model.vehicle.join("options.toml").display()
        );
    }
}
