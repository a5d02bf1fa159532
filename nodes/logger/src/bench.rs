//! The logger benchmark: one code path for `rigsim bench logger` and
//! `cargo bench -p rigsim-logger`. It measures the [`Recorder`] (queue + writer thread + MCAP
//! file) without the bus, so the figures are the logger's own:
//!
//! 1. **Writer throughput** [messages/s] per chunk compression, for the rig's message mix and
//!    for ≈300-byte `BenchProbe` envelopes: N records are queued (queue as long as N, so nothing
//!    can drop) and the clock runs from the first push until the file is closed. The CPU time
//!    per message (getrusage of the whole process over the run) gives the rate one core would
//!    sustain if the machine were not shared.
//! 2. **Sustained rate**: 300-byte probes paced at 80 % of the measured zstd probe rate with
//!    the default queue, in 1 ms batches like the bus delivers them, then 60, 40, 20 % until a
//!    run drops nothing: the rate the writer sustains *with zero drops* (the figure the
//!    ≥ 200 000 msg/s target is checked against), to 20 % resolution.
//! 3. **Rig load** (4 101 messages/s, real time): CPU share of one core, split into the writer
//!    thread and the producing thread (which stands in for the bus callback), and the
//!    **queue-to-file latency** of every record: from the push to the moment the writer handed
//!    it to the MCAP writer (the writer then ends the chunk and hands it to the OS in the same
//!    pass). Its median is about half the writer's poll interval by design.
//! 4. **Per-message write cost**: the duration of each [`LogFile::write`] call (JSON encoding,
//!    chunk buffering, and for the call that closes a chunk, its compression), p50/p99/max.
//!
//! Wall-clock figures depend on the machine's load; the load average is printed with them.

use crate::synthetic::{RigTraffic, MESSAGES_PER_SECOND};
use crate::{
    ChunkCompression, LogFile, LogRecord, Recorder, RecorderConfig, SessionInfo,
    DEFAULT_QUEUE_CAPACITY,
};
use anyhow::{ensure, Context, Result};
use rigsim_bus::ticker::percentile;
use std::io::Write;
use std::time::{Duration, Instant, SystemTime};

/// Targets of issue 9.
pub const TARGET_MSGS_PER_S: f64 = 200_000.0;
/// CPU share of one core at rig load [%].
pub const TARGET_CPU_PERCENT: f64 = 5.0;

/// How long each part runs.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// Rig-mix ticks for the throughput runs (1 tick = 1 ms of rig traffic = 4.1 records).
    pub throughput_ticks: u64,
    /// Probe records for the throughput runs.
    pub probe_messages: usize,
    /// Length of the paced 80 % check [s].
    pub paced_seconds: f64,
    /// Length of the rig-load run [s].
    pub rig_seconds: f64,
    /// Compressions to measure (the paced and rig-load parts use zstd, the node's default).
    pub compressions: Vec<ChunkCompression>,
}

impl BenchOptions {
    /// The full benchmark: about 25 s on a quiet 2-core machine.
    pub fn full() -> Self {
        Self {
            throughput_ticks: 50_000, // 50 s of rig traffic = 205 050 records
            probe_messages: 200_000,
            paced_seconds: 3.0,
            rig_seconds: 5.0,
            compressions: vec![
                ChunkCompression::Zstd,
                ChunkCompression::Lz4,
                ChunkCompression::None,
            ],
        }
    }

    /// A smoke run (`cargo test --benches`): every code path, tiny sizes, figures meaningless.
    pub fn quick() -> Self {
        Self {
            throughput_ticks: 200,
            probe_messages: 1000,
            paced_seconds: 0.2,
            rig_seconds: 0.5,
            compressions: vec![ChunkCompression::Zstd],
        }
    }
}

/// CPU time (user + system) of the whole process [s].
pub fn process_cpu_s() -> f64 {
    rusage(libc::RUSAGE_SELF)
}

