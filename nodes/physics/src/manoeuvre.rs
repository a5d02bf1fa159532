//! Scripted manoeuvres with a speed-holding driver, run faster than real time into standard
//! channels (issue 5 §4).
//!
//! The driver: throttle/brake from a PI controller on speed, gear from engine speed (up above
//! 6500 rpm, down below 4000 rpm), steering from the manoeuvre's script; for `constant-radius` a
//! PI controller on yaw rate towards speed / radius, with the curvature ramped in over 4 s.

use crate::channels::Channels;
use crate::inputs::{Drive, Inputs};
use crate::measurement::MeasurementChain;
use crate::model::{Model, ModelState, G};
use std::f64::consts::PI;

/// A steering script.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Manoeuvre {
    /// Sinusoidal steering of `amplitude_deg` at `freq_hz` from t = 1 s.
    Weave { amplitude_deg: f64, freq_hz: f64 },
    /// Steering ramp from t = 1 s at `rate_deg_s` up to `amplitude_deg`, then held.
    RampSteer { amplitude_deg: f64, rate_deg_s: f64 },
    /// Step to `amplitude_deg` at t = 1 s (over 50 ms), then held.
    StepSteer { amplitude_deg: f64 },
    /// Constant-radius cornering, radius [m] (+ = left turn).
    ConstantRadius { radius_m: f64 },
    /// Linear chirp of `amplitude_deg` from 0.1 Hz to `freq_hz` over the run, from t = 1 s.
    SineSweep { amplitude_deg: f64, freq_hz: f64 },
}

/// A run: manoeuvre, target speed, duration, logging rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSpec {
    pub manoeuvre: Manoeuvre,
    pub speed_kmh: f64,
    pub duration_s: f64,
    /// Samples per second written to the channels (≤ 1000).
    pub log_hz: f64,
}

/// The speed-holding / steering driver's controller state.
struct Driver {
    int_speed: f64,
    int_yaw: f64,
    up_held: bool,
    down_held: bool,
}

/// Run `spec` on `model` (reset to the target speed first) and return the standard channels as
/// they are measured: the setup's measurement chain (`[measurement.*]` options) applied at the
/// model rate before the channels are logged at `log_hz`, noise seeded with 0.
pub fn run(model: &mut Model, spec: &RunSpec) -> Channels {
    run_seeded(model, spec, 0)
}

/// As [`run`], with the measurement noise seeded by `seed`.
pub fn run_seeded(model: &mut Model, spec: &RunSpec, seed: u64) -> Channels {
    run_driven(model, spec, seed, false, &mut |_| true)
}

/// As [`run_seeded`], calling `observe` with the model's true state after every 1 ms tick (for
/// what the channels do not carry, e.g. body sideslip or world position). The run stops early,
/// after logging the tick, when `observe` returns `false`.
pub fn run_observed(
    model: &mut Model,
    spec: &RunSpec,
    seed: u64,
    observe: &mut dyn FnMut(&ModelState) -> bool,
) -> Channels {
    run_driven(model, spec, seed, false, observe)
}

/// As [`run`] with the forward motion prescribed instead of driven (thesis §5.1.7, how the
/// thesis's SimMechanics model was run): the car's forward speed is held at the target and the
/// wheels roll freely ([`Inputs::prescribed`]); no throttle, brake or gearshift. The model for a
/// lateral-only tyre (`options.tyre.lateral_only`), which gives no tractive force.
pub fn run_prescribed(model: &mut Model, spec: &RunSpec) -> Channels {
    run_driven(model, spec, 0, true, &mut |_| true)
}

