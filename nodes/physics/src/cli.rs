//! `rigsim sim` and `rigsim metrics` (issue 5 §4). The lead wires [`SimCliCommand`] into the root
//! CLI; [`run`] prints to stdout.

use crate::manoeuvre::{self, Manoeuvre, RunSpec};
use crate::metrics::{steering_metrics_of_file, Selection};
use crate::model::Model;
use crate::setup::Setup;
use anyhow::Context;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ManoeuvreKind {
    Weave,
    RampSteer,
    StepSteer,
    ConstantRadius,
    SineSweep,
}

/// `rigsim sim`: run a manoeuvre faster than real time and write the standard channels.
#[derive(Debug, Clone, clap::Args)]
pub struct SimArgs {
    #[arg(long, value_enum)]
    pub manoeuvre: ManoeuvreKind,
    /// Target speed [km/h].
    #[arg(long)]
    pub speed: f64,
    /// Radius [m] for constant-radius (+ left, − right).
    #[arg(long, default_value_t = 100.0, allow_hyphen_values = true)]
    pub radius: f64,
    /// Steering-wheel amplitude [deg] (weave, ramp-steer, step-steer, sine-sweep).
    #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
    pub amplitude: f64,
    /// Frequency [Hz] (weave; end frequency of sine-sweep); ramp rate in deg/s for ramp-steer.
    #[arg(long, default_value_t = 0.5)]
    pub freq: f64,
    /// Duration [s].
    #[arg(long, default_value_t = 20.0)]
    pub duration: f64,
    /// Logging rate of the CSV [Hz].
    #[arg(long, default_value_t = 100.0)]
    pub log_hz: f64,
    /// Vehicle directory.
    #[arg(long, default_value = "vehicles/f312")]
    pub vehicle: PathBuf,
    /// Options file (default: <vehicle>/options.toml).
    #[arg(long)]
    pub options: Option<PathBuf>,
    /// Seed of the measurement chain's noise (`[measurement.*] noise` in the options file).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output CSV (standard channels).
    #[arg(long)]
    pub out: PathBuf,
}

/// `rigsim metrics`: steering sensitivity and torque gradient of a standard-channels CSV.
#[derive(Debug, Clone, clap::Args)]
pub struct MetricsArgs {
    pub file: PathBuf,
    /// First time [s] to use.
    #[arg(long)]
    pub from: Option<f64>,
    /// Last time [s] to use.
    #[arg(long)]
    pub to: Option<f64>,
    /// Only samples with |ay| ≥ this [g].
    #[arg(long)]
    pub min_ay: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, clap::Subcommand)]
pub enum SimCliCommand {
    /// Run a manoeuvre and write the standard channels CSV.
    Sim(SimArgs),
    /// Steering metrics of a run or measured CSV.
    Metrics(MetricsArgs),
}

pub fn run(cmd: SimCliCommand) -> anyhow::Result<()> {
    match cmd {
        SimCliCommand::Sim(a) => run_sim(&a),
        SimCliCommand::Metrics(a) => run_metrics(&a),
    }
}

/// The steering script of a manoeuvre kind with its command-line parameters: `amplitude` [deg],
/// `freq` [Hz] (ramp steer: rate [deg/s]), `radius` [m].
pub fn manoeuvre_of(kind: ManoeuvreKind, amplitude: f64, freq: f64, radius: f64) -> Manoeuvre {
    match kind {
        ManoeuvreKind::Weave => Manoeuvre::Weave {
            amplitude_deg: amplitude,
            freq_hz: freq,
        },
        ManoeuvreKind::RampSteer => Manoeuvre::RampSteer {
            amplitude_deg: amplitude,
            rate_deg_s: freq,
        },
        ManoeuvreKind::StepSteer => Manoeuvre::StepSteer {
            amplitude_deg: amplitude,
        },
        ManoeuvreKind::ConstantRadius => Manoeuvre::ConstantRadius { radius_m: radius },
        ManoeuvreKind::SineSweep => Manoeuvre::SineSweep {
            amplitude_deg: amplitude,
            freq_hz: freq,
        },
    }
}

pub fn run_sim(a: &SimArgs) -> anyhow::Result<()> {
    let opts = a
        .options
        .clone()
        .unwrap_or_else(|| a.vehicle.join("options.toml"));
    let setup = Setup::load_with_options(&a.vehicle, &opts)
        .with_context(|| format!("loading {}", a.vehicle.display()))?;
    let manoeuvre = manoeuvre_of(a.manoeuvre, a.amplitude, a.freq, a.radius);
    anyhow::ensure!(
        a.speed > 0.0 && a.speed < 400.0,
        "--speed {} km/h: expected 0 < speed < 400",
        a.speed
    );
    anyhow::ensure!(
        a.duration > 0.0 && a.duration <= 3600.0,
        "--duration {} s: expected 0 < duration <= 3600",
        a.duration
    );
    anyhow::ensure!(
        a.manoeuvre != ManoeuvreKind::ConstantRadius || a.radius.abs() >= 5.0,
        "--radius {} m: expected |radius| >= 5",
        a.radius
    );
    let mut model = Model::new(setup)?;
    let t0 = std::time::Instant::now();
    let ch = manoeuvre::run_seeded(
        &mut model,
        &RunSpec {
            manoeuvre,
            speed_kmh: a.speed,
            duration_s: a.duration,
            log_hz: a.log_hz,
        },
        a.seed,
    );
    let wall = t0.elapsed().as_secs_f64();
    ch.write(&a.out)?;
    let ay = ch.column("ay").unwrap_or(&[]);
    let max_ay = ay.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    println!("wrote {} ({} samples, {:.1} s simulated in {:.2} s wall, {:.0}x real time), max |ay| {:.2} g", a.out.display(), ch.len(), a.duration, wall, a.duration / wall.max(1e-9), max_ay);
    Ok(())
}

pub fn run_metrics(a: &MetricsArgs) -> anyhow::Result<()> {
    let m = steering_metrics_of_file(
        &a.file,
        Selection {
            from_s: a.from,
            to_s: a.to,
            min_ay_g: a.min_ay,
        },
    )?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&m)?);
    } else {
        println!("samples                   {}", m.samples);
        println!(
            "steering sensitivity      {:8.3} deg/g  (offset {:7.3} deg)",
            m.steering_sensitivity.gradient, m.steering_sensitivity.offset
        );
        println!(
            "steering torque gradient  {:8.3} Nm/g   (offset {:7.3} Nm)",
            m.steering_torque_gradient.gradient, m.steering_torque_gradient.offset
        );
    }
    Ok(())
}
