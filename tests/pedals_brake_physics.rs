//! Mock pedals drive the physics node in lockstep, and the car brakes as the pressure profile
//! asks (issue 8 §4).
//!
//! Two real processes, `rigsim node physics --lockstep` and `rigsim node inputs --mock steps:...
//! --lockstep`, on a loopback bus whose hub is this test (it records every `VehicleState` it
//! receives). The inputs node stamps tick k's pedals `header.tick = k` and waits for the physics'
//! `VehicleState` of tick k before sending k + 1; the physics steps exactly when inputs for its
//! next tick arrive. So the run is deterministic and independent of wall time, and the test only
//! looks at `VehicleState` values (sim ticks, speed, applied pressure, loads, wheel speeds).
//!
//! Profile: 200 km/h rolling start on the flat 2 km straight, throttle 0 throughout; brake line
//! pressure 0 bar for 1.5 s (coast), then 15 bar for 1.5 s, then 30 bar for 1.5 s (steps).
//! In each phase the measured deceleration (least-squares slope of speed over sim time in the
//! phase's last second) is compared with a hand calculation from the car's data files (below).
//!
//! A second test runs the demo's pedal chain in lockstep: the autonomous driver publishing its
//! pedal demand (`--pedal-topic`), the inputs node as a simulated pedal box (`--follow`), and
//! the physics driven by the pedal box's output.

mod common;

use common::{child_bus_args, hub, rigsim, unique_rig, Proc};
use rigsim_inputs::source::Follower;
use rigsim_inputs::Calibration;
use rigsim_schemas::{DriverInputs, VehicleState};
use rigsim_track::Track;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// Pressure levels of the profile [bar] and how long each is held [s].
const LEVELS_BAR: [f64; 3] = [0.0, 15.0, 30.0];
const HOLD_S: f64 = 1.5;
/// Rolling start [km/h].
const START_KMH: f64 = 200.0;
/// Skipped at the start of each phase before measuring [ticks = ms]: the pitch/heave response
/// to the pressure step and the tyres' slip relaxation settle well within this (relaxation
/// length ≈ 0.1–0.3 m at ≥ 20 m/s is ≈ 10 ms; body pitch mode ≈ 2–3 Hz, damped).
const SETTLE_TICKS: u64 = 500;

// ---- Hand-calculation data, each from the file named -------------------------------------------
/// vehicles/f312/masses.toml `vehicle.total_mass` [kg].
const MASS_KG: f64 = 565.0;
/// vehicles/f312/brakes.toml: front `piston_area_per_side` 16.15 cm², `pad_friction` 0.45,
/// `effective_radius` 115 mm; torque = p · A · 2 faces · μ · r (the file's formula) [N·m per Pa].
const FRONT_NM_PER_PA: f64 = 16.15e-4 * 2.0 * 0.45 * 0.115;
/// brakes.toml rear: 14.14 cm², 0.45, 110 mm, at `rear_pressure_ratio` 0.80 of the line
/// pressure [N·m per Pa of front line pressure].
const REAR_NM_PER_PA: f64 = 0.80 * 14.14e-4 * 2.0 * 0.45 * 0.110;
/// vehicles/f312/tyres/{front,rear}.tir `UNLOADED_RADIUS` [m] and `VERTICAL_STIFFNESS` [N/m]:
/// loaded radius = R0 − Fz / Kz (the model's linear tyre spring; Fz from the state).
const R0_M: f64 = 0.2755;
const KZ_N_PER_M: f64 = 170_000.0;
/// .tir `QSY1` = 0.01 with QSY2..QSY6 = 0, QSY7 = 1: rolling-resistance moment My = 0.01 · R0 · Fz
/// (MF-Tyre My with these coefficients), i.e. a force 0.01 · Fz · R0 / rl at the contact.
const QSY1: f64 = 0.01;
/// vehicles/f312/aero.toml: `air_density` 1.225 kg/m³, `drag_area` 0.65 m² → drag = ½ ρ CdA v².
const HALF_RHO_CDA: f64 = 0.5 * 1.225 * 0.65;
/// vehicles/f312/powertrain.toml: gear `ratios`, `final_drive` 2.33, closed-throttle drag
/// torque 15 N·m + 0.005 N·m/rpm (`friction_torque_base`, `friction_torque_per_rpm`), engine
/// `inertia` 0.08 kg·m² (reflected to the rear wheels as J·i², half each).
const RATIOS: [f64; 6] = [2.92, 2.20, 1.79, 1.52, 1.32, 1.17];
const FINAL_DRIVE: f64 = 2.33;
const ENGINE_DRAG_NM: f64 = 15.0;
const ENGINE_DRAG_NM_PER_RPM: f64 = 0.005;
const ENGINE_INERTIA: f64 = 0.08;
/// vehicles/f312/masses.toml wheel spin inertias (front, rear) [kg·m²].
const J_FRONT: f64 = 0.5617;
const J_REAR: f64 = 0.6919;

