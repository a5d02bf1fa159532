//! An independent reader checks our files: the PyPI `mcap` package reads a file the library
//! wrote, and python-jsonschema validates every JSON message against its schema
//! (tests/py/check_mcap.py).
//!
//! If `python3` is missing the test says so loudly and passes without checking (a machine
//! without Python cannot run it); if `mcap` or `jsonschema` is missing it installs them with pip
//! and prints what it did; if that fails, the test fails.

use rigsim_logger::synthetic::RigTraffic;
use rigsim_logger::*;
use serde_json::json;
use std::collections::BTreeMap;
use std::process::Command;

fn python_has_modules() -> bool {
    Command::new("python3")
        .args(["-c", "import mcap, jsonschema"])
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn python_mcap_reads_our_file_and_every_message_validates() {
    if Command::new("python3").arg("--version").output().is_err() {
        eprintln!("\n!!!!!!!! SKIPPED: python3 is not installed, the independent MCAP reader check did not run !!!!!!!!\n");
        return;
    }
    if !python_has_modules() {
        eprintln!(
            "python3 lacks mcap/jsonschema: running `python3 -m pip install mcap jsonschema`"
        );
        let out = Command::new("python3")
            .args(["-m", "pip", "install", "mcap", "jsonschema"])
            .output()
            .unwrap();
        eprintln!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.status.success() && python_has_modules(),
            "pip could not install mcap and jsonschema"
        );
    }

    let dir = tempfile::tempdir().unwrap();
    let mut cfg = RecorderConfig::new(dir.path());
    cfg.file.raw_channels = true;
    let rec = Recorder::start(
        cfg,
        SessionInfo {
            rig: "desk".into(),
            ..Default::default()
        },
    )
    .unwrap();
    let mut gen = RigTraffic::new("desk").unwrap();
    let mut records = Vec::new();
    // 1.5 s of every topic, and a SimControl (an enum with data) for good measure.
    for tick in 0..1500 {
        gen.tick(tick, 1_000_000_000 + tick as i64 * 1_000_000, &mut records);
    }
    let ctl = rigsim_schemas::SimControl {
        header: Default::default(),
        command: rigsim_schemas::SimCommand::LoadSetup {
            path: "vehicles/f312/setup.toml".into(),
        },
    };
    records.push(LogRecord {
        key: "rigsim/desk/control".into(),
        payload: rigsim_schemas::encode(&ctl),
        received_mono_ns: 3_600_000_000,
    });
    let mut counts: BTreeMap<String, (u64, &'static str)> = BTreeMap::new();
    for r in &records {
        let name = rigsim_schemas::registry::decode_any(&r.payload)
            .unwrap()
            .name;
        counts.entry(r.key.clone()).or_insert((0, name)).0 += 1;
        assert!(rec.push(r.clone()));
    }
    assert!(rec.push(LogRecord {
        key: "rigsim/desk/junk".into(),
        payload: b"junk".to_vec(),
        received_mono_ns: 3_700_000_000
    }));
    let path = rec.finish().unwrap().files[0].path.clone();

    let mut channels = serde_json::Map::new();
    for (topic, (n, schema)) in &counts {
        channels.insert(topic.clone(), json!({"schema": schema, "schema_encoding": "jsonschema", "message_encoding": "json", "count": n}));
        channels.insert(
            format!("{RAW_TOPIC_PREFIX}{topic}"),
            json!({"schema": schema, "schema_encoding": "jsonschema", "message_encoding": MESSAGE_ENCODING_RAW, "count": n}),
        );
    }
    channels.insert(UNDECODABLE_TOPIC.into(), json!({"schema": "rigsim.logger.Undecodable", "schema_encoding": "jsonschema", "message_encoding": "json", "count": 1}));
    channels.insert(STATS_TOPIC.into(), json!({"schema": "rigsim.logger.Stats", "schema_encoding": "jsonschema", "message_encoding": "json", "count": -1}));
    let expected = dir.path().join("expected.json");
    std::fs::write(
        &expected,
        serde_json::to_vec_pretty(&json!({ "channels": channels })).unwrap(),
    )
    .unwrap();

    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/py/check_mcap.py");
    let out = Command::new("python3")
        .arg(script)
        .arg(&path)
        .arg(&expected)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    eprintln!("{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        out.status.success(),
        "the Python reader found problems (see above)"
    );
    assert!(stdout.contains("rigsim/desk/vehicle/state") && stdout.trim_end().ends_with("OK"));
}
