//! Issue 21 §2: the room's edge router over TLS, with real zenoh sessions on loopback. The
//! rig is the test's hub (a zenoh peer) with a synthetic node; the edge router connects to it
//! and listens on `tls/` with the certificates `rigsim certs` made. An engineer's client (the
//! zenoh file `rigsim certs issue --client-config` wrote) may subscribe to telemetry and
//! nothing else, the JSON mirror of the telemetry (issue 21 §3) included; whatever it publishes
//! never reaches the rig; a room host's certificate over the same TLS endpoint is the rig (its
//! control message arrives); no certificate, or one of another CA, is refused at the handshake.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use zenoh::Wait;

struct Edge {
    _router: Proc,
    tcp: String,
    tls: String,
}

/// The edge router on free loopback ports: TCP for the room (as a room host's router, its
/// nodes connect to it) and TLS for the engineers.
fn edge(rig: &str, ca: &Path) -> Edge {
    let (router, tcp, tls) =
        start_tls_router(rig, &ca.display().to_string(), &["--room-host", "render"]);
    Edge {
        tcp,
        tls,
        _router: router,
    }
}

/// A room with a CA, the edge's certificate, engineer alice (this CA) and mallory (another).
fn room_certs(dir: &Path, edge_tls: Option<&str>) -> (PathBuf, PathBuf, PathBuf) {
    let ca = dir.join("ca");
    if !ca.join("ca.pem").exists() {
        certs(&["ca", "--out", ca.to_str().unwrap()]);
        certs(&[
            "issue",
            "edge",
            "--ca",
            ca.to_str().unwrap(),
            "--san",
            "127.0.0.1",
            "--out",
            ca.to_str().unwrap(),
        ]);
    }
    let (alice, mallory) = (dir.join("alice"), dir.join("mallory"));
    if let Some(e) = edge_tls {
        certs(&[
            "issue",
            "alice",
            "--ca",
            ca.to_str().unwrap(),
            "--client-config",
            e,
            "--out",
            alice.to_str().unwrap(),
        ]);
        let other = dir.join("other-ca");
        certs(&[
            "ca",
            "--out",
            other.to_str().unwrap(),
            "--name",
            "another CA",
        ]);
        certs(&[
            "issue",
            "mallory",
            "--ca",
            other.to_str().unwrap(),
            "--client-config",
            e,
            "--out",
            mallory.to_str().unwrap(),
        ]);
    }
    (ca, alice.join("alice.json5"), mallory.join("mallory.json5"))
}

fn open(config: &Path) -> Result<zenoh::Session, String> {
    let c = zenoh::Config::from_file(config).map_err(|e| e.to_string())?;
    zenoh::open(c).wait().map_err(|e| e.to_string())
}