/// The hand-calculated deceleration from the forces [m/s², positive = slowing] in the state `s`
/// with the brake line at `s.brake_bar` and the throttle closed:
///
/// a · (m + Σ J_i / rl_i²) = Σ T_brake,i / rl_i + T_engine drag · i / rl_rear + ½ ρ CdA v²
///                           + Σ 0.01 · Fz_i · R0 / rl_i
///
/// (each wheel: J ω̇ = −T_brake − Fx·rl + My + T_drive with ω̇ = −a / r; summed with the body's
/// m·a = −ΣFx − drag). The gearbox efficiency is not applied to engine braking (powertrain.rs
/// applies it under drive only). Approximation: the wheels' angular deceleration is taken as
/// a / rl; it is a / re, and the .tir's effective rolling radius (BREFF/DREFF/FREFF) is ≈ 6 mm
/// larger than rl at these loads, so the rotating-inertia term (≈ 8 % of the effective mass) is
/// ≈ 2 % too big: the forces-only value is low by ≈ 0.2 %.
fn hand_decel_from_forces(s: &VehicleState) -> f64 {
    let p_pa = s.brake_bar * 1e5;
    let rl: Vec<f64> = s
        .corners
        .iter()
        .map(|c| R0_M - c.fz_n / KZ_N_PER_M)
        .collect();
    let torque = [
        FRONT_NM_PER_PA * p_pa,
        FRONT_NM_PER_PA * p_pa,
        REAR_NM_PER_PA * p_pa,
        REAR_NM_PER_PA * p_pa,
    ];
    let brake_n: f64 = (0..4).map(|i| torque[i] / rl[i]).sum();
    let ratio = RATIOS[(s.gear - 1) as usize] * FINAL_DRIVE;
    let rl_rear = 0.5 * (rl[2] + rl[3]);
    let engine_n = (ENGINE_DRAG_NM + ENGINE_DRAG_NM_PER_RPM * s.engine_rpm) * ratio / rl_rear;
    let v = s.velocity_mps[0];
    let drag_n = HALF_RHO_CDA * v * v;
    let roll_n: f64 = (0..4)
        .map(|i| QSY1 * s.corners[i].fz_n * R0_M / rl[i])
        .sum();
    let j_rear = J_REAR + 0.5 * ENGINE_INERTIA * ratio * ratio;
    let j = [J_FRONT, J_FRONT, j_rear, j_rear];
    let m_eff = MASS_KG + (0..4).map(|i| j[i] / (rl[i] * rl[i])).sum::<f64>();
    (brake_n + engine_n + drag_n + roll_n) / m_eff
}

/// Least-squares slope of speed [m/s] over sim time [s].
fn speed_slope(states: &[&VehicleState]) -> f64 {
    let n = states.len() as f64;
    let t: Vec<f64> = states.iter().map(|s| s.header.tick as f64 * 1e-3).collect();
    let v: Vec<f64> = states.iter().map(|s| s.speed_mps).collect();
    let (tm, vm) = (t.iter().sum::<f64>() / n, v.iter().sum::<f64>() / n);
    let sxy: f64 = t.iter().zip(&v).map(|(t, v)| (t - tm) * (v - vm)).sum();
    let sxx: f64 = t.iter().map(|t| (t - tm) * (t - tm)).sum();
    sxy / sxx
}

