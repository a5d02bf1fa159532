//! `rigsim bench logger`: maximum sustained write rate and CPU share at the rig's load.
//!
//! Run: `cargo bench -p rigsim-logger --bench logger`. Prints:
//! 1. writer throughput [messages/s] per chunk compression, for the rig's message mix and for
//!    300-byte `BenchProbe` envelopes: N records are queued (queue as long as N, so nothing can
//!    drop) and the clock runs from the first push until the file is closed;
//! 2. a paced check at 80 % of the measured zstd rate for 3 s with the default queue: drops
//!    must be zero;
//! 3. CPU share of one core at the rig's real load (4 101 messages/s, real time, 5 s), from
//!    getrusage(RUSAGE_SELF) over the window; the records are generated before the window so
//!    only queueing and writing are counted.
//!
//! Targets (issue 9): ≥ 200 000 messages/s; < 5 % of one core at rig load.

use rigsim_logger::synthetic::{RigTraffic, MESSAGES_PER_SECOND};
use rigsim_logger::*;
use std::time::{Duration, Instant};

/// CPU time (user + system) of the process [s].
fn cpu_s() -> f64 {
    rusage(libc::RUSAGE_SELF)
}

/// CPU time of the calling thread [s].
fn thread_cpu_s() -> f64 {
    rusage(libc::RUSAGE_THREAD)
}

fn rusage(who: libc::c_int) -> f64 {
    // SAFETY: getrusage writes into the struct we pass; RUSAGE_SELF/RUSAGE_THREAD are valid.
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(who, &mut ru) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(ru.ru_utime) + tv(ru.ru_stime)
}

fn rig_records(ticks: u64) -> Vec<LogRecord> {
    let mut gen = RigTraffic::new("desk").unwrap();
    let mut out = Vec::new();
    for tick in 0..ticks {
        gen.tick(tick, 1_000_000_000 + tick as i64 * 1_000_000, &mut out);
    }
    out
}

fn probe_records(n: usize) -> Vec<LogRecord> {
    // 300-byte envelope: 10 envelope + 4×(varint ≤ 9) header + length varint + padding.
    let mut probe = rigsim_schemas::BenchProbe {
        padding: vec![0xa5; 279],
        ..Default::default()
    };
    (0..n)
        .map(|i| {
            probe.header.seq = i as u64;
            probe.header.sent_mono_ns = 1_000_000_000 + i as i64 * 1000;
            LogRecord {
                key: "rigsim/desk/bench/probe".into(),
                payload: rigsim_schemas::encode(&probe),
                received_mono_ns: 1_000_000_000 + i as i64 * 1000,
            }
        })
        .collect()
}

fn config(dir: &std::path::Path, compression: ChunkCompression, queue: usize) -> RecorderConfig {
    let mut cfg = RecorderConfig::new(dir);
    cfg.file.compression = compression;
    cfg.queue_capacity = queue;
    cfg
}

/// Writer throughput [messages/s], file size [bytes] and process CPU per message [s].
fn throughput(records: Vec<LogRecord>, compression: ChunkCompression) -> (f64, u64, f64) {
    let dir = tempfile::tempdir().unwrap();
    let n = records.len();
    let rec = Recorder::start(
        config(dir.path(), compression, n),
        SessionInfo {
            rig: "desk".into(),
            ..Default::default()
        },
    )
    .unwrap();
    let cpu0 = cpu_s();
    let t0 = Instant::now();
    for r in records {
        assert!(rec.push(r));
    }
    let summary = rec.finish().unwrap();
    let dt = t0.elapsed().as_secs_f64();
    let cpu = cpu_s() - cpu0;
    assert!(summary.dropped.is_empty());
    (n as f64 / dt, summary.files[0].bytes, cpu / n as f64)
}

