//! Plane curves of the centreline: straights, circular arcs and clothoids (curvature linear in
//! arc length), and the biarc that closes a loop. Pure maths, SI units, headings in rad
//! counter-clockwise from +x, curvature in 1/m with positive = left.

use std::f64::consts::PI;

/// Position and heading on the plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub x_m: f64,
    pub y_m: f64,
    /// Heading, rad, counter-clockwise from +x; not wrapped (it accumulates along a lap).
    pub heading_rad: f64,
}

/// A segment with curvature linear in arc length: a straight (0, 0), an arc (k, k) or a
/// clothoid (k0, k1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub length_m: f64,
    pub curvature_start_1pm: f64,
    pub curvature_end_1pm: f64,
}

/// Gauss-Legendre 5-point nodes and weights on [0, 1]; exact for polynomials up to degree 9,
/// so over a sub-metre step of a clothoid the position error is at round-off level.
const GL5: [(f64, f64); 5] = [
    (0.046_910_077_030_668, 0.118_463_442_528_094_5),
    (0.230_765_344_947_158_5, 0.239_314_335_249_683_2),
    (0.5, 0.284_444_444_444_444_4),
    (0.769_234_655_052_841_5, 0.239_314_335_249_683_2),
    (0.953_089_922_969_332, 0.118_463_442_528_094_5),
];

impl Segment {
    /// Curvature, 1/m, at distance `u` (m) from the segment start.
    pub fn curvature_at(&self, u: f64) -> f64 {
        if self.length_m <= 0.0 {
            return self.curvature_start_1pm;
        }
        self.curvature_start_1pm
            + (self.curvature_end_1pm - self.curvature_start_1pm) * u / self.length_m
    }

    /// Heading change, rad, from the start to distance `u`: ∫κ = k0·u + (k1 − k0)·u²/(2L).
    pub fn heading_change(&self, u: f64) -> f64 {
        let dk = if self.length_m > 0.0 {
            (self.curvature_end_1pm - self.curvature_start_1pm) / self.length_m
        } else {
            0.0
        };
        self.curvature_start_1pm * u + 0.5 * dk * u * u
    }

    /// Pose at distance `u` from the segment start, given the pose at `u0` (< u, on the same
    /// segment). Arcs and straights in closed form; clothoids by Gauss-Legendre over [u0, u].
    pub fn advance(&self, start: &Pose, pose_u0: &Pose, u0: f64, u: f64) -> Pose {
        let heading = start.heading_rad + self.heading_change(u);
        let h = u - u0;
        let k0 = self.curvature_start_1pm;
        let is_constant = (self.curvature_end_1pm - k0).abs() < 1e-15;
        let (dx, dy) = if is_constant {
            let h0 = pose_u0.heading_rad;
            if k0.abs() < 1e-12 {
                (h * h0.cos(), h * h0.sin())
            } else {
                // Chord of an arc: from heading h0 to h1 = h0 + k·h.
                let h1 = h0 + k0 * h;
                ((h1.sin() - h0.sin()) / k0, (h0.cos() - h1.cos()) / k0)
            }
        } else {
            let mut sx = 0.0;
            let mut sy = 0.0;
            for (node, w) in GL5 {
                let th = start.heading_rad + self.heading_change(u0 + node * h);
                sx += w * th.cos();
                sy += w * th.sin();
            }
            (sx * h, sy * h)
        };
        Pose {
            x_m: pose_u0.x_m + dx,
            y_m: pose_u0.y_m + dy,
            heading_rad: heading,
        }
    }

    /// Pose at the end of the segment, integrated in steps no longer than `max_step_m`.
    pub fn end_pose(&self, start: &Pose, max_step_m: f64) -> Pose {
        let n = (self.length_m / max_step_m).ceil().max(1.0) as usize;
        let mut p = *start;
        for i in 0..n {
            let u0 = self.length_m * i as f64 / n as f64;
            let u1 = self.length_m * (i + 1) as f64 / n as f64;
            p = self.advance(start, &p, u0, u1);
        }
        p
    }
}

/// The two arcs (each possibly straight) that join pose `a` to position/heading `b` with a
/// continuous tangent: the equal-tangent-length biarc. Used to close a loop whose segments
/// end a little off the start pose.
pub fn biarc(a: &Pose, b: &Pose) -> [Segment; 2] {
    let (t0x, t0y) = (a.heading_rad.cos(), a.heading_rad.sin());
    let (t1x, t1y) = (b.heading_rad.cos(), b.heading_rad.sin());
    let (vx, vy) = (b.x_m - a.x_m, b.y_m - a.y_m);
    let vv = vx * vx + vy * vy;
    let vt = vx * (t0x + t1x) + vy * (t0y + t1y);
    let t01 = t0x * t1x + t0y * t1y;
    // |v − d(t0 + t1)| = 2d  ⇒  2(t0·t1 − 1)d² − 2(v·t)d + v·v = 0, positive root.
    let d = if (1.0 - t01).abs() < 1e-12 {
        vv / (2.0 * vt)
    } else {
        (vt - (vt * vt + 2.0 * (1.0 - t01) * vv).sqrt()) / (2.0 * (t01 - 1.0))
    };
    let (q1x, q1y) = (a.x_m + d * t0x, a.y_m + d * t0y);
    let (q2x, q2y) = (b.x_m - d * t1x, b.y_m - d * t1y);
    let (mx, my) = (0.5 * (q1x + q2x), 0.5 * (q1y + q2y));
    let mid_heading = (q2y - q1y).atan2(q2x - q1x);
    [
        arc_through(a.x_m, a.y_m, a.heading_rad, mx, my),
        arc_through(mx, my, mid_heading, b.x_m, b.y_m),
    ]
}

/// `a` [rad] wrapped into [−π, π): the one angle wrap of the workspace (headings of the track,
/// the car's yaw on the track).
pub fn wrap_pi(a: f64) -> f64 {
    (a + PI).rem_euclid(2.0 * PI) - PI
}

/// Arc leaving (x0, y0) at heading h0 and passing through (x1, y1).
fn arc_through(x0: f64, y0: f64, h0: f64, x1: f64, y1: f64) -> Segment {
    let (cx, cy) = (x1 - x0, y1 - y0);
    let chord = (cx * cx + cy * cy).sqrt();
    let mut theta = cy.atan2(cx) - h0; // angle from tangent to chord
    theta = wrap_pi(theta);
    let k = 2.0 * theta.sin() / chord.max(1e-300);
    let length = if theta.abs() < 1e-9 {
        chord
    } else {
        chord * theta / theta.sin()
    };
    Segment {
        length_m: length,
        curvature_start_1pm: k,
        curvature_end_1pm: k,
    }
}

#[cfg(test)]
mod wrap_tests {
    use super::*;

    /// By hand: a quarter turn short of a full turn either way is a quarter turn the other
    /// way; π itself is the range's start, −π; angles inside are untouched.
    #[test]
    fn wrap_pi_folds_into_minus_pi_to_pi() {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(wrap_pi(1.5 * PI), -0.5 * PI));
        assert!(close(wrap_pi(-1.5 * PI), 0.5 * PI));
        assert!(close(wrap_pi(PI), -PI));
        assert!(close(wrap_pi(0.5), 0.5));
        assert!(close(wrap_pi(7.0), 7.0 - 2.0 * PI));
        assert!(close(wrap_pi(-20.0), -20.0 + 6.0 * PI));
    }
}
