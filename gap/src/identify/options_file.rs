//! `DIR/options.toml` (issue 19 §3): the options the identification started from, with the
//! fitted effect's keys set and a provenance note on each (measured file, date, fit
//! statistics). The input file's text is kept line for line (comments, order); a key's line
//! is replaced in place, a missing key is added at the end of its section, a missing section
//! at the end of the file. The result is read back by the model's own loader before it is
//! moved into place, so a file that would not load is never written.

use super::effects::{Setting, SWITCH};
use rigsim_physics::Options;
use std::path::Path;

/// The value text of `s` with its provenance.
fn value_text(s: &Setting, source: &str) -> String {
    if s.unit == SWITCH {
        return if s.value != 0.0 { "true" } else { "false" }.into();
    }
    format!(
        "{{ value = {}, unit = \"{}\", source = \"{}\" }}",
        s.value,
        s.unit,
        source.replace('\\', "\\\\").replace('"', "'")
    )
}

/// `text` (an options file) with every setting applied.
pub fn apply_settings(text: &str, settings: &[Setting], source: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for s in settings {
        let (section, key) = s.key.rsplit_once('.').expect("keys are section.key");
        let line = format!("{key} = {}", value_text(s, source));
        let header = format!("[{section}]");
        let start = lines.iter().position(|l| l.trim() == header);
        let Some(start) = start else {
            if lines.last().is_some_and(|l| !l.trim().is_empty()) {
                lines.push(String::new());
            }
            lines.push(header);
            lines.push(line);
            continue;
        };
        let end = lines[start + 1..]
            .iter()
            .position(|l| l.trim_start().starts_with('['))
            .map_or(lines.len(), |k| start + 1 + k);
        let is_key = |l: &str| {
            let t = l.trim_start();
            t.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        };
        match (start + 1..end).find(|&i| is_key(&lines[i])) {
            Some(i) => lines[i] = line,
            None => {
                let last = (start..end)
                    .rev()
                    .find(|&i| !lines[i].trim().is_empty())
                    .unwrap_or(start);
                lines.insert(last + 1, line);
            }
        }
    }
    let mut out = lines.join("\n");
    out.push('\n');
    out
}

/// Write `input` with `settings` to `out` (atomically, validated by [`Options::load`]), with
/// `header` as a comment block at the top.
pub fn write_options(
    input: &Path,
    out: &Path,
    settings: &[Setting],
    source: &str,
    header: &str,
) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(input)
        .map_err(|e| anyhow::anyhow!("reading {}: {e}", input.display()))?;
    let mut body = String::new();
    for l in header.lines() {
        body.push_str("# ");
        body.push_str(l);
        body.push('\n');
    }
    body.push_str(&apply_settings(&text, settings, source));
    let tmp = out.with_extension("toml.tmp");
    std::fs::write(&tmp, &body).map_err(|e| anyhow::anyhow!("writing {}: {e}", tmp.display()))?;
    if let Err(e) = Options::load(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        anyhow::bail!("the fitted options do not load ({e}); nothing written");
    }
    std::fs::rename(&tmp, out).map_err(|e| anyhow::anyhow!("writing {}: {e}", out.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(key: &str, value: f64, unit: &'static str) -> Setting {
        Setting {
            key: key.into(),
            value,
            unit,
        }
    }

    #[test]
    fn keys_are_replaced_in_place_added_to_their_section_or_in_a_new_one() {
        let text =
            "# head\n[tyre]\ngrip_scale = { value = 1.0, unit = \"1\", source = \"neutral\" }\n\
                    grip_scale_x = 3\n\n[steering]\nother = 1\n";
        let out = apply_settings(
            text,
            &[
                s("tyre.grip_scale", 1.08, "1"),
                s("steering.column_compliance", 1.0, SWITCH),
                s("measurement.ay.delay", 0.05, "s"),
            ],
            "fitted",
        );
        let expected = "# head\n[tyre]\n\
            grip_scale = { value = 1.08, unit = \"1\", source = \"fitted\" }\n\
            grip_scale_x = 3\n\n[steering]\nother = 1\ncolumn_compliance = true\n\n\
            [measurement.ay]\ndelay = { value = 0.05, unit = \"s\", source = \"fitted\" }\n";
        assert_eq!(out, expected);
    }

    /// The shipped options file with a fitted key still loads, and the value is the one set.
    #[test]
    fn the_vehicle_options_with_a_fitted_key_load_back() {
        let dir = tempfile::tempdir().unwrap();
        let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles/f312/options.toml");
        let out = dir.path().join("options.toml");
        write_options(
            &input,
            &out,
            &[
                s("measurement.steer_torque.gain", 1.2, "1"),
                s("tyre.grip_scale", 0.93, "1"),
            ],
            "fitted by a test",
            "fitted\nby a test",
        )
        .unwrap();
        let o = Options::load(&out).unwrap();
        assert_eq!(o.tyre.grip_scale, 0.93);
        assert_eq!(o.measurement.get("steer_torque").gain, 1.2);
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.starts_with("# fitted\n# by a test\n"));
    }

    /// A value outside the loader's range is refused and nothing is left behind.
    #[test]
    fn options_that_would_not_load_are_not_written() {
        let dir = tempfile::tempdir().unwrap();
        let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles/f312/options.toml");
        let out = dir.path().join("options.toml");
        let e =
            write_options(&input, &out, &[s("tyre.grip_scale", 99.0, "1")], "x", "").unwrap_err();
        assert!(e.to_string().contains("grip_scale"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
