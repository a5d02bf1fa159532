//! Quantities in the vehicle data files: `{ value = 17.0, unit = "N*m/deg", source = "thesis §5.1.5" }`.
//!
//! Every number in `vehicles/<car>/*.toml` carries its unit and its source. This module is the one
//! place that knows which units each kind of quantity accepts and their factor to SI, so a file can be
//! written in the units its source uses (mm, deg, lbf/in, kg*m/deg) while the library works in SI.

use crate::error::LoadError;
use serde::de::DeserializeOwned;
use serde::Deserialize;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Standard gravity (m/s^2), the definition of kgf and lbf (ISO 80000-3).
pub const G0_M_PER_S2: f64 = 9.80665;
/// One pound-force in newtons (exact, from 0.45359237 kg x g0).
pub const LBF_N: f64 = 0.453_592_37 * G0_M_PER_S2;
/// One inch in metres (exact).
pub const INCH_M: f64 = 0.0254;

/// A value with its unit and its source, as written in a data file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawQuantity {
    pub value: Spanned<f64>,
    pub unit: Spanned<String>,
    pub source: String,
}

/// The kind of a quantity: fixes the accepted units and their factors to SI.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dim {
    /// SI: m.
    Length,
    /// SI: kg.
    Mass,
    /// SI: kg*m^2.
    Inertia,
    /// SI: rad.
    Angle,
    /// SI: 1 (a plain ratio; "%" accepted).
    Fraction,
    /// SI: N*m/rad.
    RotStiffness,
    /// SI: N/m.
    LinStiffness,
    /// SI: N*s/m.
    Damping,
    /// SI: m^2.
    Area,
    /// SI: kg/m^3.
    Density,
    /// SI: 1/m (a relative change per unit length, e.g. downforce per mm of ride height).
    PerLength,
}

impl Dim {
    /// Accepted unit spellings and their factor to SI.
    pub fn units(self) -> &'static [(&'static str, f64)] {
        use std::f64::consts::PI;
        match self {
            Dim::Length => &[("m", 1.0), ("mm", 1e-3)],
            Dim::Mass => &[("kg", 1.0)],
            Dim::Inertia => &[("kg*m^2", 1.0)],
            Dim::Angle => &[("rad", 1.0), ("deg", PI / 180.0)],
            Dim::Fraction => &[("1", 1.0), ("%", 0.01)],
            // kg*m/deg is kgf*m per degree (the Dallara setup-sheet unit).
            Dim::RotStiffness => &[
                ("N*m/rad", 1.0),
                ("N*m/deg", 180.0 / PI),
                ("kg*m/deg", G0_M_PER_S2 * 180.0 / PI),
            ],
            Dim::LinStiffness => &[("N/m", 1.0), ("N/mm", 1e3), ("lbf/in", LBF_N / INCH_M)],
            Dim::Damping => &[("N*s/m", 1.0)],
            Dim::Area => &[("m^2", 1.0)],
            Dim::Density => &[("kg/m^3", 1.0)],
            Dim::PerLength => &[("1/m", 1.0), ("1/mm", 1e3), ("%/mm", 10.0)],
        }
    }
}

/// One data file's text, kept to turn byte spans into line numbers for errors.
pub struct SourceFile {
    pub path: PathBuf,
    pub text: String,
}

impl SourceFile {
    /// Reads a file; the error names it.
    pub fn read(path: &Path) -> Result<Self, LoadError> {
        let text = std::fs::read_to_string(path).map_err(|e| LoadError {
            file: path.to_path_buf(),
            key: None,
            line: None,
            message: format!("cannot read: {e}"),
        })?;
        Ok(Self {
            path: path.to_path_buf(),
            text,
        })
    }

    /// 1-based line of a byte offset.
    pub fn line_of(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        self.text.as_bytes()[..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }

    /// An error about this file at an optional span.
    pub fn error(
        &self,
        key: &str,
        span: Option<Range<usize>>,
        message: impl Into<String>,
    ) -> LoadError {
        LoadError {
            file: self.path.clone(),
            key: (!key.is_empty()).then(|| key.to_string()),
            line: span.map(|s| self.line_of(s.start)),
            message: message.into(),
        }
    }

    /// An error at the line that assigns `key` (`table.name`: the first `name =` after `[table]`),
    /// for checks that run after parsing, when the value's span is no longer at hand.
    pub fn error_at_key(&self, key: &str, message: impl Into<String>) -> LoadError {
        let (table, name) = key.rsplit_once('.').unwrap_or(("", key));
        let header = format!("[{table}]");
        let start = if table.is_empty() {
            Some(0)
        } else {
            self.text.lines().position(|l| l.trim() == header)
        };
        let line = start.and_then(|s0| {
            self.text
                .lines()
                .skip(s0)
                .position(|l| {
                    let t = l.trim_start();
                    t.strip_prefix(name)
                        .is_some_and(|rest| rest.trim_start().starts_with('='))
                })
                .map(|p| s0 + p + 1)
        });
        LoadError {
            file: self.path.clone(),
            key: Some(key.to_string()),
            line,
            message: message.into(),
        }
    }

    /// Parses the whole file into `T`; unknown keys, missing keys and wrong types are errors with a line.
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, LoadError> {
        toml::from_str(&self.text).map_err(|e| LoadError {
            file: self.path.clone(),
            key: None,
            line: e.span().map(|s| self.line_of(s.start)),
            message: e.message().trim().to_string(),
        })
    }

    /// Converts a quantity to SI, checking its unit, its source and that it lies in `range_si`
    /// (inclusive, SI units).
    pub fn si(
        &self,
        key: &str,
        q: &RawQuantity,
        dim: Dim,
        range_si: (f64, f64),
    ) -> Result<f64, LoadError> {
        let unit = q.unit.get_ref().as_str();
        let Some(&(_, factor)) = dim.units().iter().find(|(u, _)| *u == unit) else {
            let accepted: Vec<&str> = dim.units().iter().map(|(u, _)| *u).collect();
            return Err(self.error(
                key,
                Some(q.unit.span()),
                format!("unit `{unit}` is not accepted here; expected one of {accepted:?}"),
            ));
        };
        if q.source.trim().is_empty() {
            return Err(self.error(key, Some(q.value.span()), "empty `source`: say where the value comes from (thesis section or \"assumed: reason\")"));
        }
        let v = *q.value.get_ref();
        let v_si = v * factor;
        if !v_si.is_finite() || v_si < range_si.0 || v_si > range_si.1 {
            return Err(self.error(
                key,
                Some(q.value.span()),
                format!(
                    "value {v} {unit} is outside the accepted range [{}, {}] {unit}",
                    range_si.0 / factor,
                    range_si.1 / factor
                ),
            ));
        }
        Ok(v_si)
    }
}
