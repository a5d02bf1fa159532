//! `rigsim study thesis` as a user runs it (issue 22 §1), on the short targets file of the gap
//! crate's study tests (gap/tests/data/study-short.toml): the tables on stdout, study.json and
//! report.html in the output directory; a bad targets file is refused and writes nothing.

use std::path::{Path, PathBuf};

mod common;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn rigsim(args: &[&str]) -> std::process::Output {
    common::rigsim()
        .args(args)
        .current_dir(root())
        .output()
        .expect("rigsim runs")
}

/// Two short cases with made-up values (the file's header gives the differences by hand).
const TARGETS: &str = "gap/tests/data/study-short.toml";

#[test]
fn study_thesis_prints_the_tables_and_writes_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = rigsim(&[
        "study",
        "thesis",
        "--targets",
        TARGETS,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    // model A against the real car: (6 − 5) / 5 = +20 %, by hand
    for s in [
        "== Short weave (weave)",
        "== Short corner (corner)",
        "Steering sensitivity [deg/g]",
        "rigsim lateral-only",
        "thesis: model A",
        "+20.0",
        "wrote",
    ] {
        assert!(stdout.contains(s), "{s}: {stdout}");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("A test weave.") && html.contains("A test corner."));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    assert_eq!(json["cases"][0]["runs"].as_array().unwrap().len(), 3);

    // a bad targets file: refused with the file and field named, nothing written
    let bad = dir.path().join("bad.toml");
    let text = std::fs::read_to_string(root().join(TARGETS)).unwrap();
    std::fs::write(&bad, text.replace("duration_s = 5.0", "duration_s = 0.5")).unwrap();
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
