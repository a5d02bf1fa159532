//! The whole signal path, one call per tick, time passed in (no clock, no bus, no device):
//!
//! ```text
//! column torque ─► ×gain ─► ×speed fade ─► + damping + friction/inertia comp + end stops
//!   ─► soft knee ─► min force ─► × watchdog × fade-in ─► slew limit ─► |y| ≤ limit, NaN → 0
//! ```
//! The safety layer is last, so nothing before it can break the limit. The slew limit is the last
//! stage before the hard limit, so whatever changes the torque — a watchdog trip or recovery after
//! a stall, the fade-in, the start-up [`SignCheck`]'s test torque, a jump in the physics — the
//! output moves by at most `slew_nm_per_ms` × the real time since the last tick, that time capped
//! at [`crate::slew::MAX_SLEW_DT_MS`] so a long stall cannot integrate into a step. The two
//! exceptions go straight to zero: an e-stop, and a non-finite physics torque (a broken physics
//! is not followed, not even for a ramp).

use crate::clip_report::{ClipReport, ClipStats};
use crate::config::{ConfigError, FfbConfig};
use crate::effects::{
    damping, end_stop, friction_compensation, min_force, speed_fade, InertiaCompensation,
};
use crate::knee::soft_knee;
use crate::sign_check::{SignCheck, SignCheckState};
use crate::slew::SlewLimiter;
use crate::watchdog::Watchdog;
use rigsim_schemas::{FfbStatus, WatchdogState};

/// The newest `SteeringTorque` and how old it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueSample {
    /// Physics column torque [Nm], positive = anticlockwise. Unclipped.
    pub column_torque_nm: f64,
    /// When the sample was sent, on the node's monotonic clock [ns]: its age for the watchdog is
    /// `now − received_ns`. The node takes it from the sample's own header
    /// ([`crate::freshness::Freshness`]), not from its arrival, so a sample that waited in a
    /// queue during a stall is as old as it really is.
    pub received_ns: i64,
}

/// What the wheel's encoder and buttons read this tick.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WheelReading {
    /// Steering-wheel angle [rad], positive = anticlockwise.
    pub angle_rad: f64,
    /// Steering-wheel rate [rad/s].
    pub rate_rad_s: f64,
    /// Rim buttons, one bit each.
    pub buttons: u32,
}

/// Everything one tick needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickInput {
    /// Now, on the same monotonic clock as `TorqueSample::received_ns` [ns].
    pub now_ns: i64,
    /// The newest torque sample (may be one already seen; `None` = nothing received yet).
    pub torque: Option<TorqueSample>,
    pub wheel: WheelReading,
    /// Vehicle speed [m/s], `None` when unknown.
    pub speed_mps: Option<f64>,
    /// E-stop requested by the bus (`SimControl::Stop` until `Start`). Rim buttons in
    /// `estop_button_mask` are added by the pipeline.
    pub estop: bool,
}

/// The result of one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickOutput {
    /// Torque to command to the motor [Nm]; always finite and within ±limit.
    pub motor_nm: f64,
    /// Physics torque × gain, before fade, knee and limit [Nm] (0 for non-finite input).
    pub requested_nm: f64,
    /// |requested| > limit.
    pub clipping: bool,
    pub watchdog: WatchdogState,
    pub sign_check: SignCheckState,
}

/// Signal-path state.
#[derive(Debug, Clone)]
pub struct FfbPipeline {
    cfg: FfbConfig,
    last_now_ns: Option<i64>,
    torque: Option<TorqueSample>,
    slew: SlewLimiter,
    inertia: InertiaCompensation,
    watchdog: Watchdog,
    sign_check: SignCheck,
    fade_in: f64,
    clip: ClipStats,
    last: TickOutput,
    non_finite_inputs: u64,
}

/// The last word: finite and within ±limit, whatever came before.
pub fn limit_output(x_nm: f64, limit_nm: f64) -> f64 {
    if x_nm.is_finite() {
        x_nm.clamp(-limit_nm, limit_nm)
    } else {
        0.0
    }
}

impl FfbPipeline {
    /// A pipeline for a validated config.
    pub fn new(cfg: FfbConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let sign_check = SignCheck::new(cfg.sign_check.clone());
        Ok(Self {
            last: TickOutput {
                motor_nm: 0.0,
                requested_nm: 0.0,
                clipping: false,
                watchdog: WatchdogState::Starting,
                sign_check: sign_check.state(),
            },
            cfg,
            last_now_ns: None,
            torque: None,
            slew: SlewLimiter::default(),
            inertia: InertiaCompensation::default(),
            watchdog: Watchdog::default(),
            sign_check,
            fade_in: 0.0,
            clip: ClipStats::default(),
            non_finite_inputs: 0,
        })
    }

    pub fn config(&self) -> &FfbConfig {
        &self.cfg
    }

    /// Restarts a failed (or interrupted) sign check.
    pub fn retry_sign_check(&mut self) {
        self.sign_check.restart();
    }

