//! `dampers.toml`: linear damper coefficients along the damper (front) / coil-over (rear) axis.

use super::q;
use crate::units::{Dim, RawQuantity, SourceFile};
use crate::LoadError;
use serde::Deserialize;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxle {
    coefficient: RawQuantity,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    front: RawAxle,
    rear: RawAxle,
}

/// Linear dampers: force (N) = coefficient x damper (not wheel) velocity.
#[derive(Debug, Clone, PartialEq)]
pub struct Dampers {
    /// Front damper coefficient, N*s/m along the damper.
    pub front_n_s_per_m: f64,
    /// Rear damper coefficient, N*s/m along the coil-over.
    pub rear_n_s_per_m: f64,
}

impl Dampers {
    pub(crate) fn load(file: &SourceFile) -> Result<Self, LoadError> {
        let raw: Raw = file.parse()?;
        let range = (100.0, 100_000.0);
        Ok(Self {
            front_n_s_per_m: q(
                file,
                "front",
                "coefficient",
                &raw.front.coefficient,
                Dim::Damping,
                range,
            )?,
            rear_n_s_per_m: q(
                file,
                "rear",
                "coefficient",
                &raw.rear.coefficient,
                Dim::Damping,
                range,
            )?,
        })
    }
}