/// The two lockstep runs go one after the other: on a 2-core machine two at once load the
/// loopback enough for the best-effort 1 kHz topics to drop many samples to the recorder.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn mock_pedal_steps_brake_the_car_as_the_pressure_asks() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let rig = unique_rig("pedals-brake");
    let hub = hub(&rig);
    let states_q = hub.queue::<VehicleState>(100_000).unwrap();
    let bus = child_bus_args(&hub);
    let total_s = HOLD_S * LEVELS_BAR.len() as f64;

    let mut physics_cmd = rigsim();
    physics_cmd
        .args([
            "node",
            "physics",
            "--lockstep",
            "--start-speed",
            &START_KMH.to_string(),
        ])
        .args(["--seconds", &total_s.to_string()])
        .arg("--vehicle")
        .arg(root().join("vehicles/f312"))
        .arg("--track")
        .arg(root().join("tracks/straight.toml"))
        .args(&bus);
    let mut physics = Proc::spawn(physics_cmd);

    let levels: Vec<String> = LEVELS_BAR.iter().map(|b| b.to_string()).collect();
    let profile = format!(
        "steps:throttle=0,brake_bar={},hold_s={HOLD_S}",
        levels.join("/")
    );
    let mut inputs_cmd = rigsim();
    inputs_cmd
        .args(["node", "inputs", "--lockstep", "--mock", &profile])
        .args(&bus);
    let _inputs = Proc::spawn(inputs_cmd);

    // Record until the physics exits after `total_s` of sim time (the deadline only guards a
    // hang; nothing below depends on how long the run took).
    let last_tick = (total_s * 1000.0).round() as u64;
    let mut by_tick: BTreeMap<u64, VehicleState> = BTreeMap::new();
    let deadline = Instant::now() + Duration::from_secs(300);
    let mut exited = None;
    while Instant::now() < deadline {
        while let Some(r) = states_q.try_recv() {
            by_tick.insert(r.msg.header.tick, r.msg);
        }
        if exited.is_none() {
            exited = physics.child.try_wait().unwrap();
        }
        if exited.is_some() {
            std::thread::sleep(Duration::from_millis(300));
            while let Some(r) = states_q.try_recv() {
                by_tick.insert(r.msg.header.tick, r.msg);
            }
            break;
        }
        if let Some(r) = states_q.recv_timeout(Duration::from_millis(50)) {
            by_tick.insert(r.msg.header.tick, r.msg);
        }
    }
    let status = exited.expect("the physics did not finish its 4.5 s of sim time within 300 s");
    assert!(status.success(), "physics exited with {status}");
    assert_eq!(
        by_tick.keys().next_back().copied(),
        Some(last_tick),
        "the run reached its last tick"
    );
    // The best-effort 1 kHz topic may drop a few samples to this recorder under load; the
    // regression below needs most, not all, of them.
    assert!(
        by_tick.len() as u64 > last_tick * 9 / 10,
        "only {} of {last_tick} states recorded",
        by_tick.len()
    );

    let mut decel = Vec::new();
    for &level in &LEVELS_BAR {
        // The phase is where the physics applied this pressure (VehicleState.brake_bar), so the
        // test does not assume which tick the inputs node started at.
        let phase: Vec<&VehicleState> = by_tick
            .values()
            .filter(|s| s.header.tick > 0 && s.brake_bar == level)
            .collect();
        let first = phase
            .first()
            .unwrap_or_else(|| panic!("no tick applied {level} bar"))
            .header
            .tick;
        let last = phase.last().unwrap().header.tick;
        assert!(
            last - first + 1 >= 1490,
            "{level} bar applied on ticks {first}..={last} only"
        );
        let window: Vec<&VehicleState> = phase
            .into_iter()
            .filter(|s| s.header.tick >= first + SETTLE_TICKS)
            .collect();
        assert!(
            window.len() > 800,
            "{level} bar: {} states in the window",
            window.len()
        );
        assert!(
            window.iter().all(|s| s.throttle == 0.0 && s.gear >= 1),
            "throttle closed, in gear"
        );

        let measured = -speed_slope(&window);
        let mean = |f: &dyn Fn(&VehicleState) -> f64| {
            window.iter().map(|s| f(s)).sum::<f64>() / window.len() as f64
        };
        // Forces only: the model's contact forces lie in the road plane and along its normal, so
        // the body's aero-induced pitch (0.1–0.4° nose-up here) adds no g·sin(pitch) term.
        let hand = mean(&hand_decel_from_forces);
        let v0 = window.first().unwrap().speed_mps * 3.6;
        let v1 = window.last().unwrap().speed_mps * 3.6;
        let worst_slip = window
            .iter()
            .flat_map(|s| s.corners.iter().map(|c| c.slip_ratio))
            .fold(0.0f64, f64::min);
        println!(
            "{level:>4} bar: measured {measured:.3} m/s², hand calculation from the forces {hand:.3} m/s² ({:+.2} %), {v0:.1} → {v1:.1} km/h, gear {}, most negative slip ratio {worst_slip:.4}",
            100.0 * (measured - hand) / hand,
            window[0].gear
        );
        // Tolerance 0.5 %: what the hand calculation leaves out is worth < 0.5 % together (wheel
        // inertia at a/rl instead of a/re, ≈ +0.2 % — the measured value is expected that much
        // above the hand one, as it is: +0.15 … +0.21 %; the tyre damping share of the load in
        // rl and slip/pitch still settling, far smaller after 0.5 s; the speed's curvature
        // within the 1 s window, < 0.1 % with a linear fit against the window's mean
        // prediction). A body-axis gravity term at the 0.1–0.4° aero pitch would add
        // 0.02–0.07 m/s² (0.2–2.5 %; the model had one until its contact forces went to the road
        // frame). A real error in the brake path is larger still: no rear circuit ratio (rear
        // torque +25 % → ≈ +9 % at 30 bar), one friction face instead of two (≈ −40 %), the
        // brake torque acting at the unloaded radius (≈ −4 %), or the engine braking missing
        // (≈ −9 % at 15 bar).
        assert!(
            (measured - hand).abs() <= 0.005 * hand,
            "{level} bar: measured {measured:.3} m/s², hand calculation {hand:.3} m/s²"
        );

        // No wheel lock: every wheel keeps turning at about road speed (slip ratio −1 is locked).
        for s in &window {
            for (i, c) in s.corners.iter().enumerate() {
                assert!(
                    c.slip_ratio > -0.10 && c.wheel_speed_rad_s > 0.0,
                    "{level} bar, tick {}: corner {i} slip ratio {:.3}, wheel speed {:.1} rad/s",
                    s.header.tick,
                    c.slip_ratio,
                    c.wheel_speed_rad_s
                );
            }
        }
        decel.push(measured);
    }
    assert!(
        decel[0] < decel[1] && decel[1] < decel[2],
        "deceleration rises with pressure: {decel:?}"
    );
}

