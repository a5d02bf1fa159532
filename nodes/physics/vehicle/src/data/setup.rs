//! `setup.toml`: the top file of a vehicle directory. It names the other files (relative paths) and
//! holds the static setup and the range of the kinematics tables.

use super::q;
use crate::units::{Dim, RawQuantity, SourceFile};
use crate::LoadError;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};
use toml::Spanned;

#[derive(Deserialize)]
struct RawFiles {
    hardpoints: Spanned<String>,
    masses: Spanned<String>,
    springs: Spanned<String>,
    dampers: Spanned<String>,
    anti_roll_bars: Spanned<String>,
    aero: Spanned<String>,
    steering: Spanned<String>,
    tyre_front: Spanned<String>,
    tyre_rear: Spanned<String>,
    /// Files of other crates (brakes, powertrain, model options, ...), by name.
    #[serde(flatten)]
    /// (Plain strings: serde cannot carry spans through `flatten`.)
    other: BTreeMap<String, String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStatic {
    camber_front: RawQuantity,
    camber_rear: RawQuantity,
    toe_front: RawQuantity,
    toe_rear: RawQuantity,
    ride_height_front: RawQuantity,
    ride_height_rear: RawQuantity,
    brake_front_fraction: RawQuantity,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawKinematics {
    wheel_travel_min: RawQuantity,
    wheel_travel_max: RawQuantity,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    name: String,
    files: RawFiles,
    #[serde(rename = "static")]
    static_: RawStatic,
    kinematics: RawKinematics,
}

/// Paths of the vehicle's data files, resolved against the vehicle directory.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleFiles {
    pub setup: PathBuf,
    pub hardpoints: PathBuf,
    pub masses: PathBuf,
    pub springs: PathBuf,
    pub dampers: PathBuf,
    pub anti_roll_bars: PathBuf,
    pub aero: PathBuf,
    pub steering: PathBuf,
    /// TNO .tir file of the front tyre (loaded by rigsim-tyre, not here).
    pub tyre_front: PathBuf,
    /// TNO .tir file of the rear tyre.
    pub tyre_rear: PathBuf,
    /// Further files named in `[files]` for other crates (e.g. `brakes`, `powertrain`), resolved
    /// against the directory; not read here.
    pub other: BTreeMap<String, PathBuf>,
}

/// Static setup in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticSetup {
    /// Expected static camber (rad, negative = top of the wheel toward the car), checked against the
    /// hardpoints; (front, rear).
    pub camber_rad: [f64; 2],
    /// Static toe (rad, positive = toe-in), applied to the wheel at zero travel; (front, rear).
    pub toe_in_rad: [f64; 2],
    /// Static ride heights, m; (front, rear). Used for the aero map at static.
    pub ride_height_m: [f64; 2],
    /// Front share of the braking force, 0..1 (only for the anti-dive figure).
    pub brake_front_fraction: f64,
}

/// The whole `setup.toml`.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    pub name: String,
    pub files: VehicleFiles,
    pub static_setup: StaticSetup,
    /// Wheel-travel range of the K&C tables, m (min < 0 < max).
    pub wheel_travel_range_m: (f64, f64),
}

impl Setup {
    pub(crate) fn load(dir: &Path, file: &SourceFile) -> Result<Self, LoadError> {
        let raw: Raw = file.parse()?;
        let path = |key: &str, s: &Spanned<String>| -> Result<PathBuf, LoadError> {
            let p = Path::new(s.get_ref());
            let inside = !p.as_os_str().is_empty()
                && p.components().all(|c| matches!(c, Component::Normal(_)));
            if !inside {
                return Err(file.error(
                    &format!("files.{key}"),
                    Some(s.span()),
                    "expected a relative path inside the vehicle directory",
                ));
            }
            Ok(dir.join(p))
        };
        let f = &raw.files;
        let files = VehicleFiles {
            setup: file.path.clone(),
            hardpoints: path("hardpoints", &f.hardpoints)?,
            masses: path("masses", &f.masses)?,
            springs: path("springs", &f.springs)?,
            dampers: path("dampers", &f.dampers)?,
            anti_roll_bars: path("anti_roll_bars", &f.anti_roll_bars)?,
            aero: path("aero", &f.aero)?,
            steering: path("steering", &f.steering)?,
            tyre_front: path("tyre_front", &f.tyre_front)?,
            tyre_rear: path("tyre_rear", &f.tyre_rear)?,
            other: f
                .other
                .iter()
                .map(|(k, v)| {
                    let p = Path::new(v);
                    if p.as_os_str().is_empty()
                        || !p.components().all(|c| matches!(c, Component::Normal(_)))
                    {
                        return Err(file.error_at_key(
                            &format!("files.{k}"),
                            "expected a relative path inside the vehicle directory",
                        ));
                    }
                    Ok((k.clone(), dir.join(p)))
                })
                .collect::<Result<_, LoadError>>()?,
        };
        let s = &raw.static_;
        let camber = (-0.15, 0.05);
        let toe = (-0.05, 0.05);
        let rh = (0.0, 0.15);
        let k = &raw.kinematics;
        let travel_min = q(
            file,
            "kinematics",
            "wheel_travel_min",
            &k.wheel_travel_min,
            Dim::Length,
            (-0.15, -0.005),
        )?;
        let travel_max = q(
            file,
            "kinematics",
            "wheel_travel_max",
            &k.wheel_travel_max,
            Dim::Length,
            (0.005, 0.15),
        )?;
        Ok(Self {
            name: raw.name,
            files,
            static_setup: StaticSetup {
                camber_rad: [
                    q(
                        file,
                        "static",
                        "camber_front",
                        &s.camber_front,
                        Dim::Angle,
                        camber,
                    )?,
                    q(
                        file,
                        "static",
                        "camber_rear",
                        &s.camber_rear,
                        Dim::Angle,
                        camber,
                    )?,
                ],
                toe_in_rad: [
                    q(file, "static", "toe_front", &s.toe_front, Dim::Angle, toe)?,
                    q(file, "static", "toe_rear", &s.toe_rear, Dim::Angle, toe)?,
                ],
                ride_height_m: [
                    q(
                        file,
                        "static",
                        "ride_height_front",
                        &s.ride_height_front,
                        Dim::Length,
                        rh,
                    )?,
                    q(
                        file,
                        "static",
                        "ride_height_rear",
                        &s.ride_height_rear,
                        Dim::Length,
                        rh,
                    )?,
                ],
                brake_front_fraction: q(
                    file,
                    "static",
                    "brake_front_fraction",
                    &s.brake_front_fraction,
                    Dim::Fraction,
                    (0.0, 1.0),
                )?,
            },
            wheel_travel_range_m: (travel_min, travel_max),
        })
    }
}