/// CPU time of the calling thread [s].
pub fn thread_cpu_s() -> f64 {
    rusage(libc::RUSAGE_THREAD)
}

fn rusage(who: libc::c_int) -> f64 {
    // SAFETY: getrusage only writes into the struct we pass; RUSAGE_SELF and RUSAGE_THREAD are
    // valid selectors on Linux.
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(who, &mut ru) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(ru.ru_utime) + tv(ru.ru_stime)
}

/// `ticks` ms of the rig's traffic (every topic at its real rate).
pub fn rig_records(ticks: u64) -> Result<Vec<LogRecord>> {
    Ok(rig_stream(ticks)?.collect())
}

/// The records of [`rig_records`], made one tick at a time as they are taken.
pub fn rig_stream(ticks: u64) -> Result<impl Iterator<Item = LogRecord>> {
    let mut gen = RigTraffic::new("desk")?;
    let mut out = Vec::new();
    Ok((0..ticks).flat_map(move |tick| {
        out.clear();
        gen.tick(tick, 1_000_000_000 + tick as i64 * 1_000_000, &mut out);
        std::mem::take(&mut out)
    }))
}

/// `n` `BenchProbe` envelopes of 300 bytes on one topic.
pub fn probe_records(n: usize) -> Vec<LogRecord> {
    probe_stream(n).collect()
}

/// The records of [`probe_records`], each made as it is taken.
pub fn probe_stream(n: usize) -> impl Iterator<Item = LogRecord> {
    // 300 bytes: the envelope (10) + header varints + length varint + 279 bytes of padding.
    let mut probe = rigsim_schemas::BenchProbe {
        padding: vec![0xa5; 279],
        ..Default::default()
    };
    (0..n).map(move |i| {
        probe.header.seq = i as u64;
        probe.header.sent_mono_ns = 1_000_000_000 + i as i64 * 1000;
        LogRecord {
            key: "rigsim/desk/bench/probe".into(),
            payload: rigsim_schemas::encode(&probe),
            received_mono_ns: 1_000_000_000 + i as i64 * 1000,
        }
    })
}

fn session() -> SessionInfo {
    SessionInfo {
        rig: "desk".into(),
        ..Default::default()
    }
}

fn config(dir: &std::path::Path, compression: ChunkCompression, queue: usize) -> RecorderConfig {
    let mut cfg = RecorderConfig::new(dir);
    cfg.file.compression = compression;
    cfg.queue_capacity = queue;
    cfg
}

/// One throughput run.
#[derive(Debug, Clone, Copy)]
pub struct Throughput {
    /// Records written per wall-clock second [messages/s].
    pub msgs_per_s: f64,
    /// Process CPU time per record [s].
    pub cpu_s_per_msg: f64,
    /// File size per record [bytes].
    pub bytes_per_msg: f64,
}

/// Queues every record at once (queue as long as the input) and times until the file is closed.
pub fn throughput(records: Vec<LogRecord>, compression: ChunkCompression) -> Result<Throughput> {
    let dir = tempfile::tempdir()?;
    let n = records.len();
    let rec = Recorder::start(config(dir.path(), compression, n), session())?;
    let cpu0 = process_cpu_s();
    let t0 = Instant::now();
    for r in records {
        ensure!(
            rec.push(r),
            "a record was dropped with a queue as long as the run"
        );
    }
    let summary = rec.finish()?;
    let dt = t0.elapsed().as_secs_f64();
    let cpu = process_cpu_s() - cpu0;
    ensure!(summary.dropped.is_empty(), "dropped {:?}", summary.dropped);
    Ok(Throughput {
        msgs_per_s: n as f64 / dt,
        cpu_s_per_msg: cpu / n as f64,
        bytes_per_msg: summary.files[0].bytes as f64 / n as f64,
    })
}

