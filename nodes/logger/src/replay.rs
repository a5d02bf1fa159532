//! `rigsim log replay FILE`: republish a recording on the bus, at real time, faster, or one
//! simulation step at a time.
//!
//! Payloads: the raw envelope (`raw/<key>` channels, bit-exact) when the file has them,
//! otherwise the JSON message decoded into its type (by schema name) and encoded again, which
//! gives the same envelope. Headers are kept as recorded (seq, tick, sent_mono_ns), so a
//! receiver's latency figures refer to the recording. Only `rigsim/...` topics are replayed,
//! moved onto the replaying node's rig (`--rig`); the logger's own topics are not.
//!
//! **Telemetry only, by default.** A replay goes onto a live rig, where nodes act on what they
//! receive: the FFB node turns `SteeringTorque` into motor torque in a driver's hands and obeys
//! `SimControl`, and the physics steps on `DriverInputs` and `WheelState` (and so publishes
//! steering torque of its own). Those [`COMMAND_TYPES`] are replayed only with
//! [`ReplayOptions::commands`] (`--with-commands`), and then with a warning.

use crate::log_file::RAW_TOPIC_PREFIX;
use crate::scan::scan_records;
use crate::{MESSAGE_ENCODING_JSON, MESSAGE_ENCODING_RAW};
use anyhow::{anyhow, bail, Context};
use mcap::records::Record;
use rigsim_bus::{Node, Publisher};
use rigsim_schemas::{
    encode, DriverInputs, Message, SimCommand, SimControl, SteeringTorque, Topics, WheelState,
};
use std::collections::HashMap;
use std::path::Path;
use std::time::{Duration, Instant};

/// Message types that make a live rig act (see the module docs): replayed only on request.
pub const COMMAND_TYPES: &[&str] = &[
    <SteeringTorque as Message>::NAME,
    <SimControl as Message>::NAME,
    <DriverInputs as Message>::NAME,
    <WheelState as Message>::NAME,
];

/// How to replay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplayOptions {
    /// Recording seconds per wall-clock second.
    pub speed: f64,
    /// Wait for `SimControl::Step { ticks }` on the control topic and publish `ticks` ms of
    /// recording per step.
    pub lockstep: bool,
    /// Also replay the [`COMMAND_TYPES`] (steering torque, control, driver inputs, wheel state).
    pub commands: bool,
}

impl Default for ReplayOptions {
    fn default() -> Self {
        ReplayOptions {
            speed: 1.0,
            lockstep: false,
            commands: false,
        }
    }
}

/// What a replay did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReplayReport {
    pub published: u64,
    /// Messages not replayed (foreign topics, command types without
    /// [`ReplayOptions::commands`], control messages in lockstep).
    pub skipped: u64,
    /// Topics left out because they carry command types (without [`ReplayOptions::commands`]).
    pub withheld_topics: Vec<String>,
    /// Recording time covered [s].
    pub span_s: f64,
}

/// Publishes one envelope.
pub type Sink = Box<dyn Fn(&[u8]) -> anyhow::Result<()>>;

/// Publisher for the message type named `schema` on `key`, taking envelopes (with that type's
/// delivery class). Also for tests that play recorded traffic onto a bus.
pub fn sink_for(node: &Node, schema: &str, key: String) -> anyhow::Result<Sink> {
    macro_rules! try_type {
        ($t:ty) => {
            if schema == <$t as Message>::NAME {
                let p: Publisher<$t> = node.publisher_on::<$t>(key)?;
                return Ok(Box::new(move |bytes: &[u8]| p.put_raw(bytes)));
            }
        };
    }
    rigsim_schemas::for_each_message!(try_type);
    bail!("unknown message type {schema:?} (not in rigsim-schemas)")
}

/// JSON text of a message of type `schema` → its envelope.
fn json_to_envelope(schema: &str, json: &[u8]) -> anyhow::Result<Vec<u8>> {
    macro_rules! try_type {
        ($t:ty) => {
            if schema == <$t as Message>::NAME {
                let msg: $t = serde_json::from_slice(json)
                    .with_context(|| format!("a {schema} message does not parse"))?;
                return Ok(encode(&msg));
            }
        };
    }
    rigsim_schemas::for_each_message!(try_type);
    bail!("unknown message type {schema:?}")
}

/// `rigsim/<any rig>/<suffix>` → `rigsim/<our rig>/<suffix>`.
fn retarget(topics: &Topics, key: &str) -> Option<String> {
    let rest = key.strip_prefix("rigsim/")?;
    let (_, suffix) = rest.split_once('/')?;
    Some(topics.key(suffix))
}

