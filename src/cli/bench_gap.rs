//! `rigsim bench gap` (issue 19 §6): a session of laps by the autonomous driver at 200 Hz with
//! one effect hidden in it (a 15 % tyre grip loss, through realistic sensors), identified with
//! every candidate of the library. Prints the wall time of each stage and the verdict; no
//! asserts (figures only). Build with `--release`.

use anyhow::Result;
use rigsim_gap::identify::{identify, IdentifyOptions};
use rigsim_gap::synth::{flat_track, session, Drive};
use rigsim_physics::Setup;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct BenchGapArgs {
    /// Session length [min].
    #[arg(long, default_value_t = 10.0)]
    pub minutes: f64,
    #[arg(long, default_value = "vehicles/f312")]
    pub vehicle: PathBuf,
    #[arg(long, default_value = "tracks/default.toml")]
    pub track: PathBuf,
}

pub fn run(a: BenchGapArgs) -> Result<()> {
    let base = Setup::load(&a.vehicle)?;
    let mut truth = base.clone();
    truth.options.tyre.grip_scale = 0.85;
    let m = &mut truth.options.measurement;
    // realistic sensors (as the identification tests: gap/tests/identify.rs)
    m.get_mut("steer_torque").noise_sd = 0.05;
    m.get_mut("ay").noise_sd = 0.01;
    m.get_mut("yaw_rate").noise_sd = 0.1;
    m.get_mut("steer_angle").noise_sd = 0.05;
    let track = flat_track(&a.track)?;
    let t0 = Instant::now();
    let measured = session(
        truth,
        &Drive::Laps {
            track: &track,
            laps: None,
            seconds: a.minutes * 60.0,
        },
        200.0,
        1,
    )?;
    let made = t0.elapsed().as_secs_f64();
    println!(
        "session: {:.0} s of laps at 200 Hz ({} samples), made in {made:.1} s",
        a.minutes * 60.0,
        measured.len()
    );
    let t1 = Instant::now();
    let id = identify(&measured, &base, &IdentifyOptions::default())?;
    let wall = t1.elapsed().as_secs_f64();
    println!(
        "identify: {} candidates, {} replays, {} + {} pieces, on {} threads: {wall:.1} s wall ({:.0}x real time, all replays together)",
        id.candidates.len(),
        id.replays,
        id.pieces[0],
        id.pieces[1],
        rayon::current_num_threads(),
        id.replays as f64 * a.minutes * 60.0 / wall.max(1e-9)
    );
    println!(
        "verdict {:?}: {:?} {:?}; held-out gap {:.4} -> {:.4} ({:.0} % shrink); truth grip_scale 0.85",
        id.verdict,
        id.effect,
        id.parameters,
        id.gap_before,
        id.gap_after,
        100.0 * id.gap_shrink
    );
    Ok(())
}
