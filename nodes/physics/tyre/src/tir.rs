//! Parser for TNO tyre property files (`.tir`, MF-Tyre / MF-Swift format).
//!
//! Accepted syntax, per line (CRLF or LF):
//! * `[SECTION]` starts a section;
//! * `KEY = value $comment` (value numeric or `'quoted string'`; the comment is optional);
//! * lines starting with `$` or `!` are comments, blank lines are ignored;
//! * inside `[SHAPE]` (an obsolete MF 5.2 table) lines without `=` are kept as table rows.
//!
//! Numeric keys go into [`MfCoefficients`]; keys this crate does not know are kept in
//! [`Tyre::unknown_keys`] (MFeval ignores them too) and reported once, as one warning, at load.

use crate::params::MfCoefficients;
use std::path::Path;

/// Error reading a .tir file: always names the file, the 1-based line and the key.
#[derive(Debug, thiserror::Error)]
pub enum TirError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}:{line}: key {key}: {msg}")]
    Bad {
        file: String,
        line: usize,
        key: String,
        msg: String,
    },
    #[error("{file}: required key {key} is missing ({msg})")]
    Missing {
        file: String,
        key: String,
        msg: String,
    },
}

/// Which Magic Formula equations a file selects via `FITTYP`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MfVersion {
    /// MF 5.2 (`FITTYP` = 6 or 52): MFeval's MF 5.2 branches (Kyg0, SHy, My, Mz, contact
    /// patch, relaxation lengths), MF 6.2 loaded-radius equations.
    Mf52,
    /// MF 6.1 (`FITTYP` = 61): closed-form loaded radius.
    Mf61,
    /// MF 6.2 (`FITTYP` = 62): loaded radius solved from the 6.2 vertical-force equation.
    Mf62,
}

/// A key found in the file that this crate does not use.
#[derive(Debug, Clone, PartialEq)]
pub struct UnknownKey {
    pub section: String,
    pub key: String,
    pub value: String,
    pub line: usize,
}

/// Keys without which a file is rejected (a silent library default would hide a broken file).
pub const REQUIRED_KEYS: &[&str] = &[
    "FITTYP",
    "UNLOADED_RADIUS",
    "WIDTH",
    "FNOMIN",
    "VERTICAL_STIFFNESS",
    "PCX1",
    "PDX1",
    "PKX1",
    "PCY1",
    "PDY1",
    "PKY1",
];

/// String-valued keys (not used by the equations, kept for the record).
const STRING_KEYS: &[&str] = &[
    "FILE_TYPE",
    "FILE_FORMAT",
    "TYRESIDE",
    "PROPERTY_FILE_FORMAT",
    "FUNCTION_NAME",
];

/// The `[UNITS]` the equations assume; anything else is rejected rather than silently misread.
const SI_UNITS: &[(&str, &str)] = &[
    ("LENGTH", "meter"),
    ("FORCE", "newton"),
    ("ANGLE", "radians"),
    ("MASS", "kg"),
    ("TIME", "second"),
];

/// A parsed tyre property file: typed coefficients plus what the parser noticed.
#[derive(Debug, Clone)]
pub struct Tyre {
    /// Where the file came from (for messages).
    pub source: String,
    /// The coefficients used by the evaluator.
    pub p: MfCoefficients,
    /// Equations selected by `FITTYP`.
    pub version: MfVersion,
    strings: Vec<(String, String)>,
    unknown: Vec<UnknownKey>,
    defaulted: Vec<&'static str>,
    shape_rows: usize,
}

