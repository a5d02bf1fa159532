//! The force-feedback chain end to end as real processes on a loopback zenoh bus (issue #7 §3):
//! `rigsim node physics` (1 kHz, real time, 100 km/h rolling start), `rigsim node driver --mode
//! lap` and `rigsim node ffb --mock` (mock wheel: the driver's hands on a simulated rim). The test
//! process is the rig's hub and records what the nodes publish.
//!
//! The issue's requirement: "a session with torques up to 3× the limit shows clipping share < 1 %
//! after calibration and the watchdog ramp when physics is killed". So:
//! 1. session 1 with a gain that makes the physics torque request up to 3× the 16 Nm motor limit
//!    (derived from the physics itself, see [`gain_for_3x_limit`]); its `SteeringTorque` stream is
//!    written to a channels CSV;
//! 2. `rigsim ffb calibrate <csv> --limit 16 --config <copy of session 1's config>` (a process)
//!    writes the calibrated gain;
//! 3. session 2 with that config: the FFB's own clip share (`FfbStatus.clip_share`) < 1 %;
//! 4. physics is SIGKILLed: the FFB's watchdog trips and the commanded torque (`WheelState.
//!    motor_torque_nm`, every FFB tick) ramps to zero — never above the limit, never growing, never
//!    changing sign — and stays there.
//!
//! No timing asserts: sessions are measured in *sim* time (the physics' `VehicleState` clock), wall
//! time only bounds how long we wait before giving up. Watchdog trips from stalls of a loaded
//! machine during the sessions are counted and printed, not failed on.

mod common;

use common::{child_bus_args, hub, rigsim, unique_rig, Proc};
use rigsim_bus::{mono_now_ns, Node, Queue};
use rigsim_driver::node::{f3_knowledge, inputs_for, observe, UPSHIFT_RPM};
use rigsim_driver::{Driver, DriverMode, DriverParams};
use rigsim_ffb::FfbConfig;
use rigsim_physics::rt::inputs::StalePolicy;
use rigsim_physics::rt::sim::Sim;
use rigsim_physics::{Model, Setup};
use rigsim_schemas::{
    FfbStatus, NodeHealth, SteeringTorque, VehicleState, WatchdogState, WheelState,
};
use rigsim_track::Track;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Motor limit [Nm]: the thesis rig's SimSteering (nodes/ffb/ffb.toml).
const LIMIT_NM: f64 = 16.0;
/// Rolling start [km/h], as `rigsim demo`.
const START_KMH: f64 = 100.0;
/// Sim time of each session [s]: from the grid (25 m before the line) down the start straight and
/// 5 s into the R 250 m sweeper T1 (~220 km/h, the session's torque), so physics is killed in
/// mid-corner, with torque on the wheel.
const SESSION_S: f64 = 15.0;
/// Give up waiting for a session after this much wall time [s] (a guard, not a timing assert).
const SESSION_WALL_LIMIT_S: u64 = 120;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn drain<T: rigsim_schemas::Message>(q: &Queue<T>, out: &mut Vec<T>) {
    while let Some(r) = q.try_recv() {
        out.push(r.msg);
    }
}

