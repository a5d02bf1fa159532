//! `rigsim router` (issue 21 §1): a zenoh router in the same binary, for the room's edge. A
//! node and a tap that are given only the router's endpoint exchange messages; a wildcard
//! listen endpoint is refused before anything listens.

mod common;
use common::*;

#[test]
fn a_node_and_a_tap_meet_through_the_router() {
    let rig = unique_rig("router");
    let (router, endpoints) = start_router(&["--rig", &rig, "--listen", "tcp/127.0.0.1:0"]);
    let endpoint = endpoints[0].clone();
    assert!(endpoint.starts_with("tcp/127.0.0.1:"), "{endpoints:?}");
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
    tap_sees(
        &mut tap,
        5,
        &format!("rigsim/{rig}/vehicle/state"),
        "a tap through the router",
    );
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
