//! # rigsim-logger — every rigsim topic to MCAP
//!
//! A [`Recorder`] takes [`LogRecord`]s (key, rigsim envelope, receive time) from any thread
//! through a bounded, never-blocking queue and writes them on its own thread into MCAP files
//! that Foxglove and any MCAP reader decode.
//!
//! ## File layout
//! - Name `<rig>_<YYYYmmdd-HHMMSS>_<setup>.mcap` (UTC), `_2`, `_3`... if taken (rotation within
//!   one second). Written under its real name from the start: there is no temporary name, so a
//!   crash leaves the file where it is expected, readable up to the last flush and repairable
//!   with [`recover::recover`].
//! - Metadata record [`SESSION_METADATA`] (`rigsim.session`): rig, rigsim_version, git_commit,
//!   launch_file, setup_files, tyre_files, setup_name, file_index (rotation count), opened_utc,
//!   time_base, mono_to_unix_offset_ns.
//! - Attachments `launch/<file>`, `setup/<file>`, `tyre/<file>`: the files' bytes at start.
//! - One channel per topic key, message encoding `json`, schema = the message's JSON Schema
//!   (draft 2020-12, schema encoding `jsonschema`, name e.g. `rigsim.VehicleState`) from
//!   [`rigsim_schemas::registry`]; channel metadata `rigsim_schema_id`, `rigsim_schema_version`.
//!   `log_time` = receive time, `publish_time` = `header.sent_mono_ns`, both CLOCK_MONOTONIC
//!   [ns] (so `log_time − publish_time` is the bus latency, plus, in `rigsim node logger`, up to
//!   one 100 ms drain of receive coalescing: see [`rx_coalesce`]); `sequence` = low 32 bits of
//!   `header.seq`.
//! - With `raw_channels`: a second channel per topic, topic `raw/<key>`, message encoding
//!   [`MESSAGE_ENCODING_RAW`] (`rigsim-bincode`): the envelope exactly as received (magic,
//!   schema id, version, CRC, bincode 2 body, see `rigsim_schemas::codec`), for bit-exact replay.
//!   Its schema record is the same JSON Schema (encoding `jsonschema`), describing the decoded
//!   message.
//! - `rigsim-logger/undecodable` (JSON, [`Undecodable`]): payloads the decoder refused.
//! - `rigsim-logger/stats` (JSON, [`LoggerStats`]): written/dropped/undecodable per topic since
//!   the file opened, every second, so even a crashed file says what it lost.
//! - Chunks zstd (level 1) by default, ended and flushed every 500 ms ([`RecorderConfig`]).
//! - At close: metadata record [`DROPS_METADATA`] (`rigsim.logger.drops`), then summary
//!   (schemas, channels, statistics, chunk/metadata/attachment indexes) and footer.

pub mod bench;
pub mod cli;
mod counting_file;
pub mod export;
pub mod info;
mod json_payload;
pub mod log_file;
pub mod naming;
pub mod node;
pub mod recorder;
pub mod recover;
pub mod replay;
pub mod rx_coalesce;
mod scan;
pub mod session;
pub mod synthetic;

pub use json_payload::{payload_to_json, DecodedInfo};
pub use log_file::{
    ChunkCompression, FileOptions, FileSummary, LogFile, LogFileError, LoggerStats, Undecodable,
    DROPS_METADATA, RAW_TOPIC_PREFIX, SESSION_METADATA, STATS_TOPIC, UNDECODABLE_TOPIC,
};
pub use recorder::{
    Recorder, RecorderConfig, RecorderCounters, RecorderError, RecorderSummary,
    DEFAULT_QUEUE_CAPACITY,
};
pub use session::SessionInfo;

/// Schema encoding of every schema record.
pub const SCHEMA_ENCODING_JSON: &str = "jsonschema";
/// Message encoding of the decoded channels.
pub const MESSAGE_ENCODING_JSON: &str = "json";
/// Message encoding of the raw channels: a rigsim envelope (see `rigsim_schemas::codec`).
pub const MESSAGE_ENCODING_RAW: &str = "rigsim-bincode";

/// One payload as it came off the bus.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogRecord {
    /// Full key, e.g. `rigsim/desk/vehicle/state`; becomes the channel's topic.
    pub key: String,
    /// The rigsim envelope, undecoded.
    pub payload: Vec<u8>,
    /// Receiver's CLOCK_MONOTONIC when it arrived [ns]; becomes the message's log_time.
    pub received_mono_ns: i64,
}
