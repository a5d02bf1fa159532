//! Per-pixel geometry of one projector: where each pixel's ray meets the screen, the channel's
//! view frustum from the eye, and the warp map (projector pixel → rendered-view coordinate).
//!
//! The renderer draws each channel as an ordinary perspective view from the eye through the
//! channel's frustum; the projector pixel (i, j) then shows the rendered image at
//! `warp[(i, j)]`, so that the light it throws on the screen comes from the right direction
//! as seen from the eye. Maps are row-major, row 0 at the top of the framebuffer, sampled at
//! pixel centres (i + 0.5, j + 0.5).

use nalgebra::{Point3, Vector3};

use crate::frustum::{Frustum, ViewUv};
use crate::room::Room;

/// Where each pixel centre's ray meets the screen (`None`: off the screen), row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenPoints {
    /// (px)
    pub width: u32,
    /// (px)
    pub height: u32,
    /// Rig frame (m).
    pub points: Vec<Option<Point3<f64>>>,
}

impl ScreenPoints {
    /// Traces every pixel centre of projector `k`.
    pub fn trace(room: &Room, k: usize) -> ScreenPoints {
        let p = &room.projectors[k];
        let mut points = Vec::with_capacity(p.width as usize * p.height as usize);
        for j in 0..p.height {
            for i in 0..p.width {
                points.push(room.screen_point(k, f64::from(i) + 0.5, f64::from(j) + 0.5));
            }
        }
        ScreenPoints {
            width: p.width,
            height: p.height,
            points,
        }
    }

    /// The point of pixel (i, j).
    pub fn at(&self, i: u32, j: u32) -> Option<Point3<f64>> {
        self.points[(j * self.width + i) as usize]
    }
}

/// The channel's frustum from the eye: level (pitch 0, roll 0), turned to the middle of the
/// azimuths its projector lights on the screen, and just wide enough to hold every lit pixel's
/// direction from the eye. Asymmetric vertically unless the eye is at the screen's mid height.
/// `None` if the projector lights no screen at all.
pub fn channel_frustum(room: &Room, points: &ScreenPoints) -> Option<Frustum> {
    let lit = || points.points.iter().flatten();
    let (mut lo, mut hi) = (f64::INFINITY, -f64::INFINITY);
    for p in lit() {
        let a = room.eye_azimuth(p);
        lo = lo.min(a);
        hi = hi.max(a);
    }
    if !lo.is_finite() {
        return None;
    }
    // Rig azimuth (positive left) → MPCDI yaw (positive right).
    let yaw_deg = -(room.screen.azimuth_centre + 0.5 * (lo + hi)).to_degrees();
    Frustum::bounding(yaw_deg, 0.0, lit().map(|p| p - room.eye))
}

/// Warp map: for each projector pixel, the normalised (u, v) of the channel's rendered image it
/// must show (u right, v down, both in [0, 1]); NaN for pixels off the screen (they show black).
#[derive(Debug, Clone, PartialEq)]
pub struct WarpMap {
    /// (px)
    pub width: u32,
    /// (px)
    pub height: u32,
    /// Row-major (u, v).
    pub uv: Vec<[f32; 2]>,
}

impl WarpMap {
    /// The warp of one projector through its channel's frustum.
    pub fn compute(room: &Room, points: &ScreenPoints, frustum: &Frustum) -> WarpMap {
        let uv = points
            .points
            .iter()
            .map(|p| match p.and_then(|p| frustum.project(&(p - room.eye))) {
                Some((u, v)) => [u as f32, v as f32],
                None => [f32::NAN; 2],
            })
            .collect();
        WarpMap {
            width: points.width,
            height: points.height,
            uv,
        }
    }

    /// Bilinear interpolation at continuous framebuffer coordinates (pixel centres at +0.5);
    /// `None` outside the pixel centres' span or next to an off-screen pixel.
    pub fn sample(&self, x: f64, y: f64) -> Option<ViewUv> {
        let (fx, fy) = (x - 0.5, y - 0.5);
        if fx < 0.0 || fy < 0.0 || fx > f64::from(self.width - 1) || fy > f64::from(self.height - 1)
        {
            return None;
        }
        let i0 = (fx.floor() as u32).min(self.width.saturating_sub(2));
        let j0 = (fy.floor() as u32).min(self.height.saturating_sub(2));
        let (tx, ty) = (fx - f64::from(i0), fy - f64::from(j0));
        let g = |i: u32, j: u32| self.uv[(j * self.width + i) as usize];
        let c = [g(i0, j0), g(i0 + 1, j0), g(i0, j0 + 1), g(i0 + 1, j0 + 1)];
        if c.iter().any(|q| q[0].is_nan() || q[1].is_nan()) {
            return None;
        }
        let lerp = |n: usize| {
            let top = f64::from(c[0][n]) * (1.0 - tx) + f64::from(c[1][n]) * tx;
            let bottom = f64::from(c[2][n]) * (1.0 - tx) + f64::from(c[3][n]) * tx;
            top * (1.0 - ty) + bottom * ty
        };
        Some((lerp(0), lerp(1)))
    }

    /// Inverse warp: the continuous framebuffer coordinates whose interpolated warp is `target`
    /// (to 1e-6 px), found by Newton's method from the nearest of a coarse grid of pixels.
    /// `None` if no pixel of this projector shows `target`.
    pub fn inverse(&self, target: ViewUv) -> Option<(f64, f64)> {
        let step = 8;
        let mut best: Option<(f64, f64, f64)> = None;
        for j in (0..self.height).step_by(step) {
            for i in (0..self.width).step_by(step) {
                let q = self.uv[(j * self.width + i) as usize];
                if q[0].is_nan() {
                    continue;
                }
                let d = (f64::from(q[0]) - target.0).powi(2) + (f64::from(q[1]) - target.1).powi(2);
                if best.is_none_or(|b| d < b.2) {
                    best = Some((f64::from(i) + 0.5, f64::from(j) + 0.5, d));
                }
            }
        }
        let (mut x, mut y, _) = best?;
        for _ in 0..50 {
            let (u, v) = self.sample(x, y)?;
            let (ru, rv) = (target.0 - u, target.1 - v);
            let h = 0.25;
            let (ux, vx) = self.sample(x + h, y).or_else(|| {
                self.sample(x - h, y)
                    .map(|(a, b)| (2.0 * u - a, 2.0 * v - b))
            })?;
            let (uy, vy) = self.sample(x, y + h).or_else(|| {
                self.sample(x, y - h)
                    .map(|(a, b)| (2.0 * u - a, 2.0 * v - b))
            })?;
            let (a, b, c, d) = ((ux - u) / h, (uy - u) / h, (vx - v) / h, (vy - v) / h);
            let det = a * d - b * c;
            if det.abs() < 1e-18 {
                return None;
            }
            let dx = (d * ru - b * rv) / det;
            let dy = (-c * ru + a * rv) / det;
            x += dx;
            y += dy;
            if dx.abs() < 1e-6 && dy.abs() < 1e-6 {
                return self.sample(x, y).map(|_| (x, y));
            }
        }
        None
    }
}

/// The direction from the eye to a screen point.
pub fn eye_direction(room: &Room, p: &Point3<f64>) -> Vector3<f64> {
    p - room.eye
}
