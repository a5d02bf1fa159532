//! Reading `{ value, unit, source }` entries from the vehicle TOML files, with errors that name the
//! file, the key and the expected unit. Conversion to SI happens here and only here.

use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DataError {
    #[error("{file}: {message}")]
    File { file: PathBuf, message: String },
    #[error("{file}: key '{key}': {message}")]
    Key {
        file: PathBuf,
        key: String,
        message: String,
    },
}

/// One parsed TOML file plus its path, for error messages.
pub struct DataFile {
    pub path: PathBuf,
    pub root: toml::Table,
}

/// SI factor for the units this crate accepts.
fn si_factor(unit: &str) -> Option<f64> {
    Some(match unit {
        "1" | "-" | "m" | "s" | "rad/s" | "kg" | "N" | "N*m" | "kg*m^2" | "m^2" | "kg/m^3"
        | "N*m*s/rad" | "N*m/rad" | "N*s/m" | "N/m" | "Pa" | "rad" => 1.0,
        "mm" => 1e-3,
        "cm^2" => 1e-4,
        "bar" => 1e5,
        "%" => 0.01,
        "deg" => std::f64::consts::PI / 180.0,
        "rpm" => std::f64::consts::PI / 30.0,
        "N*m/rpm" => 30.0 / std::f64::consts::PI,
        "N/mm" => 1e3,
        "N*m/deg" => 180.0 / std::f64::consts::PI,
        "N*m*s/deg" => 180.0 / std::f64::consts::PI,
        "ms" => 1e-3,
        "km/h" => 1.0 / 3.6,
        "g" => crate::model::G,
        "m/s" | "m/s^2" => 1.0,
        "deg/s" => std::f64::consts::PI / 180.0,
        "Hz" | "1/s" => 1.0,
        _ => return None,
    })
}

