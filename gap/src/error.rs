//! Errors of the importers. Each names the file and, where there is one, the row (1-based line of
//! a CSV file, or the message number of an MCAP topic), the column and its unit.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error("{file}: {source}")]
    Io {
        file: PathBuf,
        source: std::io::Error,
    },
    /// A cell that is not a number, a malformed row (`Format`), a wrong unit on a standard
    /// channel: the physics crate's channels errors, which name file, row, column and unit.
    #[error(transparent)]
    Channels(#[from] rigsim_physics::channels::ChannelsError),
    /// `place`: "row R, column C ('Time' [s])" in a CSV, "message N of TOPIC (field [unit])" in MCAP.
    #[error("{file}: {place}: time {t} s is not after the previous sample's {previous} s")]
    TimeNotIncreasing {
        file: PathBuf,
        place: String,
        t: f64,
        previous: f64,
    },
    #[error("{file}: {place}: a gap of {gap_s:.4} s in time after {t_before} s ({place_before}), more than the {limit_s:.4} s allowed (5 median steps, at least 50 ms)")]
    Gap {
        file: PathBuf,
        place_before: String,
        place: String,
        t_before: f64,
        gap_s: f64,
        limit_s: f64,
    },
    #[error("{file}: column {column} ('{name}'): unknown unit '{unit}' (known: {known})")]
    UnknownUnit {
        file: PathBuf,
        column: usize,
        name: String,
        unit: String,
        known: String,
    },
    #[error("{file}: column {column} ('{name}' [{unit}]): {message}")]
    UnitContradicts {
        file: PathBuf,
        column: usize,
        name: String,
        unit: String,
        message: String,
    },
    #[error("{file}: required channel {wanted} is missing{hint}")]
    Missing {
        file: PathBuf,
        /// e.g. `'speed' [km/h]` or `one of 'steer_torque', 'ay', 'yaw_rate'`.
        wanted: String,
        /// What the file has instead, or how to map it.
        hint: String,
    },
    #[error("{file}: median sample rate {rate_hz:.3} Hz is outside the 20 Hz – 1 kHz the importer reads")]
    Rate { file: PathBuf, rate_hz: f64 },
    #[error("{file}: channel map: {message}")]
    Map { file: PathBuf, message: String },
    #[error("{file}: {message}")]
    Mcap { file: PathBuf, message: String },
}
