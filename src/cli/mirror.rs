//! `rigsim node mirror`: the rig's telemetry as JSON, for clients with zenoh and no decoder of
//! the envelope (`examples/python/`; why: [`rigsim_bridge::mirror`]).
//!
//! Subscribes to the telemetry keys ([`TelemetryPump`]), keeps the newest payload of each
//! topic, and publishes it decoded as JSON on `rigsim/<rig>/json/<suffix>` at most `--rate`
//! times a second per topic. It never holds the rig up: the pump's queues drop when full,
//! older payloads of a topic are replaced, not queued, and its publishers are best effort and
//! drop on congestion, so a slow engineer's link costs the rig nothing.

use super::telemetry_pump::TelemetryPump;
use anyhow::{anyhow, Result};
use rigsim_bridge::{mirror, Decimator};
use rigsim_bus::{BusArgs, Node};
use std::collections::HashMap;
use std::sync::atomic::Ordering::Relaxed;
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

pub fn run(args: MirrorArgs) -> Result<()> {
    let decimator = Decimator::new(args.rate).map_err(|e| anyhow!(e))?;
    let node = Node::start(&args.name, &args.bus)?;
    let topics = node.topics().clone();
    let mut pump = TelemetryPump::subscribe(&node, decimator)?;
    let mut publishers: HashMap<String, zenoh::pubsub::Publisher<'static>> = HashMap::new();
    let (mut published, mut undecodable) = (0u64, 0u64);
    eprintln!(
        "mirror: {} as JSON under {} at most {} Hz per topic",
        rigsim_bridge::sources().join(", "),
        topics.key(rigsim_schemas::topics::JSON_MIRROR),
        args.rate
    );
    pump.run(&node, |key, payload| {
        let (Some(json_key), Some(suffix)) =
            (mirror::json_key(&topics, key), topics.suffix_of(key))
        else {
            return Ok(());
        };
        let text = match mirror::to_json(suffix, &payload) {
            Ok(t) => t,
            Err(e) => {
                undecodable += 1;
                if undecodable == 1 || undecodable.is_multiple_of(1000) {
                    eprintln!("mirror: {key}: undecodable payload ({undecodable} so far): {e}");
                }
                return Ok(());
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
        Ok(())
    })?;
    eprintln!(
        "mirror: published {published} JSON message(s); {undecodable} undecodable, {} dropped (queue full), {} refused (more than {} topics)",
        pump.dropped(),
        pump.refused(),
        rigsim_bridge::MAX_TOPICS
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
