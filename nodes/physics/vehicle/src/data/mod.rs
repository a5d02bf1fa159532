//! The vehicle data files, one module per file of a vehicle directory. Each module has the raw TOML
//! shape (private) and the validated, SI-unit struct the rest of the crate uses (public).

pub mod aero;
pub mod anti_roll_bars;
pub mod dampers;
pub mod hardpoints;
pub mod masses;
pub mod setup;
pub mod springs;
pub mod steering;

use crate::units::{Dim, RawQuantity, SourceFile};
use crate::LoadError;

/// Axle-agnostic helper: `file.si(key, q, dim, range)` with the key built from a prefix.
pub(crate) fn q(
    file: &SourceFile,
    prefix: &str,
    name: &str,
    raw: &RawQuantity,
    dim: Dim,
    range: (f64, f64),
) -> Result<f64, LoadError> {
    let key = if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    };
    file.si(&key, raw, dim, range)
}
