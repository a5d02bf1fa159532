//! The effect library (issue 19 §1): every physical effect or sensor fault the identification
//! can add to the model, in one table ([`library`]). Adding a candidate is one entry here.
//!
//! Each candidate has one parameter (its main parameter, the one reported and checked), given
//! relative to the options the identification starts from: scales multiply the current value,
//! "shift" parameters move a split at a constant total, and sensor values are absolute. A
//! candidate's [`Candidate::apply`] writes its parameter into the model options in memory
//! and returns the options-file keys it set (with value and unit) for `options.toml`.
//!
//! `replay`: whether the candidate changes what the replay computes (physics, or the measured
//! steering angle that the replay prescribes) and so needs a replay per evaluation; the others
//! act on the measurement chain only and are evaluated on the simulated channels as they are.

use rigsim_physics::channels::Channels;
use rigsim_physics::{Options, Setup};
use rigsim_vehicle::Axle;

/// One options-file value a candidate sets: `key` (dotted path), value in `unit` (a switch has
/// unit [`SWITCH`] and value 1 for on, 0 for off).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Setting {
    pub key: String,
    pub value: f64,
    pub unit: &'static str,
}

/// Column compliance below which the column is modelled rigid [deg/(N·m)] (stiffness above
/// 28 600 N·m/rad; with the 0.02 kg·m² column inertia its mode would pass 190 Hz).
pub const RIGID_COMPLIANCE_DEG_PER_NM: f64 = 0.002;

/// The unit of a switch setting.
pub const SWITCH: &str = "switch";

/// What the library knows of the vehicle to express splits at a constant total.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitContext {
    /// Front share of the downforce at the aero map's reference ride heights [-].
    pub aero_front_share: f64,
    /// Front and rear anti-roll-bar roll stiffness at the start options [N·m/rad].
    pub arb_front: f64,
    pub arb_rear: f64,
}

impl SplitContext {
    pub fn of(setup: &Setup) -> SplitContext {
        let v = &setup.vehicle;
        // any speed: both axles scale with q
        let l = v.aero.loads(50.0, 0.010, 0.020);
        let o = &setup.options;
        let (f, r) = (
            l.front_downforce_n * o.front_downforce_scale,
            l.rear_downforce_n * o.rear_downforce_scale,
        );
        SplitContext {
            aero_front_share: if f + r > 0.0 { f / (f + r) } else { 0.5 },
            arb_front: v.arb_roll_stiffness_n_m_per_rad(Axle::Front) * o.arb_front_scale,
            arb_rear: v.arb_roll_stiffness_n_m_per_rad(Axle::Rear) * o.arb_rear_scale,
        }
    }
}

/// Whether a candidate is a physical effect or a sensor (measurement-chain) effect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    Physics,
    Measurement,
}

/// One candidate effect.
pub struct Candidate {
    pub name: &'static str,
    pub family: Family,
    /// The parameter's name and unit, as reported.
    pub parameter: &'static str,
    pub unit: &'static str,
    /// Bounds of the parameter.
    pub bounds: (f64, f64),
    /// Finite-difference step for the screening sensitivity (parameter units).
    pub probe: f64,
    /// The signature it leaves (README, reports).
    pub signature: &'static str,
    /// Whether evaluating it needs a replay (module docs).
    pub replay: bool,
    /// The parameter's value in the start options (its neutral point for this session).
    pub start: fn(&Options, &SplitContext) -> f64,
    /// Where the start value gives the residual no sensitivity to the parameter (a clip above
    /// every value), a first guess from the measured session to start the fit from instead.
    pub first_guess: Option<fn(&Channels) -> Option<f64>>,
    /// Write parameter `p` into `o` (which holds the start options) and list the keys set.
    pub apply: fn(&mut Options, &SplitContext, f64) -> Vec<Setting>,
}

fn set(key: &str, value: f64, unit: &'static str) -> Setting {
    Setting {
        key: key.into(),
        value,
        unit,
    }
}

/// `start` with each of `cands` set to its parameter in `p` (one each), and the options-file
/// keys they set: what every evaluation of a candidate (or pair) runs.
pub fn with_candidates(
    start: &Options,
    ctx: &SplitContext,
    cands: &[&Candidate],
    p: &[f64],
) -> (Options, Vec<Setting>) {
    let mut o = start.clone();
    let mut settings = Vec::new();
    for (c, v) in cands.iter().zip(p) {
        settings.extend((c.apply)(&mut o, ctx, *v));
    }
    (o, settings)
}

