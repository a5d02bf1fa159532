//! The Foxglove bridge (issue 21 §3) without the bus or the server: its listen address, and the
//! channel table, one Foxglove channel per rig topic. `rigsim bridge foxglove` (the `rigsim`
//! CLI) wires this to zenoh and to the `foxglove` crate's WebSocket server.
//!
//! Each channel carries the message as JSON (`encoding = "json"`), the same JSON `rigsim tap
//! --json` prints, under the message type's name (`rigsim.VehicleState`) with its JSON Schema
//! from the registry, so Foxglove's plots list every field with its doc comment and the JSON
//! follows the messages as they change.

use rigsim_schemas::registry::{all_schemas, decode_any, AnyDecodeError};
use std::collections::HashMap;
use std::net::{IpAddr, SocketAddr};

/// Where the server listens unless told otherwise: loopback, as everything in rigsim, on
/// Foxglove's usual port.
pub const DEFAULT_LISTEN: &str = "127.0.0.1:8765";
/// The message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "json";
/// The encoding of every channel's schema.
pub const SCHEMA_ENCODING: &str = "jsonschema";

/// `--listen ADDR`: an IP address and a port (0 picks a free one). No host names: what a name
/// resolves to (and so which interfaces are opened to the room) would not be visible here.
pub fn parse_listen(s: &str) -> Result<SocketAddr, String> {
    s.parse().map_err(|_| {
        format!(
            "--listen {s:?}: expected IP:PORT, such as {DEFAULT_LISTEN} (loopback, the default), \
             10.77.0.4:8765 (one of this PC's addresses) or [::1]:8765; port 0 picks a free port"
        )
    })
}

/// The host part of `addr` as the server binds it (`host:port`): IPv6 in brackets.
pub fn bind_host(addr: &SocketAddr) -> String {
    match addr.ip() {
        IpAddr::V4(ip) => ip.to_string(),
        IpAddr::V6(ip) => format!("[{ip}]"),
    }
}

/// The Foxglove topic of the rig's `rigsim/<rig>/<suffix>`: `/<suffix>`, so a plot's message
/// path reads `/vehicle/state.speed_mps`.
pub fn channel_topic(suffix: &str) -> String {
    format!("/{suffix}")
}

/// What the server advertises for one channel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelSpec {
    /// `/<suffix>` ([`channel_topic`]).
    pub topic: String,
    /// The message type, `rigsim.VehicleState`.
    pub schema_name: &'static str,
    /// Its JSON Schema (draft 2020-12) as JSON text.
    pub schema: String,
}

/// Why a message was not passed on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refused {
    #[error("undecodable payload: {0}")]
    Undecodable(#[from] AnyDecodeError),
    /// A channel has one schema: a second type on a topic would not match what was advertised.
    #[error("{topic}: a {message_type} on the channel of {channel_type}")]
    OtherType {
        topic: String,
        channel_type: &'static str,
        message_type: &'static str,
    },
    #[error("{topic}: no JSON Schema for {message_type}")]
    NoSchema {
        topic: String,
        message_type: &'static str,
    },
    #[error("{topic}: opening the channel: {error}")]
    Open { topic: String, error: String },
}

/// The channels by rig topic, each with the server's handle `C` of it (a Foxglove channel in
/// the bridge, anything in a test). A channel is opened the first time its topic brings a
/// message, since `vehicle/**` and `health/**` name no topic beforehand; the topics' count is
/// capped before this, by the decimation ([`crate::MAX_TOPICS`]).
pub struct ChannelTable<C> {
    /// Message type → its JSON Schema text.
    schemas: HashMap<&'static str, String>,
    /// Rig key suffix → (message type, channel).
    channels: HashMap<String, (&'static str, C)>,
}

impl<C> Default for ChannelTable<C> {
    fn default() -> Self {
        Self::new()
    }
}

impl<C> ChannelTable<C> {
    pub fn new() -> Self {
        Self {
            schemas: all_schemas()
                .into_iter()
                .map(|s| (s.name, s.json_schema))
                .collect(),
            channels: HashMap::new(),
        }
    }

    /// Channels opened so far.
    pub fn len(&self) -> usize {
        self.channels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.channels.is_empty()
    }