/// The manoeuvre with the speed PI driver (`prescribed` false) or the forward speed imposed;
/// `observe` as in [`run_observed`].
fn run_driven(
    model: &mut Model,
    spec: &RunSpec,
    seed: u64,
    prescribed: bool,
    observe: &mut dyn FnMut(&ModelState) -> bool,
) -> Channels {
    let v_target = spec.speed_kmh / 3.6;
    let g0 = model.start_gear(v_target);
    model.reset_at(v_target, g0);
    let mut d = Driver {
        int_speed: 0.0,
        int_yaw: 0.0,
        up_held: false,
        down_held: false,
    };
    let mut ch = Channels::standard();
    let n = (spec.duration_s * 1000.0).round() as usize;
    let every = (1000.0 / spec.log_hz.clamp(1.0, 1000.0)).round().max(1.0) as usize;
    let mut row = vec![0.0; ch.names().len()];
    let mut sensors = MeasurementChain::new(
        &model.setup().options.measurement,
        ch.names(),
        crate::model::DT,
        seed,
    );
    for k in 0..n {
        let t = k as f64 * 1e-3;
        let s = *model.state();
        let sw = steer(spec, &mut d, &s, t, v_target);
        // speed PI: throttle for positive effort, brake (bar) for negative
        let e = v_target - s.speed;
        d.int_speed = (d.int_speed + e * 1e-3).clamp(-5.0, 5.0);
        let effort = 0.5 * e + 0.2 * d.int_speed;
        let (throttle, brake) = if effort >= 0.0 {
            (effort.min(1.0), 0.0)
        } else {
            (0.0, (-effort * 40.0).min(110.0))
        };
        let up = s.engine_rpm > 6500.0 && s.gear < 6;
        let down = s.engine_rpm < 4000.0 && s.gear > 1;
        let mut inp = if prescribed {
            Inputs::prescribed(sw, v_target)
        } else {
            Inputs::closed(sw, throttle, brake)
        };
        if let Drive::ClosedLoop(c) = &mut inp.drive {
            c.gear_up = up && !d.up_held;
            c.gear_down = down && !d.down_held;
        }
        d.up_held = up && !d.up_held;
        d.down_held = down && !d.down_held;
        model.step(&inp);
        fill_row(&mut row, model.state());
        sensors.apply_row(&mut row);
        if k % every == 0 {
            ch.push_row(&row);
        }
        if !observe(model.state()) {
            break;
        }
    }
    ch
}

fn steer(spec: &RunSpec, d: &mut Driver, s: &ModelState, t: f64, v: f64) -> f64 {
    let t1 = (t - 1.0).max(0.0);
    let deg = match spec.manoeuvre {
        Manoeuvre::Weave {
            amplitude_deg,
            freq_hz,
        } => amplitude_deg * (2.0 * PI * freq_hz * t1).sin(),
        Manoeuvre::RampSteer {
            amplitude_deg,
            rate_deg_s,
        } => (rate_deg_s * t1).min(amplitude_deg.abs()) * amplitude_deg.signum(),
        Manoeuvre::StepSteer { amplitude_deg } => amplitude_deg * (t1 / 0.05).min(1.0),
        Manoeuvre::SineSweep {
            amplitude_deg,
            freq_hz,
        } => {
            let dur = (spec.duration_s - 1.0).max(1.0);
            let k = (freq_hz - 0.1) / dur;
            amplitude_deg * (2.0 * PI * (0.1 * t1 + 0.5 * k * t1 * t1)).sin()
        }
        Manoeuvre::ConstantRadius { radius_m } => {
            let ramp = (t1 / 4.0).min(1.0);
            let r_target = v * ramp / radius_m;
            let e = r_target - s.angular_velocity[2];
            d.int_yaw = (d.int_yaw + e * 1e-3).clamp(-2.0, 2.0);
            return (1.5 * e + 6.0 * d.int_yaw).clamp(-3.0, 3.0);
        }
    };
    deg.to_radians()
}

/// One row of the standard channels from the model state (order of `STANDARD_CHANNELS`).
pub fn fill_row(row: &mut [f64], s: &ModelState) {
    let kmh = 3.6;
    let c = &s.corners;
    let vals = [
        s.t,
        s.speed * kmh,
        s.steering_wheel_rad.to_degrees(),
        // what a column torque sensor reports: the driver's torque, + turning left
        -s.steering.column_torque_nm,
        s.acceleration[1] / G,
        s.acceleration[0] / G,
        s.angular_velocity[2].to_degrees(),
        s.throttle * 100.0,
        s.brake_bar,
        s.gear as f64,
        s.engine_rpm,
        c[0].spin * c[0].rolling_radius * kmh,
        c[1].spin * c[1].rolling_radius * kmh,
        c[2].spin * c[2].rolling_radius * kmh,
        c[3].spin * c[3].rolling_radius * kmh,
        s.orientation[0].to_degrees(),
        c[0].fz,
        c[1].fz,
        c[2].fz,
        c[3].fz,
        c[0].alpha.to_degrees(),
        c[1].alpha.to_degrees(),
        c[2].alpha.to_degrees(),
        c[3].alpha.to_degrees(),
    ];
    row.copy_from_slice(&vals);
}
