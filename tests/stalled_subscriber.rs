//! Issue 16 §2: no real-time loop ever waits on the bus. The rig runs as real processes (`rigsim
//! node physics`, `node driver --mode lap`, `node ffb --mock`), and a subscriber of every topic
//! (`rigsim tap --rates`) is stopped with SIGSTOP for 5 s. The FFB used to publish its status with
//! zenoh's blocking put from its 1 kHz loop: once the stopped reader's link was full, the loop
//! froze (for up to zenoh's 5 s `wait_before_close`) with the wheel holding its last torque.
//!
//! The loops' timing is read from what the nodes publish: every FFB tick sends a `WheelState` and
//! every physics tick a `VehicleState`, each stamped by the sender with its CLOCK_MONOTONIC
//! (`header.sent_mono_ns`, the same clock as this process on one PC), so the gaps between
//! consecutive send times are the loops' own gaps; and each node's `NodeHealth.loop_stats`
//! (ticker period error, skipped ticks). Both are printed for the 5 s before the stop and the 5 s
//! of the stop, same run. Three seconds into the stop physics is SIGKILLed: the FFB must then
//! bring the torque to zero on its own (watchdog) while the reader is still stopped — a frozen
//! FFB loop would hold it.
//!
//! The stopped reader runs with its own small TCP buffers and zenoh batches (its zenoh config
//! file; the rig keeps the defaults) so that its links fill within the 5 s: with default buffers
//! the same happens after tens of seconds. Asserts are robust to a loaded VM (pauses of tens of
//! ms): no loop gap over 1 s, torque zero within the stop; the figures are printed, not asserted.

mod common;

use common::{child_bus_args, hub, rigsim, unique_rig, Proc};
use rigsim_bus::{mono_now_ns, Queue};
use rigsim_schemas::{LoopStats, Message, NodeHealth, VehicleState, WheelState};
use std::path::PathBuf;
use std::time::{Duration, Instant};

const STOP_S: f64 = 5.0;
/// Physics is killed this long into the stop [s].
const KILL_AFTER_S: f64 = 3.0;
/// Sim time driven before the measurement starts [s]: the stop then spans T1.
const PREROLL_SIM_S: f64 = 8.0;
/// A loop gap longer than this is a loop that waited on the bus (a VM pause is tens of ms).
const MAX_GAP_S: f64 = 1.0;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// (send time [ns], message) of everything queued so far.
fn drain<T: Message>(q: &Queue<T>, out: &mut Vec<T>) {
    while let Some(r) = q.try_recv() {
        out.push(r.msg);
    }
}

/// Gaps between consecutive send times within [from, to) [ms]: (count, p50, p99, max).
fn gaps_ms<T: Message>(msgs: &[T], from: i64, to: i64) -> (usize, f64, f64, f64) {
    let mut t: Vec<i64> = msgs
        .iter()
        .map(|m| m.header().sent_mono_ns)
        .filter(|&t| t >= from && t < to)
        .collect();
    t.sort_unstable();
    let mut g: Vec<f64> = t.windows(2).map(|w| (w[1] - w[0]) as f64 * 1e-6).collect();
    // The edges of the window count too: a loop frozen across the whole window sends nothing.
    if let (Some(first), Some(last)) = (t.first(), t.last()) {
        g.push((first - from) as f64 * 1e-6);
        g.push((to - last) as f64 * 1e-6);
    } else {
        g.push((to - from) as f64 * 1e-6);
    }
    g.sort_by(|a, b| a.total_cmp(b));
    let pick = |p: f64| rigsim_bus::ticker::percentile(&g, p);
    (t.len(), pick(50.0), pick(99.0), pick(100.0))
}

/// The node's last `loop_stats` sent before `before` [ns].
fn stats_before(h: &[NodeHealth], before: i64) -> Option<LoopStats> {
    h.iter()
        .filter(|m| m.header.sent_mono_ns < before)
        .filter_map(|m| m.loop_stats.clone())
        .next_back()
}

fn print_window<T: Message>(what: &str, msgs: &[T], from: i64, to: i64) -> f64 {
    let (n, p50, p99, max) = gaps_ms(msgs, from, to);
    println!("  {what:<44} {n:6} sent, gap p50 {p50:6.2} ms, p99 {p99:7.2} ms, max {max:8.1} ms");
    max
}

