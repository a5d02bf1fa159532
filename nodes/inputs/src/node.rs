//! The inputs node: pedals → `DriverInputs` on `rigsim/<rig>/driver/inputs` at 1 kHz.
//!
//! Sources (see [`SourceArgs`]): the real device (default), `--mock PROFILE`, `--replay FILE`.
//!
//! **Real time** (default): a [`Ticker`] with absolute deadlines; after a stall the missed ticks
//! are skipped, not burst (the ticker resynchronises), and pedal time for mock/replay advances by
//! the skipped ticks too, so it stays on wall time. The header carries no simulation tick (this
//! node does not know the sim clock; `tick = 0`, `sim_time_ns = 0`); the publisher stamps
//! `seq` and `sent_mono_ns`.
//!
//! **Lockstep** (`--lockstep`, mock or replay only): the inputs are stamped with the simulation
//! tick they are for, and the node waits for the physics to publish the `VehicleState` of that
//! tick before sending the next, so a replay drives the car deterministically at whatever speed
//! the physics runs. Protocol (for the physics node's lockstep mode, issue 6): the first tick is
//! the newest `VehicleState` tick + 1, or 1 when none has been seen (tick 0 = the initial state);
//! inputs for tick k carry `header.tick = k`, `sim_time_ns = k·1 ms`, and the pedal time is
//! (k − first tick) ms; while waiting, tick k's inputs are re-sent every 200 ms.
//!
//! **Follow** (`--follow SUFFIX`): a simulated pedal box ([`Follower`]) driven by the pedal
//! demand another node publishes as `DriverInputs` on `rigsim/<rig>/SUFFIX` (the autonomous
//! driver with `--pedal-topic SUFFIX`): demand → inverse calibration → 12-bit counts → BU0836
//! report → the real device/processing path → the official `DriverInputs`. In real time, each
//! tick uses the newest demand if it arrived within [`DEMAND_TIMEOUT_NS`] (else the board counts
//! as unplugged: throttle 0, brake fallback, status `Disconnected`). With `--lockstep`, one
//! output per demand tick (from a FIFO), stamped with the demand's tick, pedal time (tick − first
//! tick) ms; a repeated demand tick (the driver answering a re-published state) is answered with
//! the same output, not a new filter step.

use crate::cli::SourceArgs;
use crate::source::{Follower, Pedals};
use anyhow::{bail, Context, Result};
use rigsim_bus::ticker::Window;
use rigsim_bus::{mono_now_ns, BusArgs, Latest, Node, Queue, Ticker};
use rigsim_schemas::{DeviceStatus, DriverInputs, VehicleState};
use std::time::{Duration, Instant};

/// Node name on the bus (health, liveliness).
pub const NODE_NAME: &str = "inputs";
/// Simulation tick length [ns].
const TICK_NS: i64 = 1_000_000;
/// Follow mode: a pedal demand older than this is no demand (the board counts as unplugged)
/// [ns]; the physics node's stale-input timeout, so both notice a dead driver alike.
pub const DEMAND_TIMEOUT_NS: i64 = 100_000_000;

#[derive(clap::Args, Debug, Clone)]
pub struct NodeArgs {
    #[command(flatten)]
    pub bus: BusArgs,
    #[command(flatten)]
    pub source: SourceArgs,
    /// Simulated pedal box following the pedal demand (DriverInputs) published on
    /// rigsim/<rig>/SUFFIX, e.g. `driver/pedal-demand` (the driver's --pedal-topic); the demand
    /// goes through --calibration's sensors and the real processing path.
    #[arg(long, value_name = "SUFFIX", conflicts_with_all = ["mock", "replay"])]
    pub follow: Option<String>,
    /// Lockstep with the physics (with --mock or --replay): one tick of inputs per VehicleState;
    /// with --follow: one output per demand tick.
    #[arg(long)]
    pub lockstep: bool,
    /// Stop after this much pedal time [s]. A replay also stops at its last row.
    #[arg(long)]
    pub seconds: Option<f64>,
}

/// Runs the node until SIGINT/SIGTERM, `--seconds`, or the end of a replay.
pub fn run(args: NodeArgs) -> Result<()> {
    if let Some(suffix) = &args.follow {
        return run_follow(&args, suffix);
    }
    if args.lockstep && args.source.mock.is_none() && args.source.replay.is_none() {
        bail!(
            "--lockstep needs --mock, --replay or --follow: a real pedal board runs on wall time"
        );
    }
    let mut pedals = args.source.build()?;
    let node = Node::start(NODE_NAME, &args.bus)?;
    let publisher = node.publisher::<DriverInputs>()?;
    tracing::info!("inputs: {}", pedals.describe());
    let end_ns = end_of(&pedals, args.seconds);
    if args.lockstep {
        run_lockstep(&node, &publisher, &mut pedals, end_ns)
    } else {
        run_real_time(&node, &publisher, &mut pedals, end_ns)
    }
}

