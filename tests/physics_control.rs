//! The real-time physics node (a real process) on a loopback bus, driven by `SimControl` and
//! `DriverInputs` from this test (the hub): stale-input policy, Stop/Start, Reset to the grid,
//! and LoadSetup with a bad and a good vehicle directory. Every assertion is on what the node
//! publishes (states, health warnings, its log), never on how fast it happens: the waits are
//! generous because this VM can stall a process for tens of milliseconds.

mod common;
use common::*;
use rigsim_bus::{Publisher, Queue};
use rigsim_schemas::{DriverInputs, NodeHealth, SimCommand, SimControl, VehicleState};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// Waits (≤ `secs`) for a VehicleState satisfying `f`.
fn wait_state(
    q: &Queue<VehicleState>,
    secs: u64,
    what: &str,
    f: impl Fn(&VehicleState) -> bool,
) -> VehicleState {
    let until = Instant::now() + Duration::from_secs(secs);
    while Instant::now() < until {
        if let Some(r) = q.recv_timeout(Duration::from_millis(50)) {
            if f(&r.msg) {
                return r.msg;
            }
        }
    }
    panic!("no VehicleState with {what} within {secs} s");
}

/// Waits (≤ `secs`) for a physics NodeHealth whose warnings satisfy `f`.
fn wait_health(
    q: &Queue<NodeHealth>,
    secs: u64,
    what: &str,
    f: impl Fn(&[String]) -> bool,
) -> Vec<String> {
    let until = Instant::now() + Duration::from_secs(secs);
    let mut last = None;
    while Instant::now() < until {
        if let Some(r) = q.recv_timeout(Duration::from_millis(100)) {
            if f(&r.msg.warnings) {
                return r.msg.warnings;
            }
            last = Some(r.msg.warnings);
        }
    }
    panic!("no physics health with {what} within {secs} s (last warnings: {last:?})");
}

fn control(p: &Publisher<SimControl>, command: SimCommand) {
    p.put(&mut SimControl {
        header: Default::default(),
        command,
    })
    .unwrap();
}

/// Publishes `inputs` about every millisecond for `d`, draining nothing.
fn drive_for(p: &Publisher<DriverInputs>, inputs: &DriverInputs, d: Duration) {
    let until = Instant::now() + d;
    while Instant::now() < until {
        p.put(&mut inputs.clone()).unwrap();
        std::thread::sleep(Duration::from_millis(1));
    }
}

fn drain(q: &Queue<VehicleState>) {
    while q.try_recv().is_some() {}
}

