//! Writes calibration results into an FFB config file without disturbing the rest of it: the
//! user's comments, key order and other keys stay as they are (`toml_edit`). The new text is
//! validated as an [`FfbConfig`] first and written to a temporary file in the same directory that
//! is then renamed over the old one, so a crash never leaves a half-written config.

use crate::config::FfbConfig;
use anyhow::{Context, Result};
use std::io::Write;
use std::path::Path;

/// Sets `gain` [-] and `limit_nm` [Nm] in the config at `path` (created if missing).
pub fn write_gain(path: &Path, gain: f64, limit_nm: f64) -> Result<()> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(e).with_context(|| format!("reading FFB config {}", path.display())),
    };
    let mut doc: toml_edit::DocumentMut = text
        .parse()
        .with_context(|| format!("FFB config {} is not valid TOML", path.display()))?;
    // Rounded to 6 significant digits: a gain is not known better than that from one session.
    let round = |x: f64| format!("{x:.5e}").parse::<f64>().unwrap_or(x);
    set_keeping_comment(&mut doc, "gain", round(gain));
    set_keeping_comment(&mut doc, "limit_nm", limit_nm);
    let new_text = doc.to_string();
    FfbConfig::from_toml_str(&new_text).with_context(|| {
        format!(
            "FFB config {} would be invalid after setting the gain",
            path.display()
        )
    })?;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut tmp = tempfile::NamedTempFile::new_in(dir)
        .with_context(|| format!("creating a temporary file in {}", dir.display()))?;
    tmp.write_all(new_text.as_bytes())?;
    tmp.as_file().sync_all()?;
    tmp.persist(path)
        .with_context(|| format!("replacing {}", path.display()))?;
    Ok(())
}

/// Sets `key = value`, keeping the old value's surroundings (the comment after it on its line):
/// a plain `doc[key] = value(..)` would drop e.g. `# hard motor limit [Nm]`.
fn set_keeping_comment(doc: &mut toml_edit::DocumentMut, key: &str, value: f64) {
    let mut new = toml_edit::Value::from(value);
    if let Some(old) = doc.get(key).and_then(|i| i.as_value()) {
        *new.decor_mut() = old.decor().clone();
    }
    doc[key] = toml_edit::Item::Value(new);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_comments_and_other_keys() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("ffb.toml");
        std::fs::write(&p, "# my rig\nknee_fraction = 0.7 # softer\ngain = 1.0   # physics Nm -> motor Nm [-]\n\n[sign_check]\nenabled = false\n").unwrap();
        write_gain(&p, 0.3232323, 16.0).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(
            text.contains("# my rig") && text.contains("# softer"),
            "{text}"
        );
        assert!(
            text.contains("gain = 0.323232   # physics Nm -> motor Nm [-]\n"),
            "{text}"
        );
        let c = FfbConfig::load(&p).unwrap();
        assert_eq!(c.gain, 0.323232);
        assert_eq!(c.knee_fraction, 0.7);
        assert!(!c.sign_check.enabled);
        assert_eq!(c.limit_nm, 16.0);
    }

    #[test]
    fn creates_missing_file_and_refuses_broken() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("new.toml");
        write_gain(&p, 0.5, 12.0).unwrap();
        assert_eq!(FfbConfig::load(&p).unwrap().gain, 0.5);
        let bad = dir.path().join("bad.toml");
        std::fs::write(&bad, "gain = = 1\n").unwrap();
        assert!(write_gain(&bad, 0.5, 16.0).is_err());
        assert_eq!(
            std::fs::read_to_string(&bad).unwrap(),
            "gain = = 1\n",
            "left untouched"
        );
        let typo = dir.path().join("typo.toml");
        std::fs::write(&typo, "gian = 1\n").unwrap();
        assert!(write_gain(&typo, 0.5, 16.0).is_err());
    }
}
