//! The autonomous driver launches the full F312 model from rest on the grid (offline: the same
//! `Sim` and driver code the nodes run, without a bus, so the test is deterministic and fast).
//! What a race engineer expects of a standing start: the car never rolls backwards, the
//! driver does not change up while the rear wheels spin, it reaches racing speed, and it
//! stays on the track.

use rigsim_driver::node::{inputs_for, observe};
use rigsim_driver::{Driver, DriverMode, DriverParams};
use rigsim_physics::rt::inputs::StalePolicy;
use rigsim_physics::rt::sim::Sim;
use rigsim_physics::{Model, Setup};
use rigsim_track::Track;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn driver_launches_from_rest_and_laps() {
    let track = Track::load(root().join("tracks/default.toml")).unwrap();
    let setup = Setup::load(&root().join("vehicles/f312")).unwrap();
    // The driver knows the car from the same files (as `rigsim node driver --vehicle` does).
    let knowledge = rigsim_physics::driver_knowledge::driver_knowledge(&setup).unwrap();
    let mut params = DriverParams::for_vehicle(&knowledge, 0.8);
    params.upshift_rpm = rigsim_driver::node::UPSHIFT_RPM;
    let mut driver = Driver::new(params, DriverMode::Lap, &track).unwrap();
    let mut sim = Sim::new(Model::new(setup).unwrap(), &track, 0.0);
    let policy = StalePolicy::default();
    let start = sim.vehicle_state();
    let mut min_vx = 0.0f64;
    let mut t100 = None;
    let mut upshift_speeds = Vec::new();
    let mut gear = start.gear;
    let mut max_launch_slip = 0.0f64;
    let seconds = 100u64;
    for k in 0..seconds * 1000 {
        let vs = sim.vehicle_state();
        let cmd = driver.step(&observe(&vs), &track);
        let di = inputs_for(&cmd, vs.header.tick);
        let chosen = policy.choose(Some((&di, 0)), None);
        sim.step(&chosen.inputs);
        let vs = sim.vehicle_state();
        min_vx = min_vx.min(vs.velocity_mps[0]);
        if vs.gear > gear {
            upshift_speeds.push((vs.gear, vs.speed_mps * 3.6, k));
        }
        gear = vs.gear;
        if t100.is_none() && vs.speed_mps * 3.6 >= 100.0 {
            t100 = Some(k as f64 * 1e-3);
        }
        // Slip ratio (ωR − V)/V has no meaning near standstill (V → 0), so from 10 km/h.
        if t100.is_none() && vs.speed_mps * 3.6 > 10.0 {
            max_launch_slip = max_launch_slip
                .max(vs.corners[2].slip_ratio.abs())
                .max(vs.corners[3].slip_ratio.abs());
        }
        if sim.laps() >= 1 {
            break;
        }
        if k % 2000 == 0 {
            let c = &vs.corners;
            eprintln!(
                "t {:5.1} v {:6.1} km/h gear {} rpm {:5.0} thr {:.2} brk {:5.1} slip RL {:+.3} RR {:+.3} w_r {:6.1} off {:+.2}",
                k as f64 * 1e-3, vs.speed_mps * 3.6, vs.gear, vs.engine_rpm, vs.throttle, vs.brake_bar,
                c[2].slip_ratio, c[3].slip_ratio, c[2].wheel_speed_rad_s, sim.track_position().1
            );
        }
        assert!(
            sim.on_track(),
            "left the track at t = {:.2} s: {:?}",
            k as f64 * 1e-3,
            sim.track_position()
        );
    }
    eprintln!(
        "min vx {min_vx:.3} m/s, 0-100 km/h {t100:?} s, max rear slip ratio to 100 km/h {max_launch_slip:.3}, lap {:?} s, upshifts (gear, km/h, tick) {upshift_speeds:?}",
        sim.best_lap_s()
    );
    assert!(min_vx > -0.05, "rolled backwards at {min_vx:.3} m/s");
    assert!(t100.is_some(), "never reached 100 km/h");
    // Traction: the peak of a racing slick's Fx(κ) curve lies near κ ≈ 0.1 (thesis App. B, the
    // Hankook F3 fit); a launch that spins the rears beyond 0.15 is wheelspin, not drive.
    assert!(
        max_launch_slip < 0.15,
        "wheelspin at launch: slip ratio {max_launch_slip:.3}"
    );
    // The launch's upshifts go 1→2→3… at rising speed (the bug this guards against: shifting
    // up on a spinning wheel's rpm, into 6th at 50 km/h).
    let launch: Vec<_> = upshift_speeds.iter().take_while(|u| u.2 < 15_000).collect();
    assert!(
        launch.len() >= 3,
        "fewer than 3 upshifts in the first 15 s: {launch:?}"
    );
    for w in launch.windows(2) {
        assert_eq!(w[1].0, w[0].0 + 1, "gears skipped: {launch:?}");
        assert!(
            w[1].1 > w[0].1,
            "upshift at a lower speed than the one before: {launch:?}"
        );
    }
    assert!(
        sim.laps() >= 1,
        "no lap completed in {seconds} s of sim time"
    );
}
