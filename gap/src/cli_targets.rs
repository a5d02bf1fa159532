//! `rigsim gap --targets FILE.toml`: the workflow on measured steering metrics (issue 22 §3).
//! Thin: load, identify, print (text or one JSON object), and with `--out DIR` write
//! `targets.json`, `table.md` (the before/after table) and, for an `effect`, `options.toml`.

use crate::cli_identify::{date_utc, progress_bar, IdentifyArgs};
use crate::identify::options_file::write_options;
use crate::identify::Verdict;
use crate::targets::identify::chosen_settings;
use crate::targets::{identify_targets, TargetIdentification, TargetOptions, TargetsFile};
use anyhow::Context;
use std::path::{Path, PathBuf};

pub fn run(file: &Path, a: &IdentifyArgs) -> anyhow::Result<()> {
    let targets = TargetsFile::load(file)?;
    let setup = a.model.setup()?;
    let options_in = a.model.options_path();
    let wall = std::time::Instant::now();
    let bar = progress_bar();
    let b = bar.clone();
    let o = TargetOptions {
        only: a.only.clone(),
        progress: Some(std::sync::Arc::new(move |done, total| {
            b.set_length(total as u64);
            b.set_position(done as u64);
        })),
    };
    let id = identify_targets(&targets.cases, &setup, &o)?;
    bar.finish_and_clear();
    let wall = wall.elapsed().as_secs_f64();
    let mut updated: Option<PathBuf> = None;
    if let Some(dir) = &a.out {
        // everything is built first; the options file (checked by the model's loader) first
        let options_out = chosen_settings(&id).map(|_| dir.join("options.toml"));
        let json = serde_json::to_string_pretty(&json(&id, options_out.as_deref()))?;
        let table = table_md(&id);
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        if let (Some(settings), Some(path)) = (chosen_settings(&id), &options_out) {
            let date = date_utc();
            let params = id
                .parameters
                .iter()
                .map(|(k, v)| format!("{k} = {v:.4}"))
                .collect::<Vec<_>>()
                .join(", ");
            let source = format!(
                "fitted by rigsim gap --targets on {date}: effect {} ({params}) to {} ({} targets); left-out gap {:.3} -> {:.3}",
                id.effect.as_deref().unwrap_or_default(),
                file.display(),
                id.targets,
                id.gap_before,
                id.gap_after
            );
            let header = format!(
                "Written by `rigsim gap --targets {}` on {date}: the options of {} with the\n\
                 effect '{}' switched on and fitted ({params}). Review it, then make it the\n\
                 vehicle's own by copying it over the vehicle's options.toml (rigsim never does\n\
                 that itself).\n",
                file.display(),
                options_in.display(),
                id.effect.as_deref().unwrap_or_default(),
            );
            write_options(&options_in, path, settings, &source, &header)?;
            updated = Some(path.clone());
        }
        for (name, body) in [
            ("targets.json", json.as_str()),
            ("table.md", table.as_str()),
        ] {
            let tmp = dir.join(format!("{name}.tmp"));
            std::fs::write(&tmp, body).with_context(|| format!("writing {}", tmp.display()))?;
            std::fs::rename(&tmp, dir.join(name))?;
        }
    }
    if a.json {
        println!("{}", json(&id, updated.as_deref()));
        return Ok(());
    }
    print_text(&id, &targets, wall, updated.as_deref(), &a.model.vehicle);
    Ok(())
}

fn json(id: &TargetIdentification, updated: Option<&Path>) -> serde_json::Value {
    let mut v = serde_json::to_value(id).unwrap_or_default();
    if let Some(m) = v.as_object_mut() {
        m.insert(
            "updated_options".into(),
            serde_json::json!(updated.map(|p| p.display().to_string())),
        );
    }
    v
}

fn pct(model: f64, real: f64) -> String {
    if model.is_finite() {
        format!("{:+.1} %", 100.0 * (model - real) / real)
    } else {
        "failed".into()
    }
}

fn verdict_word(v: Verdict) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default()
}

