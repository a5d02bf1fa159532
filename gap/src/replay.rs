//! The measured inputs replayed through the model offline, faster than real time.
//!
//! Per 1 ms tick the steering-wheel angle is prescribed from the measured `steer_angle`,
//! first low-passed without phase shift ([`ReplayOptions::steer_filter_hz`]: a 2nd-order
//! Butterworth run forwards and backwards), because the column's inertia, damping and friction
//! torques follow the steering rate, and a sensor's noise differentiated at the log rate is
//! tens of deg/s of rate that hands never made (Catmull–Rom cubic interpolation; a sample at time t records the input of the tick that ends at t, as
//! `rigsim sim` logs). The longitudinal side, by [`Drive`]:
//! * [`Drive::SpeedFollowing`]: a controller on throttle and brake makes the simulated speed
//!   follow the measured `speed`: feed-forward of the measured acceleration (its central
//!   difference over ±[`ReplayOptions::accel_window_s`]) plus a PI controller on the speed error
//!   against the measured speed [`ReplayOptions::preview_s`] ahead. Effort 1 = full throttle or
//!   [`BRAKE_BAR_PER_EFFORT`] of brake, worth about [`ACCEL_PER_EFFORT`].
//! * [`Drive::OpenLoop`]: the measured `throttle` [%] and `brake_pressure` [bar] as they are.
//! * [`Drive::TrimmedPedals`]: the measured pedals with a small PI trim on the speed error
//!   (gains [`TRIM_KP`], [`TRIM_KI`]) on the pedal in use (the brake where the measured
//!   pressure exceeds [`TRIM_BRAKE_ON_BAR`], else the throttle): a right model follows the
//!   measured pedals exactly (the same wheel slips and load transfer as the car had), and a
//!   model whose engine, drag or brakes differ does not drift away in speed.
//!
//! Gears: the measured `gear` when the session has it (a paddle press whenever the model's gear
//! differs, one press per shift time), else the engine-speed rule of `rigsim sim` (up above
//! 6500 rpm, down below 4000 rpm).
//!
//! [`Mode::Whole`] runs the session in one go from `Model::reset_at(measured speed, gear)`;
//! [`Mode::PerSegment`] starts every segment afresh the same way [`ReplayOptions::lead_in_s`]
//! before its start (so drift on one straight does not spoil every later corner) and keeps only
//! the segment's own samples.
//!
//! Output: the simulated standard channels on the measured grid (the model state at the tick
//! nearest each grid time).

use crate::resample::Hold;
use crate::segment::Segment;
use rigsim_physics::channels::Channels;
use rigsim_physics::inputs::Drive as ModelDrive;
use rigsim_physics::manoeuvre::fill_row;
use rigsim_physics::{Inputs, Model, DT};

/// Brake pressure of effort −1 [bar] (as `rigsim sim`'s speed controller).
pub const BRAKE_BAR_PER_EFFORT: f64 = 40.0;
/// Longitudinal acceleration that one unit of effort is worth, roughly, for the F312 [m/s²]:
/// 40 bar ≈ 1 g of braking, full throttle ≈ 1 g at 100 km/h (175 kW / 600 kg / 28 m/s).
pub const ACCEL_PER_EFFORT: f64 = 9.81;

/// Slip ratio below which a braked wheel counts as locking [-] (a slick's Fx peak lies near
/// κ ≈ 0.1: thesis App. B).
pub const LOCK_SLIP: f64 = 0.12;

/// How throttle and brake are found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Drive {
    /// A controller makes the simulated speed follow the measured one.
    SpeedFollowing,
    /// The measured throttle and brake pressure.
    OpenLoop,
    /// The measured throttle and brake pressure with a PI trim on the speed error.
    TrimmedPedals,
}

/// Speed trim of [`Drive::TrimmedPedals`]: proportional gain [effort per m/s] (assumed: a tenth
/// of a unit of effort per 0.36 km/h, gentle enough not to fight the measured pedals).
pub const TRIM_KP: f64 = 1.0;
/// Integral gain [effort per m].
pub const TRIM_KI: f64 = 1.0;
/// Measured brake pressure above which the trim acts on the brake [bar].
pub const TRIM_BRAKE_ON_BAR: f64 = 0.5;