impl Tyre {
    /// Read and parse a .tir file. Unknown keys are logged once (one `tracing::warn!`).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Tyre, TirError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| TirError::Io {
            file: name.clone(),
            source,
        })?;
        let text = String::from_utf8_lossy(&bytes);
        let tyre = Tyre::parse(&text, &name)?;
        if !tyre.unknown.is_empty() {
            let keys: Vec<&str> = tyre.unknown.iter().map(|u| u.key.as_str()).collect();
            tracing::warn!(file = %name, "{} key(s) not used by rigsim-tyre: {}", keys.len(), keys.join(", "));
        }
        Ok(tyre)
    }

    /// Parse .tir text; `source` names it in error messages.
    pub fn parse(text: &str, source: &str) -> Result<Tyre, TirError> {
        let mut p = MfCoefficients::default();
        let mut seen: Vec<&'static str> = Vec::new();
        // 1-based line of each key in `seen` (same index), for errors found after the loop.
        let mut seen_line: Vec<usize> = Vec::new();
        let mut strings = Vec::new();
        let mut unknown = Vec::new();
        let mut section = String::new();
        let mut shape_rows = 0;
        let bad = |line: usize, key: &str, msg: String| TirError::Bad {
            file: source.to_string(),
            line,
            key: key.to_string(),
            msg,
        };
        for (idx, raw) in text.split('\n').enumerate() {
            let line_no = idx + 1;
            let line = raw.strip_suffix('\r').unwrap_or(raw).trim();
            if line.is_empty() || line.starts_with('$') || line.starts_with('!') {
                continue;
            }
            if line.starts_with('[') {
                let Some(end) = line.find(']') else {
                    return Err(bad(
                        line_no,
                        line,
                        "section header without closing ']'".into(),
                    ));
                };
                section = line[1..end].trim().to_ascii_uppercase();
                continue;
            }
            let Some(eq) = line.find('=') else {
                if section == "SHAPE" {
                    shape_rows += 1;
                    continue;
                }
                return Err(bad(line_no, line, "expected `KEY = value`".into()));
            };
            if section == "SHAPE" {
                shape_rows += 1;
                continue;
            }
            let key = line[..eq].trim().to_ascii_uppercase();
            if key.is_empty() {
                return Err(bad(line_no, "", "empty key before '='".into()));
            }
            let rest = line[eq + 1..].trim_start();
            let (value, quoted) = if let Some(stripped) = rest.strip_prefix('\'') {
                match stripped.find('\'') {
                    Some(end) => (stripped[..end].to_string(), true),
                    None => return Err(bad(line_no, &key, "unterminated quoted string".into())),
                }
            } else {
                let v = match rest.find('$') {
                    Some(d) => &rest[..d],
                    None => rest,
                };
                (v.trim().to_string(), false)
            };
            if section == "UNITS" {
                let expected = SI_UNITS.iter().find(|(k, _)| *k == key);
                match expected {
                    Some((_, unit)) if value.eq_ignore_ascii_case(unit) => {}
                    Some((_, unit)) => {
                        return Err(bad(line_no, &key, format!(
                            "unit '{value}' not supported: rigsim-tyre reads SI files only (expected '{unit}')")))
                    }
                    None => unknown.push(UnknownKey { section: section.clone(), key: key.clone(), value: value.clone(), line: line_no }),
                }
                strings.push((key, value));
                continue;
            }
            if quoted || STRING_KEYS.contains(&key.as_str()) {
                if STRING_KEYS.contains(&key.as_str()) {
                    strings.push((key, value));
                } else if MfCoefficients::KEYS.contains(&key.as_str()) {
                    return Err(bad(
                        line_no,
                        &key,
                        format!("expected a number, found '{value}'"),
                    ));
                } else {
                    unknown.push(UnknownKey {
                        section: section.clone(),
                        key,
                        value,
                        line: line_no,
                    });
                }
                continue;
            }
            // The inertia MASS shares its name with the units MASS; MFeval calls it MASS1.
            let field = if key == "MASS" {
                "MASS1".to_string()
            } else {
                key.clone()
            };
            let Some(&known) = MfCoefficients::KEYS.iter().find(|k| **k == field) else {
                unknown.push(UnknownKey {
                    section: section.clone(),
                    key,
                    value,
                    line: line_no,
                });
                continue;
            };
            let v: f64 = parse_number(&value)
                .ok_or_else(|| bad(line_no, &key, format!("expected a number, found '{value}'")))?;
            if !v.is_finite() {
                return Err(bad(line_no, &key, format!("value '{value}' is not finite")));
            }
            p.set(known, v);
            match seen.iter().position(|k| *k == known) {
                Some(i) => seen_line[i] = line_no,
                None => {
                    seen.push(known);
                    seen_line.push(line_no);
                }
            }
        }
        for key in REQUIRED_KEYS {
            if !seen.contains(key) {
                return Err(TirError::Missing {
                    file: source.to_string(),
                    key: key.to_string(),
                    msg: "every Magic Formula file must define it".into(),
                });
            }
        }
        // Line of a key's (last) value; 0 when it was not in the file (readTIR default).
        let line_of = |key: &str| {
            seen.iter()
                .position(|k| *k == key)
                .map(|i| seen_line[i])
                .unwrap_or(0)
        };
        let fittyp = if p.FITTYP.fract() == 0.0 {
            p.FITTYP as i64
        } else {
            -1
        };
        let version = match fittyp {
            6 | 52 => MfVersion::Mf52,
            61 => MfVersion::Mf61,
            62 => MfVersion::Mf62,
            _ => {
                return Err(TirError::Bad {
                    file: source.to_string(),
                    line: line_of("FITTYP"),
                    key: "FITTYP".into(),
                    msg: format!(
                    "FITTYP {} not supported (expected 6 or 52 = MF5.2, 61 = MF6.1, 62 = MF6.2)",
                    p.FITTYP
                ),
                })
            }
        };
        // MFeval only tests FITTYP == 6 for its MF5.2 branches: normalise 52 to 6.
        if version == MfVersion::Mf52 {
            p.FITTYP = 6.0;
        }
        let positive = [
            ("UNLOADED_RADIUS", p.UNLOADED_RADIUS),
            ("FNOMIN", p.FNOMIN),
            ("VERTICAL_STIFFNESS", p.VERTICAL_STIFFNESS),
            ("NOMPRES", p.NOMPRES),
            ("LONGVL", p.LONGVL),
        ];
        for (k, v) in positive {
            if v <= 0.0 {
                return Err(TirError::Bad {
                    file: source.to_string(),
                    line: line_of(k),
                    key: k.into(),
                    msg: format!("must be > 0, found {v}"),
                });
            }
        }
        let defaulted = MfCoefficients::KEYS
            .iter()
            .copied()
            .filter(|k| !seen.contains(k))
            .collect();
        Ok(Tyre {
            source: source.to_string(),
            p,
            version,
            strings,
            unknown,
            defaulted,
            shape_rows,
        })
    }

    /// Build a tyre directly from coefficients (e.g. a fitted or generated file).
    pub fn from_coefficients(p: MfCoefficients, source: &str) -> Result<Tyre, TirError> {
        let text = crate::tir_writer::to_tir_text(&p, "");
        Tyre::parse(&text, source)
    }

    /// Keys present in the file but unused by this crate (kept, not evaluated).
    pub fn unknown_keys(&self) -> &[UnknownKey] {
        &self.unknown
    }

    /// Numeric keys absent from the file, which therefore carry MFeval's `readTIR` default.
    pub fn defaulted_keys(&self) -> &[&'static str] {
        &self.defaulted
    }

    /// String-valued keys (FILE_TYPE, TYRESIDE, units, ...).
    pub fn string_value(&self, key: &str) -> Option<&str> {
        self.strings
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Number of rows of the obsolete MF 5.2 `[SHAPE]` table (kept but unused, as in MFeval).
    pub fn shape_rows(&self) -> usize {
        self.shape_rows
    }
}

/// Parse a .tir number: accepts Fortran-style `D` exponents as well as `E`.
fn parse_number(s: &str) -> Option<f64> {
    let s = s.trim();
    if s.is_empty() {
        return None;
    }
    s.parse::<f64>()
        .ok()
        .or_else(|| s.replace(['d', 'D'], "e").parse::<f64>().ok())
}
