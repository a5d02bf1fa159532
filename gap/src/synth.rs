//! Hidden-effect data (issue 19 §4): the model with a "truth" setup, driven by a scripted
//! manoeuvre or by the autonomous driver on a track, logged through the truth's measurement
//! chain (noise, quantisation, sample rate, anti-alias filter). The identification never sees
//! the truth setup, only the channels this writes.
//!
//! The driver varies from seed to seed, as a human does from lap to lap: its grip share (how
//! close to the limit it drives) is drawn from [`GRIP_SHARE_RANGE`], and its steering carries a
//! small correction wobble (an Ornstein–Uhlenbeck process of [`WOBBLE_TAU_S`] correlation time
//! through a first-order low-pass of [`WOBBLE_SMOOTH_S`], about [`WOBBLE_SD_DEG`] standard
//! deviation: hands are smooth at the logger's rate) that its path follower then corrects. The
//! wobble also excites the car across frequencies, which is what tells lags from gains.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rigsim_physics::channels::Channels;
use rigsim_physics::lap_drive::LapDrive;
use rigsim_physics::manoeuvre::{self, fill_row, RunSpec};
use rigsim_physics::measurement::MeasurementChain;
use rigsim_physics::{Model, Setup, DT};
use rigsim_track::Track;

/// The driver's share of the car's grip, drawn per session (assumed: a driver on a test day
/// laps within ±5 % of a steady 80 % of the limit).
pub const GRIP_SHARE_RANGE: (f64, f64) = (0.75, 0.85);
/// Standard deviation of the driver's steering wobble [deg at the steering wheel] (assumed: a
/// driver's small corrections, well under a degree).
pub const WOBBLE_SD_DEG: f64 = 0.6;
/// Correlation time of the wobble [s] (assumed: hand corrections at about 1 Hz and above).
pub const WOBBLE_TAU_S: f64 = 0.15;
/// Time constant of the wobble's smoothing [s] (assumed: hands move little above 5 Hz).
pub const WOBBLE_SMOOTH_S: f64 = 0.03;

/// `path`'s track with its elevation, banking, kerbs and roughness removed: the replay runs
/// the model on a flat, smooth road (a measured session carries no road profile), so
/// hidden-effect sessions that are to be explained by the effect library are driven on one.
pub fn flat_track(path: &std::path::Path) -> anyhow::Result<Track> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("reading track {}: {e}", path.display()))?;
    let mut doc: toml::Table = text
        .parse()
        .map_err(|e| anyhow::anyhow!("track {}: {e}", path.display()))?;
    doc.remove("elevation");
    doc.remove("banking");
    doc.remove("kerb");
    doc.remove("roughness");
    Ok(Track::from_toml_str(&toml::to_string(&doc)?, path)?)
}

/// How the truth car is driven.
#[derive(Debug, Clone)]
pub enum Drive<'a> {
    /// The autonomous driver laps `track` from a rolling start at 100 km/h until it has
    /// completed `laps` laps (when given) or `seconds` have passed, whichever comes first.
    Laps {
        track: &'a Track,
        laps: Option<u32>,
        seconds: f64,
    },
    /// A scripted manoeuvre (`rigsim sim`'s driver).
    Manoeuvre(RunSpec),
}

/// A measured session: the truth `setup` driven by `drive`, logged at `log_hz` through the
/// setup's measurement chain (noise seeded with `seed`; the driver's variability too).
pub fn session(
    setup: Setup,
    drive: &Drive,
    log_hz: f64,
    seed: u64,
) -> Result<Channels, anyhow::Error> {
    anyhow::ensure!(
        log_hz > 0.0 && log_hz <= 1000.0,
        "log rate {log_hz} Hz: expected 0 < rate <= 1000 (the model runs at 1 kHz)"
    );
    let every = (1000.0 / log_hz).round().max(1.0) as u64;
    match drive {
        Drive::Manoeuvre(spec) => {
            let mut model = Model::new(setup)?;
            let spec = RunSpec {
                log_hz: 1000.0 / every as f64,
                ..*spec
            };
            Ok(manoeuvre::run_seeded(&mut model, &spec, seed))
        }
        Drive::Laps {
            track,
            laps: n,
            seconds,
        } => laps(setup, track, *n, *seconds, every, seed),
    }
}

fn laps(
    setup: Setup,
    track: &Track,
    n_laps: Option<u32>,
    seconds: f64,
    every: u64,
    seed: u64,
) -> Result<Channels, anyhow::Error> {
    anyhow::ensure!(
        seconds > 0.0 && seconds <= 7200.0,
        "session length {seconds} s: expected 0 < length <= 7200"
    );
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5EED_D21F_u64);
    let (lo, hi) = GRIP_SHARE_RANGE;
    let grip_share = lo + (hi - lo) * rand::Rng::gen::<f64>(&mut rng);
    let chain_options = setup.options.measurement.clone();
    let mut drive = LapDrive::new(setup, track, grip_share, 100.0 / 3.6)?;
    let mut ch = Channels::standard();
    let mut row = vec![0.0; ch.names().len()];
    let mut sensors = MeasurementChain::new(&chain_options, ch.names(), DT, seed);
    // Ornstein–Uhlenbeck wobble, exact discretisation per 1 ms tick.
    let a = (-DT / WOBBLE_TAU_S).exp();
    let kick = Normal::new(0.0, WOBBLE_SD_DEG.to_radians() * (1.0 - a * a).sqrt())?;
    let mut wobble = 0.0;
    let mut smooth = 0.0;
    let b = 1.0 - (-DT / WOBBLE_SMOOTH_S).exp();
    for k in 0..(seconds * 1000.0).round() as u64 {
        wobble = a * wobble + kick.sample(&mut rng);
        smooth += b * (wobble - smooth);
        drive.step_with(|inputs| inputs.steering_wheel_rad += smooth);
        fill_row(&mut row, drive.sim().model().state());
        sensors.apply_row(&mut row);
        if k % every == 0 {
            ch.push_row(&row);
        }
        if n_laps.is_some_and(|n| drive.sim().laps() >= n) {
            break;
        }
    }
    Ok(ch)
}
