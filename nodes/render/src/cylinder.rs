//! The screen: a section of a vertical circular cylinder, seen from inside.
//!
//! Frame: the rig frame (metres; x forward, y left, z up, see `screen_file`). Azimuths are
//! measured about the cylinder's axis from +x towards +y (left), in radians.

use nalgebra::{Point3, Vector3};

/// A vertical cylinder section: the projection surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    /// Where the axis meets the floor plane z = 0 (m); the axis is vertical.
    pub axis_x: f64,
    /// (m)
    pub axis_y: f64,
    /// Radius (m), > 0.
    pub radius: f64,
    /// Height of the screen's lower edge above the floor (m).
    pub z_bottom: f64,
    /// Height of the screen's upper edge above the floor (m), > `z_bottom`.
    pub z_top: f64,
    /// Azimuth of the middle of the arc about the axis (rad, from +x towards +y).
    pub azimuth_centre: f64,
    /// Angular width of the arc about the axis (rad), in (0, 2π).
    pub arc: f64,
}

impl Cylinder {
    /// Where a ray from inside the cylinder meets the infinite cylinder going forwards: the ray
    /// parameter `t` (in units of `dir`'s length) and the point. `None` for a vertical ray or an
    /// origin outside the cylinder (then the forward hit is not the inner surface).
    ///
    /// Solves |o_h + t·d_h − c|² = R² for the larger root: from inside, that is the one hit in
    /// front of the origin (the smaller root is behind it).
    pub fn intersect_inside(
        &self,
        origin: &Point3<f64>,
        dir: &Vector3<f64>,
    ) -> Option<(f64, Point3<f64>)> {
        let ox = origin.x - self.axis_x;
        let oy = origin.y - self.axis_y;
        let a = dir.x * dir.x + dir.y * dir.y;
        if a <= 0.0 {
            return None;
        }
        let b = ox * dir.x + oy * dir.y;
        let c = ox * ox + oy * oy - self.radius * self.radius;
        if c > 0.0 {
            return None;
        }
        // a t² + 2 b t + c = 0, c ≤ 0 so the discriminant is ≥ 0 and the larger root ≥ 0.
        let disc = (b * b - a * c).max(0.0);
        let t = (-b + disc.sqrt()) / a;
        Some((t, origin + dir * t))
    }

    /// Azimuth of a point about the axis, relative to the arc's centre, in (−π, π] (rad).
    pub fn relative_azimuth(&self, p: &Point3<f64>) -> f64 {
        let az = (p.y - self.axis_y).atan2(p.x - self.axis_x);
        wrap_pi(az - self.azimuth_centre)
    }

    /// Whether a point on the cylinder lies within the screen's height and arc.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        p.z >= self.z_bottom
            && p.z <= self.z_top
            && self.relative_azimuth(p).abs() <= 0.5 * self.arc
    }

    /// The point of the screen surface at an azimuth relative to the arc's centre (rad) and a
    /// height above the floor (m).
    pub fn point_at(&self, relative_azimuth: f64, z: f64) -> Point3<f64> {
        let az = self.azimuth_centre + relative_azimuth;
        Point3::new(
            self.axis_x + self.radius * az.cos(),
            self.axis_y + self.radius * az.sin(),
            z,
        )
    }

    /// Where the ray meets the screen itself (inside its height and arc), if it does.
    pub fn hit_screen(&self, origin: &Point3<f64>, dir: &Vector3<f64>) -> Option<Point3<f64>> {
        let (_, p) = self.intersect_inside(origin, dir)?;
        self.contains(&p).then_some(p)
    }
}

/// An angle wrapped to (−π, π].
pub fn wrap_pi(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut w = a.rem_euclid(two_pi);
    if w > std::f64::consts::PI {
        w -= two_pi;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn screen() -> Cylinder {
        Cylinder {
            axis_x: 0.0,
            axis_y: 0.0,
            radius: 1.6,
            z_bottom: 0.28,
            z_top: 1.08,
            azimuth_centre: 0.0,
            arc: 117f64.to_radians(),
        }
    }

    #[test]
    fn ray_from_the_axis_hits_at_the_radius() {
        // From the axis any horizontal ray travels exactly R to the wall.
        let s = screen();
        let o = Point3::new(0.0, 0.0, 0.7);
        let d = Vector3::new(30f64.to_radians().cos(), 30f64.to_radians().sin(), 0.0);
        let (t, p) = s.intersect_inside(&o, &d).unwrap();
        assert!((t - 1.6).abs() < 1e-12);
        assert!((s.relative_azimuth(&p) - 30f64.to_radians()).abs() < 1e-12);
        assert!(s.contains(&p));
    }

    #[test]
    fn off_axis_ray_hits_where_pythagoras_says() {
        // From (0.774, 0) straight along +x: the wall is at x = R = 1.6, so t = 0.826.
        // Along +y from there: y = sqrt(R² − 0.774²) = sqrt(2.56 − 0.599076) = 1.400330...
        let s = screen();
        let o = Point3::new(0.774, 0.0, 1.24);
        let (t, p) = s
            .intersect_inside(&o, &Vector3::new(1.0, 0.0, -0.5))
            .unwrap();
        assert!((t - 0.826).abs() < 1e-12);
        assert!((p.z - (1.24 - 0.413)).abs() < 1e-12);
        let (t, _) = s
            .intersect_inside(&o, &Vector3::new(0.0, 1.0, 0.0))
            .unwrap();
        assert!((t - 1.960_924f64.sqrt()).abs() < 1e-9);
        // Outside the arc (behind the driver) and above the top edge: not on the screen.
        assert!(s.hit_screen(&o, &Vector3::new(-1.0, 0.0, 0.0)).is_none());
        assert!(s.hit_screen(&o, &Vector3::new(1.0, 0.0, 0.0)).is_none());
        // Outside the cylinder: no inner hit.
        assert!(s
            .intersect_inside(&Point3::new(2.0, 0.0, 0.5), &Vector3::x())
            .is_none());
    }
}
