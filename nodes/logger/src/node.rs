//! The logger node: every payload of `rigsim/<rig>/**` (or the configured keys) into MCAP.
//!
//! The bus subscription ([`rigsim_bus::RawQueue`]) never blocks zenoh: its callback queues the
//! payload or counts a drop. The main thread moves what is queued into the [`Recorder`] (whose
//! own queue never blocks either) every [`DRAIN_PERIOD`], and once a second copies the drop counts of both
//! queues into the node's [`rigsim_schemas::NodeHealth`] counters and into the file, and the
//! writer's per-topic counts of undecodable payloads into the health counters' `undecodable`
//! (the raw subscription does not decode; the writer does, and writes what it refuses to
//! `rigsim-logger/undecodable`).

use crate::recover::scan_dir;
use crate::{
    ChunkCompression, LogRecord, Recorder, RecorderConfig, SessionInfo, DEFAULT_QUEUE_CAPACITY,
};
use anyhow::Context;
use rigsim_bus::{BusArgs, Node};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::Ordering::Relaxed;
use std::time::{Duration, Instant};

/// How often the main loop drains the bus queues into the recorder, and opens the coalesced
/// sockets ([`crate::rx_coalesce`]): 10 wake-ups a second (each costs this VM ~40 µs of CPU).
/// The bus queues hold seconds of traffic. A message reaches the recorder's queue at most about
/// twice this after it reached the PC (held in the socket until an opening, then queued until
/// the next drain), and the disk at most one writer poll later (500 ms, when the writer also
/// ends the chunk): about 0.7 s, which keeps what a crash loses under 1 s.
pub const DRAIN_PERIOD: Duration = Duration::from_millis(100);

/// The git commit this crate was built from (`build.rs`), "unknown" outside a git checkout.
pub const BUILD_GIT_COMMIT: &str = env!("RIGSIM_BUILD_GIT_COMMIT");

/// Options of `rigsim-logger` / `rigsim node logger`.
#[derive(clap::Args, Clone, Debug)]
pub struct NodeArgs {
    #[command(flatten)]
    pub bus: BusArgs,
    /// Directory for the log files (created if missing).
    #[arg(long, value_name = "DIR", default_value = "logs")]
    pub out_dir: PathBuf,
    /// Key expression to record (repeatable). Default: everything of the rig, `rigsim/<rig>/**`.
    /// A relative one (`vehicle/*`) is taken under `rigsim/<rig>/`.
    #[arg(long = "key", value_name = "KEYEXPR")]
    pub keys: Vec<String>,
    /// Also keep every raw envelope on a `raw/<key>` channel (encoding `rigsim-bincode`) for
    /// bit-exact replay; about doubles the file size.
    #[arg(long)]
    pub raw: bool,
    /// Chunk compression.
    #[arg(long, value_enum, default_value_t = ChunkCompression::Zstd)]
    pub compression: ChunkCompression,
    /// Start a new file after this many MB (10^6 bytes).
    #[arg(long, value_name = "MB")]
    pub rotate_mb: Option<f64>,
    /// Start a new file after this many minutes.
    #[arg(long, value_name = "MIN")]
    pub rotate_minutes: Option<f64>,
    /// Queue length between the bus and the writer [messages]; the default holds 32 s at rig rate.
    #[arg(long, default_value_t = DEFAULT_QUEUE_CAPACITY)]
    pub queue: usize,
    /// Vehicle setup file to attach (repeatable); the first one names the file.
    #[arg(long = "setup", value_name = "FILE")]
    pub setups: Vec<PathBuf>,
    /// Tyre property file to attach (repeatable).
    #[arg(long = "tyre", value_name = "FILE")]
    pub tyres: Vec<PathBuf>,
    /// Launch file to attach.
    #[arg(long, value_name = "FILE")]
    pub launch_file: Option<PathBuf>,
    /// Setup name in the file name (default: the first setup file's stem).
    #[arg(long)]
    pub setup_name: Option<String>,
    /// Git commit written into the session metadata. Default: the commit this logger was built
    /// from (recorded at build time; "unknown" when built outside a git checkout).
    #[arg(long, env = "RIGSIM_GIT_COMMIT", default_value = BUILD_GIT_COMMIT)]
    pub git_commit: String,
    /// Read the bus as each message arrives instead of in batches (see `rx_coalesce`): exact
    /// receive times (`log_time`), at the cost of one wake-up of the logger per incoming batch
    /// (about 1 000 a second per publishing node).
    #[arg(long)]
    pub no_coalesce: bool,
    /// Stop by itself after this many seconds (tests, benchmarks); default: until SIGINT/SIGTERM.
    #[arg(long, value_name = "S")]
    pub duration_s: Option<f64>,
}