/// Pushes `records` at `rate` [messages/s] in 1 ms batches; returns (dropped, elapsed s,
/// process CPU s, CPU s of this producing thread).
fn paced(
    records: Vec<LogRecord>,
    rate: f64,
    compression: ChunkCompression,
) -> (u64, f64, f64, f64) {
    let dir = tempfile::tempdir().unwrap();
    let rec = Recorder::start(
        config(dir.path(), compression, DEFAULT_QUEUE_CAPACITY),
        SessionInfo {
            rig: "desk".into(),
            ..Default::default()
        },
    )
    .unwrap();
    let per_ms = (rate / 1000.0).max(1.0);
    let mut it = records.into_iter();
    let cpu0 = cpu_s();
    let own0 = thread_cpu_s();
    let t0 = Instant::now();
    let mut sent = 0.0f64;
    for ms in 1u64.. {
        let due = t0 + Duration::from_millis(ms);
        sent += per_ms;
        let mut any = false;
        while (it.len() > 0) && (sent >= 1.0) {
            rec.push(it.next().unwrap());
            sent -= 1.0;
            any = true;
        }
        if !any && it.len() == 0 {
            break;
        }
        if let Some(w) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(w);
        }
    }
    let own = thread_cpu_s() - own0;
    let summary = rec.finish().unwrap();
    let elapsed = t0.elapsed().as_secs_f64();
    let cpu = cpu_s() - cpu0;
    (summary.dropped.values().sum(), elapsed, cpu, own)
}

fn main() {
    // `cargo bench` passes --bench; `cargo test --benches` passes nothing special: keep it short then.
    let quick = !std::env::args().any(|a| a == "--bench");
    let rig_ticks = if quick { 200 } else { 50_000 }; // 50 s of rig traffic = 205 050 records
    let rig = rig_records(rig_ticks);
    let mean_len = rig.iter().map(|r| r.payload.len()).sum::<usize>() as f64 / rig.len() as f64;
    println!(
        "logger benchmark (rig mix: mean envelope {mean_len:.0} bytes; probe: {} bytes)",
        probe_records(1)[0].payload.len()
    );
    let mut zstd_rate = 0.0;
    for c in [
        ChunkCompression::Zstd,
        ChunkCompression::Lz4,
        ChunkCompression::None,
    ] {
        let (r_rig, bytes, cpu_rig) = throughput(rig.clone(), c);
        let (r_probe, _, cpu_probe) =
            throughput(probe_records(if quick { 1000 } else { 200_000 }), c);
        println!(
            "  {c:?}: rig mix {:>7.0} msg/s wall ({:.2} µs CPU/msg = {:>7.0} msg/s per core; {:.1} bytes/msg in the file); \
             300-byte probe {:>7.0} msg/s wall ({:.2} µs CPU/msg = {:>7.0} msg/s per core)",
            r_rig,
            cpu_rig * 1e6,
            1.0 / cpu_rig,
            bytes as f64 / rig.len() as f64,
            r_probe,
            cpu_probe * 1e6,
            1.0 / cpu_probe
        );
        if c == ChunkCompression::Zstd {
            zstd_rate = r_rig;
        }
    }
    let secs = if quick { 0.2 } else { 3.0 };
    let rate = 0.8 * zstd_rate;
    let n = (rate * secs) as usize;
    let recs: Vec<LogRecord> = rig.iter().cycle().take(n).cloned().collect();
    let (dropped, elapsed, _, _) = paced(recs, rate, ChunkCompression::Zstd);
    println!("  paced at {rate:.0} msg/s (80 % of zstd) for {elapsed:.1} s: {dropped} dropped");

    let rig_secs = if quick { 0.5 } else { 5.0 };
    let recs = rig_records((rig_secs * 1000.0) as u64);
    let (dropped, elapsed, cpu, producer) =
        paced(recs, MESSAGES_PER_SECOND as f64, ChunkCompression::Zstd);
    println!(
        "  rig load {MESSAGES_PER_SECOND} msg/s for {elapsed:.1} s: process CPU {:.2} % of one core = \
         writer thread {:.2} % + producing thread (1 ms pacing loop and push calls, stands in for the bus) {:.2} %; {dropped} dropped",
        100.0 * cpu / elapsed,
        100.0 * (cpu - producer) / elapsed,
        100.0 * producer / elapsed
    );
    println!(
        "  (wall-clock rates depend on the machine's load: load average {})",
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .split_whitespace()
            .next()
            .unwrap_or("?")
    );
    println!("  targets: >= 200000 msg/s, < 5 % of one core at rig load");
}