    /// The payload on `rigsim/<rig>/<suffix>` as its channel and the message's JSON; `open`
    /// makes the channel the first time the topic is seen (not called again for it).
    pub fn route<E: std::fmt::Display>(
        &mut self,
        suffix: &str,
        payload: &[u8],
        open: impl FnOnce(&ChannelSpec) -> Result<C, E>,
    ) -> Result<(&C, Vec<u8>), Refused> {
        let any = decode_any(payload)?;
        let json = serde_json::to_vec(&any.json).expect("a JSON value serialises");
        if !self.channels.contains_key(suffix) {
            let topic = channel_topic(suffix);
            let Some(schema) = self.schemas.get(any.name) else {
                return Err(Refused::NoSchema {
                    topic,
                    message_type: any.name,
                });
            };
            let spec = ChannelSpec {
                topic,
                schema_name: any.name,
                schema: schema.clone(),
            };
            let channel = open(&spec).map_err(|e| Refused::Open {
                topic: spec.topic.clone(),
                error: e.to_string(),
            })?;
            self.channels
                .insert(suffix.to_string(), (any.name, channel));
        }
        let (channel_type, channel) = &self.channels[suffix];
        if *channel_type != any.name {
            return Err(Refused::OtherType {
                topic: channel_topic(suffix),
                channel_type,
                message_type: any.name,
            });
        }
        Ok((channel, json))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_messages::{encoded, state};
    use rigsim_schemas::{FfbStatus, NodeHealth};
    use serde_json::Value;

    #[test]
    fn vehicle_state_opens_one_json_channel_with_its_schema() {
        let mut table = ChannelTable::<u32>::new();
        let mut opened = Vec::new();
        let (id, json) = table
            .route("vehicle/state", &encoded(&state()), |spec| {
                opened.push(spec.clone());
                Ok::<_, String>(17)
            })
            .unwrap();
        assert_eq!(*id, 17);
        let j: Value = serde_json::from_slice(&json).unwrap();
        assert_eq!(j["header"]["seq"], 7);
        assert_eq!(j["header"]["tick"], 1234);
        assert_eq!(j["speed_mps"], 41.5);
        assert_eq!(j["gear"], 3);
        assert_eq!(j["corners"][2]["fz_n"], 1812.25);

        assert_eq!(opened.len(), 1);
        let spec = &opened[0];
        assert_eq!(spec.topic, "/vehicle/state");
        assert_eq!(spec.schema_name, "rigsim.VehicleState");
        // the schema describes the message: an object whose properties are the message's
        // fields, every one of them required
        let schema: Value = serde_json::from_str(&spec.schema).unwrap();
        assert_eq!(schema["type"], "object");
        let props = schema["properties"].as_object().unwrap();
        let fields = j.as_object().unwrap();
        let mut names: Vec<_> = fields.keys().collect();
        let mut described: Vec<_> = props.keys().collect();
        names.sort();
        described.sort();
        assert_eq!(names, described);
        let required = schema["required"].as_array().unwrap();
        assert_eq!(required.len(), fields.len());
        assert!(props["speed_mps"]["description"]
            .as_str()
            .unwrap()
            .contains("m/s"));
    }

    #[test]
    fn a_topic_is_opened_once_and_topics_apart() {
        let mut table = ChannelTable::<usize>::new();
        let mut opens = 0;
        for _ in 0..3 {
            table
                .route("vehicle/state", &encoded(&state()), |_| {
                    opens += 1;
                    Ok::<_, String>(opens)
                })
                .unwrap();
        }
        assert_eq!(opens, 1);
        let mut spec = None;
        let (id, _) = table
            .route("health/physics", &encoded(&NodeHealth::default()), |s| {
                spec = Some(s.clone());
                Ok::<_, String>(2)
            })
            .unwrap();
        assert_eq!(*id, 2);
        let spec = spec.unwrap();
        assert_eq!(spec.topic, "/health/physics");
        assert_eq!(spec.schema_name, "rigsim.NodeHealth");
        table
            .route("ffb/status", &encoded(&FfbStatus::default()), |_| {
                Ok::<_, String>(3)
            })
            .unwrap();
        assert_eq!(table.len(), 3);
    }

    #[test]
    fn another_type_on_a_topic_and_garbage_are_refused() {
        let mut table = ChannelTable::<()>::new();
        let ok = |_: &ChannelSpec| Ok::<_, String>(());
        table
            .route("vehicle/state", &encoded(&state()), ok)
            .unwrap();
        let e = table
            .route("vehicle/state", &encoded(&NodeHealth::default()), ok)
            .err()
            .unwrap();
        assert_eq!(
            e,
            Refused::OtherType {
                topic: "/vehicle/state".into(),
                channel_type: "rigsim.VehicleState",
                message_type: "rigsim.NodeHealth",
            }
        );
        assert!(matches!(
            table.route("vehicle/state", b"not an envelope", ok),
            Err(Refused::Undecodable(_))
        ));
        let e = table
            .route("health/x", &encoded(&NodeHealth::default()), |_| {
                Err("server gone")
            })
            .err()
            .unwrap();
        assert_eq!(e.to_string(), "/health/x: opening the channel: server gone");
        assert_eq!(table.len(), 1, "nothing opened for the refused ones");
    }

    #[test]
    fn every_message_type_has_a_schema() {
        let table = ChannelTable::<()>::new();
        for s in all_schemas() {
            let schema: Value = serde_json::from_str(&table.schemas[s.name]).unwrap();
            assert_eq!(schema["type"], "object", "{}", s.name);
        }
    }

    #[test]
    fn listen_takes_an_ip_and_port_and_says_what_it_expects() {
        let a = parse_listen(DEFAULT_LISTEN).unwrap();
        assert!(a.ip().is_loopback());
        assert_eq!(a.port(), 8765);
        assert_eq!(bind_host(&a), "127.0.0.1");
        let v6 = parse_listen("[::1]:0").unwrap();
        assert_eq!(bind_host(&v6), "[::1]");
        assert_eq!(v6.port(), 0);
        for bad in [
            "localhost:8765",
            "127.0.0.1",
            "127.0.0.1:99999",
            "",
            ":8765",
        ] {
            let e = parse_listen(bad).err().unwrap();
            assert!(e.starts_with("--listen") && e.contains("IP:PORT"), "{e}");
        }
    }
}
