//! The physics node in lockstep over a real zenoh bus on loopback.
//!
//! The test process is the hub (listens on a free loopback port, connects nowhere) and records
//! every `VehicleState` and `DriverInputs`. `rigsim-physics --lockstep` runs as a real process
//! (this crate's binary). The driver is `rigsim_driver::node::run` on a thread of the test
//! process, with its own zenoh session: the same node code as the `rigsim-driver` binary,
//! without having to build another crate's binary from inside a test (cargo holds the build
//! lock while tests run). Each test uses its own `--rig`, so parallel tests don't mix.

use rigsim_bus::{BusArgs, Node, Publisher, Queue};
use rigsim_physics::rt::inputs::StalePolicy;
use rigsim_physics::rt::sim::Sim;
use rigsim_physics::{Model, Setup};
use rigsim_schemas::{DriverInputs, Header, VehicleState};
use rigsim_track::Track;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The two tests run one after the other: on a 2-core machine two lockstep runs at once load
/// the loopback enough for the best-effort 1 kHz topics to drop samples.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn hub(rig: &str) -> (Node, Vec<String>) {
    let args = BusArgs {
        rig: rig.into(),
        listen: vec!["tcp/127.0.0.1:0".into()],
        connect: vec!["none".into()],
        ..Default::default()
    };
    let node = Node::start("test-hub", &args).expect("hub");
    let locators: Vec<String> = node
        .locators()
        .into_iter()
        .filter(|l| l.starts_with("tcp/127.0.0.1"))
        .collect();
    assert!(
        !locators.is_empty(),
        "hub has no loopback locator: {:?}",
        node.locators()
    );
    (node, locators)
}

fn drain<T: rigsim_schemas::Message>(q: &Queue<T>, out: &mut Vec<T>) {
    while let Some(r) = q.try_recv() {
        out.push(r.msg);
    }
}

/// The lap driver of the lockstep test: 80 % of the grip, lockstep, on the default track.
fn lap_driver_args(bus: BusArgs) -> rigsim_driver::node::NodeArgs {
    rigsim_driver::node::NodeArgs {
        track: root().join("tracks/default.toml"),
        mode: rigsim_driver::node::ModeArg::Lap,
        speed: 80.0,
        amplitude: 30.0,
        frequency: 0.5,
        start_time: 10.0,
        radius: 50.0,
        angle: 45.0,
        rate: 500.0,
        grip_share: 0.8,
        lockstep: true,
        pedal_topic: None,
        bus,
    }
}

