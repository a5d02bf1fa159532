//! The recorder: a bounded queue in front of a writer thread that owns the current
//! [`LogFile`], flushes it periodically and rotates it by size or age.
//!
//! [`Recorder::push`] never blocks: when the queue is full the record is dropped and counted
//! against its topic. The default queue holds [`DEFAULT_QUEUE_CAPACITY`] records, about 32 s of
//! the rig's ~4 000 messages/s, so a writer paused by the virtual machine or a slow disk for a
//! few seconds loses nothing.

use crate::log_file::{FileOptions, FileSummary, LogFile, LogFileError};
use crate::naming::{file_name, unused_path};
use crate::session::{load_attachments, AttachError, LoadedAttachment, SessionInfo};
use crate::LogRecord;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TryRecvError, TrySendError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant, SystemTime};

/// Default queue length [records]: 32 s at the rig's 4 000 messages/s, and 0.65 s at the
/// 200 000 messages/s of the throughput target, so that a writer the VM pauses for a few hundred
/// milliseconds at that rate loses nothing (the earlier 32 768 held 0.16 s there). The queue's
/// ring takes 8 MB (a 64-byte slot per record: the record and a sequence stamp) from the start.
pub const DEFAULT_QUEUE_CAPACITY: usize = 131_072;

/// How the recorder writes.
#[derive(Debug, Clone)]
pub struct RecorderConfig {
    /// Directory the files go into (created if missing).
    pub out_dir: PathBuf,
    /// Queue length [records].
    pub queue_capacity: usize,
    /// End the current chunk and flush at least this often. 500 ms bounds the data a crash
    /// loses to well under 1 s.
    pub flush_interval: Duration,
    /// Sleep between queue polls when the queue was empty (cut short by the next flush); a
    /// push that finds the queue a quarter full wakes the writer early, so a fast producer is
    /// not limited to one queue per poll. The default equals the flush interval, so the writer
    /// wakes twice a second, writes what has queued (about 2 000 records at the rig's 4 000
    /// messages/s; a queue of [`DEFAULT_QUEUE_CAPACITY`] covers 64 polls) and ends the chunk at
    /// once: a record reaches the disk at most one poll after it was queued, as it did with a
    /// shorter poll and the same flush, since the file only sees a record at a flush anyway.
    /// The poll is set by CPU, not latency: a thread that sleeps and wakes costs this VM some
    /// 40 µs of CPU each time, and the writer's code and zstd tables are cold after a sleep.
    /// Measured at the rig's load (`rigsim bench logger` part 3, the writer thread, 3
    /// interleaved 20 s runs each): median 3.14 % of a core with 100 ms, 2.36 % with 500 ms.
    pub poll_interval: Duration,
    /// Write a [`crate::LoggerStats`] record at least this often.
    pub stats_interval: Duration,
    /// Start a new file once the current one holds this many bytes.
    pub rotate_bytes: Option<u64>,
    /// Start a new file once the current one is this old.
    pub rotate_after: Option<Duration>,
    pub file: FileOptions,
    /// Keep, for every record, the time from its `received_mono_ns` to the moment the writer
    /// handed it to the MCAP writer [ns], in [`RecorderSummary::latencies_ns`] (benchmarks; the
    /// node leaves it off: 8 bytes per message).
    pub record_latency: bool,
}

impl RecorderConfig {
    pub fn new(out_dir: impl Into<PathBuf>) -> Self {
        Self {
            out_dir: out_dir.into(),
            queue_capacity: DEFAULT_QUEUE_CAPACITY,
            flush_interval: Duration::from_millis(500),
            poll_interval: Duration::from_millis(500),
            stats_interval: Duration::from_secs(1),
            rotate_bytes: None,
            rotate_after: None,
            file: FileOptions::default(),
            record_latency: false,
        }
    }
}

