//! `rigsim synth`: hidden-effect data (issue 19 §4). The model with a "truth" options file,
//! driven by a scripted manoeuvre or by the autonomous driver on a track, logged through the
//! truth's measurement chain. `rigsim gap` never sees the truth file.

use crate::synth::{session, Drive};
use anyhow::Context;
use rigsim_physics::cli::{manoeuvre_of, ManoeuvreKind};
use rigsim_physics::manoeuvre::RunSpec;
use rigsim_physics::Setup;
use std::path::PathBuf;

#[derive(Debug, Clone, clap::Args)]
#[command(group(clap::ArgGroup::new("drive").required(true).args(["manoeuvre", "track"])))]
pub struct SynthArgs {
    /// The truth: an options file (effects switched on, sensors' gain, offset, delay, lag,
    /// noise, quantisation, sample rate, clip in its [measurement.*] sections).
    #[arg(long)]
    pub options: PathBuf,
    /// Vehicle directory.
    #[arg(long, default_value = "vehicles/f312")]
    pub vehicle: PathBuf,
    /// A scripted manoeuvre (as `rigsim sim`), or …
    #[arg(long, value_enum)]
    pub manoeuvre: Option<ManoeuvreKind>,
    /// … laps of a track file by the autonomous driver.
    #[arg(long)]
    pub track: Option<PathBuf>,
    /// Keep the track's elevation, banking, kerbs and roughness (default: driven flat and
    /// smooth, as the replay of `rigsim gap` assumes; with them the road itself is a hidden
    /// effect that no candidate of the library explains).
    #[arg(long)]
    pub road_profile: bool,
    /// Laps to drive (with --track).
    #[arg(long, default_value_t = 1)]
    pub laps: u32,
    /// Longest session [s] (with --track: stops earlier when the laps are done); the
    /// manoeuvre's duration.
    #[arg(long, default_value_t = 600.0)]
    pub duration: f64,
    /// Manoeuvre: target speed [km/h].
    #[arg(long, default_value_t = 120.0)]
    pub speed: f64,
    /// Manoeuvre: steering-wheel amplitude [deg].
    #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
    pub amplitude: f64,
    /// Manoeuvre: frequency [Hz] (ramp-steer: rate [deg/s]).
    #[arg(long, default_value_t = 0.5)]
    pub freq: f64,
    /// Manoeuvre: radius [m] for constant-radius.
    #[arg(long, default_value_t = 100.0, allow_hyphen_values = true)]
    pub radius: f64,
    /// Logging rate [Hz].
    #[arg(long, default_value_t = 200.0)]
    pub log_hz: f64,
    /// Seed of the sensor noise and of the driver's variability.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output: standard-channels CSV (written only when the whole run succeeds).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: &SynthArgs) -> anyhow::Result<()> {
    let setup = Setup::load_with_options(&a.vehicle, &a.options).with_context(|| {
        format!(
            "loading {} with {}",
            a.vehicle.display(),
            a.options.display()
        )
    })?;
    let track;
    let drive = match (&a.manoeuvre, &a.track) {
        (Some(kind), None) => {
            anyhow::ensure!(
                a.speed > 0.0 && a.speed < 400.0,
                "--speed {} km/h: expected 0 < speed < 400",
                a.speed
            );
            Drive::Manoeuvre(RunSpec {
                manoeuvre: manoeuvre_of(*kind, a.amplitude, a.freq, a.radius),
                speed_kmh: a.speed,
                duration_s: a.duration,
                log_hz: a.log_hz,
            })
        }
        (None, Some(path)) => {
            track = if a.road_profile {
                rigsim_track::Track::load(path)
                    .with_context(|| format!("loading track {}", path.display()))?
            } else {
                crate::synth::flat_track(path)?
            };
            Drive::Laps {
                track: &track,
                laps: Some(a.laps),
                seconds: a.duration,
            }
        }
        _ => anyhow::bail!("give either --manoeuvre or --track"),
    };
    let t0 = std::time::Instant::now();
    let ch = session(setup, &drive, a.log_hz, a.seed)?;
    ch.write(&a.out)?;
    let t = ch.column("t").unwrap_or(&[]);
    println!(
        "wrote {} ({} samples, {:.1} s at {:.0} Hz, made in {:.1} s)",
        a.out.display(),
        ch.len(),
        t.last().copied().unwrap_or(0.0),
        a.log_hz,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
