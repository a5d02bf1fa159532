//! Every rigsim process runs zenoh's receive path on one thread (`rigsim_bus::
//! zenoh_receive_on_one_thread`), unless the user set `ZENOH_RUNTIME` — checked on a real node
//! process by the names zenoh gives its runtime threads (`rx-N`, `acc-N`, `app-N`, `net-N`).

mod common;
use common::*;
use rigsim_schemas::VehicleState;
use std::time::Duration;

/// Thread names of a running process (Linux `/proc/PID/task/*/comm`).
fn thread_names(pid: u32) -> Vec<String> {
    std::fs::read_dir(format!("/proc/{pid}/task"))
        .expect("the child's task list")
        .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("comm")).ok())
        .map(|n| n.trim().to_string())
        .collect()
}

/// Starts a synth node connected to a hub in this test and returns its thread names once its
/// messages arrive (so its links are up and its receive path has run).
fn names_of_a_running_node(zenoh_runtime: Option<&str>) -> Vec<String> {
    let rig = unique_rig("zthreads");
    let hub = hub(&rig);
    let states = hub.queue::<VehicleState>(1000).unwrap();
    let mut cmd = rigsim();
    cmd.args(["node", "synth", "--rate", "200"])
        .args(child_bus_args(&hub));
    cmd.env_remove("ZENOH_RUNTIME");
    if let Some(v) = zenoh_runtime {
        cmd.env("ZENOH_RUNTIME", v);
    }
    let node = Proc::spawn(cmd);
    for _ in 0..20 {
        states
            .recv_timeout(Duration::from_secs(30))
            .expect("the synth node publishes");
    }
    thread_names(node.child.id())
}

#[test]
fn zenoh_receives_on_its_net_thread_only_unless_the_user_says_otherwise() {
    let names = names_of_a_running_node(None);
    let is = |prefix: &str| names.iter().any(|n| n.starts_with(prefix));
    assert!(is("net-"), "zenoh's net runtime runs: {names:?}");
    for handed_over in ["rx-", "acc-", "app-"] {
        assert!(
            !is(handed_over),
            "no {handed_over}* thread (handed over to net): {names:?}"
        );
    }

    // The user's own setting wins: zenoh's default receive runtime has 2 threads.
    let names = names_of_a_running_node(Some("(rx: (worker_threads: 2))"));
    let rx = names.iter().filter(|n| n.starts_with("rx-")).count();
    assert_eq!(rx, 2, "the user's ZENOH_RUNTIME is kept: {names:?}");
}
