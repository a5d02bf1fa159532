//! The autonomous driver on the bus (`rigsim-driver`, or `rigsim node driver`): observes
//! `VehicleState`, publishes `DriverInputs` (pedals, paddles and the steering-wheel angle its
//! hands aim for, `steer_target_rad`).
//!
//! * Real time: a 1 kHz [`Ticker`]; the driver steps once per new `VehicleState` and every tick
//!   publishes its latest command stamped `header.tick` = that state's tick + 1.
//! * Lockstep (`--lockstep`): exactly one `DriverInputs` per received `VehicleState` (from a
//!   FIFO, none skipped), stamped with the next tick. A repeated state (same tick, e.g. the
//!   physics node's idle re-publish) is answered with the same command, not a new step.
//! * `SimControl::Reset` resets the driver's memory (the car is back on the grid).
//! * `--pedal-topic SUFFIX`: the commands go to `rigsim/<rig>/SUFFIX` as a pedal demand for a
//!   simulated pedal box (`rigsim node inputs --follow SUFFIX`), which publishes the official
//!   `driver/inputs` after the real pedal processing.
//!
//! Vehicle knowledge: the bus carries no vehicle data. `rigsim node driver --vehicle DIR` (the
//! `rigsim` binary, which links the physics crate) computes it from the vehicle files and calls
//! [`run_with`]; the standalone `rigsim-driver` uses [`f3_knowledge`] (assumed Formula-3 figures).

pub use crate::wire::{inputs_for, observe, UPSHIFT_RPM};
use crate::{Driver, DriverCommand, DriverMode, DriverParams, VehicleKnowledge};
use anyhow::{Context, Result};
use rigsim_bus::{BusArgs, Node, Ticker};
use rigsim_schemas::{DriverInputs, SimCommand, SimControl, VehicleState};
use rigsim_track::Track;
use std::path::PathBuf;
use std::time::Duration;

/// Driving task on the command line.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeArg {
    Lap,
    Weave,
    ConstantRadius,
    StepSteer,
}

/// Options of the driver node.
#[derive(clap::Args, Clone, Debug)]
pub struct NodeArgs {
    /// Track file (the same one the physics node runs).
    #[arg(long, value_name = "FILE", default_value = "tracks/default.toml")]
    pub track: PathBuf,
    /// What to do: lap the track, or a scripted manoeuvre.
    #[arg(long, value_enum, default_value = "lap")]
    pub mode: ModeArg,
    /// Manoeuvre speed [km/h] (weave, constant-radius, step-steer).
    #[arg(long, value_name = "KMH", default_value_t = 80.0)]
    pub speed: f64,
    /// Weave: steering-wheel amplitude [deg].
    #[arg(long, value_name = "DEG", default_value_t = 30.0)]
    pub amplitude: f64,
    /// Weave: frequency [Hz].
    #[arg(long, value_name = "HZ", default_value_t = 0.5)]
    pub frequency: f64,
    /// Weave / step steer: sim time the manoeuvre starts [s] (before it: follow the line).
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub start_time: f64,
    /// Constant radius: radius [m], positive = left.
    #[arg(long, value_name = "M", default_value_t = 50.0)]
    pub radius: f64,
    /// Step steer: steering-wheel angle [deg], positive = left.
    #[arg(long, value_name = "DEG", default_value_t = 45.0)]
    pub angle: f64,
    /// Step steer: steering-wheel rate [deg/s].
    #[arg(long, value_name = "DEG_S", default_value_t = 500.0)]
    pub rate: f64,
    /// Planned share of the peak grip (speed profile), 0..1.
    #[arg(long, default_value_t = 0.8)]
    pub grip_share: f64,
    /// One command per vehicle state (tests), instead of 1 kHz wall time.
    #[arg(long)]
    pub lockstep: bool,
    /// Publish the commands (DriverInputs) on rigsim/<rig>/SUFFIX instead of the official
    /// driver/inputs, as a pedal demand for `rigsim node inputs --follow SUFFIX` (a simulated
    /// pedal box between the driver's feet and the car), e.g. `driver/pedal-demand`.
    #[arg(long, value_name = "SUFFIX")]
    pub pedal_topic: Option<String>,
    #[command(flatten)]
    pub bus: BusArgs,
}

impl NodeArgs {
    /// The library's mode from the options.
    pub fn driver_mode(&self) -> DriverMode {
        let speed_mps = self.speed / 3.6;
        match self.mode {
            ModeArg::Lap => DriverMode::Lap,
            ModeArg::Weave => DriverMode::Weave {
                speed_mps,
                amplitude_deg: self.amplitude,
                frequency_hz: self.frequency,
                start_time_s: self.start_time,
            },
            ModeArg::ConstantRadius => DriverMode::ConstantRadius {
                speed_mps,
                radius_m: self.radius,
            },
            ModeArg::StepSteer => DriverMode::StepSteer {
                speed_mps,
                step_time_s: self.start_time,
                angle_deg: self.angle,
                rate_degps: self.rate,
            },
        }
    }
}