impl DataFile {
    pub fn read(path: &Path) -> Result<DataFile, DataError> {
        let text = std::fs::read_to_string(path).map_err(|e| DataError::File {
            file: path.into(),
            message: e.to_string(),
        })?;
        DataFile::parse(&text, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<DataFile, DataError> {
        let root: toml::Table = text.parse().map_err(|e: toml::de::Error| DataError::File {
            file: path.into(),
            message: format!("not valid TOML: {e}"),
        })?;
        Ok(DataFile {
            path: path.into(),
            root,
        })
    }

    fn err(&self, key: &str, message: impl Into<String>) -> DataError {
        DataError::Key {
            file: self.path.clone(),
            key: key.into(),
            message: message.into(),
        }
    }

    /// The entry at a dotted key (`"engine.inertia"`).
    fn entry(&self, key: &str) -> Result<&toml::Value, DataError> {
        let mut cur: Option<&toml::Value> = None;
        let mut table = &self.root;
        for (i, part) in key.split('.').enumerate() {
            let v = table.get(part).ok_or_else(|| self.err(key, "missing"))?;
            if i + 1 < key.split('.').count() {
                table = v
                    .as_table()
                    .ok_or_else(|| self.err(key, format!("'{part}' is not a table")))?;
            }
            cur = Some(v);
        }
        cur.ok_or_else(|| self.err(key, "empty key"))
    }

    fn unit_of(&self, key: &str, v: &toml::Value, expected: &[&str]) -> Result<f64, DataError> {
        let t = v
            .as_table()
            .ok_or_else(|| self.err(key, "expected { value, unit, source }"))?;
        let unit = t.get("unit").and_then(|u| u.as_str()).ok_or_else(|| {
            self.err(
                key,
                format!("missing 'unit' (expected one of {expected:?})"),
            )
        })?;
        if t.get("source")
            .and_then(|s| s.as_str())
            .is_none_or(|s| s.trim().is_empty())
        {
            return Err(self.err(
                key,
                "missing 'source' (thesis section or 'assumed: reason')",
            ));
        }
        if !expected.contains(&unit) {
            return Err(self.err(key, format!("unit '{unit}', expected one of {expected:?}")));
        }
        si_factor(unit).ok_or_else(|| self.err(key, format!("unit '{unit}' not known")))
    }

    /// A scalar in SI, checked against `[min, max]` (given in SI).
    pub fn scalar(&self, key: &str, units: &[&str], min: f64, max: f64) -> Result<f64, DataError> {
        let v = self.entry(key)?;
        let f = self.unit_of(key, v, units)?;
        let raw = v
            .get("value")
            .and_then(toml_num)
            .ok_or_else(|| self.err(key, "'value' must be a number"))?;
        let si = raw * f;
        if !(si >= min && si <= max) {
            return Err(self.err(
                key,
                format!(
                    "{raw} {} is outside the accepted range {}..{} (SI)",
                    v["unit"].as_str().unwrap_or(""),
                    min,
                    max
                ),
            ));
        }
        Ok(si)
    }

    /// Whether the dotted key is present (for optional sections and entries).
    pub fn has(&self, key: &str) -> bool {
        self.entry(key).is_ok()
    }

    /// As [`DataFile::scalar`], or `default` (SI) when the key is absent.
    pub fn scalar_or(
        &self,
        key: &str,
        units: &[&str],
        min: f64,
        max: f64,
        default: f64,
    ) -> Result<f64, DataError> {
        if self.has(key) {
            self.scalar(key, units, min, max)
        } else {
            Ok(default)
        }
    }

    /// An array of numbers in SI, each in `[min, max]`, at least `min_len` long.
    pub fn array(
        &self,
        key: &str,
        units: &[&str],
        min: f64,
        max: f64,
        min_len: usize,
    ) -> Result<Vec<f64>, DataError> {
        let v = self.entry(key)?;
        let f = self.unit_of(key, v, units)?;
        let arr = v
            .get("value")
            .and_then(|a| a.as_array())
            .ok_or_else(|| self.err(key, "'value' must be an array of numbers"))?;
        if arr.len() < min_len {
            return Err(self.err(
                key,
                format!("{} values, expected at least {min_len}", arr.len()),
            ));
        }
        arr.iter()
            .enumerate()
            .map(|(i, x)| {
                let raw = toml_num(x)
                    .ok_or_else(|| self.err(key, format!("element {i} is not a number")))?;
                let si = raw * f;
                if si >= min && si <= max {
                    Ok(si)
                } else {
                    Err(self.err(
                        key,
                        format!("element {i} = {raw} outside {min}..{max} (SI)"),
                    ))
                }
            })
            .collect()
    }

    /// A plain boolean option (no unit).
    pub fn boolean(&self, key: &str) -> Result<bool, DataError> {
        self.entry(key)?
            .as_bool()
            .ok_or_else(|| self.err(key, "expected true or false"))
    }

    /// A plain string option.
    pub fn string(&self, key: &str) -> Result<String, DataError> {
        Ok(self
            .entry(key)?
            .as_str()
            .ok_or_else(|| self.err(key, "expected a string"))?
            .to_string())
    }
}

fn toml_num(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_file_key_and_unit() {
        let f = DataFile::parse("[a]\nx = { value = 3.0, unit = \"mm\", source = \"s\" }\ny = { value = 1.0, unit = \"furlong\", source = \"s\" }\nz = { value = 1.0, unit = \"mm\" }\n", Path::new("f.toml")).unwrap();
        assert_eq!(f.scalar("a.x", &["mm", "m"], 0.0, 1.0).unwrap(), 0.003);
        let e = f.scalar("a.y", &["mm"], 0.0, 1.0).unwrap_err().to_string();
        assert_eq!(
            e,
            "f.toml: key 'a.y': unit 'furlong', expected one of [\"mm\"]"
        );
        assert!(f
            .scalar("a.z", &["mm"], 0.0, 1.0)
            .unwrap_err()
            .to_string()
            .contains("missing 'source'"));
        assert!(f
            .scalar("a.x", &["mm"], 0.01, 1.0)
            .unwrap_err()
            .to_string()
            .contains("outside"));
        assert!(f
            .scalar("a.q", &["mm"], 0.0, 1.0)
            .unwrap_err()
            .to_string()
            .contains("key 'a.q': missing"));
    }
}