fn print_stats(node: &str, window: &str, a: &Option<LoopStats>, b: &Option<LoopStats>) {
    match (a, b) {
        (Some(a), Some(b)) => println!(
            "  {node:<8} {window:<18} health loop_stats: period error p99 {:7.1} us, max-so-far {:9.1} us, skipped ticks +{}, late ticks +{}",
            b.period_error_p99_us,
            b.period_error_max_us,
            b.missed_ticks.saturating_sub(a.missed_ticks),
            b.late_ticks.saturating_sub(a.late_ticks)
        ),
        _ => println!("  {node:<8} {window:<18} health loop_stats: none received"),
    }
}

/// What the hub (this process) receives from the rig.
struct Recorder {
    wheel_q: Queue<WheelState>,
    state_q: Queue<VehicleState>,
    ffb_h: Queue<NodeHealth>,
    phys_h: Queue<NodeHealth>,
    wheel: Vec<WheelState>,
    states: Vec<VehicleState>,
    ffb_health: Vec<NodeHealth>,
    phys_health: Vec<NodeHealth>,
}

impl Recorder {
    /// Records for `secs` of wall time.
    fn pump(&mut self, secs: f64) {
        let until = Instant::now() + Duration::from_secs_f64(secs);
        while Instant::now() < until {
            drain(&self.wheel_q, &mut self.wheel);
            drain(&self.state_q, &mut self.states);
            drain(&self.ffb_h, &mut self.ffb_health);
            drain(&self.phys_h, &mut self.phys_health);
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

#[test]
fn a_stopped_subscriber_does_not_stall_the_ffb_or_physics_loop() {
    let hub = hub(&unique_rig("stall"));
    let mut rec = Recorder {
        wheel_q: hub.queue(200_000).unwrap(),
        state_q: hub.queue(200_000).unwrap(),
        ffb_h: hub.queue_on(hub.topics().health("ffb"), 1000).unwrap(),
        phys_h: hub.queue_on(hub.topics().health("physics"), 1000).unwrap(),
        wheel: Vec::new(),
        states: Vec::new(),
        ffb_health: Vec::new(),
        phys_health: Vec::new(),
    };

    let bus = child_bus_args(&hub);
    let mut cmd = rigsim();
    cmd.args(["node", "ffb", "--mock", "--no-realtime"])
        .args(&bus);
    let mut ffb = Proc::spawn(cmd);
    let mut cmd = rigsim();
    cmd.args(["node", "driver", "--mode", "lap", "--track"])
        .arg(root().join("tracks/default.toml"))
        .args(&bus);
    let _driver = Proc::spawn(cmd);
    let mut cmd = rigsim();
    cmd.args(["node", "physics", "--no-realtime", "--start-speed", "100"])
        .arg("--vehicle")
        .arg(root().join("vehicles/f312"))
        .arg("--track")
        .arg(root().join("tracks/default.toml"))
        .args(&bus);
    let mut physics = Proc::spawn(cmd);

    // The stopped reader: every topic, its own small TCP buffers and zenoh batches.
    let dir = tempfile::tempdir().unwrap();
    let zcfg = dir.path().join("reader.json5");
    std::fs::write(
        &zcfg,
        r#"{ mode: "peer",
             scouting: { multicast: { enabled: false }, gossip: { enabled: true } },
             transport: { link: { tx: { batch_size: 2048 },
                                  tcp: { so_rcvbuf: 4096, so_sndbuf: 4096 } } } }"#,
    )
    .unwrap();
    let mut cmd = rigsim();
    cmd.args([
        "tap",
        "--rates",
        "--rig",
        hub.topics().rig(),
        "--zenoh-config",
    ])
    .arg(&zcfg)
    .args(["--listen", "tcp/127.0.0.1:0", "--connect"])
    .arg(hub.locators().join(","));
    let reader = Proc::spawn(cmd);

    // Until the rig runs and the reader sees the FFB's status (a rates table naming it).
    let until = Instant::now() + Duration::from_secs(120);
    loop {
        rec.pump(0.1);
        let live = !rec.wheel.is_empty() && !rec.states.is_empty();
        if live
            && reader
                .wait_line(Duration::from_millis(10), |l| l.contains("ffb/status"))
                .is_some()
        {
            break;
        }
        assert!(
            Instant::now() < until,
            "the rig or the reader did not start in 120 s"
        );
        assert!(
            physics.child.try_wait().unwrap().is_none(),
            "physics exited"
        );
        assert!(ffb.child.try_wait().unwrap().is_none(), "ffb exited");
    }

    // Drive on into the sweeper T1 (~10 s of sim time from the grid at 100 km/h, as in
    // tests/ffb_rig.rs), so physics dies with torque on the wheel.
    while rec
        .states
        .last()
        .is_none_or(|v| (v.header.sim_time_ns as f64) < PREROLL_SIM_S * 1e9)
    {
        rec.pump(0.1);
        assert!(
            Instant::now() < until,
            "physics did not reach {PREROLL_SIM_S} s of sim time"
        );
        assert!(
            physics.child.try_wait().unwrap().is_none(),
            "physics exited"
        );
    }

    let t0 = mono_now_ns();
    rec.pump(STOP_S);
    let t_stop = mono_now_ns();
    reader.signal(libc::SIGSTOP);
    rec.pump(KILL_AFTER_S);
    let t_kill = mono_now_ns();
    physics.signal(libc::SIGKILL);
    rec.pump(STOP_S - KILL_AFTER_S);
    let t_cont = mono_now_ns();
    reader.signal(libc::SIGCONT);
    rec.pump(2.0);
    let t_end = mono_now_ns();
    assert!(
        ffb.child.try_wait().unwrap().is_none(),
        "ffb exited during the test"
    );

    println!("\nloop timing from the send times of every message (same run):");
    print_window(
        "FFB WheelState, 5 s before the stop",
        &rec.wheel,
        t0,
        t_stop,
    );
    let ffb_max = print_window(
        "FFB WheelState, 5 s reader stopped",
        &rec.wheel,
        t_stop,
        t_cont,
    );
    print_window(
        "FFB WheelState, 2 s after SIGCONT",
        &rec.wheel,
        t_cont,
        t_end,
    );
    print_window(
        "physics VehicleState, 3 s before the stop",
        &rec.states,
        t_stop - 3_000_000_000,
        t_stop,
    );
    let phys_max = print_window(
        "physics VehicleState, 3 s reader stopped",
        &rec.states,
        t_stop,
        t_kill,
    );
    println!("loop statistics the nodes published (NodeHealth, 1 Hz):");
    let s = |h: &[NodeHealth], t| stats_before(h, t);
    print_stats(
        "ffb",
        "before the stop",
        &s(&rec.ffb_health, t0),
        &s(&rec.ffb_health, t_stop),
    );
    print_stats(
        "ffb",
        "reader stopped",
        &s(&rec.ffb_health, t_stop),
        &s(&rec.ffb_health, t_cont),
    );
    print_stats(
        "physics",
        "before the stop",
        &s(&rec.phys_health, t0),
        &s(&rec.phys_health, t_stop),
    );
    print_stats(
        "physics",
        "reader stopped",
        &s(&rec.phys_health, t_stop),
        &s(&rec.phys_health, t_kill),
    );
    let after = |h: &[NodeHealth], from: i64, to: i64| {
        h.iter()
            .filter(|m| m.header.sent_mono_ns >= from && m.header.sent_mono_ns < to)
            .count()
    };
    println!(
        "  health messages received while the reader was stopped: ffb {}, physics {}",
        after(&rec.ffb_health, t_stop, t_cont),
        after(&rec.phys_health, t_stop, t_kill)
    );

    assert!(
        ffb_max < MAX_GAP_S * 1e3,
        "the FFB loop stopped for {ffb_max:.0} ms while a reader was stopped"
    );
    assert!(
        phys_max < MAX_GAP_S * 1e3,
        "the physics loop stopped for {phys_max:.0} ms while a reader was stopped"
    );
    // No torque held: physics died 3 s into the stop; from 1 s later (watchdog 20 + 50 ms, and
    // the slew limit, with room for a loaded VM) until the reader resumed, every torque the FFB
    // commanded is zero, and it did command some.
    let late: Vec<f64> = rec
        .wheel
        .iter()
        .filter(|w| w.header.sent_mono_ns >= t_kill + 1_000_000_000)
        .filter(|w| w.header.sent_mono_ns < t_cont)
        .map(|w| w.motor_torque_nm)
        .collect();
    let before_kill = rec
        .wheel
        .iter()
        .filter(|w| w.header.sent_mono_ns >= t_stop && w.header.sent_mono_ns < t_kill)
        .map(|w| w.motor_torque_nm.abs())
        .fold(0.0, f64::max);
    println!(
        "  FFB torque: up to {before_kill:.2} Nm before physics was killed; {} commands from 1 s after, largest {:.3} Nm",
        late.len(),
        late.iter().map(|t| t.abs()).fold(0.0, f64::max)
    );
    assert!(
        late.len() > 100,
        "the FFB loop commanded only {} torques in the second before the reader resumed",
        late.len()
    );
    assert!(
        late.iter().all(|&t| t == 0.0),
        "torque held after physics died while a reader was stopped"
    );
}