/// The session-1 gain, from what the physics produces: the same physics (`Sim`) and driver
/// (`Driver`, set up as `rigsim node driver` does) run offline in this process for the same
/// `SESSION_S` from the same rolling start, the driver's steering target as the wheel angle (the
/// physics node's source when no wheel reports). The gain puts the largest |column torque| of that
/// run at 3 × `LIMIT_NM`. The live session differs a little (the mock wheel's angle, the bus), so
/// the test checks afterwards what the FFB actually saw.
fn gain_for_3x_limit() -> (f64, f64) {
    let setup = Setup::load(&root().join("vehicles/f312")).unwrap();
    let track = Track::load(root().join("tracks/default.toml")).unwrap();
    let mut sim = Sim::new(Model::new(setup).unwrap(), &track, START_KMH / 3.6);
    let mut params = DriverParams::for_vehicle(&f3_knowledge(), 0.8);
    params.upshift_rpm = UPSHIFT_RPM;
    let mut driver = Driver::new(params, DriverMode::Lap, &track).unwrap();
    let policy = StalePolicy::default();
    let mut peak = 0.0f64;
    for _ in 0..(SESSION_S * 1000.0) as u64 {
        let vs = sim.vehicle_state();
        let cmd = driver.step(&observe(&vs), &track);
        let di = inputs_for(&cmd, vs.header.tick);
        sim.step(&policy.choose(Some((&di, 0)), None).inputs);
        peak = peak.max(sim.steering_torque().column_torque_nm.abs());
    }
    assert!(
        peak.is_finite() && peak > 1.0,
        "offline run: peak column torque {peak} Nm"
    );
    (3.0 * LIMIT_NM / peak, peak)
}

/// What one session recorded.
#[derive(Default)]
struct Recording {
    torques: Vec<SteeringTorque>,
    states: Vec<VehicleState>,
    status: Vec<FfbStatus>,
    wheel: Vec<WheelState>,
}

struct Rig {
    physics: Proc,
    driver: Proc,
    ffb: Proc,
}

struct Queues {
    torques: Queue<SteeringTorque>,
    states: Queue<VehicleState>,
    status: Queue<FfbStatus>,
    wheel: Queue<WheelState>,
    /// The FFB node's health, for a failure's message: what it received, per topic.
    ffb_health: Queue<NodeHealth>,
}

impl Queues {
    fn new(hub: &Node) -> Queues {
        Queues {
            torques: hub.queue(100_000).unwrap(),
            states: hub.queue(100_000).unwrap(),
            status: hub.queue(100_000).unwrap(),
            wheel: hub.queue(100_000).unwrap(),
            ffb_health: hub.queue_on(hub.topics().health("ffb"), 100).unwrap(),
        }
    }
    /// The FFB's newest health report's topic counters, as text.
    fn ffb_counters(&self) -> String {
        let mut last = None;
        while let Some(h) = self.ffb_health.try_recv() {
            last = Some(h.msg);
        }
        last.map_or("no FFB health received".into(), |h| {
            let topics = h
                .topics
                .iter()
                .map(|t| {
                    format!(
                        "{}: sent {} received {} dropped {}",
                        t.topic, t.sent, t.received, t.dropped
                    )
                })
                .collect::<Vec<_>>()
                .join("; ");
            format!("{topics}; warnings {:?}", h.warnings)
        })
    }
    fn drain(&self, r: &mut Recording) {
        drain(&self.torques, &mut r.torques);
        drain(&self.states, &mut r.states);
        drain(&self.status, &mut r.status);
        drain(&self.wheel, &mut r.wheel);
    }
}

/// Starts FFB (mock wheel) first and waits for its `WheelState`, so the physics steers by the
/// wheel's encoder from its first tick (no switch of steering source mid-run); then driver and
/// physics. `--no-realtime`: no SCHED_FIFO spinning on a CI machine shared with other tests.
fn start_rig(hub: &Node, q: &Queues, rec: &mut Recording, config: &Path) -> Rig {
    let bus = child_bus_args(hub);
    let mut cmd = rigsim();
    cmd.args(["node", "ffb", "--mock", "--no-realtime", "--config"])
        .arg(config)
        .args(&bus);
    let ffb = Proc::spawn(cmd);
    let until = Instant::now() + Duration::from_secs(60);
    while rec.wheel.is_empty() {
        assert!(
            Instant::now() < until,
            "no WheelState from the FFB node in 60 s"
        );
        std::thread::sleep(Duration::from_millis(20));
        q.drain(rec);
    }
    let mut cmd = rigsim();
    cmd.args(["node", "driver", "--mode", "lap", "--track"])
        .arg(root().join("tracks/default.toml"))
        .args(&bus);
    let driver = Proc::spawn(cmd);
    let mut cmd = rigsim();
    cmd.args([
        "node",
        "physics",
        "--no-realtime",
        "--start-speed",
        &START_KMH.to_string(),
        "--vehicle",
    ])
    .arg(root().join("vehicles/f312"))
    .arg("--track")
    .arg(root().join("tracks/default.toml"))
    .args(&bus);
    let physics = Proc::spawn(cmd);
    Rig {
        physics,
        driver,
        ffb,
    }
}

