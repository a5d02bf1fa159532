//! Reads a run in rigsim's standard channels CSV: a header row of channel names, a second row of
//! units, then one row per sample. Calibration needs `t` [s] and `steer_torque` [Nm]; `lap_distance`
//! [m] is used when present (per-corner figures).

use std::path::{Path, PathBuf};

/// The channels calibration uses, one value per sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TorqueSession {
    /// Time [s].
    pub t_s: Vec<f64>,
    /// Physics column torque [Nm].
    pub steer_torque_nm: Vec<f64>,
    /// Distance from the start line [m], when the run has it.
    pub lap_distance_m: Option<Vec<f64>>,
}

/// Why a run file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error("{path}: {source}")]
    Csv { path: PathBuf, source: csv::Error },
    #[error("{path}: {msg}")]
    Format { path: PathBuf, msg: String },
    #[error(
        "{path} line {line}, column `{column}`: expected a finite number in {unit}, got {got:?}"
    )]
    Value {
        path: PathBuf,
        line: u64,
        column: String,
        unit: String,
        got: String,
    },
}

fn find(
    path: &Path,
    names: &csv::StringRecord,
    units: &csv::StringRecord,
    name: &str,
    unit: &str,
    required: bool,
) -> Result<Option<usize>, SessionError> {
    let Some(i) = names.iter().position(|n| n.trim() == name) else {
        if required {
            return Err(SessionError::Format {
                path: path.into(),
                msg: format!("no column `{name}` [{unit}] in the header row"),
            });
        }
        return Ok(None);
    };
    let got = units.get(i).unwrap_or("").trim();
    if got != unit {
        return Err(SessionError::Format {
            path: path.into(),
            msg: format!(
                "column `{name}` has unit {got:?} in the units row (line 2); expected {unit:?}"
            ),
        });
    }
    Ok(Some(i))
}

/// Reads the channels calibration needs from a standard channels CSV.
pub fn read_channels_csv(path: &Path) -> Result<TorqueSession, SessionError> {
    let csv_err = |source| SessionError::Csv {
        path: path.into(),
        source,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(false)
        .from_path(path)
        .map_err(csv_err)?;
    let mut records = rdr.records();
    let names = records
        .next()
        .ok_or_else(|| SessionError::Format {
            path: path.into(),
            msg: "empty file: expected a header row of channel names".into(),
        })?
        .map_err(csv_err)?;
    let units = records
        .next()
        .ok_or_else(|| SessionError::Format {
            path: path.into(),
            msg: "no units row (line 2)".into(),
        })?
        .map_err(csv_err)?;
    let it = find(path, &names, &units, "t", "s", true)?.unwrap();
    let iq = find(path, &names, &units, "steer_torque", "Nm", true)?.unwrap();
    let id = find(path, &names, &units, "lap_distance", "m", false)?;
    let mut s = TorqueSession {
        lap_distance_m: id.map(|_| Vec::new()),
        ..Default::default()
    };
    for rec in records {
        let rec = rec.map_err(csv_err)?;
        let line = rec.position().map_or(0, |p| p.line());
        let get = |i: usize, unit: &str| -> Result<f64, SessionError> {
            let cell = rec.get(i).unwrap_or("").trim();
            cell.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| SessionError::Value {
                    path: path.into(),
                    line,
                    column: names.get(i).unwrap_or("").to_string(),
                    unit: unit.to_string(),
                    got: cell.to_string(),
                })
        };
        s.t_s.push(get(it, "s")?);
        s.steer_torque_nm.push(get(iq, "Nm")?);
        if let (Some(i), Some(d)) = (id, s.lap_distance_m.as_mut()) {
            d.push(get(i, "m")?);
        }
    }
    if s.t_s.is_empty() {
        return Err(SessionError::Format {
            path: path.into(),
            msg: "no samples after the units row".into(),
        });
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn file(text: &str) -> tempfile::NamedTempFile {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        f.write_all(text.as_bytes()).unwrap();
        f
    }

    #[test]
    fn reads_columns_in_any_order() {
        let f = file(
            "speed,steer_torque,t,lap_distance\nm/s,Nm,s,m\n10,1.5,0.000,0\n10,-2.5,0.001,0.01\n",
        );
        let s = read_channels_csv(f.path()).unwrap();
        assert_eq!(s.t_s, vec![0.0, 0.001]);
        assert_eq!(s.steer_torque_nm, vec![1.5, -2.5]);
        assert_eq!(s.lap_distance_m, Some(vec![0.0, 0.01]));
    }

    #[test]
    fn lap_distance_optional() {
        let f = file("t,steer_torque\ns,Nm\n0,1\n");
        assert_eq!(read_channels_csv(f.path()).unwrap().lap_distance_m, None);
    }

    #[test]
    fn errors_name_file_line_column_unit() {
        let f = file("t,steer_torque\ns,Nm\n0,1\n0.001,abc\n");
        let e = read_channels_csv(f.path()).unwrap_err().to_string();
        assert!(
            e.contains("line 4")
                && e.contains("steer_torque")
                && e.contains("Nm")
                && e.contains("abc"),
            "{e}"
        );
        let f = file("t,steer_torque\ns,kgf\n0,1\n");
        let e = read_channels_csv(f.path()).unwrap_err().to_string();
        assert!(e.contains("steer_torque") && e.contains("kgf"), "{e}");
        let f = file("t,torque\ns,Nm\n0,1\n");
        assert!(read_channels_csv(f.path())
            .unwrap_err()
            .to_string()
            .contains("no column `steer_torque`"));
        let f = file("t,steer_torque\ns,Nm\n0,NaN\n");
        assert!(read_channels_csv(f.path()).is_err());
    }
}
