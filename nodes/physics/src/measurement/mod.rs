//! The measurement chain: how a logged channel differs from the truth by its sensor and the
//! logger (gain, offset, delay, lag, anti-alias filter and sample rate, noise, clip,
//! quantisation; [`sensor`] has the stages and their order).
//!
//! One module for every user: `rigsim sim` applies it to the simulated run, the synthetic-data
//! and fitting tools of the disagreement workflow apply it to theirs, and a node may apply it
//! sample by sample. The model itself always computes the truth.
//!
//! Options: `[measurement.<channel>]` sections of options.toml, one per measured channel
//! ([`MEASURED_CHANNELS`]); a missing section or key is the ideal sensor (neutral value). Values
//! are given with units and converted to the channel's unit in the standard-channels CSV (deg,
//! Nm, g, deg/s, km/h: `channels::STANDARD_CHANNELS`), where the chain works.

pub mod sensor;

use crate::channels::{standard_unit, Channels};
use crate::datafile::{DataError, DataFile};
pub use sensor::{Biquad, Sensor, SensorSpec};

/// The channels a measurement chain can act on, and the units an options file may give their
/// offset, clip, quantisation and noise in (the first is the channel's CSV unit).
pub const MEASURED_CHANNELS: &[(&str, &[&str])] = &[
    ("steer_angle", &["deg", "rad"]),
    ("steer_torque", &["N*m"]),
    ("ay", &["g", "m/s^2"]),
    ("ax", &["g", "m/s^2"]),
    ("yaw_rate", &["deg/s", "rad/s"]),
    ("speed", &["km/h", "m/s"]),
    ("wheel_speed_fl", &["km/h", "m/s"]),
    ("wheel_speed_fr", &["km/h", "m/s"]),
    ("wheel_speed_rl", &["km/h", "m/s"]),
    ("wheel_speed_rr", &["km/h", "m/s"]),
];

/// SI value of one unit of a standard channel's CSV unit (deg → rad, g → m/s², ...): the one
/// table that turns options (SI) into the chain's units.
pub fn si_per_csv_unit(channel: &str) -> Option<f64> {
    Some(match standard_unit(channel)? {
        "deg" | "deg/s" => std::f64::consts::PI / 180.0,
        "Nm" => 1.0,
        "g" => crate::model::G,
        "km/h" => 1.0 / 3.6,
        _ => return None,
    })
}

/// Per-channel sensor specifications (channel name, spec in the channel's CSV unit).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeasurementOptions {
    pub channels: Vec<(String, SensorSpec)>,
}

impl MeasurementOptions {
    /// The spec of `channel` (ideal when not listed).
    pub fn get(&self, channel: &str) -> SensorSpec {
        self.channels
            .iter()
            .find(|(n, _)| n == channel)
            .map(|(_, s)| *s)
            .unwrap_or_default()
    }

    /// The spec of `channel`, to change in place (added as ideal when not listed). Panics for a
    /// channel outside [`MEASURED_CHANNELS`] (a programming error, not input).
    pub fn get_mut(&mut self, channel: &str) -> &mut SensorSpec {
        assert!(
            MEASURED_CHANNELS.iter().any(|(n, _)| *n == channel),
            "'{channel}' is not a measured channel"
        );
        if let Some(i) = self.channels.iter().position(|(n, _)| n == channel) {
            return &mut self.channels[i].1;
        }
        self.channels.push((channel.to_string(), SensorSpec::IDEAL));
        &mut self.channels.last_mut().unwrap().1
    }

    /// Whether every channel is ideal.
    pub fn is_ideal(&self) -> bool {
        self.channels.iter().all(|(_, s)| s.is_ideal())
    }

    /// The `[measurement.*]` sections of the options file at `path` (absent: ideal).
    pub fn load(path: &std::path::Path) -> Result<MeasurementOptions, DataError> {
        MeasurementOptions::from_file(&DataFile::read(path)?)
    }

