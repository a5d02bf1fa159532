//! Issue 22 §2: a sweep spread over two local `rigsim worker` processes gives the same table as
//! the in-process run (bit-identical: the JSON carries every run's channel digest), both
//! workers take part, and a worker whose vehicle data differs refuses instead of answering. Lap
//! jobs (the autonomous driver on a track) run on workers too, from the worker's own tracks/.
//! Bus: the test process is the hub on a free loopback port, a unique rig id, no multicast.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// Four short runs: the base, two steering amplitudes and no rear downforce (which spins).
const SWEEP: &str = r#"name = "two-workers"
vehicle = "f312"
combine = "rows"
[run]
manoeuvre = "weave"
amplitude = { value = 12.0, unit = "deg", source = "test" }
frequency = { value = 0.5, unit = "Hz", source = "test" }
speed = { value = 210.0, unit = "km/h", source = "test" }
duration = { value = 3.0, unit = "s", source = "test" }
[[parameter]]
name = "rear_downforce"
unit = "%"
values = [100, 100, 0, 150]
[[parameter]]
name = "steer_amplitude"
unit = "%"
values = [100, 45, 100, 100]
"#;

fn worker(hub: &rigsim_bus::Node, name: &str, vehicles: &Path) -> Proc {
    worker_in(hub, name, vehicles, &root())
}

/// A worker started in `cwd` (where it finds tracks/).
fn worker_in(hub: &rigsim_bus::Node, name: &str, vehicles: &Path, cwd: &Path) -> Proc {
    let mut cmd = rigsim();
    cmd.current_dir(cwd)
        .args(["worker", "--name", name, "--threads", "1", "--vehicles-dir"])
        .arg(vehicles)
        .args(child_bus_args(hub));
    let p = Proc::spawn(cmd);
    p.wait_line(Duration::from_secs(30), |l| {
        l.contains(&format!("worker {name} ready"))
    })
    .unwrap_or_else(|| panic!("worker {name} did not start"));
    p
}

/// `rigsim sweep FILE --json [extra]`: its stdout.
fn sweep_json(file: &Path, extra: &[String]) -> String {
    let out = rigsim()
        .current_dir(root())
        .arg("sweep")
        .arg(file)
        .arg("--json")
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "rigsim sweep failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn two_workers_give_the_in_process_table() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(&file, SWEEP).unwrap();
    let rig = unique_rig("sweep");
    let hub = hub(&rig);
    let vehicles = root().join("vehicles");
    let wa = worker(&hub, "wa", &vehicles);
    let wb = worker(&hub, "wb", &vehicles);

    let local = sweep_json(&file, &[]);
    let mut remote_args = child_bus_args(&hub);
    remote_args.extend(["--workers".into(), "2".into()]);
    let remote = sweep_json(&file, &remote_args);
    assert_eq!(
        remote, local,
        "the remote table differs from the in-process one"
    );

    // what the table says (independent of where it ran): four runs, the third spins
    let t: serde_json::Value = serde_json::from_str(&local).unwrap();
    let sol: Vec<&str> = t["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["solution"].as_str().unwrap())
        .collect();
    assert_eq!(sol, ["Yes", "Yes", "No", "Yes"]);
    assert!(t["rows"][2]["outcome"]
        .as_str()
        .unwrap()
        .starts_with("spin at"));

    // both workers ran jobs (each prints one line per job answered)
    for (p, name) in [(&wa, "wa"), (&wb, "wb")] {
        assert!(
            p.wait_line(Duration::from_secs(5), |l| l
                .starts_with(&format!("{name}: sweep")))
                .is_some(),
            "worker {name} answered no job"
        );
    }
}

#[test]
fn a_worker_with_other_vehicle_data_refuses() {
    // a copy of the vehicle with one file changed (a comment: the physics is the same, the data
    // is not, and the worker cannot know that)
    let dir = tempfile::tempdir().unwrap();
    let vehicles = dir.path().join("vehicles");
    copy_dir(&root().join("vehicles/f312"), &vehicles.join("f312"));
    let springs = vehicles.join("f312/springs.toml");
    let text = std::fs::read_to_string(&springs).unwrap();
    std::fs::write(&springs, format!("{text}\n# edited on this PC\n")).unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(&file, SWEEP).unwrap();

    let rig = unique_rig("sweep-other");
    let hub = hub(&rig);
    let _w = worker(&hub, "stale", &vehicles);
    let mut args = child_bus_args(&hub);
    args.extend(["--workers".into(), "1".into()]);
    let t: serde_json::Value = serde_json::from_str(&sweep_json(&file, &args)).unwrap();
    for r in t["rows"].as_array().unwrap() {
        let o = r["outcome"].as_str().unwrap();
        assert!(
            o.contains("worker stale refused") && o.contains("differs from the caller's"),
            "{o}"
        );
        assert_eq!(r["solution"], "-");
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

#[test]
fn no_worker_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(&file, SWEEP).unwrap();
    let rig = unique_rig("sweep-none");
    let hub = hub(&rig);
    let out = rigsim()
        .current_dir(root())
        .arg("sweep")
        .arg(&file)
        .args(child_bus_args(&hub))
        .args(["--remote", "--wait-workers", "1"])
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("0 sweep worker(s) on rig") && err.contains("start `rigsim worker"),
        "{err}"
    );
    assert!(!dir.path().join("out").exists(), "nothing is written");
}

/// Eight 60 s runs (about 0.3 s each here); one of the two workers is killed (SIGKILL, a crash)
/// after its first answer. Its unanswered jobs go to the other worker: the table is complete and
/// equal to the in-process one.
#[test]
fn a_worker_dying_mid_sweep_loses_no_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    let long = SWEEP
        .replace("value = 3.0, unit = \"s\"", "value = 60.0, unit = \"s\"")
        .replace(
            "values = [100, 100, 0, 150]",
            "values = [100, 100, 0, 150, 50, 60, 70, 80]",
        )
        .replace(
            "values = [100, 45, 100, 100]",
            "values = [100, 45, 100, 100, 100, 100, 100, 100]",
        );
    std::fs::write(&file, long).unwrap();
    let rig = unique_rig("sweep-crash");
    let hub = hub(&rig);
    let vehicles = root().join("vehicles");
    let _keeps = worker(&hub, "keeps", &vehicles);
    let mut dies = worker(&hub, "dies", &vehicles);
    let mut args = child_bus_args(&hub);
    args.extend([
        "--workers".into(),
        "2".into(),
        "--job-timeout".into(),
        "60".into(),
    ]);
    let remote = std::thread::scope(|s| {
        let h = s.spawn(|| sweep_json(&file, &args));
        dies.wait_line(Duration::from_secs(60), |l| l.starts_with("dies: sweep"))
            .expect("the doomed worker answered no job");
        dies.child.kill().unwrap();
        h.join().unwrap()
    });
    let local = sweep_json(&file, &[]);
    assert_eq!(remote, local);
    let t: serde_json::Value = serde_json::from_str(&remote).unwrap();
    assert_eq!(t["rows"].as_array().unwrap().len(), 8);
}