/// Runs the logger until shutdown; prints the files written and their per-topic counts.
///
/// Unless `--no-coalesce`, it manages the receive mark of every connected TCP socket of the
/// process ([`crate::rx_coalesce`]), so it must run in a process of its own (as `rigsim node
/// logger` and `rigsim-logger` do): another zenoh session in the same process would get its
/// data up to [`DRAIN_PERIOD`] late.
pub fn run(args: NodeArgs) -> anyhow::Result<()> {
    for (path, reason) in scan_dir(&args.out_dir)? {
        tracing::warn!(
            "truncated log file from an earlier session: {} ({reason}); `rigsim log recover {}` makes it readable",
            path.display(),
            path.display()
        );
        println!("truncated log file found: {} ({reason})", path.display());
    }
    let node = Node::start("logger", &args.bus)?;
    let topics = node.topics().clone();
    let keys: Vec<String> = if args.keys.is_empty() {
        vec![topics.all()]
    } else {
        args.keys.iter().map(|k| topics.user_selector(k)).collect()
    };
    let mut config = RecorderConfig::new(&args.out_dir);
    config.queue_capacity = args.queue;
    config.rotate_bytes = args.rotate_mb.map(|mb| (mb * 1e6) as u64);
    config.rotate_after = args
        .rotate_minutes
        .map(|m| Duration::from_secs_f64(m * 60.0));
    config.file.raw_channels = args.raw;
    config.file.compression = args.compression;
    let now_ns = rigsim_bus::mono_now_ns();
    let unix_ns = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as i64)
        .unwrap_or(0);
    let session = SessionInfo {
        rig: topics.rig().to_string(),
        rigsim_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: args.git_commit.clone(),
        launch_file: args.launch_file.clone(),
        setup_files: args.setups.clone(),
        tyre_files: args.tyres.clone(),
        setup_name: args.setup_name.clone().unwrap_or_default(),
        mono_to_unix_offset_ns: Some(unix_ns - now_ns),
        extra: BTreeMap::from([("keys".to_string(), keys.join(";"))]),
    };
    let recorder = Recorder::start(config, session).context("starting the recorder")?;
    let queues = keys
        .iter()
        .map(|k| node.raw_queue(k, args.queue))
        .collect::<anyhow::Result<Vec<_>>>()?;
    println!(
        "recording {} to {}",
        keys.join(", "),
        recorder.current_file().display()
    );

    let started = Instant::now();
    let stop_at = args
        .duration_s
        .map(|s| started + Duration::from_secs_f64(s));
    let counters = node.counters().clone();
    // Recorder drops already added to the node's counters, and bus drops already given to the
    // recorder, per topic.
    let mut recorder_drops_reported: BTreeMap<String, u64> = BTreeMap::new();
    let mut bus_drops_reported: BTreeMap<String, u64> = BTreeMap::new();
    // Undecodable payloads already added to the node's counters, per topic.
    let mut undecodable_reported: BTreeMap<String, u64> = BTreeMap::new();
    let mut next_report = Instant::now();
    let mut coalescer = (!args.no_coalesce).then(crate::rx_coalesce::RxCoalescer::for_process);
    loop {
        let stopping = !node.running() || stop_at.is_some_and(|t| Instant::now() >= t);
        if stopping {
            // What the sockets still hold goes to the queues before the last drain.
            if let Some(mut c) = coalescer.take() {
                if !c.release(Duration::from_millis(500)) {
                    tracing::warn!("logger: the bus sockets were still not read empty 500 ms after shutdown began");
                }
            }
        }
        let drain = || {
            for q in &queues {
                while let Some(s) = q.try_recv() {
                    recorder.push(LogRecord {
                        key: s.key,
                        payload: s.payload,
                        received_mono_ns: s.received_mono_ns,
                    });
                }
            }
        };
        // The bus's sockets are open to zenoh while the queue is drained (see `rx_coalesce`).
        match &mut coalescer {
            Some(c) => c.open_while(drain),
            None => drain(),
        }
        if stopping || Instant::now() >= next_report {
            next_report += Duration::from_secs(1);
            for (topic, n) in recorder.dropped_by_topic() {
                let before = recorder_drops_reported.get(&topic).copied().unwrap_or(0);
                let bus_given = bus_drops_reported.get(&topic).copied().unwrap_or(0);
                // Part of the recorder's count came from the bus (note_dropped); add only its own.
                let own = n - bus_given;
                if own > before {
                    counters
                        .topic(&topic)
                        .dropped
                        .fetch_add(own - before, Relaxed);
                    recorder_drops_reported.insert(topic, own);
                }
            }
            for c in counters.snapshot() {
                let own = recorder_drops_reported.get(&c.topic).copied().unwrap_or(0);
                let bus = c.dropped.saturating_sub(own);
                let given = bus_drops_reported.get(&c.topic).copied().unwrap_or(0);
                if bus > given {
                    recorder.note_dropped(&c.topic, bus - given);
                    bus_drops_reported.insert(c.topic.clone(), bus);
                }
            }
            for (topic, n) in recorder.undecodable_by_topic() {
                let before = undecodable_reported.get(&topic).copied().unwrap_or(0);
                if n > before {
                    counters
                        .topic(&topic)
                        .undecodable
                        .fetch_add(n - before, Relaxed);
                    undecodable_reported.insert(topic, n);
                }
            }
            let mut warnings = Vec::new();
            let dropped: u64 = counters.snapshot().iter().map(|c| c.dropped).sum();
            if dropped > 0 {
                warnings.push(format!("{dropped} messages dropped by the logger"));
            }
            let undecodable: u64 = undecodable_reported.values().sum();
            if undecodable > 0 {
                warnings.push(format!("{undecodable} undecodable payloads received"));
            }
            if let Some(f) = recorder.failure() {
                warnings.push(format!("logger writer failed: {f}"));
            }
            node.set_warnings(warnings);
        }
        if stopping {
            break;
        }
        std::thread::sleep(DRAIN_PERIOD);
    }
    drop(queues);
    let summary = recorder.finish()?;
    for f in &summary.files {
        println!("wrote {} ({} bytes)", f.path.display(), f.bytes);
        for (topic, n) in &f.written {
            println!("  {topic:<40} {n:>9}");
        }
        let dropped: u64 = f.dropped.values().sum();
        let undecodable: u64 = f.undecodable.values().sum();
        println!("  dropped {dropped}, undecodable {undecodable}");
    }
    Ok(())
}
