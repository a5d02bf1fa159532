//! `steering.toml`: rack and pinion.

use super::q;
use crate::units::{Dim, RawQuantity, SourceFile};
use crate::LoadError;
use serde::Deserialize;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    pinion_pitch_diameter: RawQuantity,
    rack_travel_max: RawQuantity,
}

/// Rack-and-pinion steering. Rack travel (m) = `pinion_radius_m()` x steering-wheel angle (rad);
/// positive rack travel moves the rack to +y (left) and steers left.
#[derive(Debug, Clone, PartialEq)]
pub struct Steering {
    /// Pinion pitch ("primitive") diameter, m.
    pub pinion_pitch_diameter_m: f64,
    /// Largest rack travel either way from centre, m (the steering lock).
    pub rack_travel_max_m: f64,
}

impl Steering {
    /// Rack travel per radian of steering wheel, m/rad (half the pitch diameter).
    pub fn pinion_radius_m(&self) -> f64 {
        0.5 * self.pinion_pitch_diameter_m
    }

    pub(crate) fn load(file: &SourceFile) -> Result<Self, LoadError> {
        let raw: Raw = file.parse()?;
        Ok(Self {
            pinion_pitch_diameter_m: q(
                file,
                "",
                "pinion_pitch_diameter",
                &raw.pinion_pitch_diameter,
                Dim::Length,
                (0.005, 0.05),
            )?,
            rack_travel_max_m: q(
                file,
                "",
                "rack_travel_max",
                &raw.rack_travel_max,
                Dim::Length,
                (0.005, 0.08),
            )?,
        })
    }
}