/// Why the recorder failed.
#[derive(Debug, thiserror::Error)]
pub enum RecorderError {
    #[error("cannot create the log directory {path}: {source}")]
    Dir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Attach(#[from] AttachError),
    #[error(transparent)]
    File(#[from] LogFileError),
    #[error("the writer thread panicked")]
    Panicked,
}

/// State shared by the pushing side and the writer thread.
#[derive(Default)]
struct Shared {
    /// Records dropped because the queue was full, per topic, since start.
    dropped: Mutex<BTreeMap<String, u64>>,
    dropped_total: AtomicU64,
    /// Payloads the decoder refused, per topic, since start (the writer thread counts them).
    undecodable: Mutex<BTreeMap<String, u64>>,
    pushed: AtomicU64,
    written: AtomicU64,
    current_file: Mutex<PathBuf>,
    failure: Mutex<Option<String>>,
}

impl Shared {
    fn count_drop(&self, key: &str) {
        self.dropped_total.fetch_add(1, Ordering::Relaxed);
        let mut d = self.dropped.lock().unwrap_or_else(|p| p.into_inner());
        match d.get_mut(key) {
            Some(n) => *n += 1,
            None => {
                d.insert(key.to_string(), 1);
            }
        }
    }
    fn count_undecodable(&self, key: &str) {
        let mut u = self.undecodable.lock().unwrap_or_else(|p| p.into_inner());
        match u.get_mut(key) {
            Some(n) => *n += 1,
            None => {
                u.insert(key.to_string(), 1);
            }
        }
    }
    fn dropped_snapshot(&self) -> BTreeMap<String, u64> {
        self.dropped
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
    }
}

/// Counters of a running recorder.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RecorderCounters {
    /// Records accepted into the queue.
    pub pushed: u64,
    /// Records written to a file (decoded or as undecodable).
    pub written: u64,
    /// Records dropped, queue full, total.
    pub dropped: u64,
}

/// Everything a finished recorder wrote.
#[derive(Debug, Clone, Default)]
pub struct RecorderSummary {
    /// One entry per file, in order.
    pub files: Vec<FileSummary>,
    /// Records dropped (queue full) per topic over the whole session.
    pub dropped: BTreeMap<String, u64>,
    /// With [`RecorderConfig::record_latency`]: per record, in write order, receive time to
    /// handed to the MCAP writer [ns]. Empty otherwise.
    pub latencies_ns: Vec<i64>,
}

/// Records to MCAP on a thread of its own.
pub struct Recorder {
    tx: Option<SyncSender<LogRecord>>,
    shared: Arc<Shared>,
    thread: Option<JoinHandle<Result<RecorderSummary, RecorderError>>>,
    /// The writer, to wake it early ([`Recorder::push`]).
    writer: std::thread::Thread,
    /// Queued records at which a push wakes the writer instead of waiting for its next poll:
    /// a quarter of the queue.
    wake_writer_at: u64,
}

/// Per-topic difference `now − base`, leaving out zeros.
fn diff(now: &BTreeMap<String, u64>, base: &BTreeMap<String, u64>) -> BTreeMap<String, u64> {
    now.iter()
        .filter_map(|(k, &n)| {
            let d = n - base.get(k).copied().unwrap_or(0);
            (d > 0).then(|| (k.clone(), d))
        })
        .collect()
}

struct Opener {
    config: RecorderConfig,
    session: SessionInfo,
    attachments: Vec<LoadedAttachment>,
    next_index: u32,
}

impl Opener {
    fn open(&mut self) -> Result<LogFile, LogFileError> {
        let now = SystemTime::now();
        let name = file_name(&self.session.rig, now, &self.session.setup_for_name());
        let path = unused_path(&self.config.out_dir, &name);
        let f = LogFile::create(
            &path,
            &self.config.file,
            &self.session,
            &self.attachments,
            self.next_index,
            now,
        )?;
        self.next_index += 1;
        Ok(f)
    }
}

impl Recorder {
    /// Reads the attachments, opens the first file (so a bad directory or a missing setup file
    /// is an error here, not later on the thread) and starts the writer thread.
    pub fn start(config: RecorderConfig, session: SessionInfo) -> Result<Recorder, RecorderError> {
        std::fs::create_dir_all(&config.out_dir).map_err(|source| RecorderError::Dir {
            path: config.out_dir.clone(),
            source,
        })?;
        let attachments = load_attachments(&session)?;
        let (tx, rx) = sync_channel(config.queue_capacity.max(1));
        let wake_writer_at = (config.queue_capacity as u64 / 4).max(1);
        let shared = Arc::new(Shared::default());
        let mut opener = Opener {
            config,
            session,
            attachments,
            next_index: 0,
        };
        let first = opener.open()?;
        *shared.current_file.lock().unwrap() = first.path().to_path_buf();
        let thread_shared = shared.clone();
        let thread = std::thread::Builder::new()
            .name("rigsim-logger-writer".into())
            .spawn(move || {
                let r = writer_loop(rx, first, opener, &thread_shared);
                if let Err(e) = &r {
                    tracing::error!("logger writer stopped: {e}");
                    *thread_shared
                        .failure
                        .lock()
                        .unwrap_or_else(|p| p.into_inner()) = Some(e.to_string());
                }
                r
            })
            .expect("spawning a thread");
        Ok(Recorder {
            tx: Some(tx),
            shared,
            writer: thread.thread().clone(),
            thread: Some(thread),
            wake_writer_at,
        })
    }