/// Whole session or segment by segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    Whole,
    PerSegment,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ReplayOptions {
    pub drive: Drive,
    pub mode: Mode,
    /// Per-segment mode: how long before a segment's start its run begins [s].
    pub lead_in_s: f64,
    /// Speed controller: how far ahead the measured speed is aimed at [s].
    pub preview_s: f64,
    /// Speed controller: half-width of the measured acceleration's central difference [s].
    pub accel_window_s: f64,
    /// Speed controller: proportional gain [effort per m/s].
    pub kp: f64,
    /// Speed controller: integral gain [effort per m].
    pub ki: f64,
    /// Zero-phase low-pass of the measured steering angle [Hz]; `None`: as measured.
    pub steer_filter_hz: Option<f64>,
}

/// Default steering pre-filter [Hz]. Measured on a lap by the autonomous driver logged at
/// 200 Hz through a 0.05 deg-noise angle sensor: the steering torque's error beyond the noise
/// is 2.0 % of its scale unfiltered, 1.4 % at 8 Hz, 0.75 % at 20 Hz, 0.85 % at 30 Hz (lower
/// cut-offs take the steering's own fast content away, higher ones let the noise through).
pub const STEER_FILTER_HZ: f64 = 20.0;

/// `x` sampled every `dt` through a 2nd-order Butterworth low-pass at `fc` forwards, then
/// backwards (zero phase, magnitude squared), each pass primed on its first sample.
pub fn zero_phase_lowpass(x: &[f64], fc: f64, dt: f64) -> Vec<f64> {
    if x.is_empty() || fc * dt >= 0.5 {
        return x.to_vec();
    }
    let pass = |v: &mut Vec<f64>| {
        let mut f = rigsim_physics::measurement::Biquad::butterworth(fc, dt);
        f.prime(v[0]);
        for y in v.iter_mut() {
            *y = f.step(*y);
        }
    };
    let mut y = x.to_vec();
    pass(&mut y);
    y.reverse();
    pass(&mut y);
    y.reverse();
    y
}

impl Default for ReplayOptions {
    fn default() -> Self {
        ReplayOptions {
            drive: Drive::SpeedFollowing,
            mode: Mode::Whole,
            lead_in_s: 1.0,
            preview_s: 0.02,
            accel_window_s: 0.05,
            kp: 4.0,
            ki: 4.0,
            steer_filter_hz: Some(STEER_FILTER_HZ),
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReplayError {
    #[error("replay needs the measured channel '{0}' ({1})")]
    Missing(&'static str, &'static str),
    #[error("per-segment replay needs the segments")]
    NoSegments,
}

/// What a replay gives.
#[derive(Debug, Clone)]
pub struct Replay {
    /// Simulated standard channels on the measured grid.
    pub channels: Channels,
    /// Model steps taken (lead-ins included).
    pub ticks: u64,
    /// RMS of simulated − measured speed over the output samples [km/h].
    pub speed_rms_kmh: f64,
}

/// The measured inputs, read at tick times by linear interpolation (gear: last sample).
struct Measured<'a> {
    t: &'a [f64],
    steer_deg: &'a [f64],
    speed_kmh: &'a [f64],
    throttle_pct: Option<&'a [f64]>,
    brake_bar: Option<&'a [f64]>,
    gear: Option<&'a [f64]>,
}

impl Measured<'_> {
    /// `y` at time `x` by a Catmull–Rom cubic through the four samples around it (exact for a
    /// cubic on a regular grid; its slope is continuous, so a rate derived from it has no
    /// steps), held at the ends.
    fn cubic(&self, y: &[f64], x: f64) -> f64 {
        let t = self.t;
        let n = t.len();
        if n < 2 || x <= t[0] {
            return y[0];
        }
        if x >= t[n - 1] {
            return y[n - 1];
        }
        let i = t.partition_point(|v| *v <= x); // t[i-1] <= x < t[i]
        let u = (x - t[i - 1]) / (t[i] - t[i - 1]);
        let (p1, p2) = (y[i - 1], y[i]);
        // the end intervals use a linear continuation for the missing neighbour
        let p0 = if i >= 2 { y[i - 2] } else { 2.0 * p1 - p2 };
        let p3 = if i + 1 < n { y[i + 1] } else { 2.0 * p2 - p1 };
        p1 + 0.5
            * u
            * (p2 - p0
                + u * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + u * (3.0 * (p1 - p2) + p3 - p0)))
    }

