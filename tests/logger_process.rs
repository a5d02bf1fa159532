//! The logger as a user runs it (issue 16, item 7): the real logger process (`rigsim node
//! logger`, the same code as `rigsim-logger`) records rig traffic over the bus; Python's `mcap`
//! reader (an independent implementation) reads its file and python-jsonschema validates every
//! JSON message (nodes/logger/tests/py/check_mcap.py); a logger killed with SIGKILL leaves a file
//! that `rigsim log recover` makes readable, losing less than a second; and every session
//! records the commit the logger was built from and the launch file that started it.

mod common;
use common::*;
use rigsim_logger::synthetic::RigTraffic;
use rigsim_logger::{
    LogRecord, MESSAGE_ENCODING_RAW, RAW_TOPIC_PREFIX, SESSION_METADATA, STATS_TOPIC,
    UNDECODABLE_TOPIC,
};
use rigsim_schemas::registry::decode_any;
use serde_json::json;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// Starts `rigsim node logger` on the test hub's rig, writing into `dir`, and waits until it
/// records.
fn start_logger(hub: &rigsim_bus::Node, dir: &Path, extra: &[&str]) -> Proc {
    let mut cmd = rigsim();
    cmd.args(["node", "logger", "--out-dir"])
        .arg(dir)
        .args(extra)
        .args(child_bus_args(hub));
    let logger = Proc::spawn(cmd);
    logger
        .wait_line(Duration::from_secs(30), |l| l.starts_with("recording "))
        .expect("the logger starts recording");
    logger
}

/// Publishes recorded-style traffic (envelopes as [`RigTraffic`] makes them) from `hub`, each
/// key with its type's publisher, created on first use.
struct Player<'a> {
    hub: &'a rigsim_bus::Node,
    sinks: HashMap<String, rigsim_logger::replay::Sink>,
    /// Messages published per key, and each key's type name.
    sent: BTreeMap<String, (u64, &'static str)>,
}

impl<'a> Player<'a> {
    fn new(hub: &'a rigsim_bus::Node) -> Self {
        Player {
            hub,
            sinks: HashMap::new(),
            sent: BTreeMap::new(),
        }
    }

    fn play(&mut self, r: &LogRecord) {
        let name = decode_any(&r.payload).unwrap().name;
        let sink = self.sinks.entry(r.key.clone()).or_insert_with(|| {
            rigsim_logger::replay::sink_for(self.hub, name, r.key.clone()).unwrap()
        });
        sink(&r.payload).unwrap();
        self.sent.entry(r.key.clone()).or_insert((0, name)).0 += 1;
    }
}

/// Plays rig traffic in real time (1 ms per tick) from tick `from` until `until` returns true;
/// returns the next tick and the CLOCK_MONOTONIC time of the last one played [ns].
fn play_until(
    player: &mut Player,
    gen: &mut RigTraffic,
    from: u64,
    mut until: impl FnMut(u64) -> bool,
) -> (u64, i64) {
    let start = Instant::now();
    let mut out = Vec::new();
    let mut tick = from;
    let mut last_ns = 0;
    while !until(tick) {
        let due = start + Duration::from_millis(tick - from);
        if let Some(w) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(w);
        }
        last_ns = rigsim_bus::mono_now_ns();
        out.clear();
        gen.tick(tick, last_ns, &mut out);
        for r in &out {
            player.play(r);
        }
        tick += 1;
    }
    (tick, last_ns)
}

/// SIGTERM, then the path in the logger's `wrote PATH` line.
fn stop_logger(mut logger: Proc) -> PathBuf {
    logger.signal(libc::SIGTERM);
    let line = logger
        .wait_line(Duration::from_secs(30), |l| l.starts_with("wrote "))
        .expect("the logger names the file it wrote");
    assert!(logger
        .wait_exit(Duration::from_secs(30))
        .expect("the logger exits")
        .success());
    written_path(&line).unwrap()
}