    /// Queues a record; never blocks. Returns false when it was dropped (queue full, or the
    /// writer has failed), in which case it is counted against its topic.
    pub fn push(&self, rec: LogRecord) -> bool {
        let Some(tx) = &self.tx else { return false };
        match tx.try_send(rec) {
            Ok(()) => {
                let pushed = self.shared.pushed.fetch_add(1, Ordering::Relaxed) + 1;
                // A fast producer fills the queue within one poll interval: wake the writer at a
                // quarter full (`written` lags by < 64 records). At the rig's load the queue
                // never gets there, so the writer keeps sleeping its whole poll.
                if pushed.saturating_sub(self.shared.written.load(Ordering::Relaxed))
                    >= self.wake_writer_at
                {
                    self.writer.unpark();
                }
                true
            }
            Err(TrySendError::Full(rec)) | Err(TrySendError::Disconnected(rec)) => {
                self.shared.count_drop(&rec.key);
                false
            }
        }
    }

    /// Counts `n` records of `key` lost before they reached [`Recorder::push`] (e.g. a full bus
    /// subscription queue), so that they appear in the file's drop counts too.
    pub fn note_dropped(&self, key: &str, n: u64) {
        if n == 0 {
            return;
        }
        self.shared.dropped_total.fetch_add(n, Ordering::Relaxed);
        let mut d = self
            .shared
            .dropped
            .lock()
            .unwrap_or_else(|p| p.into_inner());
        *d.entry(key.to_string()).or_default() += n;
    }

    pub fn counters(&self) -> RecorderCounters {
        RecorderCounters {
            pushed: self.shared.pushed.load(Ordering::Relaxed),
            written: self.shared.written.load(Ordering::Relaxed),
            dropped: self.shared.dropped_total.load(Ordering::Relaxed),
        }
    }

    /// Records dropped (queue full) per topic since start.
    pub fn dropped_by_topic(&self) -> BTreeMap<String, u64> {
        self.shared.dropped_snapshot()
    }

    /// Payloads written as undecodable (not a rigsim envelope, unknown schema or version,
    /// corrupted) per topic since start. Counted by the writer thread, so a record pushed a
    /// moment ago may not be counted yet.
    pub fn undecodable_by_topic(&self) -> BTreeMap<String, u64> {
        self.shared
            .undecodable
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
    }

    /// File being written now.
    pub fn current_file(&self) -> PathBuf {
        self.shared
            .current_file
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
    }

    /// The writer thread's error, once it has stopped on one.
    pub fn failure(&self) -> Option<String> {
        self.shared
            .failure
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
    }