/// One paced run.
#[derive(Debug, Clone)]
pub struct Paced {
    /// Records pushed.
    pub pushed: u64,
    /// Records dropped (queue full).
    pub dropped: u64,
    /// Length of the pacing loop [s] (longer than asked when the machine held the producer up).
    pub paced_s: f64,
    /// Until the writer had written everything and closed the file [s]; the CPU window.
    pub elapsed_s: f64,
    /// CPU time of the whole process over the run [s].
    pub process_cpu_s: f64,
    /// CPU time of the producing thread (making the records, pacing loop, push calls) [s].
    pub producer_cpu_s: f64,
    /// Per record: push to handed to the MCAP writer [ns].
    pub latencies_ns: Vec<i64>,
}

impl Paced {
    /// Rate actually pushed [messages/s]: below the one asked for if the producer fell behind.
    pub fn achieved_msgs_per_s(&self) -> f64 {
        self.pushed as f64 / self.paced_s
    }
}

/// Pushes `records` at `rate` [messages/s] in 1 ms batches with the default queue, each stamped
/// `received_mono_ns` = its push time.
///
/// The records are made as they are pushed (pass a lazy iterator), as the bus callback makes
/// them: records made all at once beforehand are cold in the cache by the time the writer
/// reads and frees them, which measured the writer thread at 4.0 % of a core at rig load
/// against 1.5 % in a real logger process (perf: a quarter of its time in `free`).
pub fn paced(
    records: impl Iterator<Item = LogRecord>,
    rate: f64,
    compression: ChunkCompression,
) -> Result<Paced> {
    let dir = tempfile::tempdir()?;
    let mut cfg = config(dir.path(), compression, DEFAULT_QUEUE_CAPACITY);
    cfg.record_latency = true;
    let rec = Recorder::start(cfg, session())?;
    let per_ms = (rate / 1000.0).max(1.0);
    let mut it = records.peekable();
    let cpu0 = process_cpu_s();
    let own0 = thread_cpu_s();
    let t0 = Instant::now();
    let mut credit = 0.0f64;
    let mut pushed = 0u64;
    for ms in 1u64.. {
        if it.peek().is_none() {
            break;
        }
        credit += per_ms;
        while credit >= 1.0 {
            let Some(mut r) = it.next() else { break };
            r.received_mono_ns = rigsim_bus::mono_now_ns();
            rec.push(r);
            pushed += 1;
            credit -= 1.0;
        }
        let due = t0 + Duration::from_millis(ms);
        if let Some(w) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(w);
        }
    }
    let producer_cpu_s = thread_cpu_s() - own0;
    let paced_s = t0.elapsed().as_secs_f64();
    let summary = rec.finish()?;
    Ok(Paced {
        pushed,
        dropped: summary.dropped.values().sum(),
        paced_s,
        elapsed_s: t0.elapsed().as_secs_f64(),
        process_cpu_s: process_cpu_s() - cpu0,
        producer_cpu_s,
        latencies_ns: summary.latencies_ns,
    })
}

/// Duration of each [`LogFile::write`] call over `records`, in one file, no queue [ns].
pub fn write_call_ns(records: &[LogRecord], compression: ChunkCompression) -> Result<Vec<f64>> {
    let dir = tempfile::tempdir()?;
    let options = crate::FileOptions {
        compression,
        ..Default::default()
    };
    let mut file = LogFile::create(
        &dir.path().join("bench.mcap"),
        &options,
        &session(),
        &[],
        0,
        SystemTime::now(),
    )?;
    let mut out = Vec::with_capacity(records.len());
    for r in records {
        let t = Instant::now();
        file.write(r)?;
        out.push(t.elapsed().as_nanos() as f64);
    }
    file.finish(&Default::default())?;
    Ok(out)
}

