//! A projector as a pinhole with a shifted lens: framebuffer pixel ↔ ray in the rig frame.
//!
//! Pixel coordinates are continuous: `x` ∈ [0, width] to the right and `y` ∈ [0, height]
//! downwards across the framebuffer the PC sends, so pixel (i, j) has its centre at
//! (i + 0.5, j + 0.5). The lens is a pinhole: throw ratio = throw distance / image width on a
//! flat screen square to the optical axis. The lens offset moves the image off the optical axis
//! (short-throw projectors put the whole image above the axis when standing on a table).

use nalgebra::{Point3, Rotation3, Vector3};

/// How the projector body hangs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mount {
    /// Standing upright (on a table): the image lies above the lens axis for a positive offset.
    Table,
    /// Hung upside down (rolled 180° about its optical axis): the image lies below the axis.
    Inverted,
}

/// One projector: pose, panel and lens.
#[derive(Debug, Clone, PartialEq)]
pub struct Projector {
    /// Name, used as the MPCDI region id.
    pub name: String,
    /// Optical centre of the lens in the rig frame (m).
    pub position: Point3<f64>,
    /// Body orientation (rig frame ← body frame, body x = optical axis forward, y left, z up
    /// as for an upright projector): yaw about z (positive left), then pitch about y (positive
    /// nose down, ISO 8855), then roll about x (positive left side up). The 180° of an inverted
    /// mount is *not* in here: see `mount`.
    pub orientation: Rotation3<f64>,
    /// Native panel resolution (px).
    pub width: u32,
    /// (px)
    pub height: u32,
    /// Throw distance / image width (flat screen square to the axis), > 0.
    pub throw_ratio: f64,
    /// Image centre above the optical axis, in image heights, in the upright body frame.
    pub lens_offset_v: f64,
    /// Image centre right of the optical axis, in image widths, in the upright body frame.
    pub lens_offset_h: f64,
    /// How the body hangs.
    pub mount: Mount,
    /// The projector's own 180° image rotation (the "ceiling" menu setting): the framebuffer's
    /// top-left pixel is shown at the top left again when hung upside down.
    pub ceiling_mode: bool,
}

impl Projector {
    /// Tangent per image width (horizontal): 1 / throw ratio.
    fn k_h(&self) -> f64 {
        1.0 / self.throw_ratio
    }

    /// Tangent per image height (vertical): (height / width) / throw ratio (square pixels).
    fn k_v(&self) -> f64 {
        f64::from(self.height) / f64::from(self.width) / self.throw_ratio
    }

    /// Framebuffer coordinates → panel coordinates (undoes or applies the ceiling rotation;
    /// the map is its own inverse).
    fn to_panel(&self, x: f64, y: f64) -> (f64, f64) {
        if self.ceiling_mode {
            (f64::from(self.width) - x, f64::from(self.height) - y)
        } else {
            (x, y)
        }
    }

    /// Direction (not normalised; forward component 1 in the body frame) of the ray through
    /// continuous framebuffer pixel coordinates (x, y), in the rig frame.
    pub fn ray_direction(&self, x: f64, y: f64) -> Vector3<f64> {
        let (xp, yp) = self.to_panel(x, y);
        // Tangents right and up in the upright lens frame.
        let right = (xp / f64::from(self.width) - 0.5 + self.lens_offset_h) * self.k_h();
        let up = (0.5 - yp / f64::from(self.height) + self.lens_offset_v) * self.k_v();
        let body = match self.mount {
            Mount::Table => Vector3::new(1.0, -right, up),
            // Rolled 180° about the optical axis: right ↦ left, up ↦ down.
            Mount::Inverted => Vector3::new(1.0, right, -up),
        };
        self.orientation * body
    }

    /// The framebuffer coordinates whose ray passes through `p`, or `None` when `p` is behind
    /// the lens. The result may lie outside [0, width] × [0, height] (not lit by this projector).
    pub fn project(&self, p: &Point3<f64>) -> Option<(f64, f64)> {
        let d = self.orientation.inverse() * (p - self.position);
        if d.x <= 0.0 {
            return None;
        }
        let (left, up) = match self.mount {
            Mount::Table => (d.y / d.x, d.z / d.x),
            Mount::Inverted => (-d.y / d.x, -d.z / d.x),
        };
        let right = -left;
        let xp = (right / self.k_h() + 0.5 - self.lens_offset_h) * f64::from(self.width);
        let yp = (0.5 + self.lens_offset_v - up / self.k_v()) * f64::from(self.height);
        Some(self.to_panel(xp, yp))
    }

