//! Issue 21 §3: `rigsim bridge foxglove` against a real WebSocket client, the Python client
//! `tests/foxglove_client.py` (the `websockets` package; `.ci/run` installs it). The rig is the
//! test's hub: the test publishes vehicle states whose values it knows (`state_at`), so what the
//! client decodes from the Foxglove protocol's binary messageData is checked against what was
//! published. Also: the advertised schema is the message's JSON Schema and every message meets
//! it, the rate is decimated, a client cannot publish onto the bus, a stalled client neither
//! grows the bridge's memory nor stops another client's stream, and bad addresses are refused.

mod common;
use common::*;
use rigsim_bus::Node;
use rigsim_schemas::VehicleState;
use serde_json::Value;
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

const CLIENT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/foxglove_client.py");

/// Fails (not skips) when python3 lacks the client's packages: CI installs them (`.ci/run`).
fn require_python_websockets() {
    let out = Command::new("python3")
        .args(["-c", "import websockets, jsonschema"])
        .output()
        .expect("python3 is needed for the Foxglove client's test");
    assert!(
        out.status.success(),
        "python3 cannot import websockets and jsonschema; install them with `python3 -m pip \
         install websockets jsonschema` (.ci/run does): {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The vehicle state the test publishes as its n-th message (seq n, tick n, 200 Hz of
/// simulation time): values that are exact in binary, so JSON carries them unchanged.
fn state_at(n: u64) -> VehicleState {
    let mut v = VehicleState::default();
    v.header.tick = n;
    v.header.sim_time_ns = n as i64 * 5_000_000;
    v.speed_mps = 20.0 + 0.125 * n as f64;
    v.gear = (1 + n % 6) as i8;
    v.engine_rpm = 6000.0 + n as f64;
    v.lap_distance_m = 0.25 * n as f64;
    v.corners[3].fz_n = 1500.0 + 0.5 * n as f64;
    v.lap = 2;
    v
}

/// Publishes `state_at(0)`, `state_at(1)`, … on the hub's `vehicle/state` about `hz` times a
/// second until dropped.
struct Publishing(Arc<AtomicBool>, Option<std::thread::JoinHandle<()>>);

fn publish_states(hub: &Node, hz: f64) -> Publishing {
    let publisher = hub.publisher::<VehicleState>().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let stop2 = stop.clone();
    let period = Duration::from_secs_f64(1.0 / hz);
    let t = std::thread::spawn(move || {
        let mut n = 0;
        while !stop2.load(Ordering::Relaxed) {
            publisher.put(&mut state_at(n)).unwrap();
            n += 1;
            std::thread::sleep(period);
        }
    });
    Publishing(stop, Some(t))
}

impl Drop for Publishing {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
        if let Some(t) = self.1.take() {
            let _ = t.join();
        }
    }
}

/// `rigsim bridge foxglove` on the bus `bus` on a free loopback port, and its `ws://` URL (from
/// the line it prints).
fn bridge(bus: &[String], rate_hz: f64) -> (Proc, String) {
    let mut cmd = rigsim();
    cmd.args(["bridge", "foxglove", "--listen", "127.0.0.1:0"])
        .args(["--rate", &rate_hz.to_string()])
        .args(bus);
    let p = Proc::spawn(cmd);
    let line = p
        .wait_line(Duration::from_secs(20), |l| {
            l.starts_with("! foxglove: ws://")
        })
        .expect("the bridge prints its address");
    let url = line["! foxglove: ".len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .to_string();
    (p, url)
}

fn client(mode: &str, url: &str, args: &[&str]) -> Proc {
    let mut py = Command::new("python3");
    py.arg(CLIENT).args([mode, "--url", url]).args(args);
    Proc::spawn(py)
}

/// The client's `WORD JSON` lines until it exits, after checking that it exited 0.
fn facts(mut py: Proc, within: Duration) -> Vec<(String, Value)> {
    let status = py.wait_exit(within).expect("the client exits by itself");
    let mut v = Vec::new();
    while let Some(l) = py.next_stdout(Duration::from_millis(200)) {
        let (word, json) = l.split_once(' ').unwrap_or((&l, "null"));
        let json: Value = serde_json::from_str(json).unwrap_or_else(|e| panic!("{l}: {e}"));
        if word != "channel" {
            eprintln!("  client: {l}");
        }
        v.push((word.to_string(), json));
    }
    assert!(status.success(), "foxglove_client.py {status}");
    v
}

fn all<'a>(facts: &'a [(String, Value)], word: &str) -> Vec<&'a Value> {
    facts
        .iter()
        .filter(|(w, _)| w == word)
        .map(|(_, j)| j)
        .collect()
}

