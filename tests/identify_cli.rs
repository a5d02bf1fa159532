//! `rigsim synth` and `rigsim gap MEASURED` as a user runs them (issue 19): a truth options
//! file with a steering-torque sensor reading 20 % high and realistic noise, 60 s of laps by the
//! autonomous driver, identified from the command line; `--json` gives the verdict, the fitted
//! gain and the options file written, which loads and holds that gain. Bad invocations fail
//! with a clear message and write nothing.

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

/// The vehicle's options with the hidden truth appended as `[measurement.*]` sections (the
/// shipped file has a neutral `[measurement.steer_torque]`: its gain line is replaced).
fn truth_file(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("vehicles/f312/options.toml")).unwrap();
    let mut out = String::new();
    let mut in_torque = false;
    for line in text.lines() {
        if line.starts_with('[') {
            in_torque = line.trim() == "[measurement.steer_torque]";
        }
        if in_torque && line.starts_with("gain =") {
            out.push_str("gain = { value = 1.2, unit = \"1\", source = \"hidden truth\" }\n");
            out.push_str("noise = { value = 0.05, unit = \"N*m\", source = \"assumed sensor\" }\n");
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    out.push_str(
        "\n[measurement.ay]\nnoise = { value = 0.01, unit = \"g\", source = \"assumed sensor\" }\n",
    );
    let p = dir.join("truth.toml");
    std::fs::write(&p, out).unwrap();
    p
}

#[test]
fn synth_then_identify_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let truth = truth_file(dir.path());
    let measured = dir.path().join("measured.csv");
    let o = rigsim(&[
        "synth",
        "--options",
        truth.to_str().unwrap(),
        "--track",
        "tracks/default.toml",
        "--duration",
        "60",
        "--seed",
        "5",
        "--out",
        measured.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("12000 samples"));

    let out = dir.path().join("gap-out");
    let o = rigsim(&[
        "gap",
        measured.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(j["verdict"], "effect", "{j:#}");
    assert_eq!(j["effect"], "steer_torque_gain", "{j:#}");
    let gain = j["parameters"]["gain"].as_f64().unwrap();
    // the truth is 1.2: within 15 % of its change from 1
    assert!((gain - 1.2).abs() <= 0.15 * 0.2, "{gain}");
    assert!(j["gap_shrink"].as_f64().unwrap() >= 0.7, "{j:#}");
    assert_eq!(
        j["candidates"].as_array().unwrap().len(),
        19,
        "every candidate is scored"
    );
    for key in ["alternatives", "gap_before", "gap_after"] {
        assert!(!j[key].is_null(), "{key}");
    }
    let options = PathBuf::from(j["updated_options"].as_str().unwrap());
    assert_eq!(options, out.join("options.toml"));
    let text = std::fs::read_to_string(&options).unwrap();
    assert!(text.contains("fitted by rigsim gap"), "provenance: {text}");
    let loaded = rigsim_physics::Options::load(&options).expect("the fitted options load");
    assert_eq!(loaded.measurement.get("steer_torque").gain, gain);
    assert!(out.join("identify.json").exists());
    // the report: the verdict, the ranking, before/after traces of the three gap channels
    let html = std::fs::read_to_string(out.join("report.html")).expect("report.html");
    assert!(html.contains("Verdict: effect"), "verdict in the report");
    assert!(html.contains("<td class=\"t\">steer_torque_gain</td>"));
    // one trace per gap channel, and the throttle when there is a pedal check (a session
    // with pedals: measured throttle against what the model needed)
    let pedal_trace = usize::from(!j["pedals"].is_null());
    assert_eq!(pedal_trace, 1, "a synth session has pedals: {j:#}");
    assert_eq!(
        html.matches("<svg").count(),
        3 + pedal_trace,
        "one trace per gap channel and the throttle"
    );
    assert!(html.contains("throttle [%]"), "the throttle trace");
    assert!(html.contains(">after<"), "the after line's legend");
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn bad_invocations_fail_clearly_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    // no session and no subcommand
    let o = rigsim(&["gap"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("give a measured session"));
    // a session that is not there
    let o = rigsim(&["gap", "no-such.csv", "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no-such.csv"));
    assert!(!out.exists(), "nothing written");
    // synth needs exactly one of --manoeuvre and --track
    let m = dir.path().join("m.csv");
    let o = rigsim(&[
        "synth",
        "--options",
        "vehicles/f312/options.toml",
        "--out",
        m.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--manoeuvre"));
    assert!(!m.exists());
}