    /// Writes everything still queued, closes the file (summary, footer) and returns totals.
    pub fn finish(mut self) -> Result<RecorderSummary, RecorderError> {
        self.tx = None;
        // Don't wait out the writer's poll: it sees the closed queue when it wakes.
        self.writer.unpark();
        let thread = self.thread.take().expect("finish runs once");
        thread.join().map_err(|_| RecorderError::Panicked)?
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        self.tx = None;
        self.writer.unpark();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn writer_loop(
    rx: Receiver<LogRecord>,
    first: LogFile,
    mut opener: Opener,
    shared: &Shared,
) -> Result<RecorderSummary, RecorderError> {
    let cfg = opener.config.clone();
    let mut file = first;
    let mut opened_at = Instant::now();
    let mut dropped_at_open = BTreeMap::new();
    let mut next_flush = Instant::now() + cfg.flush_interval;
    let mut next_stats = Instant::now() + cfg.stats_interval;
    let mut summary = RecorderSummary::default();
    loop {
        // Poll rather than wake per record: at the rig's 4 000 messages/s a wake-up per message
        // costs more CPU than writing it. Everything queued is written, then the thread sleeps
        // for `poll_interval` (or until the next flush, or a push wakes it at a quarter-full
        // queue); a full queue is emptied without sleeping.
        let mut disconnected = false;
        let mut n = 0usize;
        // A pass may stop early for a due flush only once it has written for a quarter of the
        // flush interval (a backlog). Stopping at once, as it did, flushed only the first 64
        // records of a pass that woke at the flush time; the rest reached the disk one flush
        // later, and a SIGKILLed logger lost up to 1.1 s instead of 0.6 s.
        let may_stop_at = Instant::now() + cfg.flush_interval / 4;
        loop {
            match rx.try_recv() {
                Ok(rec) => {
                    if !file.write(&rec)? {
                        shared.count_undecodable(&rec.key);
                    }
                    if cfg.record_latency {
                        summary
                            .latencies_ns
                            .push(rigsim_bus::mono_now_ns() - rec.received_mono_ns);
                    }
                    n += 1;
                    // Count in batches: one atomic add per 64 records.
                    if n.is_multiple_of(64) {
                        shared.written.fetch_add(64, Ordering::Relaxed);
                        let t = Instant::now();
                        if t >= next_flush && t >= may_stop_at {
                            break;
                        }
                    }
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    disconnected = true;
                    break;
                }
            }
        }
        shared.written.fetch_add((n % 64) as u64, Ordering::Relaxed);
        if disconnected {
            break;
        }
        let now = Instant::now();
        if now >= next_stats {
            file.write_stats(&diff(&shared.dropped_snapshot(), &dropped_at_open))?;
            next_stats = now + cfg.stats_interval;
        }
        if now >= next_flush {
            file.flush()?;
            next_flush = now + cfg.flush_interval;
            let too_big = cfg.rotate_bytes.is_some_and(|b| file.bytes_written() >= b);
            let too_old = cfg
                .rotate_after
                .is_some_and(|d| now.duration_since(opened_at) >= d);
            if too_big || too_old {
                let dropped_now = shared.dropped_snapshot();
                let next = opener.open()?;
                *shared
                    .current_file
                    .lock()
                    .unwrap_or_else(|p| p.into_inner()) = next.path().to_path_buf();
                let old = std::mem::replace(&mut file, next);
                summary
                    .files
                    .push(old.finish(&diff(&dropped_now, &dropped_at_open))?);
                dropped_at_open = dropped_now;
                opened_at = now;
            }
        }
        if n < 64 {
            let wait = cfg
                .poll_interval
                .min(next_flush.saturating_duration_since(Instant::now()));
            // Woken early by `Recorder::push` when the queue is a quarter full.
            std::thread::park_timeout(wait);
        }
    }
    let dropped_now = shared.dropped_snapshot();
    summary
        .files
        .push(file.finish(&diff(&dropped_now, &dropped_at_open))?);
    summary.dropped = dropped_now;
    Ok(summary)
}
