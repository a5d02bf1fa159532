//! `springs.toml`: front rotational (torsion) spring on the rocker axis, rear coil-over.

use super::q;
use crate::units::{Dim, RawQuantity, SourceFile};
use crate::LoadError;
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpring {
    kind: Spanned<String>,
    rate: RawQuantity,
    rate_min: Option<RawQuantity>,
    rate_max: Option<RawQuantity>,
    rate_step: Option<RawQuantity>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    front: RawSpring,
    rear: RawSpring,
}

/// One axle's spring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spring {
    /// Torsion spring about the rocker axis: torque (N*m) per rocker rotation (rad).
    Rotational { rate_n_m_per_rad: f64 },
    /// Coil spring along the coil-over: force (N) per compression (m).
    Linear { rate_n_per_m: f64 },
}

/// The two axles' springs.
#[derive(Debug, Clone, PartialEq)]
pub struct Springs {
    pub front: Spring,
    pub rear: Spring,
}

fn load_one(file: &SourceFile, axle: &str, raw: &RawSpring) -> Result<Spring, LoadError> {
    let (dim, range) = match raw.kind.get_ref().as_str() {
        "rotational" => (Dim::RotStiffness, (1.0, 1.0e5)),
        "linear" => (Dim::LinStiffness, (1.0e3, 1.0e7)),
        other => {
            return Err(file.error(
                &format!("{axle}.kind"),
                Some(raw.kind.span()),
                format!("spring kind `{other}` unknown; expected \"rotational\" or \"linear\""),
            ))
        }
    };
    let rate = q(file, axle, "rate", &raw.rate, dim, range)?;
    let min = raw
        .rate_min
        .as_ref()
        .map(|r| q(file, axle, "rate_min", r, dim, range))
        .transpose()?;
    let max = raw
        .rate_max
        .as_ref()
        .map(|r| q(file, axle, "rate_max", r, dim, range))
        .transpose()?;
    let step = raw
        .rate_step
        .as_ref()
        .map(|r| q(file, axle, "rate_step", r, dim, range))
        .transpose()?;
    let key = format!("{axle}.rate");
    if let (Some(lo), Some(hi)) = (min, max) {
        if rate < lo * (1.0 - 1e-9) || rate > hi * (1.0 + 1e-9) {
            return Err(file.error(
                &key,
                Some(raw.rate.value.span()),
                "rate outside the [rate_min, rate_max] range of available springs",
            ));
        }
        if let Some(st) = step {
            let n = (rate - lo) / st;
            if (n - n.round()).abs() > 1e-6 {
                return Err(file.error(
                    &key,
                    Some(raw.rate.value.span()),
                    "rate is not rate_min + a whole number of rate_step (no such spring)",
                ));
            }
        }
    }
    Ok(match dim {
        Dim::RotStiffness => Spring::Rotational {
            rate_n_m_per_rad: rate,
        },
        _ => Spring::Linear { rate_n_per_m: rate },
    })
}

impl Springs {
    pub(crate) fn load(file: &SourceFile) -> Result<Self, LoadError> {
        let raw: Raw = file.parse()?;
        Ok(Self {
            front: load_one(file, "front", &raw.front)?,
            rear: load_one(file, "rear", &raw.rear)?,
        })
    }
}
