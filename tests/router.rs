//! `rigsim router` (issue 21 §1): a zenoh router in the same binary, for the room's edge. A
//! node and a tap that are given only the router's endpoint exchange messages; a wildcard
//! listen endpoint is refused before anything listens.

mod common;
use common::*;
use std::time::Duration;

#[test]
fn a_node_and_a_tap_meet_through_the_router() {
    let rig = unique_rig("router");
    let mut router = rigsim();
    router.args(["router", "--rig", &rig, "--listen", "tcp/127.0.0.1:0"]);
    let router = Proc::spawn(router);
    let line = router
        .wait_line(Duration::from_secs(20), |l| {
            l.starts_with("router: listening on")
        })
        .expect("the router says where it listens");
    let endpoint = line
        .trim_start_matches("router: listening on ")
        .split([',', ' '])
        .next()
        .unwrap()
        .to_string();
    assert!(endpoint.starts_with("tcp/127.0.0.1:"), "{line}");
    let mut synth = rigsim();
    synth.args([
        "node",
        "synth",
        "--rig",
        &rig,
        "--rate",
        "200",
        "--topics",
        "vehicle",
        "--connect",
        &endpoint,
    ]);
    let synth = Proc::spawn(synth);
    let mut tap = rigsim();
    tap.args([
        "tap",
        "--rig",
        &rig,
        "vehicle/state",
        "--json",
        "--count",
        "5",
        "--seconds",
        "30",
        "--connect",
        &endpoint,
    ]);
    let mut tap = Proc::spawn(tap);
    for i in 0..5 {
        let line = tap
            .next_stdout(Duration::from_secs(30))
            .unwrap_or_else(|| panic!("tap saw {i} of 5 messages through the router"));
        let v: serde_json::Value = serde_json::from_str(&line).unwrap();
        assert_eq!(v["topic"], format!("rigsim/{rig}/vehicle/state"));
    }
    assert!(tap.wait_exit(Duration::from_secs(10)).unwrap().success());
    drop(synth);
    drop(router);
}

#[test]
fn a_wildcard_listen_endpoint_is_refused() {
    let out = rigsim()
        .args(["router", "--listen", "tcp/0.0.0.0:7447", "--seconds", "1"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("tcp/0.0.0.0:7447") && e.contains("wildcard"),
        "{e}"
    );
}