    /// The `[measurement.*]` sections of an options file (absent: ideal). An unknown channel
    /// section is refused, naming the file and key.
    pub(crate) fn from_file(f: &DataFile) -> Result<MeasurementOptions, DataError> {
        let mut out = MeasurementOptions::default();
        let Some(section) = f.root.get("measurement").and_then(|v| v.as_table()) else {
            return Ok(out);
        };
        for name in section.keys() {
            if !MEASURED_CHANNELS.iter().any(|(n, _)| n == name) {
                return Err(DataError::Key {
                    file: f.path.clone(),
                    key: format!("measurement.{name}"),
                    message: format!(
                        "not a measured channel; expected one of {:?}",
                        MEASURED_CHANNELS
                            .iter()
                            .map(|(n, _)| *n)
                            .collect::<Vec<_>>()
                    ),
                });
            }
        }
        for (name, units) in MEASURED_CHANNELS {
            if !section.contains_key(*name) {
                continue;
            }
            let k = |key: &str| format!("measurement.{name}.{key}");
            // SI → the channel's CSV unit
            let u = si_per_csv_unit(name).expect("every measured channel is standard");
            let big = 1e6;
            let spec = SensorSpec {
                gain: f.scalar_or(&k("gain"), &["1"], -100.0, 100.0, 1.0)?,
                offset: f.scalar_or(&k("offset"), units, -big, big, 0.0)? / u,
                delay_s: f.scalar_or(&k("delay"), &["ms", "s"], 0.0, 1.0, 0.0)?,
                lag_s: f.scalar_or(&k("lag"), &["ms", "s"], 0.0, 10.0, 0.0)?,
                sample_hz: f
                    .has(&k("sample_rate"))
                    .then(|| f.scalar(&k("sample_rate"), &["Hz"], 1.0, 1e6))
                    .transpose()?,
                noise_sd: f.scalar_or(&k("noise"), units, 0.0, big, 0.0)? / u,
                clip: f
                    .has(&k("clip"))
                    .then(|| f.scalar(&k("clip"), units, 1e-12, big))
                    .transpose()?
                    .map(|c| c / u),
                quantum: f.scalar_or(&k("quantisation"), units, 0.0, big, 0.0)? / u,
            };
            out.channels.push((name.to_string(), spec));
        }
        Ok(out)
    }
}

/// The chain of every measured channel of a channels table, fed row by row.
#[derive(Debug, Clone)]
pub struct MeasurementChain {
    /// (column index, its sensor) for every non-ideal channel present in the table.
    sensors: Vec<(usize, Sensor)>,
}

impl MeasurementChain {
    /// A chain for rows laid out as `names`, fed every `dt` seconds. `seed` makes the noise
    /// repeatable; each channel draws from its own stream (seed and channel position).
    pub fn new(
        options: &MeasurementOptions,
        names: &[String],
        dt: f64,
        seed: u64,
    ) -> MeasurementChain {
        let mut sensors = Vec::new();
        for (k, (name, _)) in MEASURED_CHANNELS.iter().enumerate() {
            let spec = options.get(name);
            if spec.is_ideal() {
                continue;
            }
            if let Some(col) = names.iter().position(|n| n == name) {
                let stream = seed ^ (0x9E37_79B9_7F4A_7C15u64.wrapping_mul(k as u64 + 1));
                sensors.push((col, Sensor::new(spec, dt, stream)));
            }
        }
        MeasurementChain { sensors }
    }

    /// Replace the true values of `row` by their measured values.
    pub fn apply_row(&mut self, row: &mut [f64]) {
        for (col, sensor) in &mut self.sensors {
            row[*col] = sensor.step(row[*col]);
        }
    }

    /// The measured version of a whole table of true values sampled every `dt` seconds.
    pub fn apply_to(
        options: &MeasurementOptions,
        truth: &Channels,
        dt: f64,
        seed: u64,
    ) -> Channels {
        let mut chain = MeasurementChain::new(options, truth.names(), dt, seed);
        let mut out = truth.clone();
        for (col, sensor) in &mut chain.sensors {
            for v in out.column_mut(*col) {
                *v = sensor.step(*v);
            }
        }
        out
    }
}
