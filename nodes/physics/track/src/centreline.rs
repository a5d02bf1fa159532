//! The centreline pre-sampled into arrays at load time, and the two queries every other part
//! is built on: the point at (s, offset) and the projection of a point onto the line.
//!
//! Between samples the line is the cubic Hermite curve through the two sample positions with
//! the two sample headings as tangents (C¹ along the lap), so lap distance and lateral offset
//! are continuous functions of position — no steps in road height at sample boundaries.
//! Curvature is carried per interval from the exact segment geometry (linear in s).

use crate::geometry::{Pose, Segment};
use crate::grid::Grid;

/// Dense samples of the centreline. Interval `i` runs from sample `i` to sample `i + 1`.
#[derive(Debug, Clone)]
pub struct Centreline {
    pub(crate) s: Vec<f64>,
    pub(crate) x: Vec<f64>,
    pub(crate) y: Vec<f64>,
    /// Unwrapped heading, rad, and its cosine and sine (filled by `build_index`).
    pub(crate) heading: Vec<f64>,
    cos_h: Vec<f64>,
    sin_h: Vec<f64>,
    /// Curvature at the start and end of each interval, 1/m.
    pub(crate) k_a: Vec<f64>,
    pub(crate) k_b: Vec<f64>,
    pub(crate) closed: bool,
    pub(crate) length_m: f64,
    pub(crate) grid: Option<Grid>,
    /// A local (hinted) projection further than this from the line, m, is re-checked globally.
    pub(crate) accept_radius_m: f64,
}

/// Result of projecting a point onto the centreline.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Foot {
    pub s_m: f64,
    pub offset_m: f64,
    pub heading_rad: f64,
    pub curvature_1pm: f64,
}

impl Centreline {
    /// Samples `segments` from `start`, each segment split into equal steps of at most
    /// `spacing_m` (so segment ends are samples).
    pub fn from_segments(segments: &[Segment], start: Pose, spacing_m: f64, closed: bool) -> Self {
        let mut c = Centreline {
            s: vec![0.0],
            x: vec![start.x_m],
            y: vec![start.y_m],
            heading: vec![start.heading_rad],
            cos_h: Vec::new(),
            sin_h: Vec::new(),
            k_a: Vec::new(),
            k_b: Vec::new(),
            closed,
            length_m: 0.0,
            grid: None,
            accept_radius_m: f64::INFINITY,
        };
        let mut seg_start = start;
        for seg in segments {
            let n = (seg.length_m / spacing_m).ceil().max(1.0) as usize;
            let mut p = seg_start;
            let s0 = *c.s.last().unwrap();
            for j in 0..n {
                let u0 = seg.length_m * j as f64 / n as f64;
                let u1 = seg.length_m * (j + 1) as f64 / n as f64;
                p = seg.advance(&seg_start, &p, u0, u1);
                c.k_a.push(seg.curvature_at(u0));
                c.k_b.push(seg.curvature_at(u1));
                c.s.push(s0 + u1);
                c.x.push(p.x_m);
                c.y.push(p.y_m);
                c.heading.push(p.heading_rad);
            }
            seg_start = p;
        }
        c.length_m = *c.s.last().unwrap();
        c
    }

    /// Builds the tangent tables and the spatial index; call once after the samples are final.
    pub(crate) fn build_index(&mut self) {
        self.cos_h = self.heading.iter().map(|h| h.cos()).collect();
        self.sin_h = self.heading.iter().map(|h| h.sin()).collect();
        self.grid = Some(Grid::build(self));
    }

    /// The pose at the last sample (for closure checks).
    pub fn end_pose(&self) -> Pose {
        let n = self.s.len() - 1;
        Pose {
            x_m: self.x[n],
            y_m: self.y[n],
            heading_rad: self.heading[n],
        }
    }

    pub(crate) fn intervals(&self) -> usize {
        self.s.len() - 1
    }