#[test]
fn python_reads_the_logger_process_file_and_every_message_validates() {
    if !python_with_mcap() {
        return;
    }
    let rig = unique_rig("pyread");
    let hub = hub(&rig);
    let dir = tempfile::tempdir().unwrap();
    let logger = start_logger(&hub, dir.path(), &["--raw"]);
    let mut player = Player::new(&hub);
    let mut gen = RigTraffic::new(&rig).unwrap();
    // 1.5 s of every topic, a SimControl (an enum with data), and a payload that is no message.
    let (_, _) = play_until(&mut player, &mut gen, 0, |t| t >= 1500);
    let control = hub.publisher::<rigsim_schemas::SimControl>().unwrap();
    control
        .put(&mut rigsim_schemas::SimControl {
            header: Default::default(),
            command: rigsim_schemas::SimCommand::LoadSetup {
                path: "vehicles/f312/setup.toml".into(),
            },
        })
        .unwrap();
    let junk = hub
        .publisher_on::<rigsim_schemas::SimControl>(hub.topics().key("junk"))
        .unwrap();
    junk.put_raw(b"junk").unwrap();
    // The logger's own health and the hub's come once a second: let both be recorded.
    std::thread::sleep(Duration::from_millis(1500));
    let path = stop_logger(logger);

    // Which channels the file must have (every topic that was on the bus) and their types;
    // counts are the reader's own business ("at least one", and the summary statistics must
    // agree with what it reads): the 1 kHz topics are best effort.
    let mut channels = serde_json::Map::new();
    let mut topics: BTreeMap<String, &str> = player
        .sent
        .iter()
        .map(|(k, (_, n))| (k.clone(), *n))
        .collect();
    let t = hub.topics();
    topics.insert(t.of::<rigsim_schemas::SimControl>(), "rigsim.SimControl");
    topics.insert(t.health("test-hub"), "rigsim.NodeHealth");
    topics.insert(t.health("logger"), "rigsim.NodeHealth");
    for (topic, schema) in &topics {
        channels.insert(topic.clone(), json!({"schema": schema, "schema_encoding": "jsonschema", "message_encoding": "json", "count": -1}));
        channels.insert(
            format!("{RAW_TOPIC_PREFIX}{topic}"),
            json!({"schema": schema, "schema_encoding": "jsonschema", "message_encoding": MESSAGE_ENCODING_RAW, "count": -1}),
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
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/nodes/logger/tests/py/check_mcap.py"
    );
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
    assert!(stdout.trim_end().ends_with("OK"));
    // Nearly all of the 1 kHz traffic arrived (best effort on loopback).
    let info = rigsim_logger::info::read_info(&path).unwrap();
    let vs = t.of::<rigsim_schemas::VehicleState>();
    let got = info.topics.iter().find(|c| c.topic == vs).unwrap().count;
    assert!(
        got * 10 >= player.sent[&vs].0 * 9,
        "{got} of {}",
        player.sent[&vs].0
    );
}

#[test]
fn a_sigkilled_logger_process_is_recovered_by_the_command_losing_under_1s() {
    if !python_with_mcap() {
        return;
    }
    let rig = unique_rig("kill");
    let hub = hub(&rig);
    let dir = tempfile::tempdir().unwrap();
    let logger = start_logger(&hub, dir.path(), &[]);
    let mut player = Player::new(&hub);
    let mut gen = RigTraffic::new(&rig).unwrap();
    // Kill 2.5 s to 2.9 s into the traffic, a point that differs from run to run (pid), so the
    // kill lands at varying phases of the logger's 100 ms drain and 500 ms flush cycles.
    let kill_after = 2500 + (logger.child.id() as u64 % 400);
    let (_, last_played_ns) = play_until(&mut player, &mut gen, 0, |t| t >= kill_after);
    logger.signal(libc::SIGKILL);
    let killed_ns = rigsim_bus::mono_now_ns();
    let mut logger = logger;
    logger.wait_exit(Duration::from_secs(10)).expect("killed");

    let truncated = rigsim_logger::recover::scan_dir(dir.path()).unwrap();
    assert_eq!(truncated.len(), 1, "{truncated:?}");
    let path = &truncated[0].0;
    assert!(
        python_reads_summary(path).is_err(),
        "a killed logger's file has no summary yet"
    );
    let out = rigsim()
        .args(["log", "recover"])
        .arg(path)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{said}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(said.contains("messages"), "{said}");
    // Now every reader opens it.
    let summary = python_reads_summary(path).unwrap_or_else(|e| panic!("after recover: {e}"));
    eprintln!("recovered: {summary}");
    assert_eq!(
        rigsim_logger::recover::check(path).unwrap(),
        rigsim_logger::recover::FileState::Complete
    );
    // log_time is the logger's receive time on CLOCK_MONOTONIC, the clock of `killed_ns`.
    let bytes = std::fs::read(path).unwrap();
    let last_ns = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic.starts_with(&format!("rigsim/{rig}/")))
        .map(|m| m.log_time as i64)
        .max()
        .expect("recovered messages");
    assert!(last_ns <= killed_ns);
    let lost_s = (last_played_ns - last_ns) as f64 * 1e-9;
    eprintln!(
        "SIGKILL: the last recovered message was received {lost_s:.3} s before the last one sent"
    );
    assert!(lost_s < 1.0, "lost {lost_s:.3} s of traffic");
}

/// The session metadata of a launched rig's log: the commit the logger was built from (not
/// "unknown") and the launch file, attached.
#[test]
fn a_launched_logger_records_the_build_commit_and_the_launch_file() {
    let dir = tempfile::tempdir().unwrap();
    let rig = unique_rig("meta");
    let file = dir.path().join("meta.toml");
    let logs = dir.path().join("logs");
    std::fs::write(
        &file,
        format!(
            "[[node]]\nname = \"logger\"\nnode = \"logger\"\nargs = [\"--out-dir\", {:?}]\n",
            logs.display().to_string()
        ),
    )
    .unwrap();
    let mut launcher = launch_for(&file, &rig, 3);
    let wrote = launcher
        .wait_line(Duration::from_secs(60), |l| {
            l.starts_with("[logger] wrote ")
        })
        .expect("the logger writes its file");
    assert!(launcher
        .wait_exit(Duration::from_secs(30))
        .expect("the launcher exits")
        .success());
    let path = written_path(&wrote).unwrap();
    let info = rigsim_logger::info::read_info(&path).unwrap();
    let session = &info.metadata[SESSION_METADATA];
    // The commit, as git itself names it (when the tests run from a git checkout).
    let head = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    match head {
        Some(head) => assert_eq!(session["git_commit"], head),
        None => eprintln!("not a git checkout: git_commit = {}", session["git_commit"]),
    }
    let launch = std::fs::canonicalize(&file).unwrap();
    assert_eq!(session["launch_file"], launch.display().to_string());
    assert!(
        info.attachments
            .iter()
            .any(|(n, _)| n == "launch/meta.toml"),
        "{:?}",
        info.attachments
    );
}
