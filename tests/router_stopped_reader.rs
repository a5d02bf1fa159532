//! Issue 21 §2: a PC whose client stops reading never slows a room router, the Reliable
//! telemetry included: neither a remote engineer at the edge nor a room host.
//!
//! The FFB status (and health) are Reliable: published with zenoh's blocking congestion control.
//! A router forwarding such a message to a link whose queue is full waits for space, up to
//! zenoh's `wait_before_close` (5 s), before it closes that link, and it waits on its receive
//! thread, so it routes nothing else meanwhile. Here a room router (`rigsim router --tls`, on
//! loopback) routes a 1 kHz vehicle state between two sessions of the rig's side while a TLS
//! client (`rigsim tap health/**` with its certificate) stops (SIGSTOP). The rig's side
//! publishes a health report of 4 KB at 1 kHz, so the router's socket send buffer to the client
//! (which the kernel grows to megabytes on loopback) is full within a second: at the FFB
//! status's 150 KB/s the same took about 19 s (measured by hand with `rigsim node synth`). The
//! client chose small zenoh batches (2 KB: zenoh takes the smaller of the two ends', so the
//! router's queue for it holds 4 KB), a small receive buffer and a long lease (60 s, so the
//! router does not drop it for silence first): all the client's to choose. Routers drop
//! telemetry for a full TLS link rather than wait (`rigsim_bus::room_access`), so the vehicle
//! state keeps flowing.
//!
//! Without the drop rule the router stood still for 5.0 s ("Unable to push non droppable
//! network message ... Closing transport!"; 703 of 9000 states in 9 s), measured by disabling
//! the rule; the longest gap is printed by every run.

mod common;
use common::*;
use rigsim_bus::{BusArgs, Node};
use rigsim_schemas::{Message, NodeHealth, VehicleState};
use std::time::{Duration, Instant};

/// A client-mode session of the rig's side on the edge's TCP (loopback) endpoint: everything it
/// sends or receives goes through the router.
fn rig_client(name: &str, rig: &str, tcp: &str, dir: &std::path::Path) -> Node {
    let cfg = dir.join(format!("{name}.json5"));
    std::fs::write(
        &cfg,
        r#"{ mode: "client", scouting: { multicast: { enabled: false }, gossip: { enabled: false } } }"#,
    )
    .unwrap();
    Node::start(
        name,
        &BusArgs {
            rig: rig.into(),
            zenoh_config: Some(cfg),
            connect: vec![tcp.into()],
            listen: vec![],
        },
    )
    .unwrap()
}

/// Longest gap between consecutive receive times [s].
fn longest_gap_s(times_ns: &[i64]) -> f64 {
    times_ns
        .windows(2)
        .map(|w| (w[1] - w[0]) as f64 * 1e-9)
        .fold(0.0, f64::max)
}

#[test]
fn an_engineer_who_stops_reading_reliable_telemetry_never_stalls_the_edge() {
    stopped_client("alice", &[]);
}

/// A router told its outside endpoint (`--outside`, as the room file's edge; here loopback).
#[test]
fn the_same_on_an_edge_told_its_outside_endpoint() {
    stopped_client("alice", &["--outside", "tls/127.0.0.1:0"]);
}

/// A room host that stops reading (its certificate names a room host: the rig's rights) must
/// not stall the router either: on the cockpit's router that would freeze the projected view.
#[test]
fn a_room_host_that_stops_reading_never_stalls_the_router() {
    stopped_client("render", &["--room-host", "render"]);
}

/// `name`'s client (certificate `name`) stops reading while the router, given `router_args`,
/// routes the rig's vehicle state.
fn stopped_client(name: &str, router_args: &[&str]) {
    let rig = unique_rig("stopeng");
    let dir = tempfile::tempdir().unwrap();
    let edge = tls_edge_with(&rig, dir.path(), name, router_args);
    let tcp = edge.tcp.clone();
    let text = std::fs::read_to_string(&edge.engineer_config).unwrap();
    let stubborn = text
        .replace(
            "enable_mtls: true,",
            "enable_mtls: true, so_rcvbuf: 4096, so_sndbuf: 4096,",
        )
        .replace(
            "transport: { link: {",
            "transport: { link: { tx: { batch_size: 2048, lease: 60000 },",
        );
    assert!(
        stubborn.contains("so_rcvbuf") && stubborn.contains("batch_size"),
        "the engineer's file changed: update this test: {text}"
    );
    let alice = dir.path().join(name).join("stubborn.json5");
    std::fs::write(&alice, stubborn).unwrap();

    // the rig's side: a 4 KB health report at 1 kHz (Reliable) and the vehicle state at 1 kHz
    // (RealTime) from one session, received by another, both through the router
    let source = rig_client("source", &rig, &tcp, dir.path());
    let sink = rig_client("sink", &rig, &tcp, dir.path());
    let states = sink.queue::<VehicleState>(100_000).unwrap();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let publisher = {
        let stop = stop.clone();
        let status = source
            .publisher_on::<NodeHealth>(source.topics().health("big"))
            .unwrap();
        let state = source.publisher::<VehicleState>().unwrap();
        std::thread::spawn(move || {
            let mut s = NodeHealth {
                node: "big".into(),
                warnings: vec!["x".repeat(4096)],
                ..Default::default()
            };
            let mut v = VehicleState::default();
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                status.put(&mut s).unwrap();
                state.put(&mut v).unwrap();
                std::thread::sleep(Duration::from_millis(1));
            }
        })
    };

    let mut tap = rigsim();
    tap.args([
        "tap",
        "health/**",
        "--rig",
        &rig,
        "--rates",
        "--zenoh-config",
    ])
    .arg(&alice);
    let tap = Proc::spawn(tap);
    let topic = format!("rigsim/{rig}/{}/big", NodeHealth::TOPIC);
    tap.wait_line(Duration::from_secs(30), |l| l.starts_with(&topic))
        .unwrap_or_else(|| panic!("{name}'s tap receives the health reports"));
    while states.try_recv().is_some() {}
    unsafe { libc::kill(tap.child.id() as i32, libc::SIGSTOP) };
    let stopped = Instant::now();
    let mut times = Vec::new();
    while stopped.elapsed() < Duration::from_secs(9) {
        while let Some(r) = states.try_recv() {
            times.push(r.received_mono_ns);
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    publisher.join().unwrap();
    unsafe { libc::kill(tap.child.id() as i32, libc::SIGCONT) };

    let gap = longest_gap_s(&times);
    println!(
        "{name}'s client stopped for 9 s (router {router_args:?}): the rig's vehicle state \
         through the router, {} received (1 kHz sent), longest gap {:.0} ms",
        times.len(),
        gap * 1e3
    );
    // a stall is the 5 s wait; a loaded machine pauses a process for tens of ms
    assert!(
        gap < 0.5 && times.len() > 4500,
        "the router stalled while {name}'s client was stopped: {} states in 9 s, longest gap \
         {gap:.2} s",
        times.len()
    );
}