    /// Hermite point c(t) and derivative dc/dt on interval `i`.
    #[inline]
    pub(crate) fn eval(&self, i: usize, t: f64) -> (f64, f64, f64, f64, f64, f64) {
        let h = self.s[i + 1] - self.s[i];
        let (x0, y0, x1, y1) = (self.x[i], self.y[i], self.x[i + 1], self.y[i + 1]);
        let (tx0, ty0) = (h * self.cos_h[i], h * self.sin_h[i]);
        let (tx1, ty1) = (h * self.cos_h[i + 1], h * self.sin_h[i + 1]);
        let (t2, t3) = (t * t, t * t * t);
        let (h00, h10, h01, h11) = (
            2.0 * t3 - 3.0 * t2 + 1.0,
            t3 - 2.0 * t2 + t,
            -2.0 * t3 + 3.0 * t2,
            t3 - t2,
        );
        let (d00, d10, d01, d11) = (
            6.0 * t2 - 6.0 * t,
            3.0 * t2 - 4.0 * t + 1.0,
            -6.0 * t2 + 6.0 * t,
            3.0 * t2 - 2.0 * t,
        );
        let (e00, e10, e01, e11) = (
            12.0 * t - 6.0,
            6.0 * t - 4.0,
            -12.0 * t + 6.0,
            6.0 * t - 2.0,
        );
        (
            h00 * x0 + h10 * tx0 + h01 * x1 + h11 * tx1,
            h00 * y0 + h10 * ty0 + h01 * y1 + h11 * ty1,
            d00 * x0 + d10 * tx0 + d01 * x1 + d11 * tx1,
            d00 * y0 + d10 * ty0 + d01 * y1 + d11 * ty1,
            e00 * x0 + e10 * tx0 + e01 * x1 + e11 * tx1,
            e00 * y0 + e10 * ty0 + e01 * y1 + e11 * ty1,
        )
    }

    /// Lap distance folded into the track: wrapped on a circuit, clamped on a strip.
    #[inline]
    pub fn wrap_s(&self, s_m: f64) -> f64 {
        if self.closed {
            let w = s_m.rem_euclid(self.length_m);
            if w >= self.length_m {
                0.0
            } else {
                w
            }
        } else {
            s_m.clamp(0.0, self.length_m)
        }
    }

    /// Interval containing lap distance `s_m` and the parameter in it. O(1) for the nearly
    /// uniform sampling (a guess from s, then a short walk), O(log n) worst case.
    pub(crate) fn interval_at_s(&self, s_m: f64) -> (usize, f64) {
        let s = self.wrap_s(s_m);
        let n = self.intervals();
        let mut i = ((s / self.length_m) * n as f64) as usize;
        i = i.min(n - 1);
        let mut steps = 0;
        while steps < 8 && i > 0 && self.s[i] > s {
            i -= 1;
            steps += 1;
        }
        while steps < 8 && i + 1 < n && self.s[i + 1] < s {
            i += 1;
            steps += 1;
        }
        if self.s[i] > s || self.s[i + 1] < s {
            i = self
                .s
                .partition_point(|&v| v <= s)
                .saturating_sub(1)
                .min(n - 1);
        }
        let h = self.s[i + 1] - self.s[i];
        (i, ((s - self.s[i]) / h).clamp(0.0, 1.0))
    }

    /// Centre-line point moved `offset_m` to the left, and the heading (wrapped to (−π, π]).
    pub fn point_at(&self, s_m: f64, offset_m: f64) -> (f64, f64, f64) {
        let (i, t) = self.interval_at_s(s_m);
        let (cx, cy, dx, dy, _, _) = self.eval(i, t);
        let norm = (dx * dx + dy * dy).sqrt();
        let (nx, ny) = (-dy / norm, dx / norm);
        (cx + offset_m * nx, cy + offset_m * ny, dy.atan2(dx))
    }

    /// Curvature, 1/m, of the centreline at `s_m`.
    pub fn curvature_at(&self, s_m: f64) -> f64 {
        let (i, t) = self.interval_at_s(s_m);
        self.k_a[i] + t * (self.k_b[i] - self.k_a[i])
    }

    fn next(&self, i: usize) -> Option<usize> {
        if i + 1 < self.intervals() {
            Some(i + 1)
        } else if self.closed {
            Some(0)
        } else {
            None
        }
    }