/// The library, in report order: physics first, then the measurement chain.
pub fn library() -> Vec<Candidate> {
    use Family::*;
    vec![
        Candidate {
            name: "tyre_relaxation",
            family: Physics,
            parameter: "relaxation_length_scale",
            unit: "1",
            bounds: (0.1, 10.0),
            probe: 0.5,
            signature: "a lag of ay, yaw rate and steering torque behind the steering that grows at low speed (a length, not a time)",
            replay: true,
            start: |o, _| o.tyre.relaxation_length_scale,
            first_guess: None,
            apply: |o, _, p| {
                o.tyre.relaxation = [true, true];
                o.tyre.relaxation_length_scale = p;
                vec![
                    set("tyre.relaxation_front", 1.0, SWITCH),
                    set("tyre.relaxation_rear", 1.0, SWITCH),
                    set("tyre.relaxation_length_scale", p, "1"),
                ]
            },
        },
        Candidate {
            name: "tyre_load_sensitivity",
            family: Physics,
            parameter: "load_sensitivity_scale",
            unit: "1",
            bounds: (0.2, 5.0),
            probe: 0.3,
            signature: "grip and steering torque off in proportion to the load transfer: grows with |ay| and with downforce",
            replay: true,
            start: |o, _| o.tyre.load_sensitivity_scale,
            first_guess: None,
            apply: |o, _, p| {
                o.tyre.load_sensitivity_scale = p;
                vec![set("tyre.load_sensitivity_scale", p, "1")]
            },
        },
        Candidate {
            name: "tyre_grip",
            family: Physics,
            parameter: "grip_scale",
            unit: "1",
            bounds: (0.5, 1.6),
            probe: 0.05,
            signature: "steering torque and ay differ near the limit (saturation earlier or later), little in the linear range",
            replay: true,
            start: |o, _| o.tyre.grip_scale,
            first_guess: None,
            apply: |o, _, p| {
                o.tyre.grip_scale = p;
                vec![set("tyre.grip_scale", p, "1")]
            },
        },
        Candidate {
            name: "aero_balance",
            family: Physics,
            parameter: "front_share_shift",
            unit: "1",
            bounds: (-0.25, 0.25),
            probe: 0.04,
            signature: "understeer (steering per ay) changing with V²: the balance moves with speed, not with ay",
            replay: true,
            start: |_, _| 0.0,
            first_guess: None,
            apply: |o, c, p| {
                let s = c.aero_front_share;
                o.front_downforce_scale *= 1.0 + p / s;
                o.rear_downforce_scale *= 1.0 - p / (1.0 - s);
                vec![
                    set("aero.front_downforce_scale", o.front_downforce_scale, "1"),
                    set("aero.rear_downforce_scale", o.rear_downforce_scale, "1"),
                ]
            },
        },
        Candidate {
            name: "aero_downforce",
            family: Physics,
            parameter: "downforce_scale",
            unit: "1",
            bounds: (0.3, 2.5),
            probe: 0.15,
            signature: "grip and steering torque that grow with V² at both axles alike",
            replay: true,
            start: |_, _| 1.0,
            first_guess: None,
            apply: |o, _, p| {
                o.front_downforce_scale *= p;
                o.rear_downforce_scale *= p;
                vec![
                    set("aero.front_downforce_scale", o.front_downforce_scale, "1"),
                    set("aero.rear_downforce_scale", o.rear_downforce_scale, "1"),
                ]
            },
        },
        Candidate {
            name: "column_compliance",
            family: Physics,
            // Fitted as compliance (twist per torque, 0 = rigid) so that "off" is the start of
            // a continuous range; written to the file as the torsional stiffness.
            parameter: "column_compliance",
            unit: "deg/(N*m)",
            bounds: (0.0, 0.5),
            probe: 0.01,
            signature: "road wheels steer less than the steering wheel in proportion to the torque: a torque-dependent steering gain and a lag of the torque",
            replay: true,
            start: |o, _| {
                if o.steering.column_compliance {
                    (1.0 / o.steering.column_stiffness).to_degrees()
                } else {
                    0.0
                }
            },
            first_guess: None,
            apply: |o, _, p| {
                // Below RIGID_COMPLIANCE the column counts as rigid: the stiffer spring would
                // ring above what the 1 ms step integrates (k/J < (2/dt)²).
                if p < RIGID_COMPLIANCE_DEG_PER_NM {
                    o.steering.column_compliance = false;
                    return vec![set("steering.column_compliance", 0.0, SWITCH)];
                }
                o.steering.column_compliance = true;
                o.steering.column_stiffness = 1.0 / p.to_radians();
                vec![
                    set("steering.column_compliance", 1.0, SWITCH),
                    set("steering.column_stiffness", o.steering.column_stiffness, "N*m/rad"),
                ]
            },
        },
        Candidate {
            name: "column_friction",
            family: Physics,
            parameter: "column_friction",
            unit: "N*m",
            bounds: (0.0, 6.0),
            probe: 0.5,
            signature: "a steering-torque step of ± the friction whenever the steering rate changes sign (hysteresis)",
            replay: true,
            start: |o, _| o.steering.column_friction,
            first_guess: None,
            apply: |o, _, p| {
                o.steering.column_friction = p;
                vec![set("steering.column_friction", p, "N*m")]
            },
        },
        Candidate {
            name: "caster_trail",
            family: Physics,
            parameter: "caster_trail_offset",
            unit: "mm",
            bounds: (-40.0, 40.0),
            probe: 5.0,
            signature: "steering torque off in proportion to the front lateral force (a torque gain that follows ay, not the torque sensor)",
            replay: true,
            start: |o, _| o.steering.caster_trail_offset * 1000.0,
            first_guess: None,
            apply: |o, _, p| {
                o.steering.caster_trail_offset = p / 1000.0;
                vec![set("steering.caster_trail_offset", p, "mm")]
            },
        },
        Candidate {
            name: "steering_ratio",
            family: Physics,
            parameter: "steering_ratio_scale",
            unit: "1",
            bounds: (0.6, 1.6),
            probe: 0.05,
            signature: "ay and yaw rate per steering angle off at every speed, steering torque per ay unchanged",
            replay: true,
            start: |o, _| o.steering.steering_ratio_scale,
            first_guess: None,
            apply: |o, _, p| {
                o.steering.steering_ratio_scale = p;
                vec![set("steering.steering_ratio_scale", p, "1")]
            },
        },
        Candidate {
            name: "roll_stiffness_split",
            family: Physics,
            parameter: "front_arb_share_shift",
            unit: "1",
            bounds: (-0.4, 0.4),
            probe: 0.1,
            signature: "understeer changing with |ay| (load transfer between axles) but not with speed",
            replay: true,
            start: |_, _| 0.0,
            first_guess: None,
            apply: |o, c, p| {
                let total = c.arb_front + c.arb_rear;
                let f = (c.arb_front + p * total) / c.arb_front.max(1e-9);
                let r = (c.arb_rear - p * total) / c.arb_rear.max(1e-9);
                o.arb_front_scale *= f.max(0.0);
                o.arb_rear_scale *= r.max(0.0);
                vec![
                    set("suspension.arb_front_scale", o.arb_front_scale, "1"),
                    set("suspension.arb_rear_scale", o.arb_rear_scale, "1"),
                ]
            },
        },
        Candidate {
            name: "steer_angle_offset",
            family: Measurement,
            parameter: "offset",
            unit: "deg",
            bounds: (-10.0, 10.0),
            probe: 0.5,
            signature: "the car turns on the straights: ay and yaw rate offset where the measured steering is zero",
            replay: true,
            start: |o, _| o.measurement.get("steer_angle").offset,
            first_guess: None,
            apply: |o, _, p| {
                o.measurement.get_mut("steer_angle").offset = p;
                vec![set("measurement.steer_angle.offset", p, "deg")]
            },
        },
        Candidate {
            name: "steer_angle_gain",
            family: Measurement,
            parameter: "gain",
            unit: "1",
            bounds: (0.6, 1.6),
            probe: 0.05,
            signature: "ay, yaw rate and steering torque per measured steering angle all off by one factor",
            replay: true,
            start: |o, _| o.measurement.get("steer_angle").gain,
            first_guess: None,
            apply: |o, _, p| {
                o.measurement.get_mut("steer_angle").gain = p;
                vec![set("measurement.steer_angle.gain", p, "1")]
            },
        },
        Candidate {
            name: "steer_torque_offset",
            family: Measurement,
            parameter: "offset",
            unit: "N*m",
            bounds: (-10.0, 10.0),
            probe: 0.2,
            signature: "steering torque offset everywhere, also on the straights",
            replay: false,
            start: |o, _| o.measurement.get("steer_torque").offset,
            first_guess: None,
            apply: |o, _, p| {
                o.measurement.get_mut("steer_torque").offset = p;
                vec![set("measurement.steer_torque.offset", p, "N*m")]
            },
        },
        Candidate {
            name: "steer_torque_gain",
            family: Measurement,
            parameter: "gain",
            unit: "1",
            bounds: (0.3, 3.0),
            probe: 0.05,
            signature: "steering torque off by one factor, ay and yaw rate right",
            replay: false,
            start: |o, _| o.measurement.get("steer_torque").gain,
            first_guess: None,
            apply: |o, _, p| {
                o.measurement.get_mut("steer_torque").gain = p;
                vec![set("measurement.steer_torque.gain", p, "1")]
            },
        },
        Candidate {
            name: "steer_torque_clip",
            family: Measurement,
            parameter: "clip",
            unit: "N*m",
            bounds: (0.5, 60.0),
            probe: -0.5,
            signature: "measured steering torque flat-topped at a level the simulated one passes (a sensor or motor limit)",
            replay: false,
            start: |o, _| o.measurement.get("steer_torque").clip.unwrap_or(60.0),
            // a clipped channel tops out at its limit: start at the measured peak
            first_guess: Some(|m| {
                let x = m.column("steer_torque")?;
                Some(x.iter().fold(0.0f64, |p, v| p.max(v.abs())))
            }),
            apply: |o, _, p| {
                o.measurement.get_mut("steer_torque").clip = Some(p);
                vec![set("measurement.steer_torque.clip", p, "N*m")]
            },
        },
        Candidate {
            name: "steer_torque_lag",
            family: Measurement,
            parameter: "lag",
            unit: "s",
            bounds: (0.0, 0.5),
            probe: 0.01,
            signature: "measured steering torque late and smoothed against the simulated one (first-order lag)",
            replay: false,
            start: |o, _| o.measurement.get("steer_torque").lag_s,
            first_guess: None,
            apply: |o, _, p| {
                o.measurement.get_mut("steer_torque").lag_s = p;
                vec![set("measurement.steer_torque.lag", p, "s")]
            },
        },
        Candidate {
            name: "ay_delay",
            family: Measurement,
            parameter: "delay",
            unit: "s",
            bounds: (0.0, 0.5),
            probe: 0.01,
            signature: "measured ay late by a constant time against the simulated one (pure delay)",
            replay: false,
            start: |o, _| o.measurement.get("ay").delay_s,
            first_guess: None,
            apply: |o, _, p| {
                o.measurement.get_mut("ay").delay_s = p;
                vec![set("measurement.ay.delay", p, "s")]
            },
        },
        Candidate {
            name: "ay_offset",
            family: Measurement,
            parameter: "offset",
            unit: "g",
            bounds: (-0.5, 0.5),
            probe: 0.02,
            signature: "ay offset everywhere, also on the straights (a tilted or zeroed accelerometer)",
            replay: false,
            start: |o, _| o.measurement.get("ay").offset,
            first_guess: None,
            apply: |o, _, p| {
                o.measurement.get_mut("ay").offset = p;
                vec![set("measurement.ay.offset", p, "g")]
            },
        },
        Candidate {
            name: "yaw_rate_gain",
            family: Measurement,
            parameter: "gain",
            unit: "1",
            bounds: (0.5, 2.0),
            probe: 0.05,
            signature: "yaw rate off by one factor, ay and steering torque right",
            replay: false,
            start: |o, _| o.measurement.get("yaw_rate").gain,
            first_guess: None,
            apply: |o, _, p| {
                o.measurement.get_mut("yaw_rate").gain = p;
                vec![set("measurement.yaw_rate.gain", p, "1")]
            },
        },
    ]
}

/// The candidate called `name`.
pub fn candidate(name: &str) -> Option<Candidate> {
    library().into_iter().find(|c| c.name == name)
}
