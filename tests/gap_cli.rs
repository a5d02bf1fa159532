//! `rigsim gap import | segment | replay | compare` as a user runs them (issue 18): the shipped MoTeC
//! example through its map, a refused file that writes nothing, segments of a `rigsim sim` run and
//! its replay and comparison (summary.json and report.html).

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

#[test]
fn gap_import_segment_and_replay_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("motec.csv");
    let o = rigsim(&[
        "gap",
        "import",
        "gap/examples/motec_i2_export.csv",
        "--channel-map",
        "gap/examples/motec_i2.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.starts_with("t,speed,steer_angle,steer_torque,ay,ax,yaw_rate"),
        "{text}"
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("51 samples at 50.0 Hz"));

    // A bad map: refused with the file named, nothing written.
    let bad_map = dir.path().join("bad.toml");
    std::fs::write(&bad_map, "[channels]\nt = { source = \"Time\" }\nspeed = { source = \"Ground Speed\", unit = \"bar\" }\n").unwrap();
    let out2 = dir.path().join("never.csv");
    let o = rigsim(&[
        "gap",
        "import",
        "gap/examples/motec_i2_export.csv",
        "--channel-map",
        bad_map.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("motec_i2_export.csv: column 3 ('Ground Speed' [mph]): the map"),
        "{err}"
    );
    assert!(!out2.exists());

    // A weave from `rigsim sim`, segmented and replayed.
    let run = dir.path().join("weave.csv");
    let o = rigsim(&[
        "sim",
        "--manoeuvre",
        "weave",
        "--speed",
        "120",
        "--amplitude",
        "30",
        "--freq",
        "0.5",
        "--duration",
        "8",
        "--log-hz",
        "100",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = rigsim(&["gap", "segment", run.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("weave"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let sim = dir.path().join("replayed.csv");
    let o = rigsim(&[
        "gap",
        "replay",
        run.to_str().unwrap(),
        "--drive",
        "open-loop",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("x real time"));
    assert!(sim.exists());

    // Compared with the model it came from: summary.json holds every segment, and the weave's
    // steering torque, replayed from its own inputs, disagrees by well under 5 % of its scale.
    let cmp = dir.path().join("cmp");
    let o = rigsim(&[
        "gap",
        "compare",
        run.to_str().unwrap(),
        "--out",
        cmp.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cmp.join("summary.json")).unwrap()).unwrap();
    let classes = summary["comparison"]["classes"].as_array().unwrap();
    let torque = classes
        .iter()
        .find(|c| c[0] == "weave" && c[1] == "steer_torque")
        .expect("the weave's steer_torque compared");
    assert!(torque[2]["nrmse"].as_f64().unwrap() < 0.05, "{torque}");
    assert!(cmp.join("simulated.csv").exists());
    // the steering metrics of both sides per class
    let steering = summary["comparison"]["steering"].as_array().unwrap();
    let weave = steering.iter().find(|c| c["class"] == "weave").unwrap();
    assert!(weave["measured"]["steering_torque_gradient"]["gradient"].is_f64());
    assert!(weave["simulated"]["steering_sensitivity"]["gradient"].is_f64());
    // the report: one page with its plots inline, nothing left of the temporary files
    let html = std::fs::read_to_string(cmp.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    assert!(html.matches("<svg").count() >= 5 && !html.contains("<script"));
    assert!(String::from_utf8_lossy(&o.stdout).contains("report.html"));
    // stderr is a pipe here, not a terminal: no progress bar
    assert!(!String::from_utf8_lossy(&o.stderr).contains("replaying"));
    let left: Vec<_> = std::fs::read_dir(&cmp)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}