/// The headline figures of a run.
#[derive(Debug, Clone)]
pub struct BenchReport {
    /// zstd rig-mix writer throughput [messages/s].
    pub zstd_rig_msgs_per_s: f64,
    /// zstd 300-byte probe writer throughput [messages/s].
    pub zstd_probe_msgs_per_s: f64,
    /// Highest rate of 300-byte probes pushed with zero drops (paced at 80, 60, 40 or 20 % of
    /// the probe throughput; the rate actually pushed) [messages/s]; None if even 20 % dropped.
    pub sustained_msgs_per_s: Option<f64>,
    /// Process CPU at rig load [% of one core].
    pub rig_cpu_percent: f64,
    /// Writer thread alone at rig load [% of one core].
    pub rig_writer_cpu_percent: f64,
    /// Drops at rig load.
    pub rig_dropped: u64,
    /// Queue-to-file latency at rig load, p50 and p99 [µs].
    pub rig_latency_p50_us: f64,
    pub rig_latency_p99_us: f64,
    /// Per-message write cost (rig mix, zstd), p50 and p99 [µs].
    pub write_p50_us: f64,
    pub write_p99_us: f64,
}

/// The 1, 5 and 15 min load averages, as /proc/loadavg gives them.
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .unwrap_or_default()
        .split_whitespace()
        .take(3)
        .collect::<Vec<_>>()
        .join(" ")
}