/// Two 5 s laps of the default circuit (rear downforce 100 % and 50 %).
const LAP_SWEEP: &str = r#"name = "lap-workers"
vehicle = "f312"
combine = "rows"
[run]
manoeuvre = "lap"
track = "tracks/default.toml"
speed = { value = 100.0, unit = "km/h", source = "test" }
duration = { value = 5.0, unit = "s", source = "test" }
[[parameter]]
name = "rear_downforce"
unit = "%"
values = [100, 50]
"#;

/// A lap sweep on a worker gives the in-process table; a worker whose tracks/default.toml
/// differs (one comment line added) refuses the lap jobs.
#[test]
fn lap_jobs_run_on_workers_and_other_track_data_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("lap.toml");
    std::fs::write(&file, LAP_SWEEP).unwrap();
    let vehicles = root().join("vehicles");
    let local = sweep_json(&file, &[]);
    {
        let hub = hub(&unique_rig("sweep-lap"));
        let _w = worker(&hub, "lapper", &vehicles);
        let mut args = child_bus_args(&hub);
        args.extend(["--workers".into(), "1".into()]);
        assert_eq!(
            sweep_json(&file, &args),
            local,
            "the remote lap table differs"
        );
    }
    let t: serde_json::Value = serde_json::from_str(&local).unwrap();
    assert!(t["rows"][0]["distance_m"].as_f64().unwrap() > 0.0, "{t}");

    let other = dir.path().join("other");
    std::fs::create_dir_all(other.join("tracks")).unwrap();
    let text = std::fs::read_to_string(root().join("tracks/default.toml")).unwrap();
    std::fs::write(
        other.join("tracks/default.toml"),
        format!("{text}\n# edited on this PC\n"),
    )
    .unwrap();
    let hub = hub(&unique_rig("sweep-lap-other"));
    let _w = worker_in(&hub, "stale-track", &vehicles, &other);
    let mut args = child_bus_args(&hub);
    args.extend(["--workers".into(), "1".into()]);
    let t: serde_json::Value = serde_json::from_str(&sweep_json(&file, &args)).unwrap();
    for r in t["rows"].as_array().unwrap() {
        let o = r["outcome"].as_str().unwrap();
        assert!(
            o.contains("refused")
                && o.contains("track tracks/default.toml")
                && o.contains("differs from the caller's"),
            "{o}"
        );
    }
}