/// Runs physics (process) + driver (thread) in lockstep for `seconds` of sim time; returns
/// every VehicleState and DriverInputs seen on the bus, in arrival order.
fn run_lockstep(rig: &str, seconds: u32) -> (Vec<VehicleState>, Vec<DriverInputs>) {
    let (hub, locators) = hub(rig);
    let states_q = hub.queue::<VehicleState>(200_000).unwrap();
    let inputs_q = hub.queue::<DriverInputs>(200_000).unwrap();
    let bus = BusArgs::connecting_to(rig, &locators);

    let track = root().join("tracks/default.toml");
    let driver_args = lap_driver_args(bus.clone());
    // The thread ends with the test process.
    std::thread::spawn(move || rigsim_driver::node::run(driver_args).expect("driver node"));

    let mut child = Command::new(env!("CARGO_BIN_EXE_rigsim-physics"))
        .args([
            "--lockstep",
            "--seconds",
            &seconds.to_string(),
            "--start-speed",
            "100",
        ])
        .arg("--vehicle")
        .arg(root().join("vehicles/f312"))
        .arg("--track")
        .arg(&track)
        .args(bus.to_cli_args())
        .stdout(Stdio::piped())
        .spawn()
        .expect("starting rigsim-physics");
    let (mut states, mut inputs) = (Vec::new(), Vec::new());
    let deadline = Instant::now() + Duration::from_secs(120);
    let status = loop {
        drain(&states_q, &mut states);
        drain(&inputs_q, &mut inputs);
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!(
                "physics did not finish {seconds} s of sim time in 120 s (last tick {:?})",
                states.last().map(|s| s.header.tick)
            );
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    std::thread::sleep(Duration::from_millis(300));
    drain(&states_q, &mut states);
    drain(&inputs_q, &mut inputs);
    let out = std::io::read_to_string(child.stdout.take().unwrap()).unwrap();
    eprintln!("{out}");
    assert!(status.success(), "rigsim-physics failed: {status}");
    assert!(out.contains("physics:"), "no exit summary: {out}");
    (states, inputs)
}

fn finite(v: &VehicleState) -> bool {
    let mut xs = vec![
        v.speed_mps,
        v.steering_wheel_angle_rad,
        v.rack_travel_m,
        v.engine_rpm,
        v.throttle,
        v.brake_bar,
        v.lap_distance_m,
    ];
    xs.extend(
        v.position_m
            .iter()
            .chain(&v.orientation_rad)
            .chain(&v.velocity_mps)
            .chain(&v.angular_velocity_rad_s)
            .chain(&v.acceleration_mps2),
    );
    for c in &v.corners {
        xs.extend([
            c.fz_n,
            c.slip_angle_rad,
            c.slip_ratio,
            c.fx_n,
            c.fy_n,
            c.mz_nm,
            c.suspension_travel_m,
            c.camber_rad,
            c.steer_rad,
            c.wheel_speed_rad_s,
        ]);
    }
    xs.iter().all(|x| x.is_finite())
}

/// What this checks: over the bus, in lockstep, every tick arrives once and in order; the run is
/// the offline run of the same driver and model tick for tick (bit-identical states: the bus
/// changes nothing); and the car stays on the track at racing speed. It does not lap: 30 s
/// covers about a third of the 3.53 km lap, and a full lap in lockstep would take minutes of CI.
#[test]
fn physics_and_driver_in_lockstep_over_the_bus_are_the_offline_run_tick_for_tick() {
    const SECONDS: u32 = 30;
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (states, _inputs) = run_lockstep("lockstep-lap", SECONDS);
    let last_tick = SECONDS as u64 * 1000;

    // Every tick arrives, with consecutive sequence numbers. The node re-publishes the current
    // state (same tick, next seq) only while idle, so ticks advance by 0 or 1.
    assert!(!states.is_empty());
    assert_eq!(states[0].header.seq, 0, "first VehicleState missing");
    assert_eq!(states[0].header.tick, 0);
    for w in states.windows(2) {
        assert_eq!(
            w[1].header.seq,
            w[0].header.seq + 1,
            "VehicleState seq gap at tick {}",
            w[0].header.tick
        );
        let dt = w[1].header.tick - w[0].header.tick;
        assert!(
            dt <= 1,
            "tick jumped from {} to {}",
            w[0].header.tick,
            w[1].header.tick
        );
    }
    assert_eq!(states.last().unwrap().header.tick, last_tick);
    let mut by_tick: BTreeMap<u64, &VehicleState> = BTreeMap::new();
    for s in &states {
        by_tick.entry(s.header.tick).or_insert(s);
    }
    assert_eq!(by_tick.len() as u64, last_tick + 1);

    // No NaN, on track every tick, and the car covers real distance: lap distance summed with
    // wrap-around, > 1 km in 30 s from a 100 km/h rolling start (33 m/s average: at least the
    // start speed held, i.e. a car driving, not creeping). From a standing start the model +
    // driver covered only ~0.8 km in 30 s (slow launch), hence the rolling start.
    let track = Track::load(root().join("tracks/default.toml")).unwrap();
    let mut distance = 0.0;
    let mut prev_s = by_tick[&0].lap_distance_m;
    eprintln!(
        "lap length {:.0} m, grid at s = {prev_s:.3} m",
        track.length_m()
    );
    for s in by_tick.values() {
        assert!(finite(s), "non-finite state at tick {}", s.header.tick);
        let p = track.project(s.position_m[0], s.position_m[1], Some(prev_s));
        let half = 0.5 * track.width_at(p.s_m);
        assert!(
            p.lateral_offset_m.abs() <= half,
            "off track at tick {}: {:.2} m from the centre line",
            s.header.tick,
            p.lateral_offset_m
        );
        // Progress wrapped to (−L/2, L/2]: crossing the line forwards is small and positive.
        let l = track.length_m();
        let mut ds = (s.lap_distance_m - prev_s).rem_euclid(l);
        if ds > 0.5 * l {
            ds -= l;
        }
        distance += ds;
        prev_s = s.lap_distance_m;
    }
    let fin = by_tick[&last_tick];
    eprintln!("{SECONDS} s: {distance:.0} m driven, {:.1} km/h, gear {}, {:.0} rpm, throttle {:.2} at the end, lap {}", fin.speed_mps * 3.6, fin.gear, fin.engine_rpm, fin.throttle, fin.lap);
    assert!(distance > 1000.0, "only {distance:.0} m in {SECONDS} s");

    // The same driver and model in this process, without the bus: the driver answers the state
    // of tick k with the inputs of tick k + 1, as the node does.
    let args = lap_driver_args(BusArgs::default());
    let knowledge = rigsim_driver::node::f3_knowledge();
    let mut driver = rigsim_driver::node::driver_for(&args, &knowledge, &track).unwrap();
    let setup = Setup::load(&root().join("vehicles/f312")).unwrap();
    let mut sim = Sim::new(Model::new(setup).unwrap(), &track, 100.0 / 3.6);
    let policy = StalePolicy::default();
    assert_eq!(strip(&sim.vehicle_state()), strip(by_tick[&0]));
    for tick in 1..=last_tick {
        let state = sim.vehicle_state();
        let cmd = driver.step(&rigsim_driver::node::observe(&state), &track);
        let inputs = rigsim_driver::node::inputs_for(&cmd, tick - 1);
        sim.step(&policy.choose(Some((&inputs, 0)), None).inputs);
        assert!(
            strip(&sim.vehicle_state()) == strip(by_tick[&tick]),
            "tick {tick}: the bus run differs from the offline run"
        );
    }
}

/// A state without what only the bus run has (its sequence number and send time).
fn strip(v: &VehicleState) -> VehicleState {
    VehicleState {
        header: Header {
            seq: 0,
            sent_mono_ns: 0,
            ..v.header
        },
        ..v.clone()
    }
}

/// Scripted inputs for `tick` (a function of the tick only): full throttle then braking, a
/// 0.5 Hz steering sinusoid of 0.05 rad, and an upshift paddle pulse.
fn scripted(tick: u64) -> DriverInputs {
    let t = tick as f64 * 1e-3;
    DriverInputs {
        header: Header {
            tick,
            ..Header::default()
        },
        throttle: if t < 2.0 { 0.8 } else { 0.0 },
        brake_bar: if t < 2.0 { 0.0 } else { 30.0 },
        gear_up: (1200..1250).contains(&tick),
        steer_target_rad: Some(0.05 * (std::f64::consts::TAU * 0.5 * t).sin()),
        ..DriverInputs::default()
    }
}

#[test]
fn lockstep_output_is_bit_identical_to_the_offline_run() {
    // The test process is the driver here: it answers each VehicleState of tick k with
    // scripted(k + 1). A lost sample only delays the run (the node re-publishes its state when
    // idle and the test answers again), so the inputs of every tick are known exactly.
    const TICKS: u64 = 3000;
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let rig = "lockstep-replay";
    let (hub, locators) = hub(rig);
    let states_q = hub.queue::<VehicleState>(100_000).unwrap();
    let inputs_pub: Publisher<DriverInputs> = hub.publisher().unwrap();
    let bus = BusArgs::connecting_to(rig, &locators);
    let mut child = Command::new(env!("CARGO_BIN_EXE_rigsim-physics"))
        .args(["--lockstep", "--seconds", "3", "--start-speed", "60"])
        .arg("--vehicle")
        .arg(root().join("vehicles/f312"))
        .arg("--track")
        .arg(root().join("tracks/default.toml"))
        .args(bus.to_cli_args())
        .stdout(Stdio::null())
        .spawn()
        .expect("starting rigsim-physics");
    let mut by_tick: BTreeMap<u64, VehicleState> = BTreeMap::new();
    let deadline = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(r) = states_q.recv_timeout(Duration::from_millis(5)) {
            let k = r.msg.header.tick;
            inputs_pub.put(&mut scripted(k + 1)).unwrap();
            by_tick.entry(k).or_insert(r.msg);
        }
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            Instant::now() < deadline,
            "no progress: last tick {:?}",
            by_tick.keys().last()
        );
    };
    while let Some(r) = states_q.try_recv() {
        by_tick.entry(r.msg.header.tick).or_insert(r.msg);
    }
    assert!(status.success());
    assert_eq!(
        by_tick.len() as u64,
        TICKS + 1,
        "every tick 0..={TICKS} published"
    );

    let track = Track::load(root().join("tracks/default.toml")).unwrap();
    let setup = Setup::load(&root().join("vehicles/f312")).unwrap();
    let mut sim = Sim::new(Model::new(setup).unwrap(), &track, 60.0 / 3.6);
    let policy = StalePolicy::default();
    assert_eq!(strip(&sim.vehicle_state()), strip(&by_tick[&0]));
    for tick in 1..=TICKS {
        sim.step(&policy.choose(Some((&scripted(tick), 0)), None).inputs);
        let offline = strip(&sim.vehicle_state());
        assert!(
            offline == strip(&by_tick[&tick]),
            "tick {tick}: bus state differs from the offline run"
        );
    }
    // The script did something: the car moved and shifted up.
    let last = &by_tick[&TICKS];
    assert!(
        last.gear >= 2 && last.lap_distance_m > 30.0,
        "gear {} at {} m",
        last.gear,
        last.lap_distance_m
    );
}