    /// `y` at time `x`: linear between the samples around it (or the sample at or before it),
    /// held at the ends.
    fn at(&self, y: &[f64], x: f64, hold: Hold) -> f64 {
        let t = self.t;
        let n = t.len();
        if x <= t[0] {
            return y[0];
        }
        if x >= t[n - 1] {
            return y[n - 1];
        }
        let i = t.partition_point(|v| *v <= x); // t[i-1] <= x < t[i]
        match hold {
            Hold::Previous => y[i - 1],
            Hold::Linear => {
                let w = (x - t[i - 1]) / (t[i] - t[i - 1]);
                y[i - 1] + (y[i] - y[i - 1]) * w
            }
        }
    }
}

struct Controller {
    integ: f64,
    last_press_tick: Option<u64>,
}

/// Replay `measured` through `model`. `segments` are needed for [`Mode::PerSegment`].
pub fn replay(
    model: &mut Model,
    measured: &Channels,
    segments: Option<&[Segment]>,
    o: &ReplayOptions,
) -> Result<Replay, ReplayError> {
    let need =
        |n: &'static str, why: &'static str| measured.column(n).ok_or(ReplayError::Missing(n, why));
    let t = need("t", "time")?;
    let steer_raw = need("steer_angle", "the prescribed steering")?;
    let steer_filtered = match o.steer_filter_hz {
        Some(fc) if t.len() > 1 => {
            let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
            Some(zero_phase_lowpass(steer_raw, fc, dt))
        }
        _ => None,
    };
    let m = Measured {
        t,
        steer_deg: steer_filtered.as_deref().unwrap_or(steer_raw),
        speed_kmh: need("speed", "the speed to follow and the start state")?,
        throttle_pct: measured.column("throttle"),
        brake_bar: measured.column("brake_pressure"),
        gear: measured.column("gear"),
    };
    if o.drive != Drive::SpeedFollowing {
        need("throttle", "driving on the measured pedals")?;
        need("brake_pressure", "driving on the measured pedals")?;
    }
    let n = m.t.len();
    let spans: Vec<(usize, usize)> = match o.mode {
        Mode::Whole => vec![(0, n.saturating_sub(1))],
        Mode::PerSegment => segments
            .ok_or(ReplayError::NoSegments)?
            .iter()
            .map(|s| (s.first, s.last))
            .collect(),
    };
    let mut out = Channels::standard();
    let width = out.names().len();
    let mut rows = vec![vec![0.0; width]; n];
    let mut ticks = 0u64;
    for (a, b) in spans {
        let lead = if o.mode == Mode::PerSegment {
            o.lead_in_s
        } else {
            0.0
        };
        // One tick before the first sample: every recorded row is a state after a step, as in
        // the measured log (a reset state has no loads, slips or accelerations yet).
        let ts = (m.t[a] - lead).max(m.t[0]) - DT;
        ticks += run_span(model, &m, ts, a, b, o, &mut rows);
    }
    let mut se = 0.0;
    for (r, v) in rows.iter().zip(m.speed_kmh) {
        out.push_row(r);
        se += (r[1] - v).powi(2);
    }
    Ok(Replay {
        channels: out,
        ticks,
        speed_rms_kmh: (se / n.max(1) as f64).sqrt(),
    })
}

/// One continuous run from `ts` recording grid samples `a..=b` into `rows`; returns the ticks.
fn run_span(
    model: &mut Model,
    m: &Measured,
    ts: f64,
    a: usize,
    b: usize,
    o: &ReplayOptions,
    rows: &mut [Vec<f64>],
) -> u64 {
    let v0 = m.at(m.speed_kmh, ts, Hold::Linear) / 3.6;
    let g0 = match m.gear {
        Some(g) => (m.at(g, ts, Hold::Previous).round() as i8).max(1),
        None => model.start_gear(v0),
    };
    model.reset_at(v0, g0);
    let shift_ticks = (model.setup().powertrain.shift_time_s / DT).ceil() as u64 + 20;
    let mut c = Controller {
        integ: 0.0,
        last_press_tick: None,
    };
    let mut k: u64 = 0;
    let tick_time = |k: u64| ts + k as f64 * DT;
    for (row, &tj) in rows[a..=b].iter_mut().zip(&m.t[a..=b]) {
        // Step until the model's time is the tick nearest the grid time.
        while tick_time(k) < tj - 0.5 * DT {
            let t_end = tick_time(k + 1);
            let inp = inputs(model, m, &mut c, t_end, k, shift_ticks, o);
            model.step(&inp);
            k += 1;
        }
        fill_row(row, model.state());
        row[0] = tj;
    }
    k
}

