//! Issue 16 §4: the MCAP file of a real `rigsim demo` run is valid against its own schemas, every
//! message of every channel (not a sample): the independent Python reader
//! (nodes/logger/tests/py/check_mcap.py, PyPI `mcap` + python-jsonschema) reads the whole file.
//! The FFB node's first health message used to carry a NaN (`input_age_ms` before any torque
//! arrived; physics wrote infinity), which JSON writes as `null`, and the file failed its own
//! `rigsim.NodeHealth` schema.
//!
//! Without `python3` the test says so loudly and passes; without `mcap`/`jsonschema` it fails
//! with the command that installs them (`.ci/run` does).

mod common;

use common::{rigsim, unique_rig, Proc};
use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

#[test]
fn every_message_of_a_demo_mcap_validates() {
    if Command::new("python3").arg("--version").output().is_err() {
        eprintln!("\n!!!!!!!! SKIPPED: python3 is not installed, the demo's MCAP was not checked !!!!!!!!\n");
        return;
    }
    let has_modules = Command::new("python3")
        .args(["-c", "import mcap, jsonschema"])
        .status()
        .is_ok_and(|s| s.success());
    assert!(
        has_modules,
        "python3 lacks mcap/jsonschema: `python3 -m pip install mcap jsonschema` (.ci/run does it)"
    );

    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let logs = tempfile::tempdir().unwrap();
    let mut cmd = rigsim();
    cmd.current_dir(&root)
        .args([
            "demo",
            "--seconds",
            "8",
            "--start-speed",
            "100",
            "--log-dir",
        ])
        .arg(logs.path())
        .args(["--rig", &unique_rig("demo-mcap")])
        .args(["--listen", "tcp/127.0.0.1:0"]);
    let mut demo = Proc::spawn(cmd);
    let status = demo
        .wait_exit(Duration::from_secs(120))
        .expect("rigsim demo did not finish within 120 s");
    assert!(status.success(), "rigsim demo failed: {status}");

    let mut files: Vec<PathBuf> = walk(logs.path())
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "the demo wrote no MCAP file");
    let script = root.join("nodes/logger/tests/py/check_mcap.py");
    for f in &files {
        let out = Command::new("python3")
            .arg(&script)
            .arg(f)
            .arg("-")
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        println!(
            "{}:\n{stdout}{}",
            f.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.status.success(),
            "{}: the Python reader found problems",
            f.display()
        );
        assert!(stdout.contains("/health/ffb") && stdout.trim_end().ends_with("OK"));
    }
}

fn walk(dir: &std::path::Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}