    /// Runs one tick.
    pub fn tick(&mut self, inp: &TickInput) -> TickOutput {
        let cfg = &self.cfg;
        let dt_ms = match self.last_now_ns {
            Some(prev) => (inp.now_ns.saturating_sub(prev) as f64 * 1e-6).max(0.0),
            None => 0.0,
        };
        self.last_now_ns = Some(inp.now_ns);
        if let Some(s) = inp.torque {
            self.torque = Some(s);
        }
        let angle = inp.wheel.angle_rad;
        let rate = if inp.wheel.rate_rad_s.is_finite() {
            inp.wheel.rate_rad_s
        } else {
            0.0
        };

        // E-stop: zero at once, and everything restarts from zero when released.
        if inp.estop || inp.wheel.buttons & cfg.estop_button_mask != 0 {
            self.slew.reset(0.0);
            self.watchdog.drop_to_zero();
            self.sign_check.interrupt();
            return self.finish(0.0, dt_ms, 0.0, WatchdogState::EStop);
        }

        // Start-up sign check before any physics torque (its test torque is slewed too).
        if !self.sign_check.state().allows_output() {
            let t = self.sign_check.step(angle, dt_ms);
            return self.finish(t, dt_ms, 0.0, WatchdogState::Starting);
        }

        let age_ms = self
            .torque
            .map(|s| (inp.now_ns.saturating_sub(s.received_ns) as f64 * 1e-6).max(0.0));
        let wd = self.watchdog.step(
            age_ms,
            dt_ms,
            cfg.watchdog_timeout_ms,
            cfg.watchdog_ramp_ms,
            cfg.recover_ms,
        );
        self.fade_in = (self.fade_in + dt_ms / cfg.fade_in_ms).min(1.0);

        let tau = self.torque.map_or(0.0, |s| s.column_torque_nm);
        let non_finite = !tau.is_finite();
        if non_finite && inp.torque.is_some() {
            self.non_finite_inputs += 1;
        }
        let tau = if non_finite { 0.0 } else { tau };
        let requested = cfg.gain * tau;
        let fade = speed_fade(
            inp.speed_mps,
            cfg.parked_speed_mps,
            cfg.full_speed_mps,
            cfg.parked_factor,
        );

        let mut total = requested * fade
            + damping(cfg.damping_nm_s_per_rad, rate)
            + friction_compensation(cfg.friction_comp_nm, rate, cfg.friction_comp_rate_rad_s)
            + self.inertia.step(cfg.inertia_comp_kg_m2, rate, dt_ms);
        if angle.is_finite() {
            total += end_stop(
                angle,
                rate,
                cfg.lock_rad,
                cfg.end_stop_stiffness_nm_per_rad,
                cfg.end_stop_damping_nm_s_per_rad,
            );
        }
        let shaped = min_force(
            soft_knee(total, cfg.limit_nm, cfg.knee_fraction),
            cfg.min_force_nm,
            cfg.limit_nm,
        );
        let mut out = shaped * wd * self.fade_in;
        if non_finite {
            // Non-finite physics torque: zero now, not after a slew ramp.
            out = 0.0;
            self.slew.reset(0.0);
        }

        let fresh = !self.watchdog.is_stale() && self.torque.is_some();
        if fresh && !non_finite && fade == 1.0 && wd == 1.0 && self.fade_in == 1.0 {
            self.clip.record(tau, requested, cfg.limit_nm, dt_ms);
        }
        let state = if self.fade_in < 1.0 && fresh {
            WatchdogState::Starting
        } else {
            self.watchdog.state()
        };
        let state = if self.torque.is_none() {
            WatchdogState::Starting
        } else {
            state
        };
        self.finish(out, dt_ms, requested, state)
    }

    /// The last two stages: the slew limit towards `target_nm` over `dt_ms` (the real time since
    /// the last tick; [`SlewLimiter`] caps it), then the hard limit. The target is limited first,
    /// so the slewed value lies between two values within the limit.
    fn finish(
        &mut self,
        target_nm: f64,
        dt_ms: f64,
        requested_nm: f64,
        watchdog: WatchdogState,
    ) -> TickOutput {
        let limit = self.cfg.limit_nm;
        let slewed = self.slew.step(
            limit_output(target_nm, limit),
            dt_ms,
            self.cfg.slew_nm_per_ms,
        );
        self.last = TickOutput {
            motor_nm: limit_output(slewed, limit),
            requested_nm,
            clipping: requested_nm.abs() > self.cfg.limit_nm,
            watchdog,
            sign_check: self.sign_check.state(),
        };
        self.last
    }

    /// The last tick's output.
    pub fn last(&self) -> TickOutput {
        self.last
    }

    /// Clip statistics so far.
    pub fn clip_report(&self) -> ClipReport {
        self.clip.report(self.cfg.limit_nm)
    }

    /// Watchdog trips so far.
    pub fn watchdog_trips(&self) -> u64 {
        self.watchdog.trips()
    }

    /// Torque samples that were NaN or infinite.
    pub fn non_finite_inputs(&self) -> u64 {
        self.non_finite_inputs
    }

    /// The status message for the bus (header left for the publisher).
    pub fn status(&self) -> FfbStatus {
        let r = self.clip_report();
        FfbStatus {
            header: Default::default(),
            requested_nm: self.last.requested_nm,
            output_nm: self.last.motor_nm,
            gain: self.cfg.gain,
            limit_nm: self.cfg.limit_nm,
            clipping: self.last.clipping,
            clip_share: r.clip_share,
            peak_requested_nm: r.peak_requested_nm,
            watchdog: self.last.watchdog,
            watchdog_trips: self.watchdog.trips(),
            suggested_gain: r.suggested_gain,
        }
    }
}
