//! The study's outputs: the text of stdout, `study.json` and `report.html`, all rendered in
//! memory first and then written, so a failure leaves no half-written output.

use super::run::Study;
use super::table::{metric_title, text as table_text};
use anyhow::Context;
use std::path::{Path, PathBuf};

/// The stdout text: per case, its two tables and the lateral-acceleration range rigsim reached.
pub fn text(study: &Study) -> String {
    let mut s = String::new();
    for c in &study.cases {
        s.push_str(&format!("== {} ({})\n", c.title, c.name));
        for r in &c.runs {
            s.push_str(&format!(
                "  {:<22} ay {:+.2} … {:+.2} g, speed {:.1} … {:.1} km/h, least-squares \
                 check {:.2} deg/g, {:.2} N*m/g\n",
                r.label,
                r.ay_min_g,
                r.ay_max_g,
                r.speed_min_kmh,
                r.speed_max_kmh,
                r.least_squares_sensitivity,
                r.least_squares_torque_gradient
            ));
        }
        for t in &c.tables {
            s.push_str(&table_text(
                &format!("{} [{}]", metric_title(t.metric), t.unit),
                t,
            ));
        }
        s.push('\n');
    }
    s
}

/// Render `study.json` and `report.html`, then write both into `dir` (created if needed), each
/// through a temporary file renamed into place. Returns the paths written.
pub fn write(study: &Study, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let json = serde_json::to_string_pretty(study)?;
    let html = super::report::render(study)?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    for (name, body) in [("study.json", json), ("report.html", html)] {
        let path = dir.join(name);
        let tmp = dir.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, body).with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, &path).with_context(|| format!("writing {}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}
