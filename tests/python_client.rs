//! Issue 21 §3: a Python client reads the rig's telemetry with the `eclipse-zenoh` package
//! through the JSON mirror (`rigsim node mirror`, `examples/python/telemetry.py`). The rig is
//! the test's hub with a synthetic node, whose vehicle state at each tick is known
//! (`vehicle_state_at`), so what Python prints is checked against what was published: on one
//! PC (the hub's TCP port), and as a remote engineer through the edge router over TLS.

mod common;
use common::*;
use std::collections::HashMap;
use std::process::Command;
use std::time::{Duration, Instant};

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/python/telemetry.py");
const SYNTH_HZ: f64 = 200.0;
const MIRROR_HZ: f64 = 5.0;
const COUNT: usize = 5;

/// Fails (not skips) when python3 cannot import zenoh: CI installs it (`.ci/run`).
fn require_python_zenoh() {
    let out = Command::new("python3")
        .args(["-c", "import zenoh"])
        .output()
        .expect("python3 is needed for the Python client's test");
    assert!(
        out.status.success(),
        "python3 cannot import zenoh; install it with `python3 -m pip install eclipse-zenoh==1.10.2` \
         (.ci/run does): {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The `name=value` fields of one printed line.
fn fields(line: &str) -> HashMap<&str, &str> {
    line.split_whitespace()
        .filter_map(|w| w.split_once('='))
        .collect()
}

fn num(f: &HashMap<&str, &str>, k: &str, line: &str) -> f64 {
    f.get(k)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no number {k}= in {line:?}"))
}

/// `rigsim node ARGS` on the bus `bus` (a child's `--rig R --connect E` arguments).
fn node(args: &[&str], bus: &[String]) -> Proc {
    let mut cmd = rigsim();
    cmd.arg("node").args(args).args(bus);
    Proc::spawn(cmd)
}

/// The synthetic rig's vehicle state and the mirror, on the bus `bus`.
fn rig_and_mirror(bus: &[String]) -> (Proc, Proc) {
    let synth = node(
        &[
            "synth",
            "--topics",
            "vehicle",
            "--rate",
            &SYNTH_HZ.to_string(),
        ],
        bus,
    );
    let mirror = node(&["mirror", "--rate", &MIRROR_HZ.to_string()], bus);
    (synth, mirror)
}

/// Runs telemetry.py with `where_` (`--connect E` or `--config F`) for COUNT messages and
/// returns what it printed, after checking that it exited 0.
fn python_prints(where_: &[&str], rig: &str) -> Vec<String> {
    let mut py = Command::new("python3");
    py.arg(SCRIPT).args(where_).args([
        "--rig",
        rig,
        "--count",
        &COUNT.to_string(),
        "--timeout",
        "20",
    ]);
    let mut py = Proc::spawn(py);
    let status = py
        .wait_exit(Duration::from_secs(30))
        .expect("telemetry.py exits by itself");
    let mut lines = Vec::new();
    while let Some(l) = py.next_stdout(Duration::from_millis(200)) {
        eprintln!("  python: {l}");
        lines.push(l);
    }
    assert!(status.success(), "telemetry.py failed: {status}");
    lines
}

/// Every printed line is the synthetic node's vehicle state of the tick it names, and the ticks
/// are as far apart as the mirror's rate makes them.
fn check_printed(lines: &[String]) {
    assert_eq!(lines.len(), COUNT, "{lines:?}");
    let mut ticks = Vec::new();
    for line in lines {
        assert!(line.starts_with("vehicle/state "), "{line}");
        let f = fields(line);
        let tick = num(&f, "tick", line) as u64;
        // the synthetic node stamps tick n on its n-th message, and its publisher seq n
        assert_eq!(num(&f, "seq", line) as u64, tick, "{line}");
        let want = rigsim::cli::synth::vehicle_state_at(tick, SYNTH_HZ);
        let speed_kmh = num(&f, "speed", line);
        assert!(
            (speed_kmh - want.speed_mps * 3.6).abs() <= 0.0005 + 1e-9,
            "speed {speed_kmh} km/h, published {} m/s: {line}",
            want.speed_mps
        );
        let lap = num(&f, "lap_distance", line);
        assert!(
            (lap - want.lap_distance_m).abs() <= 0.0005 + 1e-9,
            "lap distance {lap}, published {} at tick {tick}: {line}",
            want.lap_distance_m
        );
        assert_eq!(num(&f, "gear", line), f64::from(want.gear), "{line}");
        assert_eq!(num(&f, "rpm", line), want.engine_rpm.round(), "{line}");
        ticks.push(tick);
    }
    // decimated: the mirror sends a topic at most MIRROR_HZ times a second, so consecutive
    // messages are SYNTH_HZ / MIRROR_HZ (40) ticks apart; a quarter of that allows for delivery
    // jitter, and every message passed on (1 tick apart) would fail
    let least_gap = SYNTH_HZ / MIRROR_HZ / 4.0;
    for w in ticks.windows(2) {
        assert!(
            w[1] > w[0] && (w[1] - w[0]) as f64 >= least_gap,
            "ticks {ticks:?}: expected increasing, at least {least_gap} apart"
        );
    }
}

#[test]
fn python_prints_the_published_vehicle_state_through_the_mirror() {
    require_python_zenoh();
    let started = Instant::now();
    let rig = unique_rig("py");
    let hub = hub(&rig);
    let locator = hub
        .locators()
        .into_iter()
        .find(|l| l.starts_with("tcp/"))
        .expect("the hub's tcp locator");
    let _rig = rig_and_mirror(&child_bus_args(&hub));
    check_printed(&python_prints(&["--connect", &locator], &rig));
    eprintln!("took {:.1} s", started.elapsed().as_secs_f64());
}

/// A remote engineer's PC: Python with the file `rigsim certs issue --client-config` wrote,
/// through the edge router over mutual TLS, where access control lets engineers read only
/// telemetry (`json/**` included).
#[test]
fn an_engineer_reads_the_mirror_from_python_through_the_edge_over_tls() {
    require_python_zenoh();
    let started = Instant::now();
    let rig = unique_rig("pytls");
    let dir = tempfile::tempdir().unwrap();
    let edge = tls_edge(&rig, dir.path(), "alice");
    let room = [
        "--rig".to_string(),
        rig.clone(),
        "--connect".into(),
        edge.tcp.clone(),
    ];
    let _rig = rig_and_mirror(&room);
    let config = &edge.engineer_config;
    check_printed(&python_prints(
        &["--config", config.to_str().unwrap()],
        &rig,
    ));
    eprintln!("took {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn the_mirror_refuses_a_bad_rate_and_says_the_range() {
    for bad in ["0", "-3", "5000", "fast"] {
        let out = rigsim()
            .args(["node", "mirror", "--rig", &unique_rig("badrate")])
            .args(["--connect", "none", &format!("--rate={bad}")])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "--rate {bad} was accepted");
        assert!(err.contains("--rate"), "--rate {bad}: {err}");
    }
}