#[test]
fn physics_node_obeys_sim_control_and_the_stale_input_policy() {
    let rig = unique_rig("physctl");
    let hub = hub(&rig);
    let states = hub.queue::<VehicleState>(50_000).unwrap();
    let health = hub
        .queue_on::<NodeHealth>(hub.topics().health("physics"), 100)
        .unwrap();
    let ctl = hub.publisher::<SimControl>().unwrap();
    let inputs = hub.publisher::<DriverInputs>().unwrap();

    // The node's vehicles directory (the only place a load-setup request may name): a copy of
    // the F312 ("f312") and a broken copy ("f312-bad", see 5.).
    let vehicles = tempfile::tempdir().unwrap();
    let copy_f312 = |name: &str| -> PathBuf {
        let to = vehicles.path().join(name);
        std::fs::create_dir(&to).unwrap();
        for e in std::fs::read_dir(root().join("vehicles/f312")).unwrap() {
            let e = e.unwrap();
            if e.file_type().unwrap().is_file() {
                std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
            }
        }
        std::os::unix::fs::symlink(root().join("vehicles/f312/tyres"), to.join("tyres")).unwrap();
        to
    };
    let good = copy_f312("f312");
    let bad = copy_f312("f312-bad");
    let mut cmd = rigsim();
    cmd.args(["node", "physics", "--start-speed", "60", "--no-realtime"])
        .arg("--vehicle")
        .arg(&good)
        .arg("--track")
        .arg(root().join("tracks/straight.toml"))
        .args(child_bus_args(&hub));
    let physics = Proc::spawn(cmd);

    // 1. No DriverInputs at all: throttle 0, brake held at ≥ 20 bar (StalePolicy::hold_bar), warned.
    let s = wait_state(&states, 60, "a first state", |_| true);
    let grid_s_m = s.lap_distance_m;
    let held = wait_state(&states, 10, "the stale brake hold", |v| v.header.tick > 50);
    assert_eq!(held.throttle, 0.0);
    assert!(
        held.brake_bar >= 20.0,
        "brake {} bar while no inputs",
        held.brake_bar
    );
    wait_health(&health, 10, "a 'no driver inputs' warning", |w| {
        w.iter().any(|x| x.contains("no driver inputs"))
    });

    // 2. Live inputs are used as sent; when they stop (> 100 ms), throttle 0 and the brake is
    //    held again.
    let live = DriverInputs {
        throttle: 0.3,
        brake_bar: 0.0,
        ..Default::default()
    };
    drive_for(&inputs, &live, Duration::from_millis(500));
    drain(&states);
    drive_for(&inputs, &live, Duration::from_millis(300));
    let used = wait_state(&states, 5, "the live inputs", |v| v.throttle == 0.3);
    assert_eq!(used.brake_bar, 0.0);
    let stale = wait_state(&states, 10, "the stale policy after inputs stopped", |v| {
        v.throttle == 0.0
    });
    assert!(
        stale.brake_bar >= 20.0,
        "brake {} bar after inputs went stale",
        stale.brake_bar
    );
    wait_health(&health, 10, "a stale-inputs warning", |w| {
        w.iter().any(|x| x.contains("stale"))
    });

    // 3. Stop freezes sim time (the node keeps publishing the same tick); Start resumes it.
    control(&ctl, SimCommand::Stop);
    wait_health(&health, 10, "the 'stopped' warning", |w| {
        w.iter().any(|x| x.contains("stopped"))
    });
    drain(&states);
    let a = wait_state(&states, 5, "a state while stopped", |_| true);
    std::thread::sleep(Duration::from_millis(300));
    let mut frozen = 0;
    while let Some(r) = states.try_recv() {
        assert_eq!(
            r.msg.header.tick, a.header.tick,
            "sim time advanced while stopped"
        );
        frozen += 1;
    }
    assert!(frozen > 0, "no states published while stopped");
    control(&ctl, SimCommand::Start);
    wait_state(&states, 10, "ticks advancing after Start", |v| {
        v.header.tick > a.header.tick + 10
    });

    // 4. Reset: back to the grid at rest; ticks stay monotonic. The car rolled from 60 km/h,
    //    so it is well away from the grid before.
    let before = wait_state(&states, 5, "a state before reset", |_| true);
    assert!(
        before.lap_distance_m - grid_s_m > 5.0,
        "car did not move from the grid: {:.1} m",
        before.lap_distance_m - grid_s_m
    );
    control(&ctl, SimCommand::Reset);
    let after = wait_state(&states, 10, "the car back on the grid", |v| {
        (v.lap_distance_m - grid_s_m).abs() < 0.5
    });
    assert!(
        after.header.tick > before.header.tick,
        "tick went backwards on reset"
    );
    assert!(
        after.speed_mps < 0.5,
        "car not at rest after reset: {} m/s",
        after.speed_mps
    );

    // 5. LoadSetup: a setup outside the vehicles directory is refused and nothing is read; a
    //    broken vehicle directory is refused with the file named; the node keeps stepping the
    //    running setup; a good one is loaded and the warning clears.
    control(
        &ctl,
        SimCommand::LoadSetup {
            path: root().join("vehicles/f312").display().to_string(),
        },
    );
    let w = wait_health(&health, 20, "the refused-setup warning", |w| {
        w.iter().any(|x| x.contains("refused"))
    });
    let msg = w.iter().find(|x| x.contains("refused")).unwrap();
    assert!(
        msg.contains("not a setup under the vehicles directory"),
        "the refusal says why: {msg}"
    );
    let brakes = std::fs::read_to_string(bad.join("brakes.toml")).unwrap();
    let broken = brakes.replacen("unit = \"", "unit = \"furlong", 1);
    assert_ne!(broken, brakes, "brakes.toml has no unit to break");
    std::fs::write(bad.join("brakes.toml"), broken).unwrap();
    control(
        &ctl,
        SimCommand::LoadSetup {
            path: bad.display().to_string(),
        },
    );
    let w = wait_health(&health, 20, "the rejected-setup warning", |w| {
        w.iter().any(|x| x.contains("rejected"))
    });
    let msg = w.iter().find(|x| x.contains("rejected")).unwrap();
    assert!(
        msg.contains("brakes.toml"),
        "the rejection names the file: {msg}"
    );
    let t = wait_state(&states, 5, "a state after the rejection", |_| true)
        .header
        .tick;
    wait_state(&states, 10, "ticks advancing on the running setup", |v| {
        v.header.tick > t + 100
    });

    control(
        &ctl,
        SimCommand::LoadSetup {
            // relative to the vehicles directory
            path: "f312".into(),
        },
    );
    physics
        .wait_line(Duration::from_secs(30), |l| {
            l.contains("loaded") && l.contains("f312")
        })
        .expect("the good setup is loaded");
    wait_health(&health, 10, "warnings without the rejection", |w| {
        !w.iter().any(|x| x.contains("rejected"))
    });
}