/// A pedal source stepped once per real-time tick.
trait TickSource {
    /// The message for pedal time `t_ns` [ns] (header tick/sim time as the source decides).
    fn tick_msg(&mut self, t_ns: i64) -> DriverInputs;
    fn take_events(&mut self) -> Vec<String>;
    fn describe(&self) -> String;
    /// Age of the input behind the last message, at pedal time `t_ns` [ms] (health's
    /// `input_age_ms`).
    fn input_age_ms(&self, t_ns: i64) -> f64;
}

impl<O: crate::device::DeviceOpener> TickSource for Pedals<O> {
    fn tick_msg(&mut self, t_ns: i64) -> DriverInputs {
        self.tick(t_ns).to_driver_inputs()
    }
    fn take_events(&mut self) -> Vec<String> {
        Pedals::take_events(self)
    }
    fn describe(&self) -> String {
        Pedals::describe(self)
    }
    fn input_age_ms(&self, t_ns: i64) -> f64 {
        Pedals::input_age_ms(self, t_ns)
    }
}

/// Follow mode in real time: the newest demand, if fresh, drives the simulated board.
struct Following {
    follower: Follower,
    demand: Latest<DriverInputs>,
    /// Age of the newest demand at the last tick [ms] (since the start while none came).
    demand_age_ms: f64,
    started_ns: i64,
}

impl TickSource for Following {
    fn tick_msg(&mut self, t_ns: i64) -> DriverInputs {
        let now = mono_now_ns();
        let newest = self.demand.get();
        let received = newest
            .as_ref()
            .map_or(self.started_ns, |r| r.received_mono_ns);
        self.demand_age_ms = (now - received) as f64 * 1e-6;
        let d = newest
            .filter(|r| now - r.received_mono_ns <= DEMAND_TIMEOUT_NS)
            .map(|r| r.msg);
        self.follower.step(t_ns, d.as_ref())
    }
    fn take_events(&mut self) -> Vec<String> {
        self.follower.take_events()
    }
    fn describe(&self) -> String {
        self.follower.describe()
    }
    fn input_age_ms(&self, _t_ns: i64) -> f64 {
        self.demand_age_ms
    }
}

fn run_follow(args: &NodeArgs, suffix: &str) -> Result<()> {
    let suffix = suffix.trim().trim_matches('/');
    if suffix.is_empty() || suffix.contains(['*', '$', '?', '#', '@']) {
        bail!("--follow {suffix:?}: expected a topic suffix such as driver/pedal-demand (no wildcards)");
    }
    if suffix == <DriverInputs as rigsim_schemas::Message>::TOPIC {
        bail!("--follow {suffix}: that is the official inputs topic this node publishes; give the driver --pedal-topic with another suffix, e.g. driver/pedal-demand");
    }
    let cal = args.source.calibration()?;
    let what = match &args.source.calibration {
        Some(p) => format!("pedal config {}", p.display()),
        None => "the built-in pedal config (= nodes/inputs/pedals.example.toml)".into(),
    };
    let follower = Follower::new(&cal)
        .map_err(anyhow::Error::msg)
        .with_context(|| format!("follow mode with {what}"))?;
    let node = Node::start(NODE_NAME, &args.bus)?;
    let publisher = node.publisher::<DriverInputs>()?;
    let key = node.topics().key(suffix);
    tracing::info!("inputs: simulated pedal box following {key} through {what}");
    let end_ns = args.seconds.map_or(i64::MAX, |s| (s * 1e9) as i64);
    if args.lockstep {
        let demand = node.queue_on::<DriverInputs>(key, 4096)?;
        run_follow_lockstep(&node, &publisher, follower, &demand, end_ns)
    } else {
        let demand = node.latest_on::<DriverInputs>(key)?;
        run_real_time(
            &node,
            &publisher,
            &mut Following {
                follower,
                demand,
                demand_age_ms: 0.0,
                started_ns: mono_now_ns(),
            },
            end_ns,
        )
    }
}

