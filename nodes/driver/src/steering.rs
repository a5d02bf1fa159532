//! Path-following steering: pure pursuit towards a point a speed-dependent distance ahead on
//! the line, plus two corrections a real car needs — understeer compensation (the kinematic
//! angle is not enough when the tyres slip) and a slow, clamped integral on lateral offset.

use crate::io::DriverObservation;
use crate::params::DriverParams;
use rigsim_track::{Track, TrackPosition};

/// Path-follower state: the offset integral and the curvature-loop integral.
#[derive(Debug, Clone, Default)]
pub struct PathFollower {
    offset_integral_rad: f64,
    curvature: CurvatureHold,
    /// Curvature the pure pursuit asked for on the last call, 1/m.
    pub last_curvature_cmd_1pm: f64,
    /// Previous position, m, to get the direction of travel.
    last_xy_m: Option<(f64, f64)>,
}

impl PathFollower {
    /// Road-wheel angle, rad (positive = left), to follow the line from `pos`.
    ///
    /// Outer loop: pure pursuit gives the curvature of the arc from the car to the target
    /// point. Inner loop ([`CurvatureHold`]): steer for that curvature with feedback on the
    /// measured path curvature (yaw rate / speed). The inner loop damps the yaw response and
    /// learns the car's understeer, which a kinematic pure pursuit alone cannot: at 60 m/s an
    /// F3 car needs about twice the kinematic angle.
    pub fn road_wheel_angle(
        &mut self,
        p: &DriverParams,
        obs: &DriverObservation,
        track: &Track,
        pos: &TrackPosition,
        dt_s: f64,
    ) -> f64 {
        let v = obs.speed_mps.max(0.0);
        let ld = p.lookahead_base_m + p.lookahead_time_s * v;
        let (tx, ty, _) = track.point_at(pos.s_m + ld, p.line_offset_m);
        let (dx, dy) = (tx - obs.x_m, ty - obs.y_m);
        // Aim along the direction of travel, not the nose: at high lateral acceleration the
        // body slip angle points the nose inside the path, and a pursuit based on yaw would
        // then run wide. The course comes from the last two positions (yaw until it moves).
        let course = match self.last_xy_m {
            Some((x0, y0)) if (obs.x_m - x0).hypot(obs.y_m - y0) > 1e-4 => {
                (obs.y_m - y0).atan2(obs.x_m - x0)
            }
            _ => obs.yaw_rad,
        };
        self.last_xy_m = Some((obs.x_m, obs.y_m));
        let (sn, cs) = course.sin_cos();
        let (xv, yv) = (cs * dx + sn * dy, -sn * dx + cs * dy);
        let d2 = (xv * xv + yv * yv).max(1e-6);
        // Curvature of the circle through the car, tangent to its heading, through the target.
        let kappa = 2.0 * yv / d2;
        self.last_curvature_cmd_1pm = kappa;
        let error = pos.lateral_offset_m - p.line_offset_m;
        self.offset_integral_rad = (self.offset_integral_rad
            - p.offset_integral_gain * error * dt_s)
            .clamp(-p.offset_integral_max_rad, p.offset_integral_max_rad);
        self.curvature.steer_for(p, obs, kappa, dt_s) + self.offset_integral_rad
    }
}

/// Constant-radius steering: kinematic angle for the demanded curvature, plus PI feedback on
/// the measured path curvature κ = a_y / v² (the curvature of the path of the centre of
/// gravity; yaw rate / v differs from it while the body slip angle changes), or yaw rate / v
/// below 3 m/s where a_y/v² is ill-conditioned.
#[derive(Debug, Clone, Default)]
pub struct CurvatureHold {
    integral_rad: f64,
}

/// Proportional and integral gains of the curvature loop (road-wheel rad per (1/m) of
/// curvature error, × wheelbase): P 1.0, I 2.0 /s — a 0.5 s time constant, slower than the
/// car's yaw response (~0.1–0.2 s) so the loop is calm.
const CURV_KP: f64 = 1.0;
const CURV_KI_1PS: f64 = 2.0;

impl CurvatureHold {
    /// Road-wheel angle to drive the circle of `radius_m` (signed, positive = left).
    pub fn road_wheel_angle(
        &mut self,
        p: &DriverParams,
        obs: &DriverObservation,
        radius_m: f64,
        dt_s: f64,
    ) -> f64 {
        self.steer_for(p, obs, 1.0 / radius_m, dt_s)
    }

    /// Road-wheel angle for path curvature `k_ref` (1/m): kinematic angle + understeer
    /// feed-forward + PI on the curvature error.
    pub fn steer_for(
        &mut self,
        p: &DriverParams,
        obs: &DriverObservation,
        k_ref: f64,
        dt_s: f64,
    ) -> f64 {
        let v = obs.speed_mps.max(1.0);
        let k_meas = if v > 3.0 {
            obs.lat_accel_mps2 / (v * v)
        } else {
            obs.yaw_rate_radps / v
        };
        let e = k_ref - k_meas;
        let l = p.wheelbase_m;
        self.integral_rad = (self.integral_rad + CURV_KI_1PS * l * e * dt_s).clamp(-0.1, 0.1);
        (l * k_ref).atan()
            + p.understeer_gradient_rad_per_mps2 * v * v * k_ref
            + CURV_KP * l * e
            + self.integral_rad
    }
}
