//! Ctrl-C in a terminal (issue 16, item 3): the terminal sends SIGINT to the whole process group
//! of `rigsim demo`, and the demo then sends SIGTERM to each node, so every node gets two signals
//! a few milliseconds apart. Both together must still let every node clean up: the FFB node
//! zeroes the wheel's torque, and the logger finishes its MCAP with a summary that Python's
//! `mcap` reader opens without any recovery.

mod common;
use common::*;
use rigsim_bus::{BusArgs, Node};
use rigsim_schemas::{VehicleState, WheelState};
use std::os::unix::process::CommandExt;
use std::time::{Duration, Instant};

#[test]
fn ctrl_c_on_the_demo_process_group_zeroes_the_wheel_and_completes_the_mcap() {
    if !python_with_mcap() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let rig = unique_rig("ctrlc");
    let mut cmd = rigsim();
    // The demo's default paths (vehicles/, tracks/, nodes/inputs/) are relative to the repo.
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["demo", "--laps", "0", "--seconds", "120", "--log-dir"])
        .arg(dir.path())
        .args(["--rig", &rig, "--listen", "tcp/127.0.0.1:0"])
        // Its own process group, as a shell gives a foreground job: the group is what Ctrl-C
        // signals.
        .process_group(0);
    let mut demo = Proc::spawn(cmd);
    let pgid = demo.child.id() as i32;
    let _group = Group(pgid);
    let hub = demo
        .wait_line(Duration::from_secs(30), |l| l.contains("hub listening on"))
        .expect("the demo's hub line");
    demo.wait_line(Duration::from_secs(60), |l| {
        l.contains("[logger] recording")
    })
    .expect("the logger starts recording");

    // Wait until the car drives and the wheel is under torque (not the start-up sign check's
    // pulse), so that a zero on exit is the clean-up's doing.
    let me = Node::start(
        "observer",
        &BusArgs::connecting_to(&rig, &[hub_locator(&hub)]),
    )
    .unwrap();
    let wheel = me.latest::<WheelState>().unwrap();
    let car = me.latest::<VehicleState>().unwrap();
    let until = Instant::now() + Duration::from_secs(90);
    loop {
        let torque = wheel.get().map_or(0.0, |w| w.msg.motor_torque_nm.abs());
        let speed = car.get().map_or(0.0, |v| v.msg.speed_mps);
        if torque >= 0.5 && speed >= 5.0 {
            break;
        }
        assert!(
            Instant::now() < until,
            "the car never drove with 0.5 Nm on the mock wheel ({speed:.1} m/s, {torque:.3} Nm)"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    drop((wheel, car));
    drop(me);

    // Ctrl-C: SIGINT to every process of the group at once.
    // SAFETY: killpg(2) on the process group this test created.
    assert_eq!(unsafe { libc::killpg(pgid, libc::SIGINT) }, 0);
    let status = demo
        .wait_exit(Duration::from_secs(60))
        .expect("the demo exits after Ctrl-C");
    assert!(status.success(), "demo exit: {status:?}");

    let mut lines = Vec::new();
    while let Some(l) = demo.wait_line(Duration::from_millis(500), |_| true) {
        lines.push(l);
    }
    let all = lines.join("\n");
    assert!(
        !all.contains("did not stop within") && !all.contains("clean-up skipped"),
        "a node was killed or skipped its clean-up:\n{all}"
    );
    // The mock wheel's torque after the FFB node's exit clean-up, as the device reports it.
    let torque_line = lines
        .iter()
        .find(|l| l.contains("[ffb] ffb: wheel torque on exit:"))
        .unwrap_or_else(|| panic!("the FFB node did not finish its clean-up:\n{all}"));
    let torque: f64 = torque_line
        .rsplit("wheel torque on exit: ")
        .next()
        .and_then(|t| t.strip_suffix(" Nm"))
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no torque in {torque_line:?}"));
    assert_eq!(torque, 0.0, "{torque_line}");
    // The FFB node's exit report (peak torque while driving), for the record.
    for l in lines
        .iter()
        .filter(|l| l.starts_with("[ffb]  ") || l.contains("torque on exit"))
    {
        eprintln!("{l}");
    }
    let mcap = lines
        .iter()
        .filter(|l| l.starts_with("[logger] "))
        .find_map(|l| written_path(l))
        .unwrap_or_else(|| panic!("the logger did not finish its file:\n{all}"));
    let mcap = if mcap.is_absolute() {
        mcap
    } else {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(mcap)
    };
    match python_reads_summary(&mcap) {
        Ok(s) => eprintln!("{}: {s}", mcap.display()),
        Err(e) => panic!("{}: Python's mcap reader: {e}", mcap.display()),
    }
    // The session names the rig the demo ran (item 7: the launch file in every session).
    let info = rigsim_logger::info::read_info(&mcap).unwrap();
    let session = &info.metadata[rigsim_logger::SESSION_METADATA];
    assert!(
        session["launch_file"].ends_with(rigsim::cli::demo::DEMO_LAUNCH_FILE),
        "{session:?}"
    );
    assert!(info
        .attachments
        .iter()
        .any(|(n, _)| n == &format!("launch/{}", rigsim::cli::demo::DEMO_LAUNCH_FILE)));
}

/// Kills what is left of a process group when a test ends early (a failed assertion).
struct Group(i32);

impl Drop for Group {
    fn drop(&mut self) {
        // SAFETY: killpg(2) on the test's own process group; ESRCH once it is gone is harmless.
        unsafe { libc::killpg(self.0, libc::SIGKILL) };
    }
}
