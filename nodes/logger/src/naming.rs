//! File names: `<rig>_<YYYYmmdd-HHMMSS>_<setup>.mcap`, date-time in UTC.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// Replaces every character outside `a-z A-Z 0-9 - _` by `-`, so a setup name taken from a file
/// name cannot put a separator or a space into the log file name. Empty becomes `nosetup`.
pub fn sanitize(part: &str) -> String {
    let s: String = part
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect();
    if s.is_empty() {
        "nosetup".to_string()
    } else {
        s
    }
}

/// `YYYYmmdd-HHMMSS` of `time` in UTC (whole seconds, rounded down).
pub fn utc_stamp(time: SystemTime) -> String {
    // RFC 3339 "2026-12-12T05:42:16Z" → "20261212-054216".
    let rfc = humantime::format_rfc3339_seconds(time).to_string();
    let (date, clock) = rfc
        .trim_end_matches('Z')
        .split_once('T')
        .unwrap_or((&rfc, ""));
    format!("{}-{}", date.replace('-', ""), clock.replace(':', ""))
}

/// `<rig>_<YYYYmmdd-HHMMSS>_<setup>.mcap`.
pub fn file_name(rig: &str, time: SystemTime, setup: &str) -> String {
    format!(
        "{}_{}_{}.mcap",
        sanitize(rig),
        utc_stamp(time),
        sanitize(setup)
    )
}

/// A path in `dir` for a new file named after `name` that does not exist yet: `name` itself, or
/// `<stem>_2.mcap`, `<stem>_3.mcap`, ... (two files opened within one second, e.g. on rotation).
pub fn unused_path(dir: &Path, name: &str) -> PathBuf {
    let first = dir.join(name);
    if !first.exists() {
        return first;
    }
    let stem = name.strip_suffix(".mcap").unwrap_or(name);
    (2..)
        .map(|n| dir.join(format!("{stem}_{n}.mcap")))
        .find(|p| !p.exists())
        .expect("an unused name exists")
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn names_follow_the_scheme() {
        // 1_780_000_000 s after the epoch is 2026-05-28 20:26:40 UTC (date -u -d @1780000000).
        let t = SystemTime::UNIX_EPOCH
            + Duration::from_secs(1_780_000_000)
            + Duration::from_millis(999);
        assert_eq!(utc_stamp(t), "20260528-202640");
        assert_eq!(
            file_name("desk", t, "f312 base/v2"),
            "desk_20260528-202640_f312-base-v2.mcap"
        );
        assert_eq!(
            file_name("rig-1", t, ""),
            "rig-1_20260528-202640_nosetup.mcap"
        );
    }

    #[test]
    fn an_existing_name_gets_a_counter() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(unused_path(dir.path(), "a.mcap"), dir.path().join("a.mcap"));
        std::fs::write(dir.path().join("a.mcap"), b"x").unwrap();
        assert_eq!(
            unused_path(dir.path(), "a.mcap"),
            dir.path().join("a_2.mcap")
        );
    }
}
