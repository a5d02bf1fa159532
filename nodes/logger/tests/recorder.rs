//! The recorder end to end, read back with the `mcap` crate's own reader.

use rigsim_logger::synthetic::RigTraffic;
use rigsim_logger::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn session(dir: &Path) -> SessionInfo {
    let setup = dir.join("f312_base.toml");
    std::fs::write(&setup, "# setup\nmass_kg = 565.0 # assumed\n").unwrap();
    let tyre = dir.join("front.tir");
    std::fs::write(&tyre, "[MODEL]\nFITTYP = 61\n").unwrap();
    SessionInfo {
        rig: "desk".into(),
        rigsim_version: "0.1.0".into(),
        git_commit: "abc1234".into(),
        setup_files: vec![setup],
        tyre_files: vec![tyre],
        ..Default::default()
    }
}

fn mcap_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    v.sort();
    v
}

/// Synthetic records for `ms` milliseconds, times starting at 1 s, 1 ms apart.
fn traffic(ms: u64) -> Vec<LogRecord> {
    let mut gen = RigTraffic::new("desk").unwrap();
    let mut out = Vec::new();
    for tick in 0..ms {
        gen.tick(tick, 1_000_000_000 + tick as i64 * 1_000_000, &mut out);
    }
    out
}

#[test]
fn every_record_is_written_decodable_with_its_times() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("logs");
    let records = traffic(2000);
    let mut cfg = RecorderConfig::new(&out_dir);
    cfg.file.raw_channels = true;
    let rec = Recorder::start(cfg, session(dir.path())).unwrap();
    for r in &records {
        assert!(rec.push(r.clone()));
    }
    // Three payloads the decoder must refuse: foreign bytes, a corrupted envelope, an empty one.
    let mut corrupt = records[0].payload.clone();
    corrupt[20] ^= 0xff;
    for bad in [b"not rigsim".to_vec(), corrupt, Vec::new()] {
        assert!(rec.push(LogRecord {
            key: "rigsim/desk/vehicle/state".into(),
            payload: bad,
            received_mono_ns: 3_000_000_000
        }));
    }
    // The writer counts them per topic for the node's health; wait for it to get there.
    let until = std::time::Instant::now() + Duration::from_secs(60);
    while rec.counters().written < records.len() as u64 + 3 {
        assert!(
            std::time::Instant::now() < until,
            "writer stuck at {:?}",
            rec.counters()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(
        rec.undecodable_by_topic(),
        BTreeMap::from([("rigsim/desk/vehicle/state".to_string(), 3)])
    );
    let summary = rec.finish().unwrap();
    assert_eq!(summary.files.len(), 1);
    assert!(summary.dropped.is_empty());
    assert!(
        summary.latencies_ns.is_empty(),
        "latency recording is off by default"
    );

    let files = mcap_files(&out_dir);
    assert_eq!(files.len(), 1);
    let name = files[0].file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        name.starts_with("desk_") && name.ends_with("_f312_base.mcap"),
        "{name}"
    );

    let bytes = std::fs::read(&files[0]).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a closed file has a summary");
    let mut expected: BTreeMap<String, u64> = BTreeMap::new();
    for r in &records {
        *expected.entry(r.key.clone()).or_default() += 1;
    }
    let mut got_json: BTreeMap<String, u64> = BTreeMap::new();
    let mut got_raw: BTreeMap<String, u64> = BTreeMap::new();
    let mut json_msgs = Vec::new();
    let mut undecodable = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let ch = &m.channel;
        if ch.topic == UNDECODABLE_TOPIC {
            undecodable += 1;
            let u: Undecodable = serde_json::from_slice(&m.data).unwrap();
            assert_eq!(u.topic, "rigsim/desk/vehicle/state");
            continue;
        }
        if ch.topic == STATS_TOPIC {
            continue;
        }
        let schema = ch
            .schema
            .as_ref()
            .expect("every rigsim channel has a schema");
        assert_eq!(schema.encoding, SCHEMA_ENCODING_JSON);
        if let Some(key) = ch.topic.strip_prefix(RAW_TOPIC_PREFIX) {
            assert_eq!(ch.message_encoding, MESSAGE_ENCODING_RAW);
            *got_raw.entry(key.to_string()).or_default() += 1;
        } else {
            assert_eq!(ch.message_encoding, MESSAGE_ENCODING_JSON);
            *got_json.entry(ch.topic.clone()).or_default() += 1;
            json_msgs.push((
                ch.topic.clone(),
                m.log_time,
                m.publish_time,
                m.data.into_owned(),
            ));
        }
    }
    assert_eq!(got_json, expected);
    assert_eq!(got_raw, expected);
    assert_eq!(undecodable, 3);
    // In arrival order, each JSON message is the registry's decoding of the pushed payload, with
    // log_time = receive time and publish_time = header.sent_mono_ns.
    assert_eq!(json_msgs.len(), records.len());
    for ((topic, log, publish, data), r) in json_msgs.iter().zip(&records) {
        assert_eq!(topic, &r.key);
        let any = rigsim_schemas::registry::decode_any(&r.payload).unwrap();
        assert_eq!(*log, r.received_mono_ns as u64);
        assert_eq!(*publish, any.header.sent_mono_ns as u64);
        assert_eq!(
            serde_json::from_slice::<serde_json::Value>(data).unwrap(),
            any.json
        );
    }
    // Metadata: session and drops; attachments: setup and tyre file.
    let meta: BTreeMap<String, BTreeMap<String, String>> = summary
        .metadata_indexes
        .iter()
        .map(|i| {
            let m = mcap::read::metadata(&bytes, i).unwrap();
            (m.name, m.metadata)
        })
        .collect();
    let s = &meta[SESSION_METADATA];
    assert_eq!(s["rig"], "desk");
    assert_eq!(s["git_commit"], "abc1234");
    assert_eq!(s["file_index"], "0");
    let d = &meta[DROPS_METADATA];
    assert_eq!(d["dropped_total"], "0");
    assert_eq!(d["undecodable_total"], "3");
    assert_eq!(d["undecodable/rigsim/desk/vehicle/state"], "3");
    let names: Vec<&str> = summary
        .attachment_indexes
        .iter()
        .map(|a| a.name.as_str())
        .collect();
    assert_eq!(names, ["setup/f312_base.toml", "tyre/front.tir"]);
    let a = mcap::read::attachment(&bytes, &summary.attachment_indexes[0]).unwrap();
    assert_eq!(&a.data[..], b"# setup\nmass_kg = 565.0 # assumed\n");
}

