//! The measured inputs replayed through the model offline, faster than real time.
//!
//! Per 1 ms tick the steering-wheel angle is prescribed from the measured `steer_angle`
//! (linear interpolation; a sample at time t records the input of the tick that ends at t, as
//! `rigsim sim` logs). The longitudinal side, by [`Drive`]:
//! * [`Drive::SpeedFollowing`]: a controller on throttle and brake makes the simulated speed
//!   follow the measured `speed`: feed-forward of the measured acceleration (its central
//!   difference over ±[`ReplayOptions::accel_window_s`]) plus a PI controller on the speed error
//!   against the measured speed [`ReplayOptions::preview_s`] ahead. Effort 1 = full throttle or
//!   [`BRAKE_BAR_PER_EFFORT`] of brake, worth about [`ACCEL_PER_EFFORT`].
//! * [`Drive::OpenLoop`]: the measured `throttle` [%] and `brake_pressure` [bar] as they are.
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
use std::f64::consts::PI;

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
}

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

/// The gear the engine-speed rule wants at `v` [m/s] from rest: the lowest below 6200 rpm (as
/// `rigsim sim` starts its runs).
fn gear_for(model: &Model, v: f64) -> i8 {
    let pt = &model.setup().powertrain;
    let r = model.setup().tyres[1].p.UNLOADED_RADIUS;
    for g in 1..=pt.ratios.len() as i8 {
        let rpm = v / r * pt.overall_ratio(g).unwrap_or(1.0) * 30.0 / PI;
        if rpm < 6200.0 {
            return g;
        }
    }
    pt.ratios.len() as i8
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
    let m = Measured {
        t: need("t", "time")?,
        steer_deg: need("steer_angle", "the prescribed steering")?,
        speed_kmh: need("speed", "the speed to follow and the start state")?,
        throttle_pct: measured.column("throttle"),
        brake_bar: measured.column("brake_pressure"),
        gear: measured.column("gear"),
    };
    if o.drive == Drive::OpenLoop {
        need("throttle", "open-loop drive")?;
        need("brake_pressure", "open-loop drive")?;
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
        None => gear_for(model, v0),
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
    let sw = m.at(m.steer_deg, t_end, Hold::Linear).to_radians();
    let (throttle, brake) = match o.drive {
        Drive::OpenLoop => (
            m.at(m.throttle_pct.expect("checked"), t_end, Hold::Linear) / 100.0,
            m.at(m.brake_bar.expect("checked"), t_end, Hold::Linear),
        ),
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