/// The before/after table as Markdown (README, notes): per case and metric, the real car, the
/// start model and the "after" model (the effect; or, not named, the best alternative or the
/// closest candidate), fitted to all cases and predicted with the case left out.
pub fn table_md(id: &TargetIdentification) -> String {
    let after = id.after_model.as_deref();
    let mut s = String::new();
    s.push_str(&format!(
        "Verdict: **{}**{}. Start model: χ² {:.1} over {} targets (a right model stays below {:.1} \
         with 99 %), gap {:.1} % (RMS relative error){}.\n\n",
        verdict_word(id.verdict),
        id.effect
            .as_ref()
            .map(|e| format!(
                " — {e} ({})",
                id.parameters
                    .iter()
                    .map(|(k, v)| format!("{k} = {v:.3}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
            .unwrap_or_default(),
        id.chi2_before,
        id.targets,
        id.chi2_limit,
        100.0 * id.gap_before,
        match (after, id.after_named) {
            (Some(a), false) => format!(
                "; the \"after\" columns show {a}, {}, not named",
                if id.alternatives.is_empty() {
                    "the closest candidate"
                } else {
                    "the best of the alternatives"
                }
            ),
            _ => String::new(),
        }
    ));
    s.push_str("| case | metric | real car | before | ");
    if let Some(a) = after {
        s.push_str(&format!(
            "after: {a}, fitted to all | after: {a}, case left out | "
        ));
    }
    s.push_str("source |\n|---|---|---|---|");
    if after.is_some() {
        s.push_str("---|---|");
    }
    s.push_str("---|\n");
    for r in &id.table {
        s.push_str(&format!(
            "| {} | {} [{}] | {:.2} | {:.2} ({}) | ",
            r.case,
            r.metric.name(),
            r.unit,
            r.real,
            r.before,
            pct(r.before, r.real)
        ));
        if let (Some(a), Some(h)) = (r.after, r.after_heldout) {
            s.push_str(&format!(
                "{a:.2} ({}) | {h:.2} ({}) | ",
                pct(a, r.real),
                pct(h, r.real)
            ));
        }
        s.push_str(&format!("{} |\n", r.source));
    }
    s
}

fn print_text(
    id: &TargetIdentification,
    targets: &TargetsFile,
    wall: f64,
    updated: Option<&Path>,
    vehicle: &Path,
) {
    println!(
        "{}: {} cases, {} targets; {} runs of every case in {wall:.1} s",
        targets.path.display(),
        targets.cases.len(),
        id.targets,
        id.evaluations
    );
    println!(
        "start model: χ² {:.1} (a right model stays below {:.1} with 99 %), gap {:.1} % (RMS relative error)",
        id.chi2_before,
        id.chi2_limit,
        100.0 * id.gap_before
    );
    println!(
        "{:<44} {:>9} {:>12} {:>13} {:>8}  parameter (all cases; per left-out case)",
        "candidate", "screening", "left-out χ²", "left-out gap", "fit gap"
    );
    for c in &id.candidates {
        println!(
            "{:<44} {:>9.3} {:>12.1} {:>12.1}% {:>7.1}%  {}{}{}",
            c.name,
            c.screening,
            c.criterion,
            100.0 * c.heldout_gap,
            100.0 * c.fit_gap,
            c.parameters
                .iter()
                .map(|(k, v)| format!("{k} = {v:.3}"))
                .collect::<Vec<_>>()
                .join(", "),
            if c.at_bound { " (at its bound)" } else { "" },
            if c.fitted {
                format!(
                    "; {}",
                    c.fold_parameters
                        .iter()
                        .map(|p| p
                            .iter()
                            .map(|v| format!("{v:.3}"))
                            .collect::<Vec<_>>()
                            .join("/"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            } else {
                " (not fitted)".into()
            }
        );
    }
    println!("verdict: {}", verdict_word(id.verdict));
    if let Some(e) = &id.effect {
        println!(
            "  effect {e}; left-out gap {:.1} % -> {:.1} %",
            100.0 * id.gap_before,
            100.0 * id.gap_after
        );
    }
    if !id.alternatives.is_empty() {
        println!("  alternatives: {}", id.alternatives.join(", "));
    }
    if let Some(s) = &id.separate_by {
        println!("  {s}");
    }
    if let Some(c) = &id.closest {
        println!(
            "  closest candidate: {c}, not named; what it still misses with each case left out:"
        );
    } else if !id.missed.is_empty() {
        println!("  what the start model misses:");
    }
    for m in &id.missed {
        println!(
            "    {} {}: {:.2} vs real {:.2} ({}, {:.1} uncertainties)",
            m.case,
            m.metric.name(),
            m.model,
            m.real,
            pct(m.model, m.real),
            m.sigmas
        );
    }
    println!();
    print!("{}", table_md(id));
    if let Some(p) = updated {
        println!(
            "wrote {}; to make it the vehicle's own: cp {} {}",
            p.display(),
            p.display(),
            vehicle.join("options.toml").display()
        );
    }
}
