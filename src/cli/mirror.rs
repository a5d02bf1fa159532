//! `rigsim node mirror`: the rig's telemetry as JSON, for clients with zenoh and no decoder of
//! the envelope (`examples/python/`; why: [`crate::mirror`]).
//!
//! Subscribes to the telemetry keys ([`crate::mirror::sources`]), keeps the newest payload of
//! each topic, and publishes it decoded as JSON on `rigsim/<rig>/json/<suffix>` at most
//! `--rate` times a second per topic. It never holds the rig up: its subscriptions are bounded
//! queues that drop when full (the zenoh callback never waits), older payloads of a topic are
//! replaced, not queued, and its publishers are best effort and drop on congestion, so a slow
//! engineer's link costs the rig nothing.

use crate::mirror::{self, Decimator};
use anyhow::{anyhow, Result};
use rigsim_bus::{BusArgs, Node, RawQueue};
use std::collections::HashMap;
use std::sync::atomic::Ordering::Relaxed;
use std::time::Duration;
use zenoh::bytes::Encoding;
use zenoh::qos::{CongestionControl, Priority, Reliability};
use zenoh::Wait;

#[derive(clap::Args, Debug)]
pub struct MirrorArgs {
    /// Messages per second per topic at most [Hz]: each topic's newest message, decimated.
    #[arg(long, default_value_t = 50.0)]
    pub rate: f64,
    /// Node name.
    #[arg(long, default_value = "mirror")]
    pub name: String,
    #[command(flatten)]
    pub bus: BusArgs,
}

/// Samples a subscription holds between two passes of the loop (about one period); beyond them
/// it drops. 1 kHz topics bring about 20 per pass at 50 Hz.
const QUEUE_CAPACITY: usize = 4096;

pub fn run(args: MirrorArgs) -> Result<()> {
    let mut decimator = Decimator::new(args.rate).map_err(|e| anyhow!(e))?;
    let node = Node::start(&args.name, &args.bus)?;
    let topics = node.topics().clone();
    let queues: Vec<RawQueue> = mirror::sources()
        .into_iter()
        .map(|s| node.raw_queue(&topics.key(s), QUEUE_CAPACITY))
        .collect::<Result<_>>()?;
    let mut publishers: HashMap<String, zenoh::pubsub::Publisher<'static>> = HashMap::new();
    let (mut published, mut undecodable) = (0u64, 0u64);
    let period = Duration::from_nanos(decimator.period_ns() as u64);
    eprintln!(
        "mirror: {} as JSON under {} at most {} Hz per topic",
        mirror::sources().join(", "),
        topics.key(rigsim_schemas::topics::JSON_MIRROR),
        args.rate
    );
    while node.running() {
        for q in &queues {
            while let Some(s) = q.try_recv() {
                decimator.offer(&s.key, s.payload);
            }
        }
        let now = rigsim_bus::mono_now_ns();
        for (key, payload) in decimator.take_due(now) {
            let (Some(json_key), Some(suffix)) =
                (mirror::json_key(&topics, &key), topics.suffix_of(&key))
            else {
                continue;
            };
            let text = match mirror::to_json(suffix, &payload) {
                Ok(t) => t,
                Err(e) => {
                    undecodable += 1;
                    if undecodable == 1 || undecodable.is_multiple_of(1000) {
                        eprintln!("mirror: {key}: undecodable payload ({undecodable} so far): {e}");
                    }
                    continue;
                }
            };
            if !publishers.contains_key(&json_key) {
                let p = declare(node.session(), &json_key)?;
                publishers.insert(json_key.clone(), p);
            }
            publishers[&json_key]
                .put(text)
                .wait()
                .map_err(|e| anyhow!("publishing on {json_key}: {e}"))?;
            node.counters().topic(&json_key).sent.fetch_add(1, Relaxed);
            published += 1;
        }
        // Until the next held payload is due; with none held, one period (new arrivals wait
        // at most that long).
        let wait = decimator
            .next_due_ns()
            .map_or(period, |t| {
                let left = t.saturating_sub(rigsim_bus::mono_now_ns()).max(0);
                Duration::from_nanos(left as u64)
            })
            .clamp(Duration::from_millis(1), period);
        std::thread::sleep(wait);
    }
    let dropped: u64 = queues.iter().map(RawQueue::dropped).sum();
    eprintln!(
        "mirror: published {published} JSON message(s); {undecodable} undecodable, {dropped} dropped (queue full), {} refused (more than {} topics)",
        decimator.refused(),
        mirror::MAX_TOPICS
    );
    Ok(())
}

/// A best-effort publisher of JSON on `key` that drops on congestion: a slow subscriber (an
/// engineer's link) loses samples instead of holding the mirror up.
fn declare(session: &zenoh::Session, key: &str) -> Result<zenoh::pubsub::Publisher<'static>> {
    session
        .declare_publisher(key.to_string())
        .encoding(Encoding::APPLICATION_JSON)
        .congestion_control(CongestionControl::Drop)
        .priority(Priority::DataLow)
        .reliability(Reliability::BestEffort)
        .wait()
        .map_err(|e| anyhow!("declaring the JSON publisher on {key}: {e}"))
}
