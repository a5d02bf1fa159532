//! The physics node: the vehicle model at 1 kHz on the bus (`rigsim-physics`, or
//! `rigsim node physics`). The logic lives in [`crate::rt`]; this file is the wiring.
//!
//! Behaviour (see [`crate::rt::inputs`] for the steering source and the stale-input policy):
//! * Real time: [`Ticker::kilohertz`] (absolute deadlines, sleep-then-spin; after a stall it
//!   skips, counts and lets sim time slip — never bursts). Runs from start (no `Start` needed).
//! * `Stop`: the model stops stepping; the node keeps ticking and publishes the frozen
//!   `VehicleState` (same tick) and a **zero** `SteeringTorque` every tick, so watchdogs see a
//!   live physics and the wheel gets no torque. `Start` resumes.
//! * `Reset`: grid (track start pose), at rest, 1st gear; tick numbers keep increasing.
//! * `LoadSetup { path }`: only a setup under the vehicles directory (`--vehicles-dir`, default
//!   the one holding `--vehicle`; [`crate::rt::setup_request`]); loaded and the model built on
//!   a helper thread; a refused or bad setup is logged as an error and reported as a health
//!   warning, and the running setup stays.
//! * Lockstep (`--lockstep`): one tick per `Step` tick or per `DriverInputs` stamped with the
//!   next tick (inputs taken from a FIFO, none skipped); while waiting 200 ms with nothing to
//!   do it publishes the current state again (same tick), so late joiners and lost samples
//!   never dead-lock the loop.

use crate::model::Model;
use crate::rt::inputs::StalePolicy;
use crate::rt::lockstep::Lockstep;
use crate::rt::setup_request::{default_vehicles_dir, resolve_setup_request};
use crate::rt::sim::Sim;
use crate::rt::stats::LoopStatsAcc;
use crate::setup::Setup;
use anyhow::{Context, Result};
use rigsim_bus::{mono_now_ns, BusArgs, Node, Ticker};
use rigsim_schemas::{
    DriverInputs, SimCommand, SimControl, SteeringTorque, VehicleState, WheelState,
};
use rigsim_track::Track;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Options of the physics node.
#[derive(clap::Args, Clone, Debug)]
pub struct NodeArgs {
    /// Vehicle directory (setup) to run.
    #[arg(long, value_name = "DIR", default_value = "vehicles/f312")]
    pub vehicle: PathBuf,
    /// Track file.
    #[arg(long, value_name = "FILE", default_value = "tracks/default.toml")]
    pub track: PathBuf,
    /// Advance only on tick requests / inputs for the next tick (tests), not on wall time.
    #[arg(long)]
    pub lockstep: bool,
    /// Rolling start at this speed [km/h] instead of standing on the grid.
    #[arg(long, value_name = "KMH")]
    pub start_speed: Option<f64>,
    /// Stop after this much simulated time [s].
    #[arg(long, value_name = "S")]
    pub seconds: Option<f64>,
    /// Directory a load-setup request may name setups under (relative names are taken from
    /// it); anything outside is refused. Default: the directory holding `--vehicle`.
    #[arg(long, value_name = "DIR")]
    pub vehicles_dir: Option<PathBuf>,
    /// Don't ask for SCHED_FIFO priority and CPU pinning.
    #[arg(long)]
    pub no_realtime: bool,
    #[command(flatten)]
    pub bus: BusArgs,
}

/// SCHED_FIFO priority asked for when permitted (below the kernel's IRQ threads at 50).
const RT_PRIORITY: i32 = 40;
/// Health statistics refresh period [ticks].
const STATS_EVERY: u64 = 100;
/// Lockstep: re-publish the current state after this long with nothing to do.
const LOCKSTEP_IDLE: Duration = Duration::from_millis(200);

type Built = std::result::Result<Model, String>;

