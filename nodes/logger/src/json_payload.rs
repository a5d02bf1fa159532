//! Turning a rigsim envelope into the JSON text written to the MCAP file.
//!
//! Decodes into the concrete message type (chosen by the envelope's schema id) and serialises
//! that straight to JSON, without an intermediate `serde_json::Value`: this is the logger's
//! per-message cost, so it avoids one allocation per field.

use rigsim_schemas::registry::AnyDecodeError;
use rigsim_schemas::{codec, Header, Message};

/// What the logger needs from a decoded payload besides its JSON text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DecodedInfo {
    /// [`Message::SCHEMA_ID`] of the payload's type.
    pub schema_id: u16,
    /// The message header (sender's sequence number and clocks).
    pub header: Header,
}

/// Decodes `bytes` (a whole rigsim envelope) and writes its JSON form into `out` (cleared
/// first). A payload that is not exactly one known rigsim message is refused with the reason.
///
/// Non-finite floats (NaN, ±inf) are written as JSON `null`, as serde_json does; such a message
/// then no longer validates against its JSON Schema, which is the honest outcome.
pub fn payload_to_json(bytes: &[u8], out: &mut Vec<u8>) -> Result<DecodedInfo, AnyDecodeError> {
    let info = codec::peek_schema(bytes)?;
    macro_rules! try_type {
        ($t:ty) => {
            if info.schema_id == <$t as Message>::SCHEMA_ID {
                let msg: $t = codec::decode(bytes)?;
                out.clear();
                serde_json::to_writer(&mut *out, &msg)
                    .expect("rigsim messages serialise to JSON (plain data, string keys)");
                return Ok(DecodedInfo {
                    schema_id: info.schema_id,
                    header: *msg.header(),
                });
            }
        };
    }
    rigsim_schemas::for_each_message!(try_type);
    Err(AnyDecodeError::UnknownSchema(info.schema_id))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rigsim_schemas::{encode, registry, SteeringTorque};

    #[test]
    fn json_matches_the_registry_decoder() {
        let mut msg = SteeringTorque {
            column_torque_nm: 3.25,
            rack_force_n: -120.5,
            ..Default::default()
        };
        msg.header.seq = 7;
        msg.header.sent_mono_ns = 123_456_789;
        let bytes = encode(&msg);
        let mut out = Vec::new();
        let info = payload_to_json(&bytes, &mut out).unwrap();
        assert_eq!(info.schema_id, SteeringTorque::SCHEMA_ID);
        assert_eq!(info.header, msg.header);
        let ours: serde_json::Value = serde_json::from_slice(&out).unwrap();
        assert_eq!(ours, registry::decode_any(&bytes).unwrap().json);
    }

    #[test]
    fn foreign_and_corrupt_payloads_are_refused() {
        let mut out = Vec::new();
        assert!(payload_to_json(b"hello world", &mut out).is_err());
        let mut bytes = encode(&SteeringTorque::default());
        let last = bytes.len() - 1;
        bytes[last] ^= 0x55;
        assert!(payload_to_json(&bytes, &mut out).is_err());
        // An id no message type has.
        let mut unknown = encode(&SteeringTorque::default());
        unknown[2..4].copy_from_slice(&999u16.to_le_bytes());
        assert!(matches!(
            payload_to_json(&unknown, &mut out),
            Err(AnyDecodeError::UnknownSchema(999))
        ));
    }
}