fn one<'a>(facts: &'a [(String, Value)], word: &str) -> &'a Value {
    let v = all(facts, word);
    assert_eq!(v.len(), 1, "one `{word}` line in {facts:?}");
    v[0]
}

#[test]
fn a_client_decodes_the_published_vehicle_state_with_its_schema_at_the_rate() {
    require_python_websockets();
    let started = Instant::now();
    const PUBLISH_HZ: f64 = 200.0;
    const RATE_HZ: f64 = 20.0;
    let hub = hub(&unique_rig("fox"));
    let _publishing = publish_states(&hub, PUBLISH_HZ);
    let (_bridge, url) = bridge(&child_bus_args(&hub), RATE_HZ);

    let f = facts(
        client("subscribe", &url, &["--count", "6"]),
        Duration::from_secs(40),
    );
    // read-only: the server offers no capability (no client publish, parameters, services)
    let server = one(&f, "server");
    assert_eq!(server["op"], "serverInfo");
    assert_eq!(server["capabilities"], serde_json::json!([]));
    let channel = all(&f, "channel")
        .into_iter()
        .find(|c| c["topic"] == "/vehicle/state")
        .expect("/vehicle/state advertised");
    assert_eq!(channel["encoding"], "json");
    assert_eq!(channel["schemaName"], "rigsim.VehicleState");
    assert_eq!(channel["schemaEncoding"], "jsonschema");
    let registry = rigsim_schemas::registry::all_schemas()
        .into_iter()
        .find(|s| s.name == "rigsim.VehicleState")
        .unwrap();
    let advertised: Value = serde_json::from_str(channel["schema"].as_str().unwrap()).unwrap();
    let want: Value = serde_json::from_str(&registry.json_schema).unwrap();
    assert_eq!(
        advertised, want,
        "the registry's JSON Schema of VehicleState"
    );
    // the client checked it is a valid draft 2020-12 schema and validated every message by it
    assert_eq!(one(&f, "schema-valid")["validator"], "Draft202012Validator");

    let messages = all(&f, "message");
    assert_eq!(messages.len(), 6);
    let mut ticks = Vec::new();
    for m in &messages {
        assert_eq!(m["sub"], 7, "the client's subscription id");
        assert!(m["ts"].as_u64().unwrap() > 1_700_000_000_000_000_000, "{m}");
        let msg = &m["msg"];
        let n = msg["header"]["tick"].as_u64().unwrap();
        let want = state_at(n);
        // the publisher stamps seq n on its n-th message, which the test made tick n
        assert_eq!(msg["header"]["seq"], n, "{msg}");
        assert_eq!(msg["header"]["sim_time_ns"], want.header.sim_time_ns);
        assert_eq!(msg["speed_mps"], want.speed_mps);
        assert_eq!(msg["gear"], want.gear);
        assert_eq!(msg["engine_rpm"], want.engine_rpm);
        assert_eq!(msg["lap_distance_m"], want.lap_distance_m);
        assert_eq!(msg["corners"][3]["fz_n"], want.corners[3].fz_n);
        assert_eq!(msg["lap"], 2);
        ticks.push(n);
    }
    // decimated: at most RATE_HZ a second, so consecutive messages are PUBLISH_HZ / RATE_HZ
    // (10) ticks apart; a quarter of that allows for delivery jitter, while every message
    // passed on would be 1 apart
    let least_gap = PUBLISH_HZ / RATE_HZ / 4.0;
    for w in ticks.windows(2) {
        assert!(
            w[1] > w[0] && (w[1] - w[0]) as f64 >= least_gap,
            "ticks {ticks:?}: expected increasing, at least {least_gap} apart"
        );
    }

    // the rate over a window: 4 s at 20 Hz is 80 messages; undecimated it would be 800
    let window_s = 4.0;
    let f = facts(
        client("subscribe", &url, &["--seconds", &window_s.to_string()]),
        Duration::from_secs(40),
    );
    let count = one(&f, "count");
    let n = count["messages"].as_f64().unwrap();
    let rate = n / count["seconds"].as_f64().unwrap();
    eprintln!("{n} messages in {window_s} s: {rate:.1} Hz (--rate {RATE_HZ}, published at {PUBLISH_HZ} Hz)");
    assert!(
        (RATE_HZ * 0.5..=RATE_HZ * 1.25).contains(&rate),
        "{rate:.1} Hz at --rate {RATE_HZ}"
    );
    eprintln!("took {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn a_client_cannot_publish_onto_the_bus() {
    require_python_websockets();
    let rig = unique_rig("foxpub");
    let hub = hub(&rig);
    // everything any process publishes under the rig, seen by the test
    let everything = hub.raw_queue(&format!("rigsim/{rig}/**"), 1 << 16).unwrap();
    let _publishing = publish_states(&hub, 50.0);
    let (_bridge, url) = bridge(&child_bus_args(&hub), 10.0);

    let f = facts(
        client("publish", &url, &["--topic", "/ffb/command"]),
        Duration::from_secs(30),
    );
    assert_eq!(one(&f, "sent")["messages"], 5);
    let statuses: Vec<String> = all(&f, "status")
        .iter()
        .map(|s| s["message"].as_str().unwrap().to_string())
        .collect();
    assert!(
        statuses
            .iter()
            .any(|s| s.contains("does not support clientPublish")),
        "the advertisement is refused: {statuses:?}"
    );
    // on the bus, only the test's vehicle state and the nodes' health
    let vehicle = format!("rigsim/{rig}/vehicle/state");
    let health = format!("rigsim/{rig}/health/");
    let mut seen = 0;
    while let Some(s) = everything.try_recv() {
        assert!(
            s.key == vehicle || s.key.starts_with(&health),
            "{} reached the bus",
            s.key
        );
        seen += 1;
    }
    assert!(seen > 0, "the queue saw the rig's own traffic");

    // the protocol's old subprotocol name: the Foxglove SDK's server answers with 400
    let f = facts(client("old-name", &url, &[]), Duration::from_secs(20));
    assert_eq!(one(&f, "refused")["status"], 400);
}

/// A remote engineer's PC: the bridge runs there as a zenoh client of the room's edge over
/// mutual TLS (the engineer's certificate, where access control lets engineers only read
/// telemetry), listening on the PC's loopback, where Foxglove connects.
#[test]
fn an_engineer_runs_the_bridge_on_their_pc_through_the_edge_over_tls() {
    require_python_websockets();
    let rig = unique_rig("foxtls");
    let dir = tempfile::tempdir().unwrap();
    let edge = tls_edge(&rig, dir.path(), "alice");
    // the rig: a room node connected to the edge's room side
    let room = Node::start(
        "test-rig",
        &rigsim_bus::BusArgs {
            rig: rig.clone(),
            connect: vec![edge.tcp.clone()],
            listen: vec!["tcp/127.0.0.1:0".into()],
            zenoh_config: None,
        },
    )
    .unwrap();
    let _publishing = publish_states(&room, 200.0);
    let config = edge.engineer_config.to_str().unwrap().to_string();
    let (_bridge, url) = bridge(
        &["--rig".into(), rig, "--zenoh-config".into(), config],
        20.0,
    );
    assert!(url.starts_with("ws://127.0.0.1:"), "{url}");

    let f = facts(
        client("subscribe", &url, &["--count", "3"]),
        Duration::from_secs(40),
    );
    for m in all(&f, "message") {
        let msg = &m["msg"];
        let want = state_at(msg["header"]["tick"].as_u64().unwrap());
        assert_eq!(msg["speed_mps"], want.speed_mps, "{msg}");
        assert_eq!(msg["corners"][3]["fz_n"], want.corners[3].fz_n, "{msg}");
    }
    assert_eq!(all(&f, "message").len(), 3);
}

/// VmRSS of a process [kB].
fn rss_kb(pid: u32) -> u64 {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    s.lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/PID/status")
}

#[test]
fn a_stalled_client_neither_grows_memory_nor_stops_another() {
    require_python_websockets();
    const RATE_HZ: f64 = 1000.0;
    const STALL_S: f64 = 10.0;
    let hub = hub(&unique_rig("foxstall"));
    let bus = child_bus_args(&hub);
    // the rig's 1 kHz vehicle state, every message passed on
    let mut synth = rigsim();
    synth
        .args(["node", "synth", "--topics", "vehicle", "--rate", "1000"])
        .args(&bus);
    let _synth = Proc::spawn(synth);
    let (bridge, url) = bridge(&bus, RATE_HZ);
    let pid = bridge.child.id();

    let stalled = client(
        "stall",
        &url,
        &["--seconds", &STALL_S.to_string(), "--count", "50000"],
    );
    stalled
        .wait_line(Duration::from_secs(20), |l| l.starts_with("stalling"))
        .expect("the stalled client subscribed");
    let live_s = STALL_S - 2.0;
    let live = client("subscribe", &url, &["--seconds", &live_s.to_string()]);
    let mut rss = vec![rss_kb(pid)];
    for _ in 0..10 {
        std::thread::sleep(Duration::from_secs(1));
        rss.push(rss_kb(pid));
    }
    let live = facts(live, Duration::from_secs(30));
    let stalled = facts(stalled, Duration::from_secs(60));

    let grown_mb = (*rss.iter().max().unwrap() as f64 - rss[0] as f64) / 1024.0;
    eprintln!(
        "bridge VmRSS over {} s with a stalled client at 1 kHz [MB]: {:?}; grew {grown_mb:.1} MB",
        rss.len() - 1,
        rss.iter()
            .map(|k| format!("{:.1}", *k as f64 / 1024.0))
            .collect::<Vec<_>>()
    );
    // 10 s of the synthetic 1 kHz vehicle state is 10 000 messages of about 1.2 kB of JSON
    // (the stalled client's `mean_bytes`), 12 MB: queued for the stalled client it would show;
    // the server's bound holds 256 messages (0.3 MB), and the allocator's and zenoh's buffers
    // move by a few MB
    assert!(grown_mb < 8.0, "the bridge grew {grown_mb:.1} MB");

    // the server dropped for the stalled client: after its socket's buffered messages, the
    // next it got was thousands of seq later (each message passed on is a few apart at most)
    let after = one(&stalled, "after-stall");
    let jump = after["largest_seq_jump"].as_u64().unwrap();
    eprintln!("stalled client after {STALL_S} s: {after}");
    assert!(
        jump >= 100,
        "no messages dropped for the stalled client: {after}"
    );

    // meanwhile the live client kept receiving: a quarter of the rate is the bound for a
    // loaded 2-core machine (it receives about 850 Hz here)
    let count = one(&live, "count");
    let rate = count["messages"].as_f64().unwrap() / count["seconds"].as_f64().unwrap();
    eprintln!("live client beside it: {rate:.0} Hz at --rate {RATE_HZ}");
    assert!(rate >= RATE_HZ / 4.0, "live client at {rate:.0} Hz");
}

#[test]
fn bad_addresses_and_rates_are_refused_with_what_is_expected() {
    let refused = |args: &[&str], want: &[&str]| {
        let out = rigsim()
            .args(["bridge", "foxglove", "--rig", &unique_rig("foxbad")])
            .args(["--connect", "none"])
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} was accepted");
        for w in want {
            assert!(err.contains(w), "{args:?}: {w:?} not in {err}");
        }
    };
    for bad in [
        "localhost:8765",
        "127.0.0.1",
        "127.0.0.1:70000",
        "ws://127.0.0.1:8765",
    ] {
        refused(
            &["--listen", bad],
            &["--listen", "IP:PORT", "127.0.0.1:8765"],
        );
    }
    for bad in ["0", "5000"] {
        refused(&[&format!("--rate={bad}")], &["--rate", "at most 1000"]);
    }
    // a port in use
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = taken.local_addr().unwrap().to_string();
    refused(
        &["--listen", &addr],
        &[
            &format!("--listen {addr}"),
            "cannot serve Foxglove WebSocket there",
        ],
    );
}
