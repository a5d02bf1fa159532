//! The caller's side of a sweep spread over `rigsim worker`s: finds the workers by their
//! liveliness tokens, keeps each one busy with as many jobs in flight as it has threads (plus
//! one, so it never idles between a reply and the next query), and collects the replies in job
//! order. A job whose query fails (worker gone, timeout) goes back to the queue for another
//! worker, at most [`ATTEMPTS`] times; the worker that failed gets no more jobs.

use crate::cli::worker::job_suffix;
use anyhow::{anyhow, bail, Result};
use rigsim_bus::zenoh::Wait;
use rigsim_bus::Node;
use rigsim_schemas::{codec, SweepJob, SweepJobSpec, SweepReply, SweepResult};
use rigsim_sweep::RunResult;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How often one job is sent before it is given up.
pub const ATTEMPTS: u32 = 2;

/// A worker seen on the bus: its name and thread count.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Worker {
    pub name: String,
    pub threads: usize,
}

/// The workers alive on the rig now.
pub fn workers(node: &Node) -> Result<Vec<Worker>> {
    let prefix = node.topics().key("sweep/worker/");
    let replies = node
        .session()
        .liveliness()
        .get(node.topics().key("sweep/worker/*/*"))
        .timeout(Duration::from_millis(1000))
        .wait()
        .map_err(|e| anyhow!("querying workers: {e}"))?;
    let mut out = Vec::new();
    while let Ok(r) = replies.recv() {
        if let Ok(s) = r.result() {
            let rest = s.key_expr().as_str().strip_prefix(&prefix).unwrap_or("");
            if let Some((name, threads)) = rest.split_once('/') {
                if let Ok(threads) = threads.parse::<usize>() {
                    out.push(Worker {
                        name: name.into(),
                        threads: threads.max(1),
                    });
                }
            }
        }
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    out.dedup();
    Ok(out)
}

/// Waits up to `wait` for at least `min` workers; returns those seen.
pub fn wait_for_workers(node: &Node, min: usize, wait: Duration) -> Result<Vec<Worker>> {
    let until = Instant::now() + wait;
    loop {
        let w = workers(node)?;
        if w.len() >= min.max(1) {
            return Ok(w);
        }
        if Instant::now() >= until {
            bail!(
                "{} sweep worker(s) on rig {} after {:.0} s, {} wanted: start `rigsim worker --rig {}` on the PCs (with the same --connect / --zenoh-config as this command)",
                w.len(),
                node.topics().rig(),
                wait.as_secs_f64(),
                min.max(1),
                node.topics().rig()
            );
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// Runs `jobs` on `workers`, results in job order. `on_done` is called once per finished job.
pub fn run_remote(
    node: &Node,
    sweep_id: &str,
    workers: &[Worker],
    jobs: &[SweepJobSpec],
    job_timeout: Duration,
    on_done: &(dyn Fn() + Sync),
) -> Vec<RunResult> {
    let queue: Mutex<VecDeque<(usize, u32)>> =
        Mutex::new((0..jobs.len()).map(|i| (i, 0)).collect());
    let results: Mutex<Vec<Option<RunResult>>> = Mutex::new(vec![None; jobs.len()]);
    let left = Mutex::new(jobs.len());
    std::thread::scope(|s| {
        for w in workers {
            let failed = std::sync::Arc::new(AtomicBool::new(false));
            for _ in 0..w.threads + 1 {
                let (queue, results, left, failed) = (&queue, &results, &left, failed.clone());
                s.spawn(move || {
                    let key = node.topics().key(&job_suffix(&w.name));
                    loop {
                        if failed.load(Ordering::Relaxed) || *left.lock().expect("poisoned") == 0 {
                            return;
                        }
                        let Some((i, tries)) = queue.lock().expect("poisoned").pop_front() else {
                            // others hold the last jobs; one may come back if its worker fails
                            std::thread::sleep(Duration::from_millis(20));
                            continue;
                        };
                        match ask(node, &key, sweep_id, i, &jobs[i], job_timeout) {
                            Ok(r) => {
                                results.lock().expect("poisoned")[i] = Some(r);
                                *left.lock().expect("poisoned") -= 1;
                                on_done();
                            }
                            Err(e) => {
                                tracing::warn!("worker {}: job {}: {e}", w.name, i + 1);
                                failed.store(true, Ordering::Relaxed);
                                if tries + 1 >= ATTEMPTS {
                                    results.lock().expect("poisoned")[i] = Some(Err(format!(
                                        "no worker answered ({} attempts; last: {} on {})",
                                        tries + 1,
                                        e,
                                        w.name
                                    )));
                                    *left.lock().expect("poisoned") -= 1;
                                    on_done();
                                } else {
                                    queue.lock().expect("poisoned").push_back((i, tries + 1));
                                }
                                return;
                            }
                        }
                    }
                });
            }
        }
    });
    // every worker failed with jobs still queued: those stay unanswered (None below)
    results
        .into_inner()
        .expect("poisoned")
        .into_iter()
        .map(|r| r.unwrap_or_else(|| Err("no worker left to run it".into())))
        .collect()
}

/// One job as one query; the reply decoded and checked to be this job's.
fn ask(
    node: &Node,
    key: &str,
    sweep_id: &str,
    index: usize,
    spec: &SweepJobSpec,
    timeout: Duration,
) -> Result<RunResult> {
    let job = SweepJob {
        header: Default::default(),
        sweep: sweep_id.into(),
        index: index as u32,
        spec: spec.clone(),
    };
    let replies = node
        .session()
        .get(key)
        .payload(codec::encode(&job))
        .timeout(timeout)
        .wait()
        .map_err(|e| anyhow!("query: {e}"))?;
    let reply = replies.recv().map_err(|_| {
        anyhow!(
            "no reply (the worker left, or {:.0} s passed)",
            timeout.as_secs_f64()
        )
    })?;
    let sample = reply
        .result()
        .map_err(|e| anyhow!("error reply: {:?}", e.payload().to_bytes()))?;
    let r: SweepResult = codec::decode(&sample.payload().to_bytes())?;
    if r.sweep != sweep_id || r.index as usize != index {
        bail!(
            "reply for sweep {} job {}, expected {sweep_id} job {index}",
            r.sweep,
            r.index
        );
    }
    Ok(match r.reply {
        SweepReply::Done(s) => Ok(s),
        SweepReply::Refused(why) => Err(format!("worker {} refused: {why}", r.worker)),
    })
}
