//! The JSON mirror of a rig's telemetry (issue 21 §3), without the bus: the key and JSON text of
//! each mirrored message. `rigsim node mirror` (the `rigsim` CLI) wires this to zenoh, with the
//! keys of [`crate::sources`] and the decimation of [`crate::Decimator`].
//!
//! Why a mirror and not a decoder of the envelope in each client language: the envelope and
//! body are bincode 2 (varints, schema ids, field order), which a Python client would have to
//! re-implement and keep in step with every change of a message. The mirror decodes with
//! [`decode_any`], the decoder `rigsim tap` and the logger use, so its JSON follows the messages
//! as they change, and a client needs only zenoh and a JSON parser.

use rigsim_schemas::registry::{decode_any, AnyDecodeError};
use rigsim_schemas::topics::{Topics, JSON_MIRROR};

/// The mirror's key of the message on `key`, `rigsim/<rig>/json/<suffix>`; `None` for a key of
/// another rig or one of the mirror's own.
pub fn json_key(topics: &Topics, key: &str) -> Option<String> {
    let suffix = topics.suffix_of(key)?;
    if suffix == JSON_MIRROR || suffix.starts_with(&format!("{JSON_MIRROR}/")) {
        return None;
    }
    Some(topics.key(&format!("{JSON_MIRROR}/{suffix}")))
}

/// The JSON text the mirror publishes for a payload on `rigsim/<rig>/<suffix>`: one object,
/// `{"topic": suffix, "type": message type, "header": {seq, tick, sim_time_ns, sent_mono_ns},
/// "msg": the whole message}` (`msg` holds the header too, so it is the message as `rigsim tap
/// --json` prints it).
pub fn to_json(suffix: &str, payload: &[u8]) -> Result<String, AnyDecodeError> {
    let any = decode_any(payload)?;
    let v = serde_json::json!({
        "topic": suffix,
        "type": any.name,
        "header": any.header,
        "msg": any.json,
    });
    Ok(v.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_messages::{encoded, state};

    #[test]
    fn keys_go_under_json_of_the_same_rig() {
        let t = Topics::new("r1").unwrap();
        assert_eq!(
            json_key(&t, "rigsim/r1/vehicle/state").as_deref(),
            Some("rigsim/r1/json/vehicle/state")
        );
        assert_eq!(
            json_key(&t, "rigsim/r1/health/physics").as_deref(),
            Some("rigsim/r1/json/health/physics")
        );
        assert_eq!(json_key(&t, "rigsim/r2/vehicle/state"), None);
        assert_eq!(json_key(&t, "rigsim/r1/json/vehicle/state"), None);
        assert_eq!(json_key(&t, "rigsim/r1/json"), None);
    }

    #[test]
    fn json_holds_the_message_that_was_encoded() {
        let text = to_json("vehicle/state", &encoded(&state())).unwrap();
        let j: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(j["topic"], "vehicle/state");
        assert_eq!(j["type"], "rigsim.VehicleState");
        assert_eq!(j["header"]["seq"], 7);
        assert_eq!(j["header"]["tick"], 1234);
        assert_eq!(j["msg"]["speed_mps"], 41.5);
        assert_eq!(j["msg"]["gear"], 3);
        assert_eq!(j["msg"]["corners"][2]["fz_n"], 1812.25);
    }

    #[test]
    fn an_undecodable_payload_is_an_error() {
        assert!(to_json("vehicle/state", b"not a rigsim envelope").is_err());
        assert!(to_json("vehicle/state", b"").is_err());
    }
}
