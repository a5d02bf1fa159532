//! `rigsim worker`: answers setup-sweep jobs (issue 22 §2) as a zenoh queryable, so a sweep can
//! be spread over a room's PCs. Each job names a vehicle directory (and a lap job a track file
//! under `tracks/`); the worker loads them from its **own disk** (`--vehicles-dir`, default
//! `vehicles`; tracks from its working directory's `tracks/`) and refuses a job whose vehicle-
//! data or track digest differs from its copy's, so no PC answers with other physics than the
//! caller's. It runs
//! the job with the same `rigsim_sweep::run_job` as an in-process sweep.
//!
//! On the bus: a liveliness token `rigsim/<rig>/sweep/worker/<name>/<threads>` (how callers find
//! it and how many jobs to keep in flight on it), and a queryable `rigsim/<rig>/sweep/job/<name>`
//! taking one [`SweepJob`] per query and replying one [`SweepResult`].

use anyhow::{anyhow, Context, Result};
use rigsim_bus::zenoh::Wait;
use rigsim_bus::{BusArgs, Node};
use rigsim_schemas::{codec, SweepJob, SweepReply, SweepResult};
use rigsim_sweep::{run_job, Base, TrackBase};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

#[derive(clap::Args, Debug)]
pub struct WorkerArgs {
    /// Worker name (one key chunk: a-z, 0-9, '-', '_'); default `worker-<host pid>`.
    #[arg(long)]
    pub name: Option<String>,
    /// Directory holding the vehicle directories jobs name (this PC's copy).
    #[arg(long, default_value = "vehicles")]
    pub vehicles_dir: PathBuf,
    /// Jobs run at once (default: the PC's cores).
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub bus: BusArgs,
}

/// `sweep/worker/<name>/<threads>` under the rig: a worker's liveliness token.
pub fn worker_token_suffix(name: &str, threads: usize) -> String {
    format!("sweep/worker/{name}/{threads}")
}

/// `sweep/job/<name>` under the rig: a worker's queryable.
pub fn job_suffix(name: &str) -> String {
    format!("sweep/job/{name}")
}

/// What a worker keeps loaded (vehicles by name, tracks by path), each with the digest of its
/// files; an entry is read again when a job's digest differs from the copy in memory (the files
/// may have been updated on disk since).
struct Cache<T> {
    loaded: Mutex<HashMap<String, Arc<T>>>,
    digest: fn(&T) -> u64,
}

impl<T> Cache<T> {
    fn new(digest: fn(&T) -> u64) -> Cache<T> {
        Cache {
            loaded: Mutex::new(HashMap::new()),
            digest,
        }
    }

    fn get(
        &self,
        key: &str,
        digest: u64,
        load: impl FnOnce() -> Result<T, String>,
    ) -> Result<Arc<T>, String> {
        if let Some(v) = self.loaded.lock().expect("poisoned").get(key) {
            if (self.digest)(v) == digest {
                return Ok(v.clone());
            }
        }
        let v = Arc::new(load()?);
        self.loaded
            .lock()
            .expect("poisoned")
            .insert(key.into(), v.clone());
        Ok(v)
    }
}

/// The vehicles (from `dir`) and lap tracks (from `root`'s tracks/) this worker has loaded.
struct Loaded {
    dir: PathBuf,
    root: PathBuf,
    vehicles: Cache<Base>,
    tracks: Cache<TrackBase>,
}

impl Loaded {
    fn vehicle(&self, name: &str, digest: u64) -> Result<Arc<Base>, String> {
        self.vehicles.get(name, digest, || {
            Base::load(&self.dir, name).map_err(|e| e.to_string())
        })
    }

    fn track(&self, path: &str, digest: u64) -> Result<Arc<TrackBase>, String> {
        self.tracks.get(path, digest, || {
            TrackBase::load(&self.root, path).map_err(|e| e.to_string())
        })
    }
}

