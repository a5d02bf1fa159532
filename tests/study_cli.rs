//! `rigsim study thesis` as a user runs it (issue 22 §1), on a one-case targets file written
//! here (a 4 s weave, so the test is short): the tables on stdout, study.json and report.html
//! in the output directory; a bad targets file is refused and writes nothing.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn rigsim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rigsim"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("rigsim runs")
}

const TARGETS: &str = r#"
[[case]]
name = "weave"
title = "Short weave"
source = "test"
manoeuvre = { kind = "weave", amplitude_deg = 10.0, freq_hz = 0.5 }
speed_kmh = 150.0
duration_s = 4.0
metrics_from_s = 1.0
approximation = "A test weave."
[[case.target]]
metric = "steering_sensitivity"
value = 5.0
unit = "deg/g"
uncertainty = 0.1
source = "made up"
[[case.reference]]
model = "model A"
metric = "steering_sensitivity"
value = 4.0
unit = "deg/g"
source = "made up"
"#;

#[test]
fn study_thesis_prints_the_tables_and_writes_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let targets = dir.path().join("targets.toml");
    std::fs::write(&targets, TARGETS).unwrap();
    let out = dir.path().join("out");
    let o = rigsim(&[
        "study",
        "thesis",
        "--targets",
        targets.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    // (4 − 5) / 5 = −20 %, by hand
    for s in [
        "== Short weave (weave)",
        "Steering sensitivity [deg/g]",
        "rigsim lateral-only",
        "thesis: model A",
        "-20.0",
        "wrote",
    ] {
        assert!(stdout.contains(s), "{s}: {stdout}");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("A test weave.") && html.contains("<svg"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    assert_eq!(json["cases"][0]["runs"].as_array().unwrap().len(), 3);

    // a bad targets file: refused with the file and field named, nothing written
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        TARGETS.replace("duration_s = 4.0", "duration_s = 0.5"),
    )
    .unwrap();
    let out2 = dir.path().join("never");
    let o = rigsim(&[
        "study",
        "thesis",
        "--targets",
        bad.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("duration_s"),
        "{err}"
    );
    assert!(!out2.exists());
}
