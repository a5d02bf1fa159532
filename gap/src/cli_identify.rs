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
    /// Output directory: identify.json, and options.toml when an effect is found.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Consider only these candidates (comma separated names; default: the whole library).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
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
        "pieces": { "train": id.pieces[0], "heldout": id.pieces[1] },
        "seconds": { "train": id.seconds[0], "heldout": id.seconds[1] },
        "replays": id.replays,
    })
}

pub fn run(a: &IdentifyArgs) -> anyhow::Result<()> {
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
    let o = IdentifyOptions {
        only: a.only.clone(),
        progress: (!a.json).then_some(progress as fn(usize, usize)),
        ..IdentifyOptions::default()
    };
    let id = identify(&measured, &setup, &o)?;
    let wall = wall.elapsed().as_secs_f64();
    if !a.json {
        eprintln!();
    }
    let mut updated = None;
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        if let (Some(best), Some(name)) = (
            id.candidates
                .iter()
                .find(|c| Some(&c.name) == id.effect.as_ref()),
            &id.effect,
        ) {
            let path = dir.join("options.toml");
            let date = date_utc();
            let source = format!(
                "fitted by rigsim gap on {date}: effect {name} from {} ({} / {} training / held-out pieces); held-out gap {:.4} -> {:.4} ({:.0} % shrink)",
                file.display(),
                id.pieces[0],
                id.pieces[1],
                id.gap_before,
                id.gap_after,
                100.0 * id.gap_shrink
            );
            let header = format!(
                "Written by `rigsim gap {}` on {date}: the options of {} with the effect\n\
                 '{name}' switched on and fitted ({}). Review it, then make it the vehicle's own\n\
                 by copying it over the vehicle's options.toml (rigsim never does that itself).\n",
                file.display(),
                options_in.display(),
                best.parameters
                    .iter()
                    .map(|(k, v)| format!("{k} = {v:.4}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            write_options(&options_in, &path, &best.settings, &source, &header)?;
            updated = Some(path);
        }
        let j = serde_json::to_string_pretty(&to_json(&id, updated.as_deref()))?;
        let tmp = dir.join("identify.json.tmp");
        std::fs::write(&tmp, &j)?;
        std::fs::rename(&tmp, dir.join("identify.json"))?;
    }
    if a.json {
        println!("{}", to_json(&id, updated.as_deref()));
        return Ok(());
    }
    print_text(&id, file, wall, updated.as_deref(), &a.model);
    Ok(())
}

fn progress(done: usize, total: usize) {
    eprint!("\rcandidates fitted: {done}/{total}");
}

/// Today's date (UTC) as YYYY-MM-DD, for provenance notes.
fn date_utc() -> String {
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
        println!(
            "  unexplained: {} in {} ({} signature, size {:.3})",
            w.channel, w.class, w.signature, w.size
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