    /// Whether continuous framebuffer coordinates fall on the panel.
    pub fn on_panel(&self, x: f64, y: f64) -> bool {
        x >= 0.0 && x <= f64::from(self.width) && y >= 0.0 && y <= f64::from(self.height)
    }

    /// Horizontal distance of x from the nearer side edge of the image (px).
    pub fn side_edge_distance(&self, x: f64) -> f64 {
        x.min(f64::from(self.width) - x)
    }
}

/// Body orientation from yaw (positive left), pitch (positive nose down) and roll (positive left
/// side up), applied in that order (z, then the new y, then the new x), all in radians.
pub fn orientation_ypr(yaw: f64, pitch: f64, roll: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), yaw)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), pitch)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), roll)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn centre() -> Projector {
        Projector {
            name: "centre".into(),
            position: Point3::new(0.774, 0.0, 1.24),
            orientation: orientation_ypr(0.0, 0.0, 0.0),
            width: 1280,
            height: 800,
            throw_ratio: 0.5,
            lens_offset_v: 0.645,
            lens_offset_h: 0.0,
            mount: Mount::Inverted,
            ceiling_mode: true,
        }
    }

    #[test]
    fn image_centre_ray_by_hand() {
        // Hand: vertical tangent per image height = (800/1280)/0.5 = 1.25. Inverted, the image
        // centre lies 0.645 image heights *below* the axis: tangent −0.645·1.25 = −0.80625,
        // straight ahead horizontally.
        let d = centre().ray_direction(640.0, 400.0);
        assert!((d - Vector3::new(1.0, 0.0, -0.80625)).norm() < 1e-12, "{d}");
        // Top edge: (0.5 − 0.645)·1.25 = −0.18125; left edge: tangent 0.5/0.5 = 1 to the left.
        let d = centre().ray_direction(0.0, 0.0);
        assert!((d - Vector3::new(1.0, 1.0, -0.18125)).norm() < 1e-12, "{d}");
    }

    #[test]
    fn upside_down_without_ceiling_mode_turns_the_picture_over() {
        // Without the projector's own rotation, framebuffer row 0 lands at the bottom of the
        // picture and column 0 on the right (seen from behind the projector).
        let p = Projector {
            ceiling_mode: false,
            ..centre()
        };
        let d = p.ray_direction(0.0, 0.0);
        assert!(
            (d - Vector3::new(1.0, -1.0, -1.43125)).norm() < 1e-12,
            "{d}"
        );
    }

    #[test]
    fn project_inverts_ray_direction() {
        for mount in [Mount::Table, Mount::Inverted] {
            for ceiling_mode in [false, true] {
                let p = Projector {
                    mount,
                    ceiling_mode,
                    orientation: orientation_ypr(0.7, 0.1, -0.05),
                    lens_offset_h: 0.03,
                    ..centre()
                };
                for (x, y) in [(0.0, 0.0), (100.5, 700.25), (1280.0, 800.0), (640.0, 13.0)] {
                    let q = p.position + 2.3 * p.ray_direction(x, y);
                    let (xb, yb) = p.project(&q).unwrap();
                    assert!(
                        (xb - x).abs() < 1e-9 && (yb - y).abs() < 1e-9,
                        "{mount:?} {x} {y}"
                    );
                }
                assert!(p
                    .project(&(p.position - p.ray_direction(10.0, 10.0)))
                    .is_none());
            }
        }
    }

    #[test]
    fn yaw_turns_left() {
        // Yaw +90° about z turns the optical axis from +x to +y (left).
        let r = orientation_ypr(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
        assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-12);
        // Pitch +90° (nose down) turns it to −z.
        let r = orientation_ypr(0.0, std::f64::consts::FRAC_PI_2, 0.0);
        assert!((r * Vector3::x() + Vector3::z()).norm() < 1e-12);
    }
}
