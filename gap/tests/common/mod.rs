//! Sessions for the gap tests, made by stepping the real model (a lockstep physics run: the test
//! is the clock, one model step per 1 ms tick).
#![allow(dead_code)]

use rigsim_physics::channels::Channels;
use rigsim_physics::manoeuvre::fill_row;
use rigsim_physics::{Inputs, Model, Setup};
use rigsim_schemas::{SteeringTorque, VehicleState};
use std::path::{Path, PathBuf};

pub fn vehicle_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles/f312")
}

pub fn model() -> Model {
    Model::new(Setup::load(&vehicle_dir()).expect("vehicle loads")).expect("model builds")
}

/// A lockstep run: per tick the standard-channels row (as `rigsim sim` logs it) and the two
/// messages the physics node publishes.
pub struct LockstepRun {
    pub channels_1khz: Channels,
    pub vehicle_states: Vec<VehicleState>,
    pub steering_torques: Vec<SteeringTorque>,
}

/// `seconds` of driving at about 100 km/h in 4th: a 0.4 Hz, 25° weave with the throttle varied,
/// so every channel moves.
pub fn lockstep_weave(seconds: f64) -> LockstepRun {
    let mut m = model();
    m.reset_at(100.0 / 3.6, 4);
    let mut ch = Channels::standard();
    let mut row = vec![0.0; ch.names().len()];
    let mut vs = Vec::new();
    let mut st = Vec::new();
    let n = (seconds * 1000.0).round() as usize;
    for k in 0..n {
        let t = k as f64 * 1e-3;
        let sw = (25f64).to_radians() * (2.0 * std::f64::consts::PI * 0.4 * t).sin();
        let throttle = 0.4 + 0.2 * (0.7 * t).sin();
        m.step(&Inputs::closed(sw, throttle, 0.0));
        fill_row(&mut row, m.state());
        ch.push_row(&row);
        vs.push(m.to_vehicle_state());
        st.push(m.steering_torque());
    }
    LockstepRun {
        channels_1khz: ch,
        vehicle_states: vs,
        steering_torques: st,
    }
}

/// Every `every`-th row of `c` (starting with the first), as `rigsim sim --log-hz` logs.
pub fn every_nth(c: &Channels, every: usize) -> Channels {
    let names: Vec<(&str, &str)> = c
        .names()
        .iter()
        .zip(c.units())
        .map(|(n, u)| (n.as_str(), u.as_str()))
        .collect();
    let mut out = Channels::new(&names);
    let cols: Vec<&[f64]> = c.names().iter().map(|n| c.column(n).unwrap()).collect();
    let mut row = vec![0.0; cols.len()];
    for r in (0..c.len()).step_by(every) {
        for (v, col) in row.iter_mut().zip(&cols) {
            *v = col[r];
        }
        out.push_row(&row);
    }
    out
}

/// `ch` with column `name` replaced by `f(samples)` (a disagreement made by hand).
pub fn with(ch: &Channels, name: &str, f: impl Fn(&[f64]) -> Vec<f64>) -> Channels {
    let mut out = Channels::new(
        &ch.names()
            .iter()
            .zip(ch.units())
            .map(|(n, u)| (n.as_str(), u.as_str()))
            .collect::<Vec<_>>(),
    );
    let cols: Vec<Vec<f64>> = ch
        .names()
        .iter()
        .map(|n| {
            let c = ch.column(n).unwrap();
            if n == name {
                f(c)
            } else {
                c.to_vec()
            }
        })
        .collect();
    for k in 0..ch.len() {
        let row: Vec<f64> = cols.iter().map(|c| c[k]).collect();
        out.push_row(&row);
    }
    out
}
