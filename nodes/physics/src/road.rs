//! The road under the car, as the model sees it: a height above the world's z = 0 plane at a
//! world (x, y) [m] and the surface normal there. Flat by default; a track crate can implement
//! [`Road`] for bumps, elevation and banking. The model loads each tyre along the normal and
//! keeps its forces in the road plane (model/mod.rs, contact frame), so grade and banking act
//! through the normal's tilt.

/// Baseline of the default normal's forward differences [m]: about a quarter of the F312 tyre's
/// contact-patch length (≈ 0.2 m), over which the footprint averages the surface anyway.
pub const NORMAL_BASELINE_M: f64 = 0.05;

/// Road height query. Must be deterministic (same point, same answer).
pub trait Road {
    /// Road surface height [m] at world (x, y) [m].
    fn height(&self, x: f64, y: f64) -> f64;

    /// Road height [m] and unit surface normal (world axes, z > 0) at world (x, y) [m]: what
    /// the model asks once per contact per step. The default takes the normal from forward
    /// differences of [`height`](Road::height) over [`NORMAL_BASELINE_M`] (two more height
    /// queries): grade, banking and crossfall tilt it; a level surface (flat road, the top of a
    /// kerb or plank) leaves it exactly +z. A road that knows its normal (the track crate's
    /// `RoadSample::normal`) should override this and save the two queries.
    fn sample(&self, x: f64, y: f64) -> (f64, [f64; 3]) {
        let h0 = self.height(x, y);
        let d = NORMAL_BASELINE_M;
        let gx = (self.height(x + d, y) - h0) / d;
        let gy = (self.height(x, y + d) - h0) / d;
        if gx == 0.0 && gy == 0.0 {
            return (h0, [0.0, 0.0, 1.0]);
        }
        let k = 1.0 / (gx * gx + gy * gy + 1.0).sqrt();
        (h0, [-gx * k, -gy * k, k])
    }
}

/// A flat road at z = 0.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FlatRoad;

impl Road for FlatRoad {
    fn height(&self, _x: f64, _y: f64) -> f64 {
        0.0
    }
    fn sample(&self, _x: f64, _y: f64) -> (f64, [f64; 3]) {
        (0.0, [0.0, 0.0, 1.0])
    }
}

/// Any closure `Fn(x, y) -> height` is a road (handy for bumps in tests); its normal is the
/// default finite-difference one.
impl<F: Fn(f64, f64) -> f64> Road for F {
    fn height(&self, x: f64, y: f64) -> f64 {
        self(x, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plane z = a·x + b·y has the normal (−a, −b, 1)/√(a² + b² + 1) (gradient of z − a·x −
    /// b·y); forward differences are exact on a plane, so the default matches it to rounding.
    #[test]
    fn default_normal_of_a_plane_is_exact() {
        let (a, b) = (0.05, -0.08); // 5 % grade, 8 % crossfall
        let plane = move |x: f64, y: f64| 1.0 + a * x + b * y;
        let (h, n) = plane.sample(3.0, -2.0);
        assert!((h - (1.0 + 3.0 * a - 2.0 * b)).abs() < 1e-12);
        let k = (a * a + b * b + 1.0f64).sqrt();
        let want = [-a / k, -b / k, 1.0 / k];
        for i in 0..3 {
            assert!((n[i] - want[i]).abs() < 1e-9, "{n:?} vs {want:?}");
        }
        assert_eq!(FlatRoad.sample(7.0, 1.0), (0.0, [0.0, 0.0, 1.0]));
    }
}