/// Follow mode in lockstep: one output per demand tick, in order.
fn run_follow_lockstep(
    node: &Node,
    publisher: &rigsim_bus::Publisher<DriverInputs>,
    mut follower: Follower,
    demand: &Queue<DriverInputs>,
    end_ns: i64,
) -> Result<()> {
    let mut first: Option<u64> = None;
    let mut last: Option<(u64, DriverInputs)> = None;
    while node.running() {
        let Some(r) = demand.recv_timeout(Duration::from_millis(20)) else {
            continue;
        };
        let k = r.msg.header.tick;
        match &last {
            Some((t, m)) if *t == k => {
                publisher.put(&mut m.clone())?;
                continue;
            }
            Some((t, _)) if k < *t => continue, // older than what was answered
            _ => {}
        }
        let f = *first.get_or_insert(k);
        let t_ns = (k - f) as i64 * TICK_NS;
        if t_ns > end_ns {
            break;
        }
        let mut msg = follower.step(t_ns, Some(&r.msg));
        publisher.put(&mut msg)?;
        for e in follower.take_events() {
            tracing::info!("{e}");
        }
        last = Some((k, msg));
    }
    Ok(())
}

/// Pedal time after which to stop [ns].
fn end_of<O: crate::device::DeviceOpener>(pedals: &Pedals<O>, seconds: Option<f64>) -> i64 {
    let replay_end = match pedals {
        Pedals::Replay(r) => Some((r.duration_s() * 1e9) as i64),
        _ => None,
    };
    let asked = seconds.map(|s| (s * 1e9) as i64);
    match (replay_end, asked) {
        (Some(a), Some(b)) => a.min(b),
        (a, b) => a.or(b).unwrap_or(i64::MAX),
    }
}

fn run_real_time<S: TickSource>(
    node: &Node,
    publisher: &rigsim_bus::Publisher<DriverInputs>,
    pedals: &mut S,
    end_ns: i64,
) -> Result<()> {
    let mut ticker = Ticker::kilohertz();
    let mut period_err = Window::new(1000);
    let mut cost = Window::new(1000);
    let (mut missed, mut late) = (0u64, 0u64);
    let mut tick: i64 = 0;
    let mut last_status = None;
    while node.running() {
        let t = ticker.wait();
        tick += 1 + t.skipped as i64;
        missed += t.skipped;
        late += t.late as u64;
        period_err.push(t.period_error_us);
        let t_ns = tick * TICK_NS;
        if t_ns > end_ns {
            break;
        }
        let started = Instant::now();
        let mut msg = pedals.tick_msg(t_ns);
        let status = msg.device;
        publisher.put(&mut msg)?;
        cost.push(started.elapsed().as_secs_f64() * 1e6);
        for e in pedals.take_events() {
            tracing::warn!("{e}");
        }
        if last_status != Some(status) {
            last_status = Some(status);
            node.set_warnings(status_warnings(status, pedals.describe()));
        }
        if tick % 1000 == 0 {
            node.set_loop_stats(rigsim_bus::ticker::loop_stats(
                &period_err,
                &cost,
                missed,
                late,
                pedals.input_age_ms(t_ns),
            ));
        }
    }
    Ok(())
}

fn status_warnings(s: DeviceStatus, describe: String) -> Vec<String> {
    match s {
        DeviceStatus::Disconnected => vec![format!(
            "pedals disconnected: throttle 0, brake on the fallback policy ({describe})"
        )],
        DeviceStatus::Fault => {
            vec!["pedal sensor out of range: throttle 0, faulted channel on its fallback".into()]
        }
        _ => vec![],
    }
}

fn run_lockstep<O: crate::device::DeviceOpener>(
    node: &Node,
    publisher: &rigsim_bus::Publisher<DriverInputs>,
    pedals: &mut Pedals<O>,
    end_ns: i64,
) -> Result<()> {
    let states = node.latest::<VehicleState>()?;
    let first: u64 = states.get().map(|s| s.msg.header.tick + 1).unwrap_or(1);
    let mut k = first;
    while node.running() {
        let t_ns = (k - first) as i64 * TICK_NS;
        if t_ns > end_ns {
            break;
        }
        let mut msg = pedals.tick(t_ns).to_driver_inputs();
        msg.header.tick = k;
        msg.header.sim_time_ns = k as i64 * TICK_NS;
        publisher.put(&mut msg)?;
        // Wait for the physics to have stepped tick k.
        let mut sent_at = Instant::now();
        loop {
            if !node.running() {
                return Ok(());
            }
            if states.get().is_some_and(|s| s.msg.header.tick >= k) {
                break;
            }
            if sent_at.elapsed() >= Duration::from_millis(200) {
                let mut again = msg.clone();
                publisher.put(&mut again)?;
                sent_at = Instant::now();
            }
            std::thread::sleep(Duration::from_micros(50));
        }
        k += 1;
    }
    Ok(())
}
