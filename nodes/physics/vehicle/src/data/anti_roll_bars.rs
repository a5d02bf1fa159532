//! `anti_roll_bars.toml`: anti-roll bars as axle roll stiffness (the thesis's rotational axle springs).

use super::q;
use crate::units::{Dim, RawQuantity, SourceFile};
use crate::LoadError;
use serde::Deserialize;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxle {
    roll_stiffness: RawQuantity,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTarget {
    front_roll_stiffness_fraction: RawQuantity,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    front: RawAxle,
    rear: RawAxle,
    target: RawTarget,
}

/// Anti-roll bars: roll moment (N*m) per body roll angle (rad) of each axle.
#[derive(Debug, Clone, PartialEq)]
pub struct AntiRollBars {
    /// Front bar roll stiffness, N*m/rad of body roll.
    pub front_n_m_per_rad: f64,
    /// Rear bar roll stiffness, N*m/rad of body roll.
    pub rear_n_m_per_rad: f64,
    /// The setup sheet's intended front share of total roll stiffness (springs + bars), 0..1.
    pub target_front_fraction: f64,
}

impl AntiRollBars {
    pub(crate) fn load(file: &SourceFile) -> Result<Self, LoadError> {
        let raw: Raw = file.parse()?;
        let range = (0.0, 1.0e7);
        Ok(Self {
            front_n_m_per_rad: q(
                file,
                "front",
                "roll_stiffness",
                &raw.front.roll_stiffness,
                Dim::RotStiffness,
                range,
            )?,
            rear_n_m_per_rad: q(
                file,
                "rear",
                "roll_stiffness",
                &raw.rear.roll_stiffness,
                Dim::RotStiffness,
                range,
            )?,
            target_front_fraction: q(
                file,
                "target",
                "front_roll_stiffness_fraction",
                &raw.target.front_roll_stiffness_fraction,
                Dim::Fraction,
                (0.0, 1.0),
            )?,
        })
    }
}
