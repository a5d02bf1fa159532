//! The standard channels CSV: the one format rigsim reads and writes for simulated runs and for
//! measured data (like a MoTeC i2 CSV export).
//!
//! Layout: row 1 holds the channel names, row 2 their units, every further row one sample. Every
//! cell of a data row is a number. Writing uses a fixed float format (`{:.6}` unless a channel asks
//! for fewer decimals), so identical inputs give byte-identical files, and goes through a temporary
//! file renamed into place so a reader never sees half a file.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The channels every rigsim run writes, with their units (issue 5 §4). Measured files may hold
/// more or fewer; a standard channel that is present must carry exactly this unit.
pub const STANDARD_CHANNELS: &[(&str, &str)] = &[
    ("t", "s"),
    ("speed", "km/h"),
    ("steer_angle", "deg"),
    ("steer_torque", "Nm"),
    ("ay", "g"),
    ("ax", "g"),
    ("yaw_rate", "deg/s"),
    ("throttle", "%"),
    ("brake_pressure", "bar"),
    ("gear", "-"),
    ("rpm", "rpm"),
    ("wheel_speed_fl", "km/h"),
    ("wheel_speed_fr", "km/h"),
    ("wheel_speed_rl", "km/h"),
    ("wheel_speed_rr", "km/h"),
    ("roll", "deg"),
    ("fz_fl", "N"),
    ("fz_fr", "N"),
    ("fz_rl", "N"),
    ("fz_rr", "N"),
    ("alpha_fl", "deg"),
    ("alpha_fr", "deg"),
    ("alpha_rl", "deg"),
    ("alpha_rr", "deg"),
];

/// The unit a standard channel must have, or `None` for a non-standard channel.
pub fn standard_unit(name: &str) -> Option<&'static str> {
    STANDARD_CHANNELS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, u)| *u)
}

/// Errors reading or writing a channels file. Rows are 1-based file lines (row 1 = names,
/// row 2 = units, row 3 = first sample).
#[derive(Debug, thiserror::Error)]
pub enum ChannelsError {
    #[error("{file}: {source}")]
    Io {
        file: PathBuf,
        source: std::io::Error,
    },
    #[error("{file}: row {row}: {message}")]
    Format {
        file: PathBuf,
        row: usize,
        message: String,
    },
    #[error("{file}: row {row}, column {column} ('{name}' [{unit}]): '{text}' is not a number")]
    BadNumber {
        file: PathBuf,
        row: usize,
        column: usize,
        name: String,
        unit: String,
        text: String,
    },
    #[error("{file}: column {column} '{name}': unit '{found}', expected '{expected}' for this standard channel")]
    WrongUnit {
        file: PathBuf,
        column: usize,
        name: String,
        found: String,
        expected: String,
    },
    #[error("{file}: channel '{name}' [{unit}] is missing")]
    Missing {
        file: PathBuf,
        name: String,
        unit: String,
    },
    #[error("{file}: channel '{name}' appears twice (columns {first} and {second})")]
    Duplicate {
        file: PathBuf,
        name: String,
        first: usize,
        second: usize,
    },
}

/// A table of channels: names, units and equally long columns of samples.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Channels {
    names: Vec<String>,
    units: Vec<String>,
    decimals: Vec<usize>,
    columns: Vec<Vec<f64>>,
}

impl Channels {
    /// A table with these (name, unit) channels and no samples; six decimals each.
    pub fn new(channels: &[(&str, &str)]) -> Channels {
        Channels {
            names: channels.iter().map(|(n, _)| n.to_string()).collect(),
            units: channels.iter().map(|(_, u)| u.to_string()).collect(),
            decimals: vec![6; channels.len()],
            columns: vec![Vec::new(); channels.len()],
        }
    }

    /// The standard channel set of [`STANDARD_CHANNELS`] (gear written without decimals).
    pub fn standard() -> Channels {
        let mut c = Channels::new(STANDARD_CHANNELS);
        if let Some(i) = c.index("gear") {
            c.decimals[i] = 0;
        }
        c
    }

