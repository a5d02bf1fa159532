//! The driver: one `step` per tick, a pure function of its inputs and its own state.

use crate::gears::GearShifter;
use crate::io::{DriverCommand, DriverObservation, DriverStatus};
use crate::modes::{DriverMode, ModeError};
use crate::params::{DriverParams, ParamError};
use crate::speed_profile::SpeedProfile;
use crate::steering::{CurvatureHold, PathFollower};
use rigsim_track::Track;

/// Why a driver could not be built.
#[derive(Debug, thiserror::Error)]
pub enum DriverError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(transparent)]
    Mode(#[from] ModeError),
}

/// Autonomous driver. Build once per track; call [`Driver::step`] every tick.
#[derive(Debug, Clone)]
pub struct Driver {
    params: DriverParams,
    mode: DriverMode,
    profile: SpeedProfile,
    follower: PathFollower,
    curvature: CurvatureHold,
    shifter: GearShifter,
    last_s_m: Option<f64>,
    last_time_s: Option<f64>,
    last_steering_wheel_rad: f64,
    frozen_throttle: Option<f64>,
    step_start: Option<(f64, f64)>,
    status: DriverStatus,
}

impl Driver {
    /// Checks the parameters and mode and plans the speed profile for `track`
    /// (the only allocation; `step` allocates nothing).
    pub fn new(
        params: DriverParams,
        mode: DriverMode,
        track: &Track,
    ) -> Result<Driver, DriverError> {
        params.validate()?;
        mode.validate()?;
        let profile = SpeedProfile::new(track, &params);
        Ok(Driver {
            params,
            mode,
            profile,
            follower: PathFollower::default(),
            curvature: CurvatureHold::default(),
            shifter: GearShifter::default(),
            last_s_m: None,
            last_time_s: None,
            last_steering_wheel_rad: 0.0,
            frozen_throttle: None,
            step_start: None,
            status: DriverStatus::default(),
        })
    }

    pub fn params(&self) -> &DriverParams {
        &self.params
    }
    pub fn mode(&self) -> DriverMode {
        self.mode
    }
    pub fn profile(&self) -> &SpeedProfile {
        &self.profile
    }
    /// Where the driver thinks the car is and what it aims for (after the last step).
    pub fn status(&self) -> DriverStatus {
        self.status
    }

    /// Switches task (e.g. from a lap to a weave) and clears the controllers' memory.
    pub fn set_mode(&mut self, mode: DriverMode) -> Result<(), ModeError> {
        mode.validate()?;
        self.mode = mode;
        self.reset();
        Ok(())
    }

    /// Forgets all state (call after the car is reset to the grid).
    pub fn reset(&mut self) {
        self.follower = PathFollower::default();
        self.curvature = CurvatureHold::default();
        self.shifter = GearShifter::default();
        self.last_s_m = None;
        self.last_time_s = None;
        self.last_steering_wheel_rad = 0.0;
        self.frozen_throttle = None;
        self.step_start = None;
    }