    fn prev(&self, i: usize) -> Option<usize> {
        if i > 0 {
            Some(i - 1)
        } else if self.closed {
            Some(self.intervals() - 1)
        } else {
            None
        }
    }

    /// Squared distance from (px, py) to the chord of interval `i`, and the chord parameter.
    #[inline]
    pub(crate) fn chord_dist2(&self, i: usize, px: f64, py: f64) -> (f64, f64) {
        let (x0, y0) = (self.x[i], self.y[i]);
        let (ex, ey) = (self.x[i + 1] - x0, self.y[i + 1] - y0);
        let len2 = ex * ex + ey * ey;
        let t = if len2 > 0.0 {
            (((px - x0) * ex + (py - y0) * ey) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (qx, qy) = (x0 + t * ex - px, y0 + t * ey - py);
        (qx * qx + qy * qy, t)
    }

    /// Foot of the perpendicular from (px, py) on the curve, starting at interval `i` and
    /// walking to neighbours at most `max_moves` times. `None` if the walk did not settle.
    pub(crate) fn refine(&self, mut i: usize, px: f64, py: f64, max_moves: usize) -> Option<Foot> {
        let mut t = self.chord_dist2(i, px, py).1;
        let mut came_from: Option<usize> = None;
        for _ in 0..=max_moves {
            for _ in 0..8 {
                let (cx, cy, dx, dy, ex, ey) = self.eval(i, t);
                let (rx, ry) = (cx - px, cy - py);
                let f = rx * dx + ry * dy;
                let fp = dx * dx + dy * dy + rx * ex + ry * ey;
                let step = if fp > 1e-12 {
                    f / fp
                } else {
                    f / (dx * dx + dy * dy)
                };
                t -= step;
                if !(-0.5..=1.5).contains(&t) || step.abs() < 1e-12 {
                    break;
                }
            }
            if t < 0.0 {
                match self.prev(i) {
                    Some(j) if Some(j) != came_from => {
                        came_from = Some(i);
                        i = j;
                        t = 1.0;
                        continue;
                    }
                    _ => t = 0.0,
                }
            } else if t > 1.0 {
                match self.next(i) {
                    Some(j) if Some(j) != came_from => {
                        came_from = Some(i);
                        i = j;
                        t = 0.0;
                        continue;
                    }
                    _ => t = 1.0,
                }
            }
            return Some(self.foot(i, t, px, py));
        }
        None
    }

    fn foot(&self, i: usize, t: f64, px: f64, py: f64) -> Foot {
        let (cx, cy, dx, dy, _, _) = self.eval(i, t);
        let norm = (dx * dx + dy * dy).sqrt();
        let offset = ((px - cx) * -dy + (py - cy) * dx) / norm;
        let s = self.s[i] + t * (self.s[i + 1] - self.s[i]);
        Foot {
            s_m: if self.closed && s >= self.length_m {
                s - self.length_m
            } else {
                s
            },
            offset_m: offset,
            heading_rad: dy.atan2(dx),
            curvature_1pm: self.k_a[i] + t * (self.k_b[i] - self.k_a[i]),
        }
    }

    /// Projection of (px, py): with a hint (a previous lap distance) a local walk from there,
    /// accepted when it lands within `accept_radius_m`; otherwise (or without a hint) the
    /// spatial grid finds the nearest interval. Allocation-free.
    pub(crate) fn project(&self, px: f64, py: f64, hint_s_m: Option<f64>) -> Foot {
        if let Some(h) = hint_s_m {
            if h.is_finite() {
                let (i, _) = self.interval_at_s(h);
                if let Some(f) = self.refine(i, px, py, 64) {
                    if f.offset_m.abs() <= self.accept_radius_m {
                        return f;
                    }
                }
            }
        }
        let i = self
            .grid
            .as_ref()
            .map(|g| g.nearest_interval(self, px, py))
            .unwrap_or(0);
        self.refine(i, px, py, 16)
            .unwrap_or_else(|| self.foot(i, self.chord_dist2(i, px, py).1, px, py))
    }
}