/// Runs the node until SIGINT/SIGTERM or `--seconds` of sim time.
pub fn run(args: NodeArgs) -> Result<()> {
    let vehicles_dir = args
        .vehicles_dir
        .clone()
        .unwrap_or_else(|| default_vehicles_dir(&args.vehicle));
    let setup = Setup::load(&args.vehicle)
        .with_context(|| format!("loading the vehicle {}", args.vehicle.display()))?;
    let model = Model::new(setup)
        .with_context(|| format!("building the model of {}", args.vehicle.display()))?;
    let track = Track::load(&args.track)
        .with_context(|| format!("loading the track {}", args.track.display()))?;
    let start_mps = args.start_speed.unwrap_or(0.0) / 3.6;
    if !(start_mps.is_finite() && start_mps >= 0.0) {
        anyhow::bail!(
            "--start-speed {:?}: expected a speed ≥ 0 km/h",
            args.start_speed
        );
    }
    let max_ticks = match args.seconds {
        Some(s) if s.is_finite() && s > 0.0 => Some((s * 1000.0).round() as u64),
        Some(s) => anyhow::bail!("--seconds {s}: expected a positive sim time in s"),
        None => None,
    };
    let mut sim = Sim::new(model, &track, start_mps);

    let node = Node::start("physics", &args.bus)?;
    let state_pub = node.publisher::<VehicleState>()?;
    let torque_pub = node.publisher::<SteeringTorque>()?;
    let wheel = node.latest::<WheelState>()?;
    let control = node.queue::<SimControl>(64)?;
    let latest_inputs = node.latest::<DriverInputs>()?;
    let input_fifo = if args.lockstep {
        Some(node.queue::<DriverInputs>(4096)?)
    } else {
        None
    };
    let (built_tx, built_rx) = mpsc::channel::<(String, Built)>();

    if !args.lockstep && !args.no_realtime {
        match rigsim_bus::sched::set_realtime_priority(RT_PRIORITY) {
            Ok(()) => tracing::info!("physics loop at SCHED_FIFO priority {RT_PRIORITY}"),
            Err(e) => tracing::info!("physics loop at normal priority ({e})"),
        }
        match rigsim_bus::sched::pin_to_last_cpu() {
            Ok(cpu) => tracing::info!("physics loop pinned to CPU {cpu}"),
            Err(e) => tracing::info!("physics loop not pinned ({e})"),
        }
    }
    tracing::info!(
        "physics: {} on {} ({:.0} m), {}",
        args.vehicle.display(),
        track.name(),
        track.length_m(),
        if args.lockstep {
            "lockstep"
        } else {
            "real time 1 kHz"
        }
    );

    let policy = StalePolicy::default();
    let mut lock = Lockstep::new();
    let mut stats = LoopStatsAcc::new(1000.0, 1000);
    let mut running = true;
    let mut last_inputs: Option<DriverInputs> = None;
    let mut setup_warning: Option<String> = None;
    let mut warnings: Vec<String> = Vec::new();
    let mut ticker = Ticker::kilohertz();
    let mut last_publish = Instant::now();
    let mut stepped_ticks = 0u64;

    let publish = |sim: &Sim, running: bool, wheel: &Option<WheelState>| -> Result<()> {
        let mut vs = sim.vehicle_state();
        state_pub.put(&mut vs)?;
        let mut st = if running {
            sim.steering_torque()
        } else {
            SteeringTorque {
                header: vs.header,
                ..Default::default()
            }
        };
        if let Some(w) = wheel {
            st.wheel_state_seq = w.header.seq;
            st.wheel_state_sent_mono_ns = w.header.sent_mono_ns;
        }
        torque_pub.put(&mut st)
    };
    // The state at tick 0, so a lockstep driver can answer it.
    publish(&sim, running, &None)?;

    while node.running() {
        if max_ticks.is_some_and(|m| sim.tick() >= m) {
            break;
        }
        // Commands first, then setups built by the helper thread.
        while let Some(c) = control.try_recv() {
            match c.msg.command {
                SimCommand::Start => running = true,
                SimCommand::Stop => running = false,
                SimCommand::Reset => {
                    sim.reset_to_grid();
                    lock.clear();
                    tracing::info!("reset to grid at tick {}", sim.tick());
                }
                SimCommand::LoadSetup { path } => {
                    match resolve_setup_request(&path, &vehicles_dir) {
                        Ok(dir) => {
                            let tx = built_tx.clone();
                            std::thread::spawn(move || {
                                let built = Setup::load(&dir)
                                    .map_err(|e| e.to_string())
                                    .and_then(|s| Model::new(s).map_err(|e| e.to_string()));
                                let _ = tx.send((path, built));
                            });
                        }
                        Err(e) => {
                            tracing::error!("setup {path} refused, the running setup stays: {e}");
                            setup_warning = Some(format!("setup {path} refused: {e}"));
                        }
                    }
                }
                SimCommand::Step { ticks } => lock.grant(ticks),
            }
        }
        if let Ok((path, built)) = built_rx.try_recv() {
            match built {
                Ok(model) => {
                    sim.replace_model(model);
                    setup_warning = None;
                    tracing::info!("setup {path} loaded");
                }
                Err(e) => {
                    tracing::error!("setup {path} rejected, the running setup stays: {e}");
                    setup_warning = Some(format!("setup {path} rejected: {e}"));
                }
            }
        }

        let (step_now, age_ns, tick_info) = if let Some(fifo) = &input_fifo {
            while let Some(r) = fifo.try_recv() {
                // The lock is offered every input (it counts them) before the first is kept.
                if lock.offer_inputs(r.msg.header.tick, sim.tick()) || last_inputs.is_none() {
                    last_inputs = Some(r.msg);
                }
            }
            let go = running && lock.take();
            if !go {
                if last_publish.elapsed() > LOCKSTEP_IDLE {
                    publish(&sim, running, &wheel.get().map(|r| r.msg))?;
                    last_publish = Instant::now();
                }
                // Wait for the next message without spinning a core.
                if let Some(r) = fifo.recv_timeout(Duration::from_millis(1)) {
                    if lock.offer_inputs(r.msg.header.tick, sim.tick()) || last_inputs.is_none() {
                        last_inputs = Some(r.msg);
                    }
                }
                continue;
            }
            let age = last_inputs
                .as_ref()
                .map(|d| (sim.tick() + 1).saturating_sub(d.header.tick) as i64 * 1_000_000);
            (true, age, None)
        } else {
            let tick = ticker.wait();
            let now = mono_now_ns();
            let r = latest_inputs.get();
            let age = r.as_ref().map(|r| now - r.received_mono_ns);
            last_inputs = r.map(|r| r.msg);
            (running, age, Some(tick))
        };

        // The wheel's newest angle, read after the tick's wait (read before it, it would be up
        // to a whole period old: the WheelState → SteeringTorque latency would gain 1 ms).
        let wheel_state = wheel.get().map(|r| r.msg);
        let t0 = Instant::now();
        let chosen = policy.choose(
            last_inputs.as_ref().zip(age_ns),
            wheel_state.as_ref().map(|w| w.angle_rad),
        );
        if step_now {
            sim.step(&chosen.inputs);
            stepped_ticks += 1;
        }
        publish(&sim, running, &wheel_state)?;
        last_publish = Instant::now();
        if let Some(tick) = tick_info {
            stats.record(
                tick.period_error_us,
                t0.elapsed().as_secs_f64() * 1e6,
                tick.skipped,
                tick.late,
            );
        } else {
            stats.record(0.0, t0.elapsed().as_secs_f64() * 1e6, 0, false);
        }
        stats.input_age_ms = age_ns.map_or(f64::INFINITY, |a| a as f64 / 1e6);

        if stats.ticks.is_multiple_of(STATS_EVERY) {
            node.set_loop_stats(stats.snapshot());
            let mut w = Vec::new();
            if chosen.stale && running {
                w.push(match age_ns {
                    Some(a) => format!(
                        "driver inputs stale ({:.0} ms old): throttle 0, brake held",
                        a as f64 / 1e6
                    ),
                    None => "no driver inputs yet: throttle 0, brake held".to_string(),
                });
            }
            if let Some(s) = &setup_warning {
                w.push(s.clone());
            }
            if !running {
                w.push("stopped (SimControl Stop)".into());
            }
            if w != warnings {
                for x in w.iter().filter(|x| !warnings.contains(x)) {
                    tracing::warn!("{x}");
                }
                warnings = w.clone();
                node.set_warnings(w);
            }
        }
    }
    node.set_loop_stats(stats.snapshot());
    let best = sim
        .best_lap_s()
        .map_or("-".to_string(), |b| format!("{b:.3} s"));
    println!(
        "physics: {} ticks stepped (sim {:.3} s), {} missed ticks, {} late, period error p99 {:.1} µs, laps {}, best lap {}",
        stepped_ticks,
        sim.tick() as f64 / 1000.0,
        stats.missed_ticks,
        stats.late_ticks,
        stats.run_period_error_percentile(99.0),
        sim.laps(),
        best
    );
    Ok(())
}