    /// One tick: observation in, command out.
    pub fn step(&mut self, obs: &DriverObservation, track: &Track) -> DriverCommand {
        let p = &self.params;
        let dt = match self.last_time_s {
            Some(t) if obs.time_s >= t => obs.time_s - t,
            _ => 0.0,
        };
        self.last_time_s = Some(obs.time_s);
        let pos = track.project(obs.x_m, obs.y_m, self.last_s_m);
        self.last_s_m = Some(pos.s_m);
        let v = obs.speed_mps;
        let s_preview = pos.s_m + v.max(0.0) * p.speed_preview_s;

        // Steering (road-wheel angle for closed-loop laws, or a scripted steering-wheel angle)
        // and speed target with its feed-forward acceleration.
        let mut scripted_sw: Option<f64> = None;
        let mut delta = 0.0;
        let (v_target, a_ff) = match self.mode {
            DriverMode::Lap => {
                delta = self.follower.road_wheel_angle(p, obs, track, &pos, dt);
                (
                    self.profile.speed_at(s_preview),
                    self.profile.accel_at(s_preview),
                )
            }
            DriverMode::Weave {
                speed_mps,
                amplitude_deg,
                frequency_hz,
                start_time_s,
            } => {
                if obs.time_s < start_time_s {
                    delta = self.follower.road_wheel_angle(p, obs, track, &pos, dt);
                } else {
                    let phase =
                        2.0 * std::f64::consts::PI * frequency_hz * (obs.time_s - start_time_s);
                    scripted_sw = Some(amplitude_deg.to_radians() * phase.sin());
                }
                self.hold_speed(speed_mps, s_preview)
            }
            DriverMode::ConstantRadius {
                speed_mps,
                radius_m,
            } => {
                delta = self.curvature.road_wheel_angle(p, obs, radius_m, dt);
                (speed_mps, 0.0)
            }
            DriverMode::StepSteer {
                speed_mps,
                step_time_s,
                angle_deg,
                rate_degps,
            } => {
                if obs.time_s < step_time_s {
                    delta = self.follower.road_wheel_angle(p, obs, track, &pos, dt);
                } else {
                    let start = *self
                        .step_start
                        .get_or_insert((obs.time_s, self.last_steering_wheel_rad));
                    let target = angle_deg.to_radians();
                    let ramp = rate_degps.to_radians() * (obs.time_s - start.0);
                    let sw = if target >= start.1 {
                        (start.1 + ramp).min(target)
                    } else {
                        (start.1 - ramp).max(target)
                    };
                    scripted_sw = Some(sw);
                }
                self.hold_speed(speed_mps, s_preview)
            }
        };
        let p = &self.params;

        let sw = match scripted_sw {
            Some(sw) => sw,
            None => {
                let want = (delta / p.steering_ratio)
                    .clamp(-p.max_steering_wheel_rad, p.max_steering_wheel_rad);
                let max_step = p.max_steering_wheel_rate_radps * dt;
                if dt > 0.0 {
                    self.last_steering_wheel_rad
                        + (want - self.last_steering_wheel_rad).clamp(-max_step, max_step)
                } else {
                    want
                }
            }
        };
        self.last_steering_wheel_rad = sw;

        // Speed controller: feed-forward from the profile plus proportional feedback.
        // The longitudinal demand is kept inside the friction ellipse left by the lateral
        // acceleration the car has now (floored at 15 %), so full throttle out of a slow corner
        // does not take all the rear grip.
        let a_lat_limit = p.a_lat_max_mps2 + p.a_lat_per_v2_1pm * v * v;
        let used = (obs.lat_accel_mps2.abs() / a_lat_limit).min(1.0);
        let ellipse = (1.0 - used * used).sqrt().max(0.15);
        let a_full = p.a_accel_max_mps2.min(p.power_to_mass_wpkg / v.max(1.0));
        let a_cmd = (a_ff + p.speed_gain_1ps * (v_target - v)).clamp(
            -p.a_brake_max_mps2 * 1.5 * ellipse.max(0.3),
            a_full * ellipse,
        );
        let (mut throttle, mut brake_bar) = if a_cmd >= 0.0 {
            ((a_cmd / a_full).clamp(0.0, 1.0), 0.0)
        } else {
            (
                0.0,
                (-a_cmd * p.brake_bar_per_mps2).clamp(0.0, p.brake_bar_max),
            )
        };
        if let DriverMode::StepSteer { step_time_s, .. } = self.mode {
            if obs.time_s >= step_time_s {
                let t = *self.frozen_throttle.get_or_insert(throttle);
                throttle = t;
                brake_bar = 0.0;
            }
        }

        let (shift_up, shift_down) =
            self.shifter
                .step(p, obs.gear, obs.engine_rpm, obs.time_s, v_target > 0.5);
        self.status = DriverStatus {
            s_m: pos.s_m,
            lateral_offset_m: pos.lateral_offset_m,
            target_speed_mps: v_target,
            road_wheel_angle_rad: sw * p.steering_ratio,
            curvature_cmd_1pm: match (self.mode, scripted_sw) {
                (_, Some(_)) => 0.0,
                (DriverMode::ConstantRadius { radius_m, .. }, None) => 1.0 / radius_m,
                _ => self.follower.last_curvature_cmd_1pm,
            },
        };
        DriverCommand {
            steering_wheel_angle_rad: sw,
            throttle,
            brake_bar,
            shift_up,
            shift_down,
        }
    }

    /// Speed target for the manoeuvres: the requested speed, but never above the profile
    /// (so a manoeuvre on a circuit still brakes for corners).
    fn hold_speed(&self, speed_mps: f64, s_preview: f64) -> (f64, f64) {
        let vp = self.profile.speed_at(s_preview);
        if vp < speed_mps {
            (vp, self.profile.accel_at(s_preview))
        } else {
            (speed_mps, 0.0)
        }
    }
}
