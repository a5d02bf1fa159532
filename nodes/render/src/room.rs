//! The room: the eye, the screen and the projectors, and the per-pixel geometry between them.

use nalgebra::{Point3, Vector3};

use crate::cylinder::Cylinder;
use crate::projector::Projector;

/// How overlaps are blended (see `blend`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlendSettings {
    /// Width of the crossfade ramp inwards from each side edge, in image widths.
    pub ramp_width_image_fraction: f64,
    /// Power-law display gamma used to encode the alpha maps (light = signal^gamma).
    pub gamma: f64,
    /// Bits per value of the alpha and beta maps: 8 or 16.
    pub bit_depth: u8,
    /// Whether to export black-level lift (MPCDI beta maps).
    pub black_level_lift: bool,
    /// A projector's black as a fraction of its white, in linear light.
    pub black_level_fraction: f64,
}

/// The eye, the screen and the projectors, in the rig frame (m; x forward, y left, z up).
#[derive(Debug, Clone, PartialEq)]
pub struct Room {
    /// The design eye point (m).
    pub eye: Point3<f64>,
    /// Horizontal field of view from the eye that must be covered (rad), centred on the
    /// screen's centre azimuth.
    pub field_of_view: f64,
    /// The projection surface.
    pub screen: Cylinder,
    /// The projectors, in the order of the channels (regions).
    pub projectors: Vec<Projector>,
    /// Blend settings.
    pub blend: BlendSettings,
}

impl Room {
    /// Loads and validates a screen file (see `screen_file`).
    pub fn load(path: &std::path::Path) -> Result<Room, crate::ScreenFileError> {
        crate::screen_file::load(path)
    }

    /// Where the ray of projector `k` through continuous framebuffer coordinates (x, y) meets
    /// the screen, or `None` if it misses the screen's height or arc.
    pub fn screen_point(&self, k: usize, x: f64, y: f64) -> Option<Point3<f64>> {
        let p = &self.projectors[k];
        self.screen.hit_screen(&p.position, &p.ray_direction(x, y))
    }

    /// Azimuth of a point seen from the eye, relative to the screen's centre azimuth (rad,
    /// positive left).
    pub fn eye_azimuth(&self, p: &Point3<f64>) -> f64 {
        let d = p - self.eye;
        crate::cylinder::wrap_pi(d.y.atan2(d.x) - self.screen.azimuth_centre)
    }

    /// The screen point seen from the eye at an azimuth (rad, relative to the screen's centre
    /// azimuth, positive left) and at height `z` (m): where the eye's horizontal ray at that
    /// azimuth meets the cylinder, at height z.
    pub fn field_point(&self, eye_azimuth: f64, z: f64) -> Option<Point3<f64>> {
        let a = self.screen.azimuth_centre + eye_azimuth;
        let (_, p) = self
            .screen
            .intersect_inside(&self.eye, &Vector3::new(a.cos(), a.sin(), 0.0))?;
        Some(Point3::new(p.x, p.y, z))
    }

    /// The projectors that light a screen point, with the framebuffer coordinates there.
    pub fn covering(&self, p: &Point3<f64>) -> Vec<(usize, f64, f64)> {
        self.projectors
            .iter()
            .enumerate()
            .filter_map(|(k, proj)| {
                let (x, y) = proj.project(p)?;
                proj.on_panel(x, y).then_some((k, x, y))
            })
            .collect()
    }

    /// The first sample of the field of view (eye azimuth in rad, height in m) that no
    /// projector lights, sampling `per_deg` azimuths per degree across the field (ends
    /// included) and `n_z` heights from the lower to the upper edge (ends included).
    pub fn coverage_gap(&self, per_deg: f64, n_z: usize) -> Option<(f64, f64)> {
        let n_az = (self.field_of_view.to_degrees() * per_deg).ceil().max(1.0) as usize;
        let n_z = n_z.max(2);
        for i in 0..=n_az {
            let az = -0.5 * self.field_of_view + self.field_of_view * i as f64 / n_az as f64;
            for j in 0..n_z {
                let z = self.screen.z_bottom
                    + (self.screen.z_top - self.screen.z_bottom) * j as f64 / (n_z - 1) as f64;
                let covered = self
                    .field_point(az, z)
                    .map(|p| !self.covering(&p).is_empty());
                if covered != Some(true) {
                    return Some((az, z));
                }
            }
        }
        None
    }
}