#[test]
fn a_full_queue_drops_without_blocking_and_counts_per_topic() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = RecorderConfig::new(dir.path());
    cfg.queue_capacity = 1;
    let rec = Recorder::start(
        cfg,
        SessionInfo {
            rig: "desk".into(),
            ..Default::default()
        },
    )
    .unwrap();
    let records = traffic(5000);
    let mut dropped_here: BTreeMap<String, u64> = BTreeMap::new();
    for r in &records {
        let key = r.key.clone();
        if !rec.push(r.clone()) {
            *dropped_here.entry(key).or_default() += 1;
        }
    }
    let c = rec.counters();
    assert_eq!(c.pushed + c.dropped, records.len() as u64);
    // A queue of one against ~20 000 pushes as fast as the loop runs: the writer (JSON + zstd
    // per message) cannot keep up, so drops must happen.
    assert!(c.dropped > 0);
    assert_eq!(rec.dropped_by_topic(), dropped_here);
    let summary = rec.finish().unwrap();
    assert_eq!(summary.dropped, dropped_here);
    let info = rigsim_logger::info::read_info(&summary.files[0].path).unwrap();
    assert_eq!(info.dropped, dropped_here);
    assert_eq!(
        info.messages()
            - info
                .topics
                .iter()
                .find(|t| t.topic == STATS_TOPIC)
                .map_or(0, |t| t.count),
        c.pushed
    );
}

#[test]
fn files_rotate_by_size_and_together_hold_everything() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = RecorderConfig::new(dir.path());
    cfg.flush_interval = Duration::from_millis(10);
    cfg.rotate_bytes = Some(20_000);
    let rec = Recorder::start(
        cfg,
        SessionInfo {
            rig: "desk".into(),
            setup_name: "rot".into(),
            ..Default::default()
        },
    )
    .unwrap();
    let records = traffic(1000);
    for batch in records.chunks(400) {
        for r in batch {
            assert!(rec.push(r.clone()));
        }
        // Give the writer a few flush ticks, where rotation is decided.
        std::thread::sleep(Duration::from_millis(40));
    }
    let summary = rec.finish().unwrap();
    assert!(summary.files.len() >= 2, "{} files", summary.files.len());
    let mut total = 0;
    for (i, f) in summary.files.iter().enumerate() {
        let info = rigsim_logger::info::read_info(&f.path).unwrap();
        assert!(info.complete, "{}", f.path.display());
        assert_eq!(info.metadata[SESSION_METADATA]["file_index"], i.to_string());
        total += f.written.values().sum::<u64>();
    }
    assert_eq!(total, records.len() as u64);
    assert_eq!(mcap_files(dir.path()).len(), summary.files.len());
}

