//! A foreign CSV export (MoTeC i2, WinDARAB) read through a [`ChannelMap`]: metadata lines before
//! the channel names are skipped, units come from the units row, the names or the map (and must
//! agree where two say), values are converted by the unit table ([`crate::units`]).

use super::assemble::{Series, Source, TimeColumn, Timeline};
use super::channel_map::{ChannelMap, UnitsIn};
use crate::error::ImportError;
use crate::units::{self, UnitError};
use rigsim_physics::channels::standard_unit;
use rigsim_physics::channels::ChannelsError;
use std::path::Path;

/// `vCar [km/h]` / `vCar (km/h)` → (`vCar`, `km/h`).
fn split_name_unit(cell: &str) -> (String, String) {
    let c = cell.trim();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if c.ends_with(close) {
            if let Some(i) = c.rfind(open) {
                return (
                    c[..i].trim().to_string(),
                    c[i + 1..c.len() - 1].trim().to_string(),
                );
            }
        }
    }
    (c.to_string(), String::new())
}

fn is_blank(rec: &csv::StringRecord) -> bool {
    rec.iter().all(|c| c.trim().is_empty())
}

pub fn read(file: &Path, map: &ChannelMap) -> Result<Source, ImportError> {
    let text = std::fs::read_to_string(file).map_err(|source| ImportError::Io {
        file: file.to_path_buf(),
        source,
    })?;
    let lay = &map.layout;
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .delimiter(lay.delimiter.as_bytes()[0])
        .from_reader(text.as_bytes());
    let mut records: Vec<(usize, csv::StringRecord)> = Vec::new();
    for r in rdr.records() {
        let rec = r.map_err(|e| {
            ImportError::Channels(ChannelsError::Format {
                file: file.to_path_buf(),
                row: e.position().map_or(0, |p| p.line() as usize),
                message: format!("not readable as CSV: {e}"),
            })
        })?;
        let line = rec.position().map_or(0, |p| p.line() as usize);
        records.push((line, rec));
    }
    let time_source = &map.channels[0].1.source;
    let cell_name = |c: &str| match lay.units {
        UnitsIn::InName => split_name_unit(c).0,
        _ => c.trim().to_string(),
    };
    let header_idx = match lay.header_row {
        Some(row) => records.iter().position(|(l, _)| *l == row).ok_or_else(|| {
            ImportError::Channels(ChannelsError::Format {
                file: file.to_path_buf(),
                row,
                message: format!(
                    "[file] header_row = {row} of {}: the file has no such row",
                    map.path.display()
                ),
            })
        })?,
        None => records
            .iter()
            .position(|(_, r)| r.iter().any(|c| cell_name(c) == *time_source))
            .ok_or_else(|| ImportError::Missing {
                file: file.to_path_buf(),
                wanted: format!("'t' (source column '{time_source}')"),
                hint: format!(
                    ": no row holds a column named '{time_source}' (map {})",
                    map.path.display()
                ),
            })?,
    };
    let (header_line, header) = &records[header_idx];
    let names: Vec<String> = header.iter().map(cell_name).collect();
    let mut data_from = header_idx + 1;
    let file_units: Vec<String> = match lay.units {
        UnitsIn::InName => header.iter().map(|c| split_name_unit(c).1).collect(),
        UnitsIn::Map => vec![String::new(); names.len()],
        UnitsIn::Row => {
            while data_from < records.len() && is_blank(&records[data_from].1) {
                data_from += 1;
            }
            let (_, u) = records.get(data_from).ok_or_else(|| {
                ImportError::Channels(ChannelsError::Format {
                    file: file.to_path_buf(),
                    row: header_line + 1,
                    message: "expected a row of units under the channel names".into(),
                })
            })?;
            data_from += 1;
            let mut u: Vec<String> = u.iter().map(|c| c.trim().to_string()).collect();
            u.resize(names.len(), String::new());
            u
        }
    };

    // Resolve every mapped channel: column, source unit, factor to the standard unit.
    struct Col {
        name: String,
        column: usize,
        source_name: String,
        source_unit: String,
        factor: f64,
    }
    let mut cols: Vec<Col> = Vec::new();
    for (std_name, m) in &map.channels {
        let std_unit = standard_unit(std_name).expect("the map holds standard channels only");
        let c = names
            .iter()
            .position(|n| *n == m.source)
            .ok_or_else(|| ImportError::Missing {
                file: file.to_path_buf(),
                wanted: format!("'{std_name}' [{std_unit}] (source column '{}')", m.source),
                hint: format!(
                    ": row {header_line} has no column '{}' (it has: {})",
                    m.source,
                    names.join(", ")
                ),
            })?;
        let file_unit = file_units[c].as_str();
        let unknown = |unit: &str| ImportError::UnknownUnit {
            file: file.to_path_buf(),
            column: c + 1,
            name: m.source.clone(),
            unit: unit.to_string(),
            known: units::known_names().join(" "),
        };
        let unit = match (m.unit.as_deref(), file_unit) {
            (None, "") => {
                return Err(ImportError::UnitContradicts {
                    file: file.to_path_buf(),
                    column: c + 1,
                    name: m.source.clone(),
                    unit: String::new(),
                    message: format!(
                        "no unit: neither the file nor the map ({}) names one for '{std_name}'",
                        map.path.display()
                    ),
                })
            }
            (Some(u), "") => u.to_string(),
            (None, f) => f.to_string(),
            (Some(u), f) => {
                let mu = units::lookup(u).ok_or_else(|| unknown(u))?;
                let fu = units::lookup(f).ok_or_else(|| unknown(f))?;
                if mu != fu {
                    return Err(ImportError::UnitContradicts {
                        file: file.to_path_buf(),
                        column: c + 1,
                        name: m.source.clone(),
                        unit: f.to_string(),
                        message: format!(
                            "the map ({}) says '{u}' but the file says '{f}'",
                            map.path.display()
                        ),
                    });
                }
                f.to_string()
            }
        };
        let factor = match units::conversion(&unit, std_unit) {
            Ok(f) => f,
            Err(UnitError::Unknown(u)) => return Err(unknown(&u)),
            Err(e @ UnitError::Contradicts { .. }) => {
                return Err(ImportError::UnitContradicts {
                    file: file.to_path_buf(),
                    column: c + 1,
                    name: m.source.clone(),
                    unit: unit.clone(),
                    message: format!("{e}: it cannot feed '{std_name}'"),
                })
            }
        };
        cols.push(Col {
            name: std_name.clone(),
            column: c,
            source_name: m.source.clone(),
            source_unit: unit,
            factor: if m.invert { -factor } else { factor },
        });
    }

    let mut rows = Vec::new();
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); cols.len()];
    for (line, rec) in &records[data_from..] {
        if is_blank(rec) {
            continue;
        }
        for (k, col) in cols.iter().enumerate() {
            let raw = rec.get(col.column).unwrap_or("").trim();
            let owned;
            let txt = if lay.decimal == "," {
                owned = raw.replace(',', ".");
                owned.as_str()
            } else {
                raw
            };
            match txt.parse::<f64>() {
                Ok(v) if v.is_finite() => values[k].push(v * col.factor),
                _ => {
                    return Err(ImportError::Channels(ChannelsError::BadNumber {
                        file: file.to_path_buf(),
                        row: *line,
                        column: col.column + 1,
                        name: col.source_name.clone(),
                        unit: col.source_unit.clone(),
                        text: raw.to_string(),
                    }))
                }
            }
        }
        rows.push(*line);
    }
    let mut it = cols.into_iter().zip(values);
    let (tcol, t) = it.next().expect("t is mapped first");
    let timeline = Timeline {
        name: tcol.source_name,
        unit: tcol.source_unit,
        at: TimeColumn::Csv(tcol.column + 1),
        rows,
        t,
    };
    let series = it
        .map(|(c, y)| Series {
            unit: standard_unit(&c.name).expect("standard").to_string(),
            name: c.name,
            timeline: 0,
            y,
        })
        .collect();
    Ok(Source {
        timelines: vec![timeline],
        series,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_in_names() {
        assert_eq!(
            split_name_unit(" vCar [km/h] "),
            ("vCar".into(), "km/h".into())
        );
        assert_eq!(
            split_name_unit("aSteer (deg)"),
            ("aSteer".into(), "deg".into())
        );
        assert_eq!(split_name_unit("Time"), ("Time".into(), String::new()));
    }
}