#[test]
fn an_engineer_reads_telemetry_only_and_a_stranger_is_refused() {
    let rig = unique_rig("edge");
    let dir = tempfile::tempdir().unwrap();
    let (ca, _, _) = room_certs(dir.path(), None);
    let edge = edge(&rig, &ca);
    let (_, alice, mallory) = room_certs(dir.path(), Some(&edge.tls));
    // the rig: a synthetic node and the test's own session, both on the router's room side
    let hub = rigsim_bus::Node::start(
        "test-rig",
        &rigsim_bus::BusArgs::connecting_to(&rig, std::slice::from_ref(&edge.tcp)),
    )
    .unwrap();
    let mut synth = rigsim();
    synth.args([
        "node",
        "synth",
        "--rig",
        &rig,
        "--rate",
        "200",
        "--topics",
        "vehicle,steering",
        "--connect",
        &edge.tcp,
    ]);
    let _synth = Proc::spawn(synth);
    // the JSON mirror of the telemetry, in the room (20 Hz per topic)
    let mut mirror = rigsim();
    mirror.args([
        "node",
        "mirror",
        "--rig",
        &rig,
        "--rate",
        "20",
        "--connect",
        &edge.tcp,
    ]);
    let _mirror = Proc::spawn(mirror);

    // allowed: the vehicle state, through the edge, with alice's certificate
    let mut tap = rigsim();
    tap.args([
        "tap",
        "vehicle/state",
        "--rig",
        &rig,
        "--json",
        "--count",
        "5",
        "--seconds",
        "30",
    ])
    .arg("--zenoh-config")
    .arg(&alice);
    let mut tap = Proc::spawn(tap);
    tap_sees(
        &mut tap,
        5,
        &format!("rigsim/{rig}/vehicle/state"),
        "alice's tap",
    );

    // forbidden subscription: the steering torque is published (by the synthetic node) but
    // alice's subscriber is never declared to the rig, so nothing arrives
    let s = open(&alice).expect("alice's session");
    let torque = s
        .declare_subscriber(format!("rigsim/{rig}/steering/torque"))
        .wait()
        .unwrap();
    let states = s
        .declare_subscriber(format!("rigsim/{rig}/vehicle/state"))
        .wait()
        .unwrap();
    let json = s
        .declare_subscriber(format!("rigsim/{rig}/json/**"))
        .wait()
        .unwrap();
    let until = Instant::now() + Duration::from_secs(3);
    let mut got_states = 0;
    let mut json_topics: Vec<(String, String)> = Vec::new();
    while Instant::now() < until {
        if states
            .recv_timeout(Duration::from_millis(50))
            .ok()
            .flatten()
            .is_some()
        {
            got_states += 1;
        }
        while let Ok(Some(m)) = json.try_recv() {
            let v: serde_json::Value = serde_json::from_slice(&m.payload().to_bytes()).unwrap();
            let topic = v["topic"].as_str().unwrap_or_default().to_string();
            json_topics.push((m.key_expr().to_string(), topic));
        }
    }
    assert!(
        got_states > 100,
        "alice's allowed subscriber got {got_states} states in 3 s"
    );
    // the mirror's JSON of the vehicle state reaches her, and only telemetry is mirrored (the
    // synthetic node's steering torque is not)
    let json_states = json_topics
        .iter()
        .filter(|(k, t)| *k == format!("rigsim/{rig}/json/vehicle/state") && t == "vehicle/state")
        .count();
    assert!(
        json_states >= 10,
        "alice got {json_states} JSON vehicle states in 3 s from a 20 Hz mirror: {json_topics:?}"
    );
    assert!(
        json_topics
            .iter()
            .all(|(_, t)| t == "vehicle/state" || t.starts_with("health/")),
        "the mirror showed alice more than telemetry: {json_topics:?}"
    );
    assert!(
        torque.try_recv().ok().flatten().is_none(),
        "alice received a steering torque"
    );

    // forbidden publications: nothing alice puts reaches the rig, on any key; the same put from
    // a session of the room reaches it (so the check can fail)
    let seen = hub
        .session()
        .declare_subscriber(format!("rigsim/{rig}/**"))
        .wait()
        .unwrap();
    let marker = b"from-an-engineer";
    for key in [
        "control",
        "steering/torque",
        "driver/inputs",
        "wheel/state",
        "vehicle/state",
        "setup/load",
    ] {
        s.put(format!("rigsim/{rig}/{key}"), marker.to_vec())
            .wait()
            .unwrap();
    }
    let q = s
        .declare_queryable(format!("rigsim/{rig}/control"))
        .wait()
        .unwrap();
    let room = zenoh::open({
        let mut c = zenoh::Config::default();
        c.insert_json5("mode", "\"peer\"").unwrap();
        c.insert_json5("scouting/multicast/enabled", "false")
            .unwrap();
        c.insert_json5("listen/endpoints", "[\"tcp/127.0.0.1:0\"]")
            .unwrap();
        c.insert_json5(
            "connect/endpoints",
            &serde_json::to_string(&hub.locators()).unwrap(),
        )
        .unwrap();
        c
    })
    .wait()
    .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    room.put(format!("rigsim/{rig}/control"), b"from-the-room".to_vec())
        .wait()
        .unwrap();
    let until = Instant::now() + Duration::from_secs(3);
    let (mut from_room, mut from_alice) = (0, Vec::new());
    while Instant::now() < until {
        if let Ok(Some(m)) = seen.recv_timeout(Duration::from_millis(50)) {
            let p = m.payload().to_bytes();
            if p.as_ref() == b"from-the-room" {
                from_room += 1;
            } else if p.as_ref() == marker {
                from_alice.push(m.key_expr().to_string());
            }
        }
    }
    assert_eq!(from_room, 1, "the room's own control message");
    assert!(
        from_alice.is_empty(),
        "alice's puts reached the rig: {from_alice:?}"
    );
    // a room host (the router knows "render" as one) over the same TLS endpoint is the rig:
    // its control message arrives
    let render_dir = dir.path().join("render");
    certs(&[
        "issue",
        "render",
        "--ca",
        ca.to_str().unwrap(),
        "--client-config",
        &edge.tls,
        "--out",
        render_dir.to_str().unwrap(),
    ]);
    let render = open(&render_dir.join("render.json5")).expect("the render host's session");
    std::thread::sleep(Duration::from_millis(500));
    render
        .put(
            format!("rigsim/{rig}/control"),
            b"from-a-room-host".to_vec(),
        )
        .wait()
        .unwrap();
    let until = Instant::now() + Duration::from_secs(3);
    let mut from_render = 0;
    while Instant::now() < until && from_render == 0 {
        if let Ok(Some(m)) = seen.recv_timeout(Duration::from_millis(50)) {
            if m.payload().to_bytes().as_ref() == b"from-a-room-host" {
                from_render += 1;
            }
        }
    }
    assert_eq!(from_render, 1, "the render host's control message over TLS");
    // her queryable on control is not declared to the rig: a query there finds nobody
    let replies: Vec<_> = hub
        .session()
        .get(format!("rigsim/{rig}/control"))
        .timeout(Duration::from_secs(1))
        .wait()
        .unwrap()
        .iter()
        .collect();
    assert!(replies.is_empty(), "alice's queryable answered the rig");
    drop(q);
    drop(s);

    // refused at the handshake: another CA's certificate, and no certificate at all
    let Err(e) = open(&mallory) else {
        panic!("mallory (another CA's certificate) was let in")
    };
    assert!(e.contains("Unable to connect"), "{e}");
    let anonymous = dir.path().join("anonymous.json5");
    let text = std::fs::read_to_string(&alice).unwrap();
    let text: String = text
        .lines()
        .filter(|l| {
            !l.contains("connect_certificate")
                && !l.contains("connect_private_key")
                && !l.contains("enable_mtls")
        })
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&anonymous, text).unwrap();
    let Err(e) = open(&anonymous) else {
        panic!("a client without a certificate was let in")
    };
    assert!(e.contains("Unable to connect"), "{e}");
}