/// Records until the physics' sim time reaches `SESSION_S` (or fails after the wall-time guard).
fn run_session(q: &Queues, rec: &mut Recording, rig: &mut Rig) {
    let until = Instant::now() + Duration::from_secs(SESSION_WALL_LIMIT_S);
    loop {
        q.drain(rec);
        let t = rec
            .states
            .last()
            .map_or(0.0, |s| s.header.sim_time_ns as f64 * 1e-9);
        if t >= SESSION_S {
            break;
        }
        for (name, p) in [
            ("physics", &mut rig.physics),
            ("driver", &mut rig.driver),
            ("ffb", &mut rig.ffb),
        ] {
            if let Ok(Some(s)) = p.child.try_wait() {
                panic!("{name} exited during the session: {s}");
            }
        }
        assert!(
            Instant::now() < until,
            "physics reached only {t:.2} s of sim time in {SESSION_WALL_LIMIT_S} s"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// SIGTERM, wait, and the lines the node printed on exit.
fn stop(mut p: Proc) -> Vec<String> {
    p.signal(libc::SIGTERM);
    p.wait_exit(Duration::from_secs(20))
        .expect("node did not exit on SIGTERM within 20 s");
    let mut lines = Vec::new();
    while let Ok(l) = p.lines.recv_timeout(Duration::from_millis(200)) {
        if !l.starts_with("! ") {
            lines.push(l);
        }
    }
    lines
}

/// One row per physics tick (the first message of each tick): `t` [s], `steer_torque` [Nm],
/// `lap_distance` [m] (from the `VehicleState` of the same tick, when it arrived), in rigsim's
/// channels CSV (row 1 names, row 2 units) that `rigsim ffb calibrate` reads.
fn write_session_csv(path: &Path, rec: &Recording) -> usize {
    let lap: BTreeMap<u64, f64> = rec
        .states
        .iter()
        .map(|s| (s.header.tick, s.lap_distance_m))
        .collect();
    let mut by_tick: BTreeMap<u64, &SteeringTorque> = BTreeMap::new();
    for t in &rec.torques {
        by_tick.entry(t.header.tick).or_insert(t);
    }
    let mut text = String::from("t,steer_torque,lap_distance\ns,Nm,m\n");
    let mut rows = 0;
    for (tick, t) in &by_tick {
        if let Some(s) = lap.get(tick) {
            writeln!(
                text,
                "{},{},{}",
                t.header.sim_time_ns as f64 * 1e-9,
                t.column_torque_nm,
                s
            )
            .unwrap();
            rows += 1;
        }
    }
    std::fs::write(path, text).unwrap();
    rows
}

/// The last `FfbStatus` received, its clip share and trips, checking every one on the way: the
/// output never exceeds the limit and the limit is the configured one.
fn check_status(status: &[FfbStatus], gain: f64) -> FfbStatus {
    for s in status {
        assert!(
            s.output_nm.is_finite() && s.output_nm.abs() <= LIMIT_NM,
            "FFB output {} Nm beyond the {LIMIT_NM} Nm limit",
            s.output_nm
        );
        assert_eq!(s.limit_nm, LIMIT_NM);
        assert_eq!(s.gain, gain, "FFB runs another gain than its config");
    }
    status.last().expect("no FfbStatus received").clone()
}

fn percentile_abs(xs: impl Iterator<Item = f64>, p: f64) -> f64 {
    let mut v: Vec<f64> = xs.map(f64::abs).collect();
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

#[test]
fn calibrated_ffb_clips_under_1_percent_and_ramps_to_zero_when_physics_is_killed() {
    let started = Instant::now();
    let dir = tempfile::tempdir().unwrap();
    let (gain1, offline_peak) = gain_for_3x_limit();
    eprintln!(
        "offline {SESSION_S} s ({:.1} s): peak |column torque| {offline_peak:.1} Nm -> session-1 gain {gain1:.5} (3 x {LIMIT_NM} Nm at that peak)",
        started.elapsed().as_secs_f64()
    );
    let cfg1 = dir.path().join("ffb-session1.toml");
    // The rest of the config stays at the documented defaults (knee 80 %, slew 2 Nm/ms,
    // watchdog 20 ms + 50 ms ramp).
    std::fs::write(&cfg1, format!("gain = {gain1}\nlimit_nm = {LIMIT_NM}\n")).unwrap();
    let gain1 = FfbConfig::load(&cfg1).unwrap().gain;

    let hub = hub(&unique_rig("ffbrig"));

    // --- session 1: the uncalibrated gain
    let q = Queues::new(&hub);
    let mut s1 = Recording::default();
    let mut rig = start_rig(&hub, &q, &mut s1, &cfg1);
    run_session(&q, &mut s1, &mut rig);
    let physics_out = stop(rig.physics);
    let _ = stop(rig.driver);
    let ffb1_out = stop(rig.ffb);
    q.drain(&mut s1);
    drop(q);
    eprintln!("session 1 physics: {}", physics_out.join(" | "));
    eprintln!("session 1 ffb: {}", ffb1_out.join(" | "));
    let st1 = check_status(&s1.status, gain1);
    let p99_1 = percentile_abs(s1.torques.iter().map(|t| t.column_torque_nm), 0.99);
    let peak_1 = percentile_abs(s1.torques.iter().map(|t| t.column_torque_nm), 1.0);
    eprintln!(
        "session 1: {} torques, |column torque| P99 {p99_1:.1} Nm, max {peak_1:.1} Nm; FFB clip share {:.2} %, peak requested {:.1} Nm, {} watchdog trip(s)",
        s1.torques.len(),
        st1.clip_share * 100.0,
        st1.peak_requested_nm,
        st1.watchdog_trips
    );
    // The session is the hard case the issue asks for: requests well beyond the limit (at least
    // twice it), and clipping above irFFB's 2.5 % threshold, before calibration.
    assert!(
        st1.peak_requested_nm >= 2.0 * LIMIT_NM,
        "session 1 requested at most {:.1} Nm",
        st1.peak_requested_nm
    );
    assert!(
        st1.clip_share > 0.025,
        "session 1 clipped only {:.2} % at the uncalibrated gain",
        st1.clip_share * 100.0
    );

    // --- calibration: a process, as a user would run it
    let csv = dir.path().join("session1.csv");
    let rows = write_session_csv(&csv, &s1);
    assert!(
        rows as f64 > 0.5 * SESSION_S * 1000.0,
        "only {rows} ticks with torque and state recorded"
    );
    let cfg2 = dir.path().join("ffb-calibrated.toml");
    std::fs::copy(&cfg1, &cfg2).unwrap();
    let out = rigsim()
        .args(["ffb", "calibrate"])
        .arg(&csv)
        .args(["--limit", &LIMIT_NM.to_string(), "--config"])
        .arg(&cfg2)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    eprintln!("{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "rigsim ffb calibrate failed");
    let gain2 = FfbConfig::load(&cfg2).unwrap().gain;
    assert!(
        gain2 > 0.0 && gain2 < gain1,
        "calibrated gain {gain2} not below the clipping gain {gain1}"
    );

    // --- session 2: the calibrated gain, then physics dies
    let q = Queues::new(&hub);
    let mut s2 = Recording::default();
    let mut rig = start_rig(&hub, &q, &mut s2, &cfg2);
    run_session(&q, &mut s2, &mut rig);
    q.drain(&mut s2);
    let st2 = check_status(&s2.status, gain2);
    eprintln!(
        "session 2: {} torques; FFB clip share {:.3} %, peak requested {:.1} Nm, {} watchdog trip(s) during the session; the FFB's health: {}",
        s2.torques.len(),
        st2.clip_share * 100.0,
        st2.peak_requested_nm,
        st2.watchdog_trips,
        q.ffb_counters()
    );
    eprintln!("session 2: the FFB's last status: {st2:?}");
    assert!(
        st2.clip_share < 0.01,
        "clip share {:.2} % after calibration (peak requested {:.0} Nm: one-tick spikes of hundreds of Nm come from the column's \
         inertia term on a bus-sampled wheel angle unless the model uses steering::ColumnKinematics)",
        st2.clip_share * 100.0,
        st2.peak_requested_nm
    );

    let kill_ns = mono_now_ns();
    let (n_status, n_wheel) = (s2.status.len(), s2.wheel.len());
    rig.physics.child.kill().unwrap(); // SIGKILL: no goodbye message, the torque just stops
    rig.physics.child.wait().unwrap();
    // Wait (bounded) until the FFB reports the watchdog tripped with zero output, then record
    // 0.5 s more to see that it stays there.
    let until = Instant::now() + Duration::from_secs(30);
    let mut tripped_at: Option<Instant> = None;
    while tripped_at.is_none_or(|t| t.elapsed() < Duration::from_millis(500)) {
        assert!(
            Instant::now() < until,
            "FFB never reported Tripped with zero output after physics was killed"
        );
        std::thread::sleep(Duration::from_millis(10));
        q.drain(&mut s2);
        if tripped_at.is_none()
            && s2.status[n_status..]
                .iter()
                .any(|s| s.watchdog == WatchdogState::Tripped && s.output_nm == 0.0)
        {
            tripped_at = Some(Instant::now());
        }
    }
    let _ = stop(rig.driver);
    let ffb2_out = stop(rig.ffb);
    eprintln!("session 2 ffb: {}", ffb2_out.join(" | "));
    check_status(&s2.status, gain2);

    // FfbStatus after the kill: from its last Ok (an earlier stall may have tripped and
    // recovered it) the watchdog goes through Fading (when a 100 Hz sample lands in the 50 ms
    // ramp) to Tripped and stays there, and the trip is counted.
    let after: Vec<&FfbStatus> = s2.status[n_status..].iter().collect();
    let states: Vec<WatchdogState> =
        after
            .iter()
            .map(|s| s.watchdog)
            .fold(Vec::new(), |mut v, w| {
                if v.last() != Some(&w) {
                    v.push(w);
                }
                v
            });
    eprintln!("FfbStatus watchdog states after the kill: {states:?}");
    let tail = &states[states
        .iter()
        .rposition(|w| *w == WatchdogState::Ok)
        .map_or(0, |i| i + 1)..];
    assert!(
        tail == [WatchdogState::Tripped] || tail == [WatchdogState::Fading, WatchdogState::Tripped],
        "after physics died the watchdog went {states:?}: expected its last Ok, then (Fading,) Tripped"
    );
    assert!(after.last().unwrap().watchdog_trips >= 1);
    assert!(after.last().unwrap().watchdog_trips >= st2.watchdog_trips);

    // WheelState (every FFB tick) sent after the kill: the commanded torque ramps to zero.
    let wheel: Vec<&WheelState> = s2.wheel[n_wheel..]
        .iter()
        .filter(|w| w.header.sent_mono_ns > kill_ns)
        .collect();
    assert!(!wheel.is_empty(), "no WheelState after the kill");
    for w in &wheel {
        assert!(
            w.motor_torque_nm.is_finite() && w.motor_torque_nm.abs() <= LIMIT_NM,
            "commanded {} Nm",
            w.motor_torque_nm
        );
    }
    // From the largest command after the kill (the held last torque), |torque| never grows,
    // never changes sign, and ends at exactly zero for the last 0.5 s.
    let i_peak = (0..wheel.len())
        .max_by(|&a, &b| {
            wheel[a]
                .motor_torque_nm
                .abs()
                .total_cmp(&wheel[b].motor_torque_nm.abs())
        })
        .unwrap();
    let held = wheel[i_peak].motor_torque_nm;
    for p in wheel[i_peak..].windows(2) {
        let (a, b) = (p[0].motor_torque_nm, p[1].motor_torque_nm);
        assert!(
            b.abs() <= a.abs() + 1e-9,
            "torque grew from {a} to {b} Nm after the kill (seq {})",
            p[1].header.seq
        );
        assert!(
            b * held >= 0.0,
            "torque changed sign ({a} -> {b} Nm) on the way to zero"
        );
    }
    let i_zero = wheel
        .iter()
        .rposition(|w| w.motor_torque_nm != 0.0)
        .map_or(0, |i| i + 1);
    assert!(
        i_zero < wheel.len(),
        "commanded torque not zero at the end: {}",
        wheel.last().unwrap().motor_torque_nm
    );
    let zero_span_ms = (wheel.last().unwrap().header.sent_mono_ns
        - wheel[i_zero].header.sent_mono_ns) as f64
        * 1e-6;
    // The ramp: commands strictly between the held torque and zero. The watchdog
    // (nodes/ffb/src/watchdog.rs) keeps the factor at 1 until the newest torque is `timeout` old,
    // lowers it by 1/`ramp` per ms of age after that, and is at 0 once the torque is
    // `timeout + ramp` old. A stall of the FFB process skips the part of the ramp it sleeps
    // through, so a jump straight to zero is legitimate when the FFB's own send times show a gap
    // covering what was left of the ramp when the held command went out. The newest torque
    // reached the FFB no earlier than it was sent (`last_torque_ns`), so the remaining ramp is at
    // least `timeout + ramp - (t_held - last_torque_ns)`, and at most `ramp`. A physics stall just
    // before the kill can have started the ramp already (the FfbStatus at 100 Hz may miss that).
    let cfg = FfbConfig::default();
    let ramp: Vec<f64> = wheel[i_peak..i_zero]
        .iter()
        .map(|w| w.motor_torque_nm)
        .filter(|m| m.abs() < held.abs() - 1e-9)
        .collect();
    let gap_ms = match i_zero {
        0 => 0.0,
        i => (wheel[i].header.sent_mono_ns - wheel[i - 1].header.sent_mono_ns) as f64 * 1e-6,
    };
    let last_torque_ns = s2
        .torques
        .iter()
        .map(|t| t.header.sent_mono_ns)
        .max()
        .expect("torques before the kill");
    let held_age_ms = (wheel[i_zero.max(1) - 1].header.sent_mono_ns - last_torque_ns) as f64 * 1e-6;
    let ramp_left_ms =
        (cfg.watchdog_timeout_ms + cfg.watchdog_ramp_ms - held_age_ms).min(cfg.watchdog_ramp_ms);
    eprintln!(
        "after the kill: held {held:.3} Nm, {} ramp commands ({}), then 0 for {zero_span_ms:.0} ms; gap before the first zero {gap_ms:.1} ms; \
         the last command before it went out {held_age_ms:.1} ms after the newest torque was sent (ramp left at most {ramp_left_ms:.1} ms)",
        ramp.len(),
        ramp.iter().map(|m| format!("{m:.2}")).collect::<Vec<_>>().join(" "),
    );
    if held.abs() > 0.5 {
        // 2 ms: one FFB tick of timing slack either side.
        assert!(
            !ramp.is_empty() || gap_ms >= ramp_left_ms - 2.0,
            "torque jumped from {held:.2} Nm to 0 with no ramp, in a {gap_ms:.1} ms gap that does not cover the {ramp_left_ms:.1} ms of ramp left"
        );
    }
    eprintln!("test wall time {:.1} s", started.elapsed().as_secs_f64());
}