fn inputs(
    model: &Model,
    m: &Measured,
    c: &mut Controller,
    t_end: f64,
    k: u64,
    shift_ticks: u64,
    o: &ReplayOptions,
) -> Inputs {
    let s = model.state();
    let shift_s = model.setup().powertrain.shift_time_s;
    // Cubic: the column's inertia, damping and friction torques follow the steering rate and
    // acceleration, which a straight line between 5 ms samples gets wrong in steps.
    let sw = m.cubic(m.steer_deg, t_end).to_radians();
    let (throttle, brake) = match o.drive {
        Drive::OpenLoop => (
            m.at(m.throttle_pct.expect("checked"), t_end, Hold::Linear) / 100.0,
            m.at(m.brake_bar.expect("checked"), t_end, Hold::Linear),
        ),
        Drive::TrimmedPedals => {
            let throttle = m.at(m.throttle_pct.expect("checked"), t_end, Hold::Linear) / 100.0;
            let brake = m.at(m.brake_bar.expect("checked"), t_end, Hold::Linear);
            let e = m.at(m.speed_kmh, t_end, Hold::Linear) / 3.6 - s.speed;
            c.integ = (c.integ + e * DT).clamp(-1.0, 1.0);
            let trim = TRIM_KP * e + TRIM_KI * c.integ;
            if brake > TRIM_BRAKE_ON_BAR {
                (
                    throttle,
                    (brake - trim * BRAKE_BAR_PER_EFFORT).clamp(0.0, 110.0),
                )
            } else {
                ((throttle + trim).clamp(0.0, 1.0), brake)
            }
        }
        Drive::SpeedFollowing => {
            let v = |t: f64| m.at(m.speed_kmh, t, Hold::Linear) / 3.6;
            // Central difference, one-sided at the ends of the session.
            let (t0, t1) = (m.t[0], m.t[m.t.len() - 1]);
            let (a, b) = (
                (t_end - o.accel_window_s).max(t0),
                (t_end + o.accel_window_s).min(t1),
            );
            let a_ff = if b > a { (v(b) - v(a)) / (b - a) } else { 0.0 };
            let e = v(t_end + o.preview_s) - s.speed;
            let effort = a_ff / ACCEL_PER_EFFORT + o.kp * e + o.ki * c.integ;
            // A braked wheel locking (slip ratio below −LOCK_SLIP): more pressure would brake
            // less, so the pressure is held below the last one instead, as a driver would.
            let locking = s.brake_bar > 0.0 && s.corners.iter().any(|w| w.kappa < -LOCK_SLIP);
            let saturated = effort >= 1.0 || -effort * BRAKE_BAR_PER_EFFORT >= 110.0;
            // Anti-windup: no integration while saturated or locking in the error's direction.
            if !((saturated || locking) && effort.signum() == e.signum()) {
                c.integ = (c.integ + e * DT).clamp(-5.0, 5.0);
            }
            if effort >= 0.0 {
                (effort.min(1.0), 0.0)
            } else {
                let brake = (-effort * BRAKE_BAR_PER_EFFORT).min(110.0);
                (
                    0.0,
                    if locking {
                        brake.min(0.95 * s.brake_bar)
                    } else {
                        brake
                    },
                )
            }
        }
    };
    // The measured gear one shift time ahead: the press that made it came that much earlier.
    let target = match m.gear {
        Some(g) => m.at(g, t_end + shift_s, Hold::Previous).round() as i8,
        None if s.engine_rpm > 6500.0 => s.gear + 1,
        None if s.engine_rpm < 4000.0 => s.gear - 1,
        None => s.gear,
    };
    let n_gears = model.setup().powertrain.ratios.len() as i8;
    let target = target.clamp(1, n_gears);
    let free = c.last_press_tick.is_none_or(|p| k >= p + shift_ticks);
    let up = free && target > s.gear;
    let down = free && target < s.gear;
    if up || down {
        c.last_press_tick = Some(k);
    }
    let mut inp = Inputs::closed(sw, throttle, brake);
    if let ModelDrive::ClosedLoop(d) = &mut inp.drive {
        d.gear_up = up;
        d.gear_down = down;
    }
    inp
}
