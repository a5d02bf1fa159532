//! Replay benchmark (issue 18 §3): laps of `tracks/default.toml` by the autonomous driver on the
//! full model (the offline `Sim` the physics node runs, lockstep, no bus), logged as standard
//! channels at 200 Hz, then replayed through the same model with the speed-following
//! controller. Prints the speed tracking error on the first lap and the replay's real-time
//! factor on one core (one thread) for the whole session.
//!
//! `cargo bench -p rigsim-gap --bench replay` (release); `-- --minutes M` sets the session
//! length (default 10). Figures only, no asserts.

use rigsim_driver::node::{inputs_for, observe};
use rigsim_driver::{Driver, DriverMode, DriverParams};
use rigsim_gap::replay::{replay, ReplayOptions};
use rigsim_physics::channels::Channels;
use rigsim_physics::manoeuvre::fill_row;
use rigsim_physics::rt::inputs::StalePolicy;
use rigsim_physics::rt::sim::Sim;
use rigsim_physics::{Model, Setup};
use rigsim_track::Track;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `seconds` of laps at 200 Hz, and the sample index where the first lap ends.
fn laps(seconds: f64) -> (Channels, Option<usize>) {
    let track = Track::load(root().join("tracks/default.toml")).expect("track");
    let setup = Setup::load(&root().join("vehicles/f312")).expect("vehicle");
    let knowledge = rigsim_physics::driver_knowledge::driver_knowledge(&setup).expect("knowledge");
    let mut params = DriverParams::for_vehicle(&knowledge, 0.8);
    params.upshift_rpm = rigsim_driver::node::UPSHIFT_RPM;
    let mut driver = Driver::new(params, DriverMode::Lap, &track).expect("driver");
    let mut sim = Sim::new(Model::new(setup).expect("model"), &track, 100.0 / 3.6);
    let policy = StalePolicy::default();
    let mut ch = Channels::standard();
    let mut row = vec![0.0; ch.names().len()];
    let mut first_lap_end = None;
    for k in 0..(seconds * 1000.0) as u64 {
        let vs = sim.vehicle_state();
        let cmd = driver.step(&observe(&vs), &track);
        let di = inputs_for(&cmd, vs.header.tick);
        sim.step(&policy.choose(Some((&di, 0)), None).inputs);
        if k % 5 == 0 {
            fill_row(&mut row, sim.model().state());
            ch.push_row(&row);
        }
        if first_lap_end.is_none() && sim.laps() >= 1 {
            first_lap_end = Some(ch.len());
        }
    }
    (ch, first_lap_end)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let minutes: f64 = args
        .iter()
        .position(|a| a == "--minutes")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(10.0);
    let t0 = Instant::now();
    let (session, lap_end) = laps(minutes * 60.0);
    println!(
        "session: {:.0} s of laps at 200 Hz made in {:.1} s; first lap ends at sample {lap_end:?}",
        minutes * 60.0,
        t0.elapsed().as_secs_f64()
    );
    let setup = Setup::load(&root().join("vehicles/f312")).expect("vehicle");
    let mut model = Model::new(setup).expect("model");
    let t1 = Instant::now();
    let r = replay(&mut model, &session, None, &ReplayOptions::default()).expect("replay");
    let wall = t1.elapsed().as_secs_f64();
    let simulated = r.ticks as f64 * rigsim_physics::DT;
    println!(
        "replay (speed following, whole session, one thread): {simulated:.0} s simulated in {wall:.2} s wall = {:.1}x real time",
        simulated / wall
    );
    println!(
        "speed RMS error, whole session: {:.3} km/h",
        r.speed_rms_kmh
    );
    if let Some(n) = lap_end {
        let (m, s) = (
            session.column("speed").unwrap(),
            r.channels.column("speed").unwrap(),
        );
        let rms = (m[..n]
            .iter()
            .zip(&s[..n])
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt();
        println!("speed RMS error, first lap: {rms:.3} km/h");
    }
}