#[test]
fn info_reports_counts_rates_and_duration() {
    let dir = tempfile::tempdir().unwrap();
    let rec = Recorder::start(
        RecorderConfig::new(dir.path()),
        SessionInfo {
            rig: "desk".into(),
            ..Default::default()
        },
    )
    .unwrap();
    for r in traffic(3000) {
        rec.push(r);
    }
    let path = rec.finish().unwrap().files[0].path.clone();
    let info = rigsim_logger::info::read_info(&path).unwrap();
    assert!(info.complete);
    let vs = info
        .topics
        .iter()
        .find(|t| t.topic == "rigsim/desk/vehicle/state")
        .unwrap();
    // 3000 messages 1 ms apart: (3000 − 1) / 2.999 s = 1000 Hz exactly.
    assert_eq!(vs.count, 3000);
    assert!((vs.rate_hz - 1000.0).abs() < 1e-6, "{}", vs.rate_hz);
    let ffb = info
        .topics
        .iter()
        .find(|t| t.topic == "rigsim/desk/ffb/status")
        .unwrap();
    // Every 10th tick of 3000: 300 messages 10 ms apart → 100 Hz.
    assert_eq!(ffb.count, 300);
    assert!((ffb.rate_hz - 100.0).abs() < 1e-6, "{}", ffb.rate_hz);
    // First message at 1.000 s, last at 2.999 s.
    assert!(
        (info.duration_s() - 2.999).abs() < 1e-9,
        "{}",
        info.duration_s()
    );
    let text = info.to_string();
    assert!(
        text.contains("rigsim/desk/vehicle/state") && text.contains("complete"),
        "{text}"
    );
}

#[test]
fn export_writes_flat_columns_with_units() {
    let dir = tempfile::tempdir().unwrap();
    let rec = Recorder::start(
        RecorderConfig::new(dir.path()),
        SessionInfo {
            rig: "desk".into(),
            ..Default::default()
        },
    )
    .unwrap();
    let records = traffic(50);
    for r in records.iter().cloned() {
        rec.push(r);
    }
    let path = rec.finish().unwrap().files[0].path.clone();
    let csv_path = dir.path().join("vs.csv");
    let report = rigsim_logger::export::export_csv(&path, "vehicle/state", &csv_path).unwrap();
    assert_eq!(report.topic, "rigsim/desk/vehicle/state");
    assert_eq!(report.rows, 50);
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(&csv_path)
        .unwrap();
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 52);
    let col = |name: &str| {
        rows[0]
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    assert_eq!(&rows[1][col("velocity_mps[0]")], "m/s");
    assert_eq!(&rows[1][col("corners[1].fz_n")], "N");
    assert_eq!(&rows[1][col("engine_rpm")], "rpm");
    // Row of tick 7: the value the generator put in, read back through JSON and CSV.
    let vs7 = records
        .iter()
        .filter(|r| r.key.ends_with("vehicle/state"))
        .nth(7)
        .map(|r| rigsim_schemas::decode::<rigsim_schemas::VehicleState>(&r.payload).unwrap())
        .unwrap();
    let row = &rows[2 + 7];
    assert_eq!(
        row[col("velocity_mps[0]")].parse::<f64>().unwrap(),
        vs7.velocity_mps[0]
    );
    assert_eq!(row[col("header.seq")].parse::<u64>().unwrap(), 7);
    assert_eq!(
        row[col("log_time_ns")].parse::<u64>().unwrap(),
        1_007_000_000
    );
    // Unknown topic: the error lists what the file has.
    let err = rigsim_logger::export::export_csv(&path, "nope", &csv_path)
        .unwrap_err()
        .to_string();
    assert!(err.contains("rigsim/desk/wheel/state"), "{err}");
}

#[test]
fn a_missing_setup_file_is_refused_with_its_path() {
    let dir = tempfile::tempdir().unwrap();
    let info = SessionInfo {
        rig: "desk".into(),
        setup_files: vec![dir.path().join("gone.toml")],
        ..Default::default()
    };
    let err = Recorder::start(RecorderConfig::new(dir.path()), info)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("gone.toml") && err.contains("setup"), "{err}");
}