    pub fn names(&self) -> &[String] {
        &self.names
    }
    pub fn units(&self) -> &[String] {
        &self.units
    }
    /// Number of samples (rows after the two header rows).
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Column index of a channel by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
    /// The samples of a channel by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.index(name).map(|i| self.columns[i].as_slice())
    }
    /// Unit of a channel by name.
    /// Column `index`'s samples, to change in place.
    pub fn column_mut(&mut self, index: usize) -> &mut [f64] {
        &mut self.columns[index]
    }

    pub fn unit(&self, name: &str) -> Option<&str> {
        self.index(name).map(|i| self.units[i].as_str())
    }

    /// Append one sample; `row` holds one value per channel in channel order.
    ///
    /// # Panics
    /// If `row` has the wrong length (a programming error, not a data error).
    pub fn push_row(&mut self, row: &[f64]) {
        assert_eq!(
            row.len(),
            self.names.len(),
            "push_row: {} values for {} channels",
            row.len(),
            self.names.len()
        );
        for (c, v) in self.columns.iter_mut().zip(row) {
            c.push(*v);
        }
    }

    /// The samples of `name`, or an error naming the file, channel and expected unit.
    pub fn require(&self, file: &Path, name: &str, unit: &str) -> Result<&[f64], ChannelsError> {
        match self.index(name) {
            Some(i) if self.units[i] == unit => Ok(&self.columns[i]),
            Some(i) => Err(ChannelsError::WrongUnit {
                file: file.to_path_buf(),
                column: i + 1,
                name: name.into(),
                found: self.units[i].clone(),
                expected: unit.into(),
            }),
            None => Err(ChannelsError::Missing {
                file: file.to_path_buf(),
                name: name.into(),
                unit: unit.into(),
            }),
        }
    }

    /// The whole file as text: names row, units row, samples in fixed format.
    pub fn to_csv_string(&self) -> String {
        let mut s = String::with_capacity(64 + self.len() * self.names.len() * 12);
        s.push_str(&self.names.join(","));
        s.push('\n');
        s.push_str(&self.units.join(","));
        s.push('\n');
        for r in 0..self.len() {
            for (c, col) in self.columns.iter().enumerate() {
                if c > 0 {
                    s.push(',');
                }
                let v = col[r];
                // -0.0 prints as "-0.000000"; normalise so equal values give equal text.
                let v = if v == 0.0 { 0.0 } else { v };
                let _ = write!(s, "{:.*}", self.decimals[c], v);
            }
            s.push('\n');
        }
        s
    }

    /// Write the file atomically (temporary file in the same directory, then rename).
    pub fn write(&self, path: &Path) -> Result<(), ChannelsError> {
        let io = |e| ChannelsError::Io {
            file: path.to_path_buf(),
            source: e,
        };
        let dir = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
        std::fs::write(&tmp, self.to_csv_string()).map_err(io)?;
        std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            io(e)
        })
    }

    /// Read a channels file. Checks: two header rows of equal width, unique names, the unit of any
    /// standard channel, every data cell a finite number, every row the header's width.
    pub fn read(path: &Path) -> Result<Channels, ChannelsError> {
        let text = std::fs::read_to_string(path).map_err(|e| ChannelsError::Io {
            file: path.to_path_buf(),
            source: e,
        })?;
        Channels::parse(&text, path)
    }

    /// Parse the text of a channels file; `file` is only used in error messages.
    pub fn parse(text: &str, file: &Path) -> Result<Channels, ChannelsError> {
        let fmt = |row: usize, message: String| ChannelsError::Format {
            file: file.to_path_buf(),
            row,
            message,
        };
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(text.as_bytes());
        let mut records = rdr.records();
        let mut next_row = |row: usize| -> Result<Option<csv::StringRecord>, ChannelsError> {
            records
                .next()
                .transpose()
                .map_err(|e| fmt(row, format!("not readable as CSV: {e}")))
        };
        let names: Vec<String> = match next_row(1)? {
            Some(r) => r.iter().map(|s| s.trim().to_string()).collect(),
            None => return Err(fmt(1, "empty file: expected a row of channel names".into())),
        };
        let units: Vec<String> = match next_row(2)? {
            Some(r) => r.iter().map(|s| s.trim().to_string()).collect(),
            None => {
                return Err(fmt(
                    2,
                    "missing the row of units under the channel names".into(),
                ))
            }
        };
        if units.len() != names.len() {
            return Err(fmt(
                2,
                format!("{} units for {} channel names", units.len(), names.len()),
            ));
        }
        for (i, n) in names.iter().enumerate() {
            if n.is_empty() {
                return Err(fmt(
                    1,
                    format!("column {} has an empty channel name", i + 1),
                ));
            }
            if let Some(j) = names[..i].iter().position(|m| m == n) {
                return Err(ChannelsError::Duplicate {
                    file: file.to_path_buf(),
                    name: n.clone(),
                    first: j + 1,
                    second: i + 1,
                });
            }
            if let Some(expected) = standard_unit(n) {
                if units[i] != expected {
                    return Err(ChannelsError::WrongUnit {
                        file: file.to_path_buf(),
                        column: i + 1,
                        name: n.clone(),
                        found: units[i].clone(),
                        expected: expected.into(),
                    });
                }
            }
        }
        let mut out = Channels {
            decimals: vec![6; names.len()],
            columns: vec![Vec::new(); names.len()],
            names,
            units,
        };
        let mut row = 2;
        while let Some(rec) = next_row(row + 1)? {
            row += 1;
            if rec.len() == 1 && rec.get(0).is_some_and(|s| s.trim().is_empty()) {
                continue; // blank line
            }
            if rec.len() != out.names.len() {
                return Err(fmt(
                    row,
                    format!(
                        "{} values, expected {} (one per channel)",
                        rec.len(),
                        out.names.len()
                    ),
                ));
            }
            for (c, cell) in rec.iter().enumerate() {
                let t = cell.trim();
                match t.parse::<f64>() {
                    Ok(v) if v.is_finite() => out.columns[c].push(v),
                    _ => {
                        return Err(ChannelsError::BadNumber {
                            file: file.to_path_buf(),
                            row,
                            column: c + 1,
                            name: out.names[c].clone(),
                            unit: out.units[c].clone(),
                            text: t.to_string(),
                        })
                    }
                }
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_byte_identical() {
        let mut c = Channels::standard();
        for i in 0..5 {
            let row: Vec<f64> = (0..STANDARD_CHANNELS.len())
                .map(|j| (i * 31 + j) as f64 * 0.1234567 - 1.0)
                .collect();
            c.push_row(&row);
        }
        let text = c.to_csv_string();
        let back = Channels::parse(&text, Path::new("mem.csv")).unwrap();
        // Re-reading then writing reproduces the same bytes (values were already rounded once).
        let again = Channels::parse(&back.to_csv_string(), Path::new("mem.csv")).unwrap();
        assert_eq!(back.to_csv_string(), again.to_csv_string());
        assert_eq!(back.len(), 5);
        assert_eq!(back.unit("steer_torque"), Some("Nm"));
    }

    #[test]
    fn write_and_read_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("run.csv");
        let mut c = Channels::new(&[("t", "s"), ("ay", "g")]);
        c.push_row(&[0.0, 0.5]);
        c.push_row(&[0.001, -0.25]);
        c.write(&p).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert_eq!(text, "t,ay\ns,g\n0.000000,0.500000\n0.001000,-0.250000\n");
        assert_eq!(
            Channels::read(&p).unwrap().column("ay").unwrap(),
            &[0.5, -0.25]
        );
    }

    #[test]
    fn bad_number_names_file_row_column_and_unit() {
        let e = Channels::parse("t,ay\ns,g\n0,0.1\n0.1,abc\n", Path::new("x.csv"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "x.csv: row 4, column 2 ('ay' [g]): 'abc' is not a number"
        );
    }

    #[test]
    fn wrong_unit_of_standard_channel_is_refused() {
        let e = Channels::parse("t,ay\ns,m/s^2\n0,1\n", Path::new("x.csv"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("column 2 'ay': unit 'm/s^2', expected 'g'"),
            "{e}"
        );
    }

    #[test]
    fn short_row_and_missing_units_are_refused() {
        let e = Channels::parse("t,ay\ns,g\n0\n", Path::new("x.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("row 3: 1 values, expected 2"), "{e}");
        let e = Channels::parse("t,ay\n", Path::new("x.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("row 2: missing the row of units"), "{e}");
        let e = Channels::parse("t,t\ns,s\n", Path::new("x.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("appears twice"), "{e}");
    }

    #[test]
    fn require_reports_missing_channel() {
        let c = Channels::new(&[("t", "s")]);
        let e = c
            .require(Path::new("r.csv"), "steer_torque", "Nm")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "r.csv: channel 'steer_torque' [Nm] is missing");
    }
}