/// Replays `file` through `node` (see [`ReplayOptions`]). Returns when the file ends or the
/// node is asked to stop.
pub fn replay(node: &Node, file: &Path, options: ReplayOptions) -> anyhow::Result<ReplayReport> {
    let ReplayOptions {
        speed,
        lockstep,
        commands,
    } = options;
    if !(speed > 0.0 && speed.is_finite()) {
        bail!("--speed must be a positive number, got {speed}");
    }
    let topics = node.topics().clone();
    let control_key = topics.of::<SimControl>();
    let steps = if lockstep {
        Some(node.queue::<SimControl>(64)?)
    } else {
        None
    };
    // Pass 1: which channels exist, and whether raw twins are there.
    let mut schemas: HashMap<u16, String> = HashMap::new();
    let mut channels: HashMap<u16, (String, String, u16)> = HashMap::new();
    scan_records(file, |rec| {
        match rec {
            Record::Schema { header, .. } => {
                schemas.insert(header.id, header.name);
            }
            Record::Channel(c) => {
                channels.insert(c.id, (c.topic, c.message_encoding, c.schema_id));
            }
            _ => {}
        }
        Ok(())
    })?;
    let has_raw = channels.values().any(|(_, e, _)| e == MESSAGE_ENCODING_RAW);
    // channel id → (sink, is_raw, schema name, is control)
    let mut plan: HashMap<u16, (Sink, bool, String, bool)> = HashMap::new();
    let mut withheld = Vec::new();
    let mut commanding = Vec::new();
    for (&id, (topic, enc, schema_id)) in &channels {
        let use_it = if has_raw {
            enc == MESSAGE_ENCODING_RAW
        } else {
            enc == MESSAGE_ENCODING_JSON
        };
        if !use_it {
            continue;
        }
        let key = if has_raw {
            topic.strip_prefix(RAW_TOPIC_PREFIX).unwrap_or(topic)
        } else {
            topic.as_str()
        };
        let Some(target) = retarget(&topics, key) else {
            continue;
        };
        let Some(schema) = schemas.get(schema_id) else {
            continue;
        };
        if COMMAND_TYPES.contains(&schema.as_str()) {
            if !commands {
                withheld.push(target);
                continue;
            }
            commanding.push(format!("{target} ({schema})"));
        }
        let is_control = target == control_key;
        plan.insert(
            id,
            (
                sink_for(node, schema, target)?,
                has_raw,
                schema.clone(),
                is_control,
            ),
        );
    }
    withheld.sort();
    commanding.sort();
    if !withheld.is_empty() {
        tracing::info!(
            "replay: not replaying {} (they command a live rig: the FFB motor, the physics); --with-commands replays them too",
            withheld.join(", ")
        );
    }
    if !commanding.is_empty() {
        tracing::warn!(
            "replay --with-commands: replaying {} onto rig {}: an FFB node on this rig puts the recorded torque on its wheel, and a physics node steps on the recorded inputs",
            commanding.join(", "),
            topics.rig()
        );
    }
    if plan.is_empty() {
        bail!(
            "{} has no rigsim topics to replay{}",
            file.display(),
            if withheld.is_empty() {
                String::new()
            } else {
                format!(
                    " without --with-commands (it has only {})",
                    withheld.join(", ")
                )
            }
        );
    }
    // Give subscribers a moment to see the new publishers before the first message.
    std::thread::sleep(Duration::from_millis(300));
    let mut report = ReplayReport {
        withheld_topics: withheld,
        ..Default::default()
    };
    let start = Instant::now();
    let mut t0: Option<u64> = None;
    let mut budget_ns: u64 = 0;
    let mut last_ns = 0;
    let end = scan_records(file, |rec| {
        let Record::Message { header, data } = rec else {
            return Ok(());
        };
        let Some((sink, raw, schema, is_control)) = plan.get(&header.channel_id) else {
            report.skipped += 1;
            return Ok(());
        };
        if !node.running() {
            return Err(anyhow!("stopped"));
        }
        let first = *t0.get_or_insert(header.log_time);
        let rel = header.log_time.saturating_sub(first);
        last_ns = rel;
        if let Some(q) = &steps {
            if *is_control {
                report.skipped += 1;
                return Ok(());
            }
            while rel >= budget_ns {
                if !node.running() {
                    return Err(anyhow!("stopped"));
                }
                if let Some(r) = q.recv_timeout(Duration::from_millis(100)) {
                    if let SimCommand::Step { ticks } = r.msg.command {
                        budget_ns += ticks * 1_000_000;
                    }
                }
            }
        } else {
            let due = start + Duration::from_secs_f64(rel as f64 * 1e-9 / speed);
            if let Some(w) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(w);
            }
        }
        if *raw {
            sink(&data)?;
        } else {
            sink(&json_to_envelope(schema, &data)?)?;
        }
        report.published += 1;
        Ok(())
    });
    match end {
        Ok(_) => {}
        Err(e) if e.to_string() == "stopped" => {}
        Err(e) => return Err(e),
    }
    report.span_s = last_ns as f64 * 1e-9;
    Ok(report)
}
