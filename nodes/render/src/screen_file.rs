//! The screen file (TOML): eye, screen cylinder, projectors and blend settings, every value with
//! its unit in the key's name. `load` parses and validates it into a [`Room`]; any problem is a
//! [`ScreenFileError`] naming the file, the key, the unit and what was expected. The example is
//! `rig/screen-f312-room.toml`, where each value's source is given.

use std::path::Path;

use nalgebra::Point3;
use serde::Deserialize;

use crate::cylinder::Cylinder;
use crate::error::ScreenFileError;
use crate::projector::{orientation_ypr, Mount, Projector};
use crate::room::{BlendSettings, Room};

/// The file as written (units in the key names).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScreenFile {
    eye: EyeToml,
    screen: ScreenToml,
    blend: BlendToml,
    projector: Vec<ProjectorToml>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EyeToml {
    position_m: [f64; 3],
    field_of_view_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScreenToml {
    axis_xy_m: [f64; 2],
    radius_m: f64,
    bottom_z_m: f64,
    height_m: f64,
    centre_azimuth_deg: f64,
    arc_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BlendToml {
    ramp_width_image_fraction: f64,
    gamma: f64,
    alpha_bit_depth: u8,
    black_level_lift: bool,
    black_level_fraction: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProjectorToml {
    name: String,
    position_m: [f64; 3],
    yaw_deg: f64,
    pitch_deg: f64,
    roll_deg: f64,
    resolution_px: [u32; 2],
    throw_ratio: f64,
    lens_offset_v_image_heights: f64,
    lens_offset_h_image_widths: f64,
    mount: MountToml,
    ceiling_mode: bool,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
enum MountToml {
    Table,
    Inverted,
}

/// Field-of-view samples per degree and per 0.8 m of height used by the coverage check at load.
const COVERAGE_SAMPLES_PER_DEG: f64 = 2.0;
const COVERAGE_SAMPLES_HEIGHT: usize = 41;

/// Reads, parses and validates a screen file.
pub fn load(path: &Path) -> Result<Room, ScreenFileError> {
    let text = std::fs::read_to_string(path).map_err(|e| ScreenFileError {
        file: path.to_path_buf(),
        key: None,
        line: None,
        message: format!("cannot read the screen file: {e}"),
    })?;
    parse(path, &text)
}

/// Parses and validates screen-file text; `path` is only used in errors.
pub fn parse(path: &Path, text: &str) -> Result<Room, ScreenFileError> {
    let file: ScreenFile = toml::from_str(text).map_err(|e| ScreenFileError {
        file: path.to_path_buf(),
        key: None,
        line: e.span().map(|s| text[..s.start].matches('\n').count() + 1),
        message: format!(
            "{} (every key, with its unit in its name, is listed in rig/screen-f312-room.toml)",
            e.message().trim_end()
        ),
    })?;
    let check = Check { path, text };
    let room = file.validate(&check)?;
    if let Some(gap) = room.coverage_gap(COVERAGE_SAMPLES_PER_DEG, COVERAGE_SAMPLES_HEIGHT) {
        return Err(check.err(
            "projector",
            format!(
                "the projectors leave a gap in the field of view: the screen point at azimuth \
                 {:.2}° from the eye (positive left), {:.3} m above the floor is lit by none of \
                 them; expected every point within ±{:.1}° and the screen's height covered",
                gap.0.to_degrees(),
                gap.1,
                0.5 * room.field_of_view.to_degrees()
            ),
        ));
    }
    Ok(room)
}

/// Error helpers that know the file (and find a key's line).
struct Check<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Check<'_> {
    fn err(&self, key: &str, message: String) -> ScreenFileError {
        let last = key.rsplit('.').next().unwrap_or(key);
        let line = self
            .text
            .lines()
            .position(|l| {
                l.trim_start().starts_with(&format!("{last} "))
                    || l.trim_start().starts_with(&format!("{last}="))
            })
            .map(|i| i + 1);
        ScreenFileError {
            file: self.path.to_path_buf(),
            key: Some(key.to_string()),
            line,
            message,
        }
    }

    /// A finite number in [min, max] (inclusive unless `open`), with the unit and the reason.
    fn range(
        &self,
        key: &str,
        v: f64,
        unit: &str,
        min: f64,
        max: f64,
        expected: &str,
    ) -> Result<f64, ScreenFileError> {
        if !v.is_finite() || v < min || v > max {
            return Err(self.err(key, format!("{v} {unit}: expected {expected}")));
        }
        Ok(v)
    }

    fn positive(
        &self,
        key: &str,
        v: f64,
        unit: &str,
        expected: &str,
    ) -> Result<f64, ScreenFileError> {
        if !v.is_finite() || v <= 0.0 {
            return Err(self.err(key, format!("{v} {unit}: expected {expected}")));
        }
        Ok(v)
    }

    fn finite(&self, key: &str, v: &[f64], unit: &str) -> Result<(), ScreenFileError> {
        if v.iter().any(|x| !x.is_finite()) {
            return Err(self.err(key, format!("{v:?} {unit}: expected finite numbers")));
        }
        Ok(())
    }
}

impl ScreenFile {
    fn validate(&self, c: &Check) -> Result<Room, ScreenFileError> {
        c.finite("eye.position_m", &self.eye.position_m, "m")?;
        let fov = c.range(
            "eye.field_of_view_deg",
            self.eye.field_of_view_deg,
            "deg",
            1e-3,
            359.0,
            "a horizontal field of view in (0, 359] deg",
        )?;
        let s = &self.screen;
        c.finite("screen.axis_xy_m", &s.axis_xy_m, "m")?;
        let radius = c.positive(
            "screen.radius_m",
            s.radius_m,
            "m",
            "a cylinder radius > 0 m",
        )?;
        let bottom = c.range(
            "screen.bottom_z_m",
            s.bottom_z_m,
            "m",
            -1e3,
            1e3,
            "the lower edge's height above the floor in m",
        )?;
        let height = c.positive("screen.height_m", s.height_m, "m", "a screen height > 0 m")?;
        let centre = c.range(
            "screen.centre_azimuth_deg",
            s.centre_azimuth_deg,
            "deg",
            -360.0,
            360.0,
            "an azimuth in [−360, 360] deg",
        )?;
        let arc = c.range(
            "screen.arc_deg",
            s.arc_deg,
            "deg",
            1e-3,
            359.0,
            "an arc about the axis in (0, 359] deg",
        )?;
        let eye = Point3::from(self.eye.position_m);
        let screen = Cylinder {
            axis_x: s.axis_xy_m[0],
            axis_y: s.axis_xy_m[1],
            radius,
            z_bottom: bottom,
            z_top: bottom + height,
            azimuth_centre: centre.to_radians(),
            arc: arc.to_radians(),
        };
        let ex = eye.x - screen.axis_x;
        let ey = eye.y - screen.axis_y;
        if (ex * ex + ey * ey).sqrt() >= 0.999 * radius {
            return Err(c.err("eye.position_m", format!(
                "{:?} m is not inside the screen cylinder (radius {radius} m about {:?} m): expected the eye inside it",
                self.eye.position_m, s.axis_xy_m
            )));
        }
        let b = &self.blend;
        let blend = BlendSettings {
            ramp_width_image_fraction: c.range(
                "blend.ramp_width_image_fraction",
                b.ramp_width_image_fraction,
                "image widths",
                1e-3,
                0.5,
                "a fraction of the image width in (0, 0.5]",
            )?,
            gamma: c.range(
                "blend.gamma",
                b.gamma,
                "(power-law exponent)",
                1.0,
                3.0,
                "a display gamma in [1, 3], e.g. 2.2",
            )?,
            bit_depth: match b.alpha_bit_depth {
                8 | 16 => b.alpha_bit_depth,
                n => {
                    return Err(c.err(
                        "blend.alpha_bit_depth",
                        format!("{n} bits: expected 8 or 16 bits per alpha/beta value"),
                    ))
                }
            },
            black_level_lift: b.black_level_lift,
            black_level_fraction: c.range(
                "blend.black_level_fraction",
                b.black_level_fraction,
                "(of white, linear light)",
                0.0,
                0.2,
                "a black level in [0, 0.2] of white",
            )?,
        };
        if self.projector.is_empty() {
            return Err(c.err(
                "projector",
                "no [[projector]]: expected at least one".into(),
            ));
        }
        let mut projectors = Vec::new();
        for (i, p) in self.projector.iter().enumerate() {
            let k = |f: &str| format!("projector[{i}].{f}");
            if p.name.is_empty() || projectors.iter().any(|q: &Projector| q.name == p.name) {
                return Err(c.err(
                    &k("name"),
                    format!(
                        "{:?}: expected a non-empty name, unique among the projectors",
                        p.name
                    ),
                ));
            }
            c.finite(&k("position_m"), &p.position_m, "m")?;
            let yaw = c.range(
                &k("yaw_deg"),
                p.yaw_deg,
                "deg",
                -360.0,
                360.0,
                "a yaw in [−360, 360] deg",
            )?;
            let pitch = c.range(
                &k("pitch_deg"),
                p.pitch_deg,
                "deg",
                -89.0,
                89.0,
                "a pitch in [−89, 89] deg",
            )?;
            let roll = c.range(
                &k("roll_deg"),
                p.roll_deg,
                "deg",
                -180.0,
                180.0,
                "a roll in [−180, 180] deg",
            )?;
            let [w, h] = p.resolution_px;
            if w == 0 || h == 0 || w > 16384 || h > 16384 {
                return Err(c.err(
                    &k("resolution_px"),
                    format!("{w}×{h} px: expected a panel resolution in 1..=16384 px each way"),
                ));
            }
            let tr = c.range(
                &k("throw_ratio"),
                p.throw_ratio,
                "(throw distance / image width)",
                0.05,
                20.0,
                "a throw ratio in [0.05, 20]",
            )?;
            let ov = c.range(
                &k("lens_offset_v_image_heights"),
                p.lens_offset_v_image_heights,
                "image heights",
                -2.0,
                2.0,
                "a vertical lens offset in [−2, 2] image heights",
            )?;
            let oh = c.range(
                &k("lens_offset_h_image_widths"),
                p.lens_offset_h_image_widths,
                "image widths",
                -2.0,
                2.0,
                "a horizontal lens offset in [−2, 2] image widths",
            )?;
            let position = Point3::from(p.position_m);
            let (px, py) = (position.x - screen.axis_x, position.y - screen.axis_y);
            if (px * px + py * py).sqrt() >= radius {
                return Err(c.err(&k("position_m"), format!(
                    "{:?} m is not inside the screen cylinder (radius {radius} m): expected a projector inside it",
                    p.position_m
                )));
            }
            projectors.push(Projector {
                name: p.name.clone(),
                position,
                orientation: orientation_ypr(
                    yaw.to_radians(),
                    pitch.to_radians(),
                    roll.to_radians(),
                ),
                width: w,
                height: h,
                throw_ratio: tr,
                lens_offset_v: ov,
                lens_offset_h: oh,
                mount: match p.mount {
                    MountToml::Table => Mount::Table,
                    MountToml::Inverted => Mount::Inverted,
                },
                ceiling_mode: p.ceiling_mode,
            });
        }
        let room = Room {
            eye,
            field_of_view: fov.to_radians(),
            screen,
            projectors,
            blend,
        };
        // The field must lie on the screen: the eye's rays at ±fov/2 must meet the arc.
        for side in [-0.5, 0.5] {
            let a = screen.azimuth_centre + side * room.field_of_view;
            let p = room.field_point(side * room.field_of_view, screen.z_bottom);
            if p.map(|p| screen.relative_azimuth(&p).abs() > 0.5 * screen.arc + 1e-9)
                .unwrap_or(true)
            {
                return Err(c.err("screen.arc_deg", format!(
                    "{arc} deg: the eye's field of view reaches azimuth {:.2}°, beyond the screen's arc; expected an arc that holds the field",
                    a.to_degrees()
                )));
            }
        }
        Ok(room)
    }
}