#[test]
fn latency_recording_keeps_one_sample_per_record_from_its_receive_time() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = RecorderConfig::new(dir.path());
    cfg.record_latency = true;
    let rec = Recorder::start(cfg, session(dir.path())).unwrap();
    let records = traffic(100);
    for mut r in records.clone() {
        r.received_mono_ns = rigsim_bus::mono_now_ns();
        assert!(rec.push(r));
    }
    let summary = rec.finish().unwrap();
    // One sample per record, and none negative: each is "handed to the writer" minus "pushed"
    // on the same monotonic clock (no timing is asserted beyond causality).
    assert_eq!(summary.latencies_ns.len(), records.len());
    assert!(
        summary.latencies_ns.iter().all(|&l| l >= 0),
        "{:?}",
        summary.latencies_ns
    );
}

#[test]
fn a_filling_queue_wakes_the_writer_before_its_poll() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = RecorderConfig::new(dir.path().join("logs"));
    // A writer that would otherwise sleep a minute between passes.
    cfg.poll_interval = Duration::from_secs(60);
    cfg.flush_interval = Duration::from_secs(60);
    cfg.stats_interval = Duration::from_secs(60);
    cfg.queue_capacity = 400;
    let rec = Recorder::start(cfg, session(dir.path())).unwrap();
    // Let the writer finish its first (empty) pass and go to sleep.
    std::thread::sleep(Duration::from_millis(300));
    let records = traffic(200);
    // Past a quarter of the queue (100 records) the writer is woken at once. 20 s is far longer
    // than any stall of this VM and far shorter than the 60 s poll, so only the wake-up can get
    // the records written in time. Only the first 100 are certain: if the writer empties the
    // queue before the last 20 are pushed, those 20 (under a quarter) wait for its next poll.
    for r in &records[..120] {
        assert!(rec.push(r.clone()));
    }
    let until = std::time::Instant::now() + Duration::from_secs(20);
    while rec.counters().written < 100 && std::time::Instant::now() < until {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(
        rec.counters().written >= 100,
        "the writer was not woken by a quarter-full queue: {} written",
        rec.counters().written
    );
    assert_eq!(rec.counters().dropped, 0);
    rec.finish().unwrap();
}

/// Everything queued when a flush falls due is on disk after that flush: a writer killed
/// afterwards loses none of it. (Before the fix a pass that woke at the flush time flushed only
/// its first 64 records; the rest waited a whole flush interval more.)
#[test]
fn records_queued_before_a_flush_are_on_disk_after_it() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = RecorderConfig::new(dir.path().join("logs"));
    // Flushes at about 1 s, 2 s, ...; the poll is the flush, as in the node.
    cfg.flush_interval = Duration::from_secs(1);
    cfg.poll_interval = Duration::from_secs(1);
    cfg.stats_interval = Duration::from_secs(60);
    let started = std::time::Instant::now();
    let rec = Recorder::start(cfg, session(dir.path())).unwrap();
    // 1 000 records, far under the quarter-full wake-up (32 768), queued while the writer sleeps
    // towards its first flush.
    std::thread::sleep(Duration::from_millis(100));
    let records = traffic(250);
    let pushed = records.len();
    let keys: std::collections::BTreeSet<String> = records.iter().map(|r| r.key.clone()).collect();
    assert!(pushed > 64, "more records than one counting batch");
    for r in records {
        assert!(rec.push(r));
    }
    // Read the open file half-way between the first flush (~1 s) and the second (~2 s): 0.5 s
    // of margin either side for a stall of this VM.
    std::thread::sleep(Duration::from_millis(1500).saturating_sub(started.elapsed()));
    // What a killed writer's file holds now: recovered (complete chunks only) into a copy.
    let copy = dir.path().join("now.mcap");
    rigsim_logger::recover::recover(&rec.current_file(), Some(&copy)).unwrap();
    let bytes = std::fs::read(&copy).unwrap();
    let on_disk = mcap::MessageStream::new(&bytes)
        .unwrap()
        .filter(|m| keys.contains(&m.as_ref().unwrap().channel.topic))
        .count();
    assert!(
        started.elapsed() < Duration::from_millis(1900),
        "the test itself was stalled past the second flush; nothing shown"
    );
    assert_eq!(on_disk, pushed, "records on disk after the first flush");
    rec.finish().unwrap();
}
