//! The car as the driver sees it, loaded from a vehicle directory: the eye point, the nose and
//! the front wheels, all in the body frame (ISO 8855, x forward, y left, z up, m; origin the CG,
//! the reference point of `VehicleState::position_m`).
//!
//! Only the eye and the nose come from `cockpit.toml`; the wheels' centres, spin and kingpin
//! axes are the hardpoints' (`rigsim_vehicle::Vehicle::corner_geometry`), the tyre's size is its
//! `.tir` file's, and the CG is the masses file's, so no number is kept twice.

use std::path::Path;

use nalgebra::{Point3, Translation3, Unit, Vector3};
use rigsim_vehicle::{Corner, LoadError, Vehicle};
use serde::Deserialize;

/// The file as written (vehicle frame, units in the key names).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CockpitFile {
    eye: EyeToml,
    nose_section: Vec<NoseSectionToml>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EyeToml {
    position_vehicle_m: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct NoseSectionToml {
    x_m: f64,
    half_width_m: f64,
    bottom_z_m: f64,
    top_z_m: f64,
}

/// One cross-section of the nose loft, body frame (m): flat top and underside, vertical sides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoseSection {
    pub x_m: f64,
    pub half_width_m: f64,
    pub bottom_z_m: f64,
    pub top_z_m: f64,
}

/// One front wheel at the design position (no steer, no suspension travel), body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheel {
    /// Wheel centre (m).
    pub centre_m: Point3<f64>,
    /// Unit spin axis pointing outboard (static toe and camber included).
    pub spin_axis: Unit<Vector3<f64>>,
    /// The steer (kingpin) axis: through the lower and upper ball joints (m).
    pub kingpin_lower_m: Point3<f64>,
    pub kingpin_upper_m: Point3<f64>,
    /// Tyre free radius (m), the `.tir` file's `UNLOADED_RADIUS`.
    pub radius_m: f64,
    /// Tyre section width (m), `WIDTH`.
    pub width_m: f64,
    /// Rim radius (m), `RIM_RADIUS`.
    pub rim_radius_m: f64,
}

/// What `scene::car` draws, body frame.
#[derive(Debug, Clone, PartialEq)]
pub struct CarGeometry {
    /// The driver's design eye point (m): the origin of the eye frame.
    pub eye_m: Point3<f64>,
    /// Front left, front right.
    pub front_wheels: [Wheel; 2],
    /// From the cockpit forward to the tip, x increasing.
    pub nose: Vec<NoseSection>,
}

impl CarGeometry {
    /// Loads `vehicle_dir/cockpit.toml` and the vehicle directory it belongs to. Errors name the
    /// file, the key and the unit.
    pub fn load(vehicle_dir: &Path) -> Result<CarGeometry, LoadError> {
        let vehicle = Vehicle::load(vehicle_dir)?;
        let src = rigsim_vehicle::units::SourceFile::read(&vehicle_dir.join("cockpit.toml"))?;
        let file: CockpitFile = src.parse()?;
        let cg = vehicle.frame_refs().cg_vehicle(vehicle.masses.cg_height_m);
        let body = |p: Vector3<f64>| Point3::from(p - cg);
        let tyre = rigsim_tyre::Tyre::from_file(&vehicle.setup.files.tyre_front).map_err(|e| {
            LoadError {
                file: vehicle.setup.files.tyre_front.clone(),
                key: None,
                line: None,
                message: e.to_string(),
            }
        })?;
        let p = &tyre.p;
        let wheel = |c: Corner| {
            let g = vehicle.corner_geometry(c);
            Wheel {
                centre_m: body(g.wheel_centre_m),
                spin_axis: Unit::new_normalize(g.spin_axis),
                kingpin_lower_m: body(g.lower_ball_joint_m),
                kingpin_upper_m: body(g.upper_ball_joint_m),
                radius_m: p.UNLOADED_RADIUS,
                width_m: p.WIDTH,
                rim_radius_m: p.RIM_RADIUS,
            }
        };
        let e = file.eye.position_vehicle_m;
        if e.iter().any(|v| !v.is_finite()) || !(0.3..=1.5).contains(&e[2]) || e[0] > 0.0 {
            return Err(src.error_at_key(
                "eye.position_vehicle_m",
                format!(
                    "{e:?} m: expected the eye behind the front axle (x ≤ 0 m) and 0.3–1.5 m \
                     above the ground (vehicle frame)"
                ),
            ));
        }
        let mut nose = Vec::new();
        for (i, s) in file.nose_section.iter().enumerate() {
            let key = |k: &str| format!("nose_section[{i}].{k}");
            let bad = |k: &str, m: String| LoadError {
                file: src.path.clone(),
                key: Some(key(k)),
                line: line_in_array_table(&src.text, "nose_section", i, k),
                message: m,
            };
            if !(s.half_width_m > 0.0 && s.half_width_m < 1.0) {
                return Err(bad(
                    "half_width_m",
                    format!("{} m: expected 0–1 m", s.half_width_m),
                ));
            }
            if !(s.bottom_z_m >= 0.0 && s.top_z_m > s.bottom_z_m && s.top_z_m < 1.5) {
                return Err(bad(
                    "top_z_m",
                    format!(
                        "bottom {} m, top {} m: expected 0 ≤ bottom_z_m < top_z_m < 1.5 m",
                        s.bottom_z_m, s.top_z_m
                    ),
                ));
            }
            if let Some(prev) = file.nose_section.get(i.wrapping_sub(1)) {
                if s.x_m.partial_cmp(&prev.x_m) != Some(std::cmp::Ordering::Greater) {
                    return Err(bad(
                        "x_m",
                        format!(
                            "{} m: expected the sections in order, x increasing (the one before \
                             is at {} m)",
                            s.x_m, prev.x_m
                        ),
                    ));
                }
            }
            let b = body(Vector3::new(s.x_m, 0.0, s.bottom_z_m));
            nose.push(NoseSection {
                x_m: b.x,
                half_width_m: s.half_width_m,
                bottom_z_m: b.z,
                top_z_m: s.top_z_m - cg.z,
            });
        }
        if nose.len() < 2 {
            return Err(src.error_at_key(
                "nose_section",
                format!(
                    "{} [[nose_section]] tables: expected at least 2",
                    nose.len()
                ),
            ));
        }
        Ok(CarGeometry {
            eye_m: body(Vector3::from(e)),
            front_wheels: [wheel(Corner::FL), wheel(Corner::FR)],
            nose,
        })
    }

    /// Body ← rig: the rig frame (screen file; fixed to the monocoque, same axes as the body)
    /// placed so that the rig's design eye `rig_eye_m` is this car's eye.
    pub fn body_from_rig(&self, rig_eye_m: &Point3<f64>) -> Translation3<f64> {
        Translation3::from(self.eye_m - rig_eye_m)
    }
}

/// 1-based line of `key = ` in the `index`-th `[[table]]` of `text`.
fn line_in_array_table(text: &str, table: &str, index: usize, key: &str) -> Option<usize> {
    let header = format!("[[{table}]]");
    let mut seen = 0;
    let mut inside = false;
    for (n, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.starts_with('[') {
            inside = t == header && {
                seen += 1;
                seen == index + 1
            };
        } else if inside
            && t.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        {
            return Some(n + 1);
        }
    }
    None
}
