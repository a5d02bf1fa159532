//! Decoding by schema id, for tools that see every topic (`rigsim tap`, the logger).

use crate::{codec, DecodeError, Message};
use serde_json::Value;

/// What a tool needs to know about one message type.
#[derive(Debug, Clone)]
pub struct SchemaInfo {
    pub name: &'static str,
    pub id: u16,
    pub version: u16,
    pub topic: &'static str,
    /// JSON Schema (draft 2020-12) of the message, as JSON text.
    pub json_schema: String,
}

fn info_of<T: Message>() -> SchemaInfo {
    let schema = schemars::schema_for!(T);
    SchemaInfo {
        name: T::NAME,
        id: T::SCHEMA_ID,
        version: T::SCHEMA_VERSION,
        topic: T::TOPIC,
        json_schema: serde_json::to_string(&schema).expect("a JSON Schema serialises"),
    }
}

/// Every message type, in [`crate::for_each_message!`] order.
pub fn all_schemas() -> Vec<SchemaInfo> {
    let mut v = Vec::new();
    macro_rules! push {
        ($t:ty) => {
            v.push(info_of::<$t>());
        };
    }
    crate::for_each_message!(push);
    v
}

/// Why a payload could not be turned into JSON.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AnyDecodeError {
    #[error(transparent)]
    Decode(#[from] DecodeError),
    #[error("unknown schema id {0}")]
    UnknownSchema(u16),
}

/// A payload decoded without knowing its type beforehand.
#[derive(Debug, Clone, PartialEq)]
pub struct AnyMessage {
    pub name: &'static str,
    pub header: crate::Header,
    pub json: Value,
}

/// Decodes any rigsim payload (type from its envelope) into JSON.
pub fn decode_any(bytes: &[u8]) -> Result<AnyMessage, AnyDecodeError> {
    let info = codec::peek_schema(bytes)?;
    macro_rules! try_type {
        ($t:ty) => {
            if info.schema_id == <$t as Message>::SCHEMA_ID {
                let msg: $t = codec::decode(bytes)?;
                return Ok(AnyMessage {
                    name: <$t as Message>::NAME,
                    header: *msg.header(),
                    json: serde_json::to_value(&msg).expect("messages serialise to JSON"),
                });
            }
        };
    }
    crate::for_each_message!(try_type);
    Err(AnyDecodeError::UnknownSchema(info.schema_id))
}
