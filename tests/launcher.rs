//! The launcher restarts a SIGKILLed node, backs off a node that keeps crashing, and stops
//! everything cleanly on SIGINT.

mod common;
use common::*;
use rigsim_bus::{BusArgs, Node};
use rigsim_schemas::VehicleState;
use std::time::{Duration, Instant};

fn write_launch(dir: &std::path::Path, body: &str) -> std::path::PathBuf {
    let p = dir.join("rig.toml");
    std::fs::write(&p, body).unwrap();
    p
}

fn pid_in(line: &str) -> u32 {
    line.split("(pid ")
        .nth(1)
        .and_then(|s| s.trim_end_matches(')').parse().ok())
        .expect("pid in line")
}

#[test]
fn a_killed_node_is_restarted_and_publishes_again_within_2s() {
    let dir = tempfile::tempdir().unwrap();
    let rig = unique_rig("launch");
    let file = write_launch(
        dir.path(),
        "[[node]]\nname = \"synth\"\nnode = \"synth\"\nargs = [\"--rate\", \"200\"]\n",
    );
    let mut cmd = rigsim();
    cmd.arg("launch")
        .arg(&file)
        .args(["--rig", &rig, "--listen", "tcp/127.0.0.1:0"]);
    let mut launcher = Proc::spawn(cmd);
    let hub_line = launcher
        .wait_line(Duration::from_secs(20), |l| l.contains("hub listening on"))
        .expect("hub line");
    let locator = hub_line
        .rsplit("hub listening on ")
        .next()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .trim()
        .to_string();
    let first = launcher
        .wait_line(Duration::from_secs(20), |l| {
            l.contains("started synth (pid")
        })
        .expect("node started");
    let pid = pid_in(&first);

    let me = Node::start("observer", &BusArgs::connecting_to(&rig, &[locator])).unwrap();
    let states = me.queue::<VehicleState>(10_000).unwrap();
    // Wait until a few messages arrived, so the old process's numbering is well above 0.
    let mut before = 0;
    let mut last_seq = 0;
    while before < 20 {
        last_seq = states
            .recv_timeout(Duration::from_secs(20))
            .expect("node publishes before the kill")
            .msg
            .header
            .seq;
        before += 1;
    }

    unsafe { libc::kill(pid as i32, libc::SIGKILL) };
    let killed_at = Instant::now();
    let restarted = launcher
        .wait_line(Duration::from_secs(10), |l| {
            l.contains("started synth (pid")
        })
        .expect("restarted");
    assert_ne!(pid_in(&restarted), pid);
    // The new process numbers its messages from 0 again: the first message whose sequence
    // number goes backwards comes from the restarted node.
    let mut republished = None;
    while killed_at.elapsed() < Duration::from_secs(10) {
        if let Some(m) = states.recv_timeout(Duration::from_millis(100)) {
            if m.msg.header.seq < last_seq {
                republished = Some(killed_at.elapsed());
                break;
            }
            last_seq = m.msg.header.seq;
        }
    }
    let took = republished.expect("the restarted node publishes again");
    // The restart delay is 250 ms and a node starts in a few hundred ms; 2 s is the contract.
    // A VM stall can still push one run over: report it clearly.
    assert!(
        took < Duration::from_secs(2),
        "restarted node published again only after {took:?}"
    );

    launcher.signal(libc::SIGINT);
    let status = launcher
        .wait_exit(Duration::from_secs(15))
        .expect("launcher stops on SIGINT");
    assert!(status.success(), "launcher exit: {status:?}");
}

#[test]
fn a_node_that_keeps_crashing_is_backed_off_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    let rig = unique_rig("crash");
    let file = write_launch(
        dir.path(),
        "[[node]]\nname = \"crasher\"\nprogram = \"/bin/false\"\nbus_args = false\nrestart = \"always\"\n",
    );
    let mut launcher = launch_for(&file, &rig, 6);
    let mut starts = 0;
    let mut reported = false;
    let until = Instant::now() + Duration::from_secs(25);
    while Instant::now() < until {
        match launcher.lines.recv_timeout(Duration::from_millis(200)) {
            Ok(l) if l.contains("started crasher") => starts += 1,
            Ok(l) if l.contains("crasher keeps crashing") => reported = true,
            Ok(l) if l.contains("all nodes stopped") => break,
            _ => {}
        }
    }
    assert!(reported, "the crash loop is reported");
    // Backoff 0.25, 0.5, 1, 2, 4 s...: within 6 s at most ~5 starts, where a hot loop would
    // make thousands.
    assert!((3..=7).contains(&starts), "{starts} starts in 6 s");
    assert!(launcher
        .wait_exit(Duration::from_secs(10))
        .expect("launcher exits")
        .success());
}

#[test]
fn a_bad_launch_file_is_refused_with_file_line_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_launch(
        dir.path(),
        "[[node]]\nname = \"x\"\nnode = \"warp-drive\"\n",
    );
    let out = rigsim()
        .arg("launch")
        .arg(&file)
        .arg("--check")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(
            "rig.toml, line 1: [[node]] #1 field `node`: unknown built-in node \"warp-drive\""
        ),
        "{err}"
    );
}

/// Issue 16, item 6: synthetic torque and commands never go out on the default rig, where an
/// FFB node would put them on its motor; the test-traffic launch file uses the test rig.
#[test]
fn synthetic_commands_are_refused_on_the_default_rig_and_test_traffic_has_its_own_rig() {
    for topics in ["steering", "vehicle,wheel", "driver"] {
        let out = rigsim()
            .args(["node", "synth", "--count", "1", "--topics", topics])
            .env_remove("RIGSIM_RIG")
            .output()
            .unwrap();
        assert!(!out.status.success(), "--topics {topics} was published");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("on the default rig \"desk\"") && err.contains("--rig synth-test"),
            "{err}"
        );
    }
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let test_file =
        rigsim::launch::file::LaunchFile::load(&root.join("launch/synth-test.toml")).unwrap();
    assert_eq!(test_file.rig, rigsim::cli::synth::TEST_RIG);
    assert_ne!(test_file.rig, rigsim_schemas::topics::DEFAULT_RIG);
    // No launch file of the repository publishes synthetic traffic on the default rig.
    for entry in std::fs::read_dir(root.join("launch")).unwrap() {
        let path = entry.unwrap().path();
        let f = rigsim::launch::file::LaunchFile::load(&path).unwrap();
        if f.nodes.iter().any(|n| n.node.as_deref() == Some("synth")) {
            assert_ne!(
                f.rig,
                rigsim_schemas::topics::DEFAULT_RIG,
                "{}",
                path.display()
            );
        }
    }
}
