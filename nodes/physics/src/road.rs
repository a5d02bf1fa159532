//! The road under the car, as the model sees it: a height above the world's z = 0 plane at a
//! world (x, y) [m]. Flat by default; a track crate can implement [`Road`] for bumps, elevation and
//! banking (the model takes the vertical only; the normal is taken as +z).

/// Road height query. Must be deterministic (same point, same answer).
pub trait Road {
    /// Road surface height [m] at world (x, y) [m].
    fn height(&self, x: f64, y: f64) -> f64;
}

/// A flat road at z = 0.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FlatRoad;

impl Road for FlatRoad {
    fn height(&self, _x: f64, _y: f64) -> f64 {
        0.0
    }
}

/// Any closure `Fn(x, y) -> height` is a road (handy for bumps in tests).
impl<F: Fn(f64, f64) -> f64> Road for F {
    fn height(&self, x: f64, y: f64) -> f64 {
        self(x, y)
    }
}
