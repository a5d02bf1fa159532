//! Newton solution of one corner's linkage.
//!
//! Unknowns: the upright's rigid pose (rotation R, translation t; a point with design position l is
//! at R l + t) and the rocker angle. Equations: the five body-to-upright links (two per wishbone, the
//! tie/toe rod) keep their lengths, and the wheel centre is `wheel_travel` above its design height
//! (vehicle frame z). Front only: the tie-rod inner end is moved by the rack travel along +y. Then the
//! rocker angle solves the pushrod length, a scalar equation. Jacobians are analytic; the rotation is
//! updated multiplicatively, so R stays a rotation exactly.

use super::geometry::CornerGeometry;
use nalgebra::{Matrix6, Rotation3, Vector3, Vector6};

/// Newton stops when every residual is below this, m (link length error, wheel-centre height error).
pub const RESIDUAL_TOL_M: f64 = 1e-13;
const MAX_ITERATIONS: u32 = 40;

/// Solved pose of one corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CornerPose {
    /// Upright rotation from the design position.
    pub rotation: Rotation3<f64>,
    /// Upright translation, m: a point at design position l is now at `rotation * l + translation`.
    pub translation: Vector3<f64>,
    /// Rocker rotation from the design position, rad, positive in bump.
    pub rocker_rad: f64,
    /// Wheel travel (m) and rack travel (m) this pose was solved for.
    pub wheel_travel_m: f64,
    pub rack_travel_m: f64,
}

impl CornerPose {
    /// The design position.
    pub fn design() -> Self {
        Self {
            rotation: Rotation3::identity(),
            translation: Vector3::zeros(),
            rocker_rad: 0.0,
            wheel_travel_m: 0.0,
            rack_travel_m: 0.0,
        }
    }

    /// Where an upright point (given at its design position) is in this pose.
    pub fn upright_point(&self, design_m: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * design_m + self.translation
    }

    /// An upright direction (given at the design position) in this pose.
    pub fn upright_dir(&self, design: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * design
    }
}

/// The linkage has no solution near the guess (travel beyond what the links allow).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{corner}: linkage did not converge at wheel travel {wheel_travel_mm:.2} mm, rack travel {rack_travel_mm:.2} mm (residual {residual_m:.3e} m)")]
pub struct SolveError {
    pub corner: &'static str,
    pub wheel_travel_mm: f64,
    pub rack_travel_mm: f64,
    pub residual_m: f64,
}

impl CornerGeometry {
    /// Body-side end of link `k` for a rack travel (only the tie rod of a steerable corner moves).
    pub fn inner_at(&self, k: usize, rack_travel_m: f64) -> Vector3<f64> {
        if k == 4 && self.steerable {
            self.inner_m[4] + Vector3::new(0.0, rack_travel_m, 0.0)
        } else {
            self.inner_m[k]
        }
    }

    fn residuals(
        &self,
        rot: &Rotation3<f64>,
        t: &Vector3<f64>,
        travel: f64,
        rack: f64,
    ) -> Vector6<f64> {
        let mut f = Vector6::zeros();
        for k in 0..5 {
            let d = rot * self.outer_m[k] + t - self.inner_at(k, rack);
            let l = self.link_lengths_m[k];
            f[k] = (d.norm_squared() - l * l) / (2.0 * l);
        }
        f[5] = (rot * self.wheel_centre_m + t).z - (self.wheel_centre_m.z + travel);
        f
    }

    /// Solves the corner at `wheel_travel_m` (wheel-centre rise relative to the body, m, + = bump) and
    /// `rack_travel_m` (m, + = rack to the left; ignored on a non-steering corner), starting from
    /// `guess` (a nearby solved pose, or `CornerPose::design()`).
    pub fn solve(
        &self,
        wheel_travel_m: f64,
        rack_travel_m: f64,
        guess: &CornerPose,
    ) -> Result<CornerPose, SolveError> {
        let rack = if self.steerable { rack_travel_m } else { 0.0 };
        let mut rot = guess.rotation;
        let mut t = guess.translation;
        let mut f = self.residuals(&rot, &t, wheel_travel_m, rack);
        let mut it = 0;
        while f.amax() > RESIDUAL_TOL_M {
            if it == MAX_ITERATIONS || !f.amax().is_finite() {
                return Err(self.error(wheel_travel_m, rack_travel_m, f.amax()));
            }
            it += 1;
            let mut j = Matrix6::zeros();
            for k in 0..5 {
                let r = rot * self.outer_m[k];
                let d = r + t - self.inner_at(k, rack);
                let l = self.link_lengths_m[k];
                let dt = d / l;
                let dth = r.cross(&d) / l;
                for c in 0..3 {
                    j[(k, c)] = dt[c];
                    j[(k, 3 + c)] = dth[c];
                }
            }
            let rwc = rot * self.wheel_centre_m;
            let dth = rwc.cross(&Vector3::z());
            j[(5, 2)] = 1.0;
            for c in 0..3 {
                j[(5, 3 + c)] = dth[c];
            }
            let Some(step) = j.lu().solve(&(-f)) else {
                return Err(self.error(wheel_travel_m, rack_travel_m, f.amax()));
            };
            t += Vector3::new(step[0], step[1], step[2]);
            rot = Rotation3::new(Vector3::new(step[3], step[4], step[5])) * rot;
            f = self.residuals(&rot, &t, wheel_travel_m, rack);
        }
        let pose = CornerPose {
            rotation: rot,
            translation: t,
            rocker_rad: guess.rocker_rad,
            wheel_travel_m,
            rack_travel_m,
        };
        let rocker_rad = self.solve_rocker(&pose)?;
        Ok(CornerPose { rocker_rad, ..pose })
    }

    /// Rocker angle that keeps the pushrod length for the upright pose (Newton on one unknown).
    fn solve_rocker(&self, pose: &CornerPose) -> Result<f64, SolveError> {
        let po = pose.upright_point(&self.pushrod_outer_m);
        let l = self.pushrod_length_m;
        let mut th = pose.rocker_rad;
        for _ in 0..MAX_ITERATIONS {
            let pr = self.rocker_point(&self.rocker_pushrod_m, th);
            let d = pr - po;
            let g = (d.norm_squared() - l * l) / (2.0 * l);
            if g.abs() <= RESIDUAL_TOL_M {
                return Ok(th);
            }
            let dg = d.dot(&self.rocker_axis.cross(&(pr - self.rocker_pivot_m))) / l;
            if dg == 0.0 || !dg.is_finite() {
                break;
            }
            th -= g / dg;
        }
        Err(self.error(pose.wheel_travel_m, pose.rack_travel_m, f64::NAN))
    }

    fn error(&self, travel: f64, rack: f64, residual_m: f64) -> SolveError {
        SolveError {
            corner: self.corner.name(),
            wheel_travel_mm: travel * 1e3,
            rack_travel_mm: rack * 1e3,
            residual_m,
        }
    }
}
