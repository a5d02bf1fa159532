//! Processes started by hand on one PC, without a launcher (issue 16, item 7): the first rigsim
//! process takes the hub's port, the next ones connect to it, so a node and `rigsim tap` in two
//! terminals see each other; and a process that finds no hub says so in plain words.
//!
//! The first test is the only one of the workspace that uses the fixed hub port
//! (`tcp/127.0.0.1:7447`, `rigsim_bus::DEFAULT_HUB`): every other test passes its own endpoints
//! (a hub on port 0), so it cannot collide with them; its rig id is unique, so a rigsim process
//! that happens to hold the port already (a demo on the same machine) only relays its traffic.

mod common;
use common::*;
use std::time::Duration;

#[test]
fn a_node_and_tap_started_by_hand_find_each_other() {
    let rig = unique_rig("byhand");
    // No bus option at all, as a user types it.
    let mut synth = rigsim();
    synth.args([
        "node", "synth", "--rig", &rig, "--rate", "200", "--topics", "vehicle",
    ]);
    let synth = Proc::spawn(synth);
    // Either it became the hub or it found one; it must not be left waiting for none.
    let joined = synth
        .wait_line(Duration::from_secs(20), |l| {
            l.contains("this process is the hub") || l.contains("no rigsim hub answers")
        })
        .expect("the node says how it joined the bus");
    let port_held_by_a_rigsim_process = !joined.contains("this process is the hub");
    assert!(
        !joined.contains("no rigsim hub answers"),
        "the node found no hub: {joined}"
    );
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
    ]);
    let mut tap = Proc::spawn(tap);
    tap_sees(
        &mut tap,
        5,
        &format!("rigsim/{rig}/vehicle/state"),
        "the tap started by hand",
    );
    if port_held_by_a_rigsim_process {
        eprintln!("note: another rigsim process held the hub port; both joined it");
    }
    drop(synth);
}

#[test]
fn a_process_that_finds_no_hub_says_so() {
    // A loopback port nobody listens on (bound once by the OS's choice, then released).
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let mut tap = rigsim();
    tap.args(["tap", "--rig", &unique_rig("nohub"), "--seconds", "3"])
        .args(["--connect", &endpoint]);
    let tap = Proc::spawn(tap);
    let said = tap
        .wait_line(Duration::from_secs(20), |l| l.contains("no rigsim hub"))
        .expect("tap says that it finds no hub");
    assert!(said.contains(&endpoint), "{said}");
    assert!(said.contains("rigsim launch"), "{said}");
}
