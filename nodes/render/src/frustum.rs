//! A channel's view frustum from the eye: what the renderer draws for one projector.
//!
//! Angles follow VESA MPCDI's `<frustum>` (degrees): yaw positive to the *right*, pitch positive
//! *up*, roll positive left side up; `left_deg`/`down_deg` are typically negative. The rig frame
//! has yaw positive to the left (ISO 8855), hence the sign flips in `basis`. The frustum is
//! asymmetric in general: the eye is not at the screen's mid height, and a channel's piece of
//! screen is not centred on its view direction.

use nalgebra::{Rotation3, Vector3};

/// An off-axis perspective frustum (angles in degrees, MPCDI conventions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frustum {
    /// View direction turned right of rig +x (deg).
    pub yaw_deg: f64,
    /// View direction raised above horizontal (deg).
    pub pitch_deg: f64,
    /// Roll about the view direction, left side up (deg).
    pub roll_deg: f64,
    /// Left edge, usually negative (deg).
    pub left_deg: f64,
    /// Right edge (deg).
    pub right_deg: f64,
    /// Top edge (deg).
    pub up_deg: f64,
    /// Bottom edge, usually negative (deg).
    pub down_deg: f64,
}

/// Normalised coordinates in a channel's rendered image: `u` from the left edge (0) to the
/// right edge (1), `v` from the top edge (0) to the bottom edge (1).
pub type ViewUv = (f64, f64);

impl Frustum {
    /// Rig frame ← view frame (view x forward, y left, z up).
    pub fn basis(&self) -> Rotation3<f64> {
        crate::projector::orientation_ypr(
            -self.yaw_deg.to_radians(),
            -self.pitch_deg.to_radians(),
            self.roll_deg.to_radians(),
        )
    }

    /// Tight frustum around a set of directions (rig frame) seen along the view direction
    /// given by yaw and pitch (deg, MPCDI signs), roll 0. Directions must lie in front (their
    /// forward component > 0); others are ignored. `None` when no direction is in front.
    pub fn bounding(
        yaw_deg: f64,
        pitch_deg: f64,
        dirs: impl Iterator<Item = Vector3<f64>>,
    ) -> Option<Frustum> {
        let mut f = Frustum {
            yaw_deg,
            pitch_deg,
            roll_deg: 0.0,
            left_deg: 0.0,
            right_deg: 0.0,
            up_deg: 0.0,
            down_deg: 0.0,
        };
        let inv = f.basis().inverse();
        let (mut l, mut r, mut d, mut u) =
            (f64::INFINITY, -f64::INFINITY, f64::INFINITY, -f64::INFINITY);
        for dir in dirs {
            let v = inv * dir;
            if v.x <= 0.0 {
                continue;
            }
            let th = -v.y / v.x;
            let tv = v.z / v.x;
            l = l.min(th);
            r = r.max(th);
            d = d.min(tv);
            u = u.max(tv);
        }
        if !l.is_finite() {
            return None;
        }
        f.left_deg = l.atan().to_degrees();
        f.right_deg = r.atan().to_degrees();
        f.down_deg = d.atan().to_degrees();
        f.up_deg = u.atan().to_degrees();
        Some(f)
    }

    /// The tangents of the left, right, down and up angles (the view plane at distance 1).
    pub(crate) fn tangents(&self) -> (f64, f64, f64, f64) {
        (
            self.left_deg.to_radians().tan(),
            self.right_deg.to_radians().tan(),
            self.down_deg.to_radians().tan(),
            self.up_deg.to_radians().tan(),
        )
    }

    /// Where a direction (rig frame) appears in the rendered image, or `None` behind the eye.
    /// Values outside [0, 1] are outside the frustum.
    pub fn project(&self, dir: &Vector3<f64>) -> Option<ViewUv> {
        let v = self.basis().inverse() * dir;
        if v.x <= 0.0 {
            return None;
        }
        let (tl, tr, td, tu) = self.tangents();
        let th = -v.y / v.x;
        let tv = v.z / v.x;
        Some(((th - tl) / (tr - tl), (tu - tv) / (tu - td)))
    }

    /// The direction (rig frame, forward component 1 in the view frame) shown at (u, v).
    pub fn unproject(&self, (u, v): ViewUv) -> Vector3<f64> {
        let (tl, tr, td, tu) = self.tangents();
        let th = tl + u * (tr - tl);
        let tv = tu - v * (tu - td);
        self.basis() * Vector3::new(1.0, -th, tv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signs_follow_mpcdi() {
        // Yaw +30° (MPCDI: to the right) looks towards rig −y; a direction straight along the
        // view axis lands mid-image of a symmetric frustum.
        let f = Frustum {
            yaw_deg: 30.0,
            pitch_deg: 0.0,
            roll_deg: 0.0,
            left_deg: -20.0,
            right_deg: 20.0,
            up_deg: 10.0,
            down_deg: -10.0,
        };
        let a = 30f64.to_radians();
        let (u, v) = f.project(&Vector3::new(a.cos(), -a.sin(), 0.0)).unwrap();
        assert!((u - 0.5).abs() < 1e-12 && (v - 0.5).abs() < 1e-12);
        // 20° further right is the right edge; 10° up is the top.
        let b = 50f64.to_radians();
        let (u, _) = f.project(&Vector3::new(b.cos(), -b.sin(), 0.0)).unwrap();
        assert!((u - 1.0).abs() < 1e-12);
        let dir = f.unproject((0.5, 0.0));
        assert!((dir.z / dir.xy().norm() - 10f64.to_radians().tan()).abs() < 1e-12);
    }

    #[test]
    fn bounding_is_tight_and_asymmetric() {
        // Directions at tangents 0.1 left, 0.3 right, 0.2 up, 0.05 down of straight ahead.
        let dirs = [
            Vector3::new(1.0, 0.1, 0.2),
            Vector3::new(1.0, -0.3, -0.05),
            Vector3::new(1.0, 0.0, 0.0),
        ];
        let f = Frustum::bounding(0.0, 0.0, dirs.into_iter()).unwrap();
        assert!((f.left_deg - (-0.1f64).atan().to_degrees()).abs() < 1e-12);
        assert!((f.right_deg - 0.3f64.atan().to_degrees()).abs() < 1e-12);
        assert!((f.up_deg - 0.2f64.atan().to_degrees()).abs() < 1e-12);
        assert!((f.down_deg - (-0.05f64).atan().to_degrees()).abs() < 1e-12);
        for d in dirs {
            let (u, v) = f.project(&d).unwrap();
            assert!((-1e-12..=1.0 + 1e-12).contains(&u) && (-1e-12..=1.0 + 1e-12).contains(&v));
            let back = f.unproject((u, v));
            assert!((back / back.x - d / d.x).norm() < 1e-12);
        }
    }
}