/// Suffix of the driver's pedal demand in the chain test (the demo's).
const DEMAND: &str = "driver/pedal-demand";

/// Driver → pedal demand → simulated pedal box → physics, all in lockstep, 30 s of the default
/// track from a 100 km/h rolling start (the first braking zone included). Checked on the recorded messages:
/// - the physics applied, tick by tick, exactly the pedal box's `driver/inputs` (not the demand);
/// - those equal the library's pedal box (`Follower`, the same code) fed with the recorded
///   demands — so the node adds nothing and loses nothing — and differ from the demand only by
///   the pedal path (quantisation, 1 ms low-pass, dead zones);
/// - the car laps: it covers more than 80 % of 30 s × 100 km/h.
#[test]
fn driver_pedal_demand_through_the_pedal_box_drives_the_car() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let rig = unique_rig("pedal-chain");
    let hub = hub(&rig);
    let states_q = hub.queue::<VehicleState>(100_000).unwrap();
    let official_q = hub.queue::<DriverInputs>(100_000).unwrap();
    let demand_q = hub
        .queue_on::<DriverInputs>(hub.topics().key(DEMAND), 100_000)
        .unwrap();
    let bus = child_bus_args(&hub);
    let seconds = 30u64;
    let track = root().join("tracks/default.toml");

    let mut physics_cmd = rigsim();
    physics_cmd
        .args([
            "node",
            "physics",
            "--lockstep",
            "--start-speed",
            "100",
            "--seconds",
            &seconds.to_string(),
        ])
        .arg("--vehicle")
        .arg(root().join("vehicles/f312"))
        .arg("--track")
        .arg(&track)
        .args(&bus);
    let mut physics = Proc::spawn(physics_cmd);
    let mut driver_cmd = rigsim();
    driver_cmd
        .args([
            "node",
            "driver",
            "--lockstep",
            "--mode",
            "lap",
            "--pedal-topic",
            DEMAND,
        ])
        .arg("--track")
        .arg(&track)
        .args(&bus);
    let _driver = Proc::spawn(driver_cmd);
    let mut inputs_cmd = rigsim();
    inputs_cmd
        .args(["node", "inputs", "--lockstep", "--follow", DEMAND])
        .arg("--calibration")
        .arg(root().join("nodes/inputs/pedals.example.toml"))
        .args(&bus);
    let _inputs = Proc::spawn(inputs_cmd);

    let (mut states, mut official, mut demand) =
        (BTreeMap::new(), BTreeMap::new(), BTreeMap::new());
    let drain = |states: &mut BTreeMap<u64, VehicleState>,
                 official: &mut BTreeMap<u64, DriverInputs>,
                 demand: &mut BTreeMap<u64, DriverInputs>| {
        while let Some(r) = states_q.try_recv() {
            states.insert(r.msg.header.tick, r.msg);
        }
        while let Some(r) = official_q.try_recv() {
            official.insert(r.msg.header.tick, r.msg);
        }
        while let Some(r) = demand_q.try_recv() {
            demand.insert(r.msg.header.tick, r.msg);
        }
    };
    let deadline = Instant::now() + Duration::from_secs(400);
    let mut exited = None;
    while Instant::now() < deadline && exited.is_none() {
        drain(&mut states, &mut official, &mut demand);
        exited = physics.child.try_wait().unwrap();
        std::thread::sleep(Duration::from_millis(20));
    }
    let status = exited.expect("the physics did not finish its 30 s of sim time within 400 s");
    assert!(status.success(), "physics exited with {status}");
    std::thread::sleep(Duration::from_millis(300));
    drain(&mut states, &mut official, &mut demand);
    let last = seconds * 1000;
    assert_eq!(states.keys().next_back().copied(), Some(last));
    for (name, n) in [
        ("states", states.len()),
        ("pedal box outputs", official.len()),
        ("demands", demand.len()),
    ] {
        assert!(
            n as u64 > last * 9 / 10,
            "only {n} {name} of {last} ticks recorded"
        );
    }

    // The physics applied the pedal box's output of the same tick (its clamp to 0..110 bar is
    // a no-op here: the pedal box publishes at most max_bar = 110).
    let mut compared = 0;
    for (k, s) in &states {
        if let Some(o) = official.get(k) {
            assert_eq!(
                (s.throttle, s.brake_bar),
                (o.throttle, o.brake_bar),
                "tick {k}: applied vs pedal box"
            );
            compared += 1;
        }
    }
    assert!(compared as u64 > last * 8 / 10, "{compared} ticks compared");

    // The node's outputs are the library pedal box's: replay each recorded output from a fresh
    // Follower fed the 60 recorded demands before it (the 1 ms low-pass forgets its start by
    // 2^-60 in 60 ticks, so the replay equals the node's state to far below 1e-9).
    let cal = Calibration::default(); // = nodes/inputs/pedals.example.toml (tested in rigsim-inputs)
    let (mut replayed, mut worst_brake, mut worst_throttle) = (0, 0.0f64, 0.0f64);
    for (&k, o) in official.iter().filter(|(&k, _)| k > 60) {
        let Some(history): Option<Vec<&DriverInputs>> =
            (k - 60..=k).map(|j| demand.get(&j)).collect()
        else {
            continue;
        };
        let mut f = Follower::new(&cal).unwrap();
        let mut m = DriverInputs::default();
        for (n, d) in history.iter().enumerate() {
            m = f.step(n as i64 * 1_000_000, Some(d));
        }
        assert!(
            (m.throttle - o.throttle).abs() < 1e-9 && (m.brake_bar - o.brake_bar).abs() < 1e-9,
            "tick {k}: node {o:?} vs library {m:?}"
        );
        assert_eq!(
            (o.gear_up, o.gear_down, o.steer_target_rad),
            (
                history[60].gear_up,
                history[60].gear_down,
                history[60].steer_target_rad
            ),
            "tick {k}"
        );
        assert_eq!(o.device, rigsim_schemas::DeviceStatus::Mock);
        worst_brake = worst_brake.max((o.brake_bar - history[60].brake_bar.min(110.0)).abs());
        worst_throttle =
            worst_throttle.max((o.throttle - history[60].throttle.clamp(0.0, 1.0)).abs());
        replayed += 1;
    }
    assert!(replayed as u64 > last / 2, "{replayed} outputs replayed");
    println!("pedal box vs demand over {replayed} ticks: worst |Δbrake| {worst_brake:.2} bar, worst |Δthrottle| {worst_throttle:.3} (steps through the 1 ms low-pass)");

    let (k_max, max_bar) = demand
        .iter()
        .map(|(k, d)| (*k, d.brake_bar))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    println!("the driver's demand peaked at {max_bar:.1} bar (tick {k_max}), the pedal box's output at {:.1} bar", official.values().map(|o| o.brake_bar).fold(0.0, f64::max));
    // The run includes the first braking zone (the driver brakes from ≈ 23 s on), so the brake
    // path above carried real pressure, not only 0 bar.
    assert!(
        max_bar > 10.0,
        "the driver never braked harder than {max_bar:.1} bar"
    );
    let (s0, s1) = (states[&0].lap_distance_m, states[&last].lap_distance_m);
    let covered = (s1 - s0).rem_euclid(Track::load(&track).unwrap().length_m());
    println!("covered {covered:.1} m in {seconds} s");
    assert!(
        covered > 0.8 * seconds as f64 * 100.0 / 3.6,
        "covered only {covered:.1} m"
    );
}
