//! The channel map of a foreign CSV export (TOML): which source column feeds which standard
//! channel, in which unit, and how the file is laid out. The format is documented in the crate's
//! README ("Channel maps"); `gap/examples/*.toml` are maps for MoTeC i2 and WinDARAB exports.

use crate::error::ImportError;
use rigsim_physics::channels::{standard_unit, STANDARD_CHANNELS};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Where a file keeps its units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum UnitsIn {
    /// The row under the channel names (MoTeC i2 CSV).
    Row,
    /// In the name: `vCar [km/h]` or `vCar (km/h)` (WinDARAB ASCII export).
    InName,
    /// Nowhere: the map's units are used.
    Map,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileLayout {
    /// Field delimiter: `","`, `";"` or `"\t"`.
    #[serde(default = "comma")]
    pub delimiter: String,
    /// Decimal mark: `"."` or `","` (German-locale exports; then the delimiter is not `,`).
    #[serde(default = "dot")]
    pub decimal: String,
    #[serde(default = "units_row")]
    pub units: UnitsIn,
    /// 1-based row of the channel names; default: the first row that holds the time source name.
    pub header_row: Option<usize>,
}

fn comma() -> String {
    ",".into()
}
fn dot() -> String {
    ".".into()
}
fn units_row() -> UnitsIn {
    UnitsIn::Row
}

impl Default for FileLayout {
    fn default() -> Self {
        FileLayout {
            delimiter: comma(),
            decimal: dot(),
            units: units_row(),
            header_row: None,
        }
    }
}

/// One mapped channel.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mapping {
    /// Column name in the source file (without the unit when units are in the name).
    pub source: String,
    /// Unit of the source column. Optional when the file names it; if both name one they must
    /// agree.
    pub unit: Option<String>,
    /// Negate the values: for a source whose sign is the opposite of ISO 8855 (left positive).
    #[serde(default)]
    pub invert: bool,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile {
    #[serde(default)]
    file: FileLayout,
    channels: BTreeMap<String, Mapping>,
}

/// A loaded, checked channel map.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelMap {
    pub path: PathBuf,
    pub layout: FileLayout,
    /// Standard channel → mapping, `t` first, then in the order of `STANDARD_CHANNELS`.
    pub channels: Vec<(String, Mapping)>,
}

impl ChannelMap {
    pub fn load(path: &Path) -> Result<ChannelMap, ImportError> {
        let text = std::fs::read_to_string(path).map_err(|source| ImportError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        ChannelMap::parse(&text, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<ChannelMap, ImportError> {
        let err = |message: String| ImportError::Map {
            file: path.to_path_buf(),
            message,
        };
        let m: MapFile = toml::from_str(text).map_err(|e| err(e.to_string()))?;
        for name in m.channels.keys() {
            if standard_unit(name).is_none() {
                return Err(err(format!(
                    "[channels] {name}: not a standard channel (those are: {})",
                    STANDARD_CHANNELS
                        .iter()
                        .map(|(n, _)| *n)
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        if !m.channels.contains_key("t") {
            return Err(err("[channels] t: the time channel must be mapped".into()));
        }
        let delim = m.file.delimiter.as_bytes();
        if delim.len() != 1 {
            return Err(err(format!(
                "[file] delimiter {:?}: expected one character such as \",\", \";\" or \"\\t\"",
                m.file.delimiter
            )));
        }
        if !matches!(m.file.decimal.as_str(), "." | ",") || (m.file.decimal == "," && delim == b",")
        {
            return Err(err(format!(
                "[file] decimal {:?} with delimiter {:?}: expected \".\", or \",\" with another delimiter",
                m.file.decimal, m.file.delimiter
            )));
        }
        let mut channels: Vec<(String, Mapping)> = Vec::new();
        for (name, _) in STANDARD_CHANNELS {
            if let Some(mapping) = m.channels.get(*name) {
                channels.push((name.to_string(), mapping.clone()));
            }
        }
        Ok(ChannelMap {
            path: path.to_path_buf(),
            layout: m.file,
            channels,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_map_names_only_standard_channels() {
        let e = ChannelMap::parse(
            "[channels]\nt = { source = \"Time\" }\nvelocity = { source = \"Speed\" }\n",
            Path::new("m.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("m.toml: channel map: [channels] velocity: not a standard channel"),
            "{e}"
        );
    }

    #[test]
    fn defaults_are_a_motec_layout() {
        let m = ChannelMap::parse(
            "[channels]\nt = { source = \"Time\", unit = \"s\" }\n",
            Path::new("m.toml"),
        )
        .unwrap();
        assert_eq!(m.layout, FileLayout::default());
        assert_eq!(m.layout.units, UnitsIn::Row);
    }
}