/// What the driver is told about the car. ASSUMED Formula-3 figures (the same as the driver
/// crate's test car): 565 kg with driver, 42.2 % front, wheelbase 2.8 m, cornering stiffness
/// 60 / 100 kN/rad, μ 1.8, ClA 2.4 m², 175 kW, 130 N/bar of brake force, steering ratio 1/12.
pub fn f3_knowledge() -> VehicleKnowledge {
    VehicleKnowledge {
        mass_kg: 565.0,
        wheelbase_m: 2.8,
        front_weight_share: 0.422,
        front_cornering_stiffness_npr: 60_000.0,
        rear_cornering_stiffness_npr: 100_000.0,
        mu: 1.8,
        cla_m2: 2.4,
        power_w: 175_000.0,
        brake_n_per_bar: 130.0,
        steering_ratio: 1.0 / 12.0,
    }
}

/// The driver this node runs for `args`, knowing the car by `knowledge` (also what a test
/// runs offline to compare with the node).
pub fn driver_for(args: &NodeArgs, knowledge: &VehicleKnowledge, track: &Track) -> Result<Driver> {
    let mut params = DriverParams::for_vehicle(knowledge, args.grip_share);
    // The F312 model's engine is limited near 7 000 rpm, below the library's default 7 300 rpm
    // upshift point, so the driver would stay in 1st gear: shift up at 6 600 rpm (assumed).
    params.upshift_rpm = UPSHIFT_RPM;
    Driver::new(params, args.driver_mode(), track).context("setting up the driver")
}

/// Runs the node until SIGINT/SIGTERM, knowing the car by the assumed [`f3_knowledge`].
pub fn run(args: NodeArgs) -> Result<()> {
    run_with(args, &f3_knowledge(), "assumed Formula-3 figures")
}

/// Runs the node with `knowledge` of the car (e.g. computed from the vehicle files by
/// `rigsim_physics::driver_knowledge`, as `rigsim node driver --vehicle DIR` does); `source`
/// says where it came from, for the log.
pub fn run_with(args: NodeArgs, knowledge: &VehicleKnowledge, source: &str) -> Result<()> {
    let track = Track::load(&args.track)
        .with_context(|| format!("loading the track {}", args.track.display()))?;
    tracing::info!("driver: car knowledge from {source}: {knowledge:?}");
    let mut driver = driver_for(&args, knowledge, &track)?;
    let node = Node::start("driver", &args.bus)?;
    let publisher = match &args.pedal_topic {
        None => node.publisher::<DriverInputs>()?,
        Some(suffix) => {
            let suffix = suffix.trim().trim_matches('/');
            if suffix.is_empty() || suffix.contains(['*', '$', '?', '#', '@']) {
                anyhow::bail!("--pedal-topic {suffix:?}: expected a topic suffix such as driver/pedal-demand (no wildcards)");
            }
            node.publisher_on::<DriverInputs>(node.topics().key(suffix))?
        }
    };
    let control = node.queue::<SimControl>(64)?;
    tracing::info!(
        "driver: {:?} on {}, {}, commands on {}",
        args.mode,
        track.name(),
        if args.lockstep { "lockstep" } else { "1 kHz" },
        publisher.key()
    );

    // (tick of the state answered, command)
    let mut last: Option<(u64, DriverCommand)> = None;
    let mut answered = 0u64;
    let check_control = |driver: &mut Driver, last: &mut Option<(u64, DriverCommand)>| {
        while let Some(c) = control.try_recv() {
            if c.msg.command == SimCommand::Reset {
                driver.reset();
                *last = None;
            }
        }
    };
    if args.lockstep {
        let states = node.queue::<VehicleState>(4096)?;
        while node.running() {
            check_control(&mut driver, &mut last);
            let Some(r) = states.recv_timeout(Duration::from_millis(20)) else {
                continue;
            };
            let tick = r.msg.header.tick;
            let cmd = match last {
                Some((t, c)) if t == tick => c,
                _ => driver.step(&observe(&r.msg), &track),
            };
            last = Some((tick, cmd));
            publisher.put(&mut inputs_for(&cmd, tick))?;
            answered += 1;
        }
    } else {
        let states = node.latest::<VehicleState>()?;
        let mut ticker = Ticker::kilohertz();
        while node.running() {
            ticker.wait();
            check_control(&mut driver, &mut last);
            if let Some(r) = states.take_new() {
                let tick = r.msg.header.tick;
                if last.is_none_or(|(t, _)| t != tick) {
                    last = Some((tick, driver.step(&observe(&r.msg), &track)));
                }
            }
            if let Some((tick, cmd)) = last {
                publisher.put(&mut inputs_for(&cmd, tick))?;
                answered += 1;
            }
        }
    }
    println!(
        "driver: {answered} inputs published, last status {:?}",
        driver.status()
    );
    Ok(())
}
