//! The wire codec: the only place that names bincode.
//!
//! A payload on the bus is an *envelope*:
//!
//! | bytes | content |
//! |---|---|
//! | 0..2 | magic `b"RS"` (a foreign payload is refused, not half-read) |
//! | 2..4 | schema id, u16 little-endian ([`Message::SCHEMA_ID`]) |
//! | 4..6 | schema version, u16 little-endian ([`Message::SCHEMA_VERSION`]) |
//! | 6..10 | CRC-32 (IEEE) of the body, u32 little-endian |
//! | 10.. | the body: the message, bincode 2.0.1 (serde, standard config: little-endian, varint integers) |
//!
//! Decoding checks magic, id, version and checksum before touching the body, limits any length
//! prefix in the body (no huge allocation from a corrupt length), and refuses trailing bytes, so a
//! message of another type or version, or a corrupted one, is rejected and counted, never
//! mis-decoded. The checksum matters because a flipped bit inside an `f64` would otherwise decode
//! into a plausible wrong number.

use crate::Message;

const MAGIC: [u8; 2] = *b"RS";
/// Size of the envelope header in bytes.
pub const ENVELOPE_LEN: usize = 10;
/// Largest message body accepted [bytes]; far above any rigsim message, small enough to refuse
/// a corrupt length prefix before allocating for it.
pub const MAX_BODY_BYTES: usize = 1 << 20;

fn config() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<MAX_BODY_BYTES>()
}

/// Why a payload was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    #[error("payload of {len} bytes is shorter than the {ENVELOPE_LEN}-byte envelope")]
    TooShort { len: usize },
    #[error("payload does not start with the rigsim magic \"RS\" (found {found:02x?})")]
    BadMagic { found: [u8; 2] },
    #[error("expected a {expected} (schema id {expected_id}), got schema id {found_id}")]
    WrongSchema {
        expected: &'static str,
        expected_id: u16,
        found_id: u16,
    },
    #[error("{name}: expected schema version {expected}, got {found}")]
    WrongVersion {
        name: &'static str,
        expected: u16,
        found: u16,
    },
    #[error("{name}: checksum mismatch (corrupted payload)")]
    BadChecksum { name: &'static str },
    #[error("{name}: malformed body: {reason}")]
    Malformed { name: &'static str, reason: String },
    #[error("{name}: {extra} trailing bytes after the message")]
    TrailingBytes { name: &'static str, extra: usize },
}

/// Schema id and version read from an envelope without decoding the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EnvelopeInfo {
    pub schema_id: u16,
    pub schema_version: u16,
}

/// Reads the envelope header only.
pub fn peek_schema(bytes: &[u8]) -> Result<EnvelopeInfo, DecodeError> {
    if bytes.len() < ENVELOPE_LEN {
        return Err(DecodeError::TooShort { len: bytes.len() });
    }
    if bytes[0..2] != MAGIC {
        return Err(DecodeError::BadMagic {
            found: [bytes[0], bytes[1]],
        });
    }
    Ok(EnvelopeInfo {
        schema_id: u16::from_le_bytes([bytes[2], bytes[3]]),
        schema_version: u16::from_le_bytes([bytes[4], bytes[5]]),
    })
}

/// Encodes a message into a new buffer.
pub fn encode<T: Message>(msg: &T) -> Vec<u8> {
    let mut buf = Vec::with_capacity(256);
    encode_into(msg, &mut buf);
    buf
}

/// Encodes a message into `buf` (cleared first), reusing its allocation.
pub fn encode_into<T: Message>(msg: &T, buf: &mut Vec<u8>) {
    buf.clear();
    buf.extend_from_slice(&MAGIC);
    buf.extend_from_slice(&T::SCHEMA_ID.to_le_bytes());
    buf.extend_from_slice(&T::SCHEMA_VERSION.to_le_bytes());
    buf.extend_from_slice(&[0; 4]);
    // Serialising plain data into a Vec cannot fail except through the size limit, which every
    // rigsim message is far below; a failure here is a programming error in a schema.
    bincode::serde::encode_into_std_write(msg, buf, config())
        .unwrap_or_else(|e| panic!("encoding {} failed: {e}", T::NAME));
    let crc = crc32fast::hash(&buf[ENVELOPE_LEN..]);
    buf[6..10].copy_from_slice(&crc.to_le_bytes());
}

/// Decodes a payload as `T`, refusing anything that is not exactly one `T` of this version.
pub fn decode<T: Message>(bytes: &[u8]) -> Result<T, DecodeError> {
    let info = peek_schema(bytes)?;
    if info.schema_id != T::SCHEMA_ID {
        return Err(DecodeError::WrongSchema {
            expected: T::NAME,
            expected_id: T::SCHEMA_ID,
            found_id: info.schema_id,
        });
    }
    if info.schema_version != T::SCHEMA_VERSION {
        return Err(DecodeError::WrongVersion {
            name: T::NAME,
            expected: T::SCHEMA_VERSION,
            found: info.schema_version,
        });
    }
    let body = &bytes[ENVELOPE_LEN..];
    let crc = u32::from_le_bytes([bytes[6], bytes[7], bytes[8], bytes[9]]);
    if crc32fast::hash(body) != crc {
        return Err(DecodeError::BadChecksum { name: T::NAME });
    }
    let (msg, used): (T, usize) =
        bincode::serde::decode_from_slice(body, config()).map_err(|e| DecodeError::Malformed {
            name: T::NAME,
            reason: e.to_string(),
        })?;
    if used != body.len() {
        return Err(DecodeError::TrailingBytes {
            name: T::NAME,
            extra: body.len() - used,
        });
    }
    Ok(msg)
}