/// The encoded reply to one query's payload, and a line saying what was done.
fn answer(loaded: &Loaded, worker: &str, bytes: &[u8]) -> (Vec<u8>, String) {
    let (sweep, index, reply) = match codec::decode::<SweepJob>(bytes) {
        Err(e) => (String::new(), 0, SweepReply::Refused(format!("job: {e}"))),
        Ok(job) => {
            let track = job
                .spec
                .track
                .as_ref()
                .map(|t| loaded.track(&t.path, t.digest))
                .transpose();
            let reply = match (
                loaded.vehicle(&job.spec.vehicle, job.spec.vehicle_digest),
                track,
            ) {
                (Err(e), _) | (_, Err(e)) => SweepReply::Refused(e),
                (Ok(base), Ok(track)) => match run_job(&base, track.as_deref(), &job.spec) {
                    Ok(s) => SweepReply::Done(s),
                    Err(e) => SweepReply::Refused(e.to_string()),
                },
            };
            (job.sweep, job.index, reply)
        }
    };
    let what = match &reply {
        SweepReply::Done(s) => format!("{:?}", s.outcome),
        SweepReply::Refused(why) => format!("refused: {why}"),
    };
    let line = format!("{worker}: sweep {sweep:?} job {index}: {what}");
    let bytes = codec::encode(&SweepResult {
        header: Default::default(),
        sweep,
        index,
        worker: worker.into(),
        reply,
    });
    (bytes, line)
}

pub fn run(a: WorkerArgs) -> Result<()> {
    let threads = a
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let name = a
        .name
        .clone()
        .unwrap_or_else(|| format!("worker-{}", std::process::id()));
    let node = Node::start(&name, &a.bus)?;
    let vehicles_dir = a
        .vehicles_dir
        .canonicalize()
        .with_context(|| format!("--vehicles-dir {}", a.vehicles_dir.display()))?;
    let loaded = Loaded {
        dir: vehicles_dir.clone(),
        root: std::env::current_dir().context("the working directory")?,
        vehicles: Cache::new(|b: &Base| b.digest),
        tracks: Cache::new(|t: &TrackBase| t.digest),
    };
    let session = node.session();
    let queryable = session
        .declare_queryable(node.topics().key(&job_suffix(&name)))
        .wait()
        .map_err(|e| anyhow!("declaring the job queryable: {e}"))?;
    let _token = session
        .liveliness()
        .declare_token(node.topics().key(&worker_token_suffix(&name, threads)))
        .wait()
        .map_err(|e| anyhow!("declaring the worker token: {e}"))?;
    // One line on stdout when ready (tests and scripts wait for it).
    println!(
        "worker {name} ready on rig {} with {threads} thread(s), vehicles from {}",
        node.topics().rig(),
        vehicles_dir.display()
    );
    let (tx, rx) = flume::bounded::<rigsim_bus::zenoh::query::Query>(threads * 4);
    std::thread::scope(|s| -> Result<()> {
        for _ in 0..threads {
            let rx = rx.clone();
            let (loaded, name) = (&loaded, &name);
            s.spawn(move || {
                while let Ok(q) = rx.recv() {
                    let bytes = q.payload().map(|p| p.to_bytes().into_owned());
                    let (out, line) = answer(loaded, name, bytes.as_deref().unwrap_or_default());
                    match q.reply(q.key_expr().clone(), out).wait() {
                        Ok(()) => println!("{line}"),
                        Err(e) => tracing::warn!("worker {name}: reply not sent: {e}"),
                    }
                }
            });
        }
        while node.running() {
            match queryable.recv_timeout(Duration::from_millis(100)) {
                Ok(Some(q)) => {
                    if tx.send(q).is_err() {
                        break;
                    }
                }
                Ok(None) => {}
                Err(e) => {
                    tracing::warn!("worker {name}: queryable closed: {e}");
                    break;
                }
            }
        }
        drop(tx);
        Ok(())
    })?;
    println!("worker {name} stopped");
    Ok(())
}