/// Runs every part and prints the figures to `out`.
pub fn run(opts: &BenchOptions, out: &mut dyn Write) -> Result<BenchReport> {
    let rig = rig_records(opts.throughput_ticks)?;
    ensure!(!rig.is_empty(), "no rig traffic to measure");
    let mean_len = rig.iter().map(|r| r.payload.len()).sum::<usize>() as f64 / rig.len() as f64;
    writeln!(
        out,
        "logger benchmark (load average {}): rig mix {} records, mean envelope {mean_len:.0} bytes; probe {} records of {} bytes",
        load_average(),
        rig.len(),
        opts.probe_messages,
        probe_records(1)[0].payload.len()
    )?;
    writeln!(
        out,
        "1. writer throughput, everything queued at once (no drop possible)"
    )?;
    let mut zstd = None;
    for &c in &opts.compressions {
        let r = throughput(rig.clone(), c).with_context(|| format!("{c:?} rig mix"))?;
        let p = throughput(probe_records(opts.probe_messages), c)
            .with_context(|| format!("{c:?} probe"))?;
        writeln!(
            out,
            "   {:<5} rig mix {:>8.0} msg/s wall ({:.2} µs CPU/msg = {:>8.0} msg/s per core; {:.1} bytes/msg in the file)\n         \
             probe   {:>8.0} msg/s wall ({:.2} µs CPU/msg = {:>8.0} msg/s per core; {:.1} bytes/msg)",
            format!("{c:?}"),
            r.msgs_per_s,
            r.cpu_s_per_msg * 1e6,
            1.0 / r.cpu_s_per_msg,
            r.bytes_per_msg,
            p.msgs_per_s,
            p.cpu_s_per_msg * 1e6,
            1.0 / p.cpu_s_per_msg,
            p.bytes_per_msg,
        )?;
        if c == ChunkCompression::Zstd {
            zstd = Some((r, p));
        }
    }
    let (zr, zp) = match zstd {
        Some(z) => z,
        None => (
            throughput(rig.clone(), ChunkCompression::Zstd)?,
            throughput(probe_records(opts.probe_messages), ChunkCompression::Zstd)?,
        ),
    };

    writeln!(
        out,
        "2. sustained: 300-byte probes paced in 1 ms batches, default queue of {DEFAULT_QUEUE_CAPACITY}, stepping down from 80 % of the zstd probe rate until nothing drops"
    )?;
    let mut sustained = None;
    for percent in [80.0, 60.0, 40.0, 20.0] {
        let rate = percent / 100.0 * zp.msgs_per_s;
        let n = (rate * opts.paced_seconds) as usize;
        let p = paced(probe_stream(n), rate, ChunkCompression::Zstd)?;
        // What was pushed, not what was asked: a producer held up by the machine pushes less.
        let achieved = p.achieved_msgs_per_s().min(rate);
        writeln!(
            out,
            "   {percent:.0} % = {rate:.0} msg/s asked, {achieved:.0} msg/s pushed for {:.1} s (written and closed after {:.1} s): {} dropped",
            p.paced_s, p.elapsed_s, p.dropped
        )?;
        if p.dropped == 0 {
            sustained = Some(achieved);
            break;
        }
    }

    let recs = rig_stream((opts.rig_seconds * 1000.0) as u64)?;
    let rl = paced(recs, MESSAGES_PER_SECOND as f64, ChunkCompression::Zstd)?;
    let lat_us: Vec<f64> = rl.latencies_ns.iter().map(|&n| n as f64 / 1e3).collect();
    let cpu_pct = 100.0 * rl.process_cpu_s / rl.elapsed_s;
    let writer_pct = 100.0 * (rl.process_cpu_s - rl.producer_cpu_s) / rl.elapsed_s;
    writeln!(
        out,
        "3. rig load {MESSAGES_PER_SECOND} msg/s (zstd) for {:.1} s (CPU window until closed: {:.1} s): {} dropped\n   \
         CPU {cpu_pct:.2} % of one core = writer thread {writer_pct:.2} % + producing thread (makes each record as it pushes it, 1 ms pacing loop; stands in for the bus callback) {:.2} %\n   \
         queue-to-file latency (push → handed to the MCAP writer): p50 {:.0} µs, p99 {:.0} µs, max {:.0} µs over {} records (writer polls every {} ms and ends a chunk every 500 ms)",
        rl.paced_s,
        rl.elapsed_s,
        rl.dropped,
        100.0 * rl.producer_cpu_s / rl.elapsed_s,
        percentile(&lat_us, 50.0),
        percentile(&lat_us, 99.0),
        percentile(&lat_us, 100.0),
        lat_us.len(),
        RecorderConfig::new(".").poll_interval.as_millis()
    )?;

    let calls = write_call_ns(&rig, ChunkCompression::Zstd)?;
    let calls_us: Vec<f64> = calls.iter().map(|n| n / 1e3).collect();
    writeln!(
        out,
        "4. per-message write cost (LogFile::write, rig mix, zstd, {} calls): p50 {:.2} µs, p99 {:.2} µs, max {:.0} µs (the slowest calls end a 4 MiB chunk: compression and the write to the OS; on a shared VM also any stall of the thread)",
        calls_us.len(),
        percentile(&calls_us, 50.0),
        percentile(&calls_us, 99.0),
        percentile(&calls_us, 100.0)
    )?;
    let report = BenchReport {
        zstd_rig_msgs_per_s: zr.msgs_per_s,
        zstd_probe_msgs_per_s: zp.msgs_per_s,
        sustained_msgs_per_s: sustained,
        rig_cpu_percent: cpu_pct,
        rig_writer_cpu_percent: writer_pct,
        rig_dropped: rl.dropped,
        rig_latency_p50_us: percentile(&lat_us, 50.0),
        rig_latency_p99_us: percentile(&lat_us, 99.0),
        write_p50_us: percentile(&calls_us, 50.0),
        write_p99_us: percentile(&calls_us, 99.0),
    };
    let verdict = |ok: bool| if ok { "met" } else { "NOT met" };
    writeln!(
        out,
        "targets (issue 9): >= {TARGET_MSGS_PER_S:.0} msg/s of 300-byte messages sustained with zero drops: {}, {}; \
         < {TARGET_CPU_PERCENT} % of one core at rig load: the writer thread alone {writer_pct:.2} %, {} (the whole logger process, bus receive included, is part 5 of `rigsim bench logger`; this process's 1 kHz stand-in producer is not part of a logger)",
        sustained.map_or("none of the rates tried".to_string(), |r| format!("{r:.0} msg/s")),
        verdict(sustained.is_some_and(|r| r >= TARGET_MSGS_PER_S)),
        verdict(writer_pct < TARGET_CPU_PERCENT && report.rig_dropped == 0),
    )?;
    writeln!(out, "(load average after the run: {})", load_average())?;
    Ok(report)
}
