//! Closed loop: the driver laps tracks/default.toml in the test bicycle model
//! (tests/common, assumed F3-like numbers) without leaving the track.

mod common;

use common::{Car, State};
use rigsim_driver::{Driver, DriverMode, DriverParams};
use rigsim_track::{LapTimer, Track};

fn track(name: &str) -> Track {
    Track::load(format!(
        "{}/../../tracks/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap_or_else(|e| panic!("{e}"))
}

/// Driver parameters matched to the test car (what the lead will do from the vehicle file).
fn params_for(car: &Car) -> DriverParams {
    // Plan for 80 % of the peak grip: the tanh tyres give the last 20 % only at huge slip.
    DriverParams::for_vehicle(&car.knowledge(), 0.8)
}

struct LapRun {
    laps: Vec<f64>,
    max_offset_m: f64,
    max_lat_g: f64,
    max_speed_mps: f64,
    sim_s: f64,
}

/// Laps from 60 m before the line, on the centreline, at `u0` m/s in `gear`.
fn run_laps(
    track: &Track,
    params: DriverParams,
    u0: f64,
    gear: i32,
    laps_wanted: u32,
    max_time_s: f64,
) -> LapRun {
    let car = Car::default();
    let mut driver = Driver::new(params, DriverMode::Lap, track).unwrap();
    let s0 = track.length_m() - 60.0;
    let (x, y, h) = track.point_at(s0, 0.0);
    let mut st = State {
        x_m: x,
        y_m: y,
        yaw_rad: h,
        u_mps: u0,
        gear,
        ..State::default()
    };
    let mut timer = LapTimer::new(track.length_m());
    let dt = 0.001;
    let mut out = LapRun {
        laps: vec![],
        max_offset_m: 0.0,
        max_lat_g: 0.0,
        max_speed_mps: 0.0,
        sim_s: 0.0,
    };
    let mut hint = Some(s0);
    while st.time_s < max_time_s && timer.laps_completed() < laps_wanted {
        let obs = car.observe(&st);
        let cmd = driver.step(&obs, track);
        car.step(&mut st, &cmd, dt);
        let pos = track.project(st.x_m, st.y_m, hint);
        hint = Some(pos.s_m);
        if let Some(lap) = timer.update(pos.s_m, st.time_s) {
            out.laps.push(lap);
        }
        assert!(st.x_m.is_finite() && st.u_mps.is_finite());
        out.max_offset_m = out.max_offset_m.max(pos.lateral_offset_m.abs());
        out.max_lat_g = out.max_lat_g.max(st.lat_accel_mps2.abs() / common::G);
        out.max_speed_mps = out.max_speed_mps.max(st.u_mps);
    }
    out.sim_s = st.time_s;
    out
}

#[test]
fn laps_the_default_circuit_without_leaving_it() {
    let t = track("default.toml");
    // Rolling start at 20 m/s in 2nd gear, driver parameters matched to the car.
    let r = run_laps(&t, params_for(&Car::default()), 20.0, 2, 2, 400.0);
    println!(
        "default circuit: laps {:?} s, max |offset| {:.2} m (half width ≥ 6 m), max lateral {:.2} g, top speed {:.1} km/h",
        r.laps, r.max_offset_m, r.max_lat_g, r.max_speed_mps * 3.6
    );
    assert_eq!(
        r.laps.len(),
        2,
        "completed {} laps in {} s",
        r.laps.len(),
        r.sim_s
    );
    // The narrowest part of the default circuit is 12 m wide.
    assert!(
        r.max_offset_m < 6.0,
        "left the track: max |offset| {} m",
        r.max_offset_m
    );
    // Sanity bound from the speed profile: not slower than 1.5 × the ideal profile lap.
    let ideal = Driver::new(params_for(&Car::default()), DriverMode::Lap, &t)
        .unwrap()
        .profile()
        .ideal_lap_time_s();
    println!("ideal profile lap {ideal:.2} s");
    assert!(
        r.laps[1] < 1.5 * ideal && r.laps[1] > 0.9 * ideal,
        "lap {} s vs profile {ideal} s",
        r.laps[1]
    );
}

#[test]
fn default_parameters_and_a_standing_start_also_lap() {
    // The driver's own defaults (2 g flat, no downforce or understeer knowledge) from rest in
    // neutral: it must still find first gear, get going and stay on the track.
    let t = track("default.toml");
    let r = run_laps(&t, DriverParams::default(), 0.0, 0, 2, 400.0);
    println!(
        "defaults, standing start: laps {:?} s, max |offset| {:.2} m",
        r.laps, r.max_offset_m
    );
    assert_eq!(r.laps.len(), 2);
    assert!(
        r.max_offset_m < 6.0,
        "left the track: max |offset| {} m",
        r.max_offset_m
    );
}
