//! One open MCAP file: channels per topic, JSON (and optionally raw) messages, session metadata,
//! drop accounting. Single-threaded; the [`crate::Recorder`] drives it from its writer thread.
//!
//! Crash safety: chunks are built in memory and written in one piece when they end
//! (`disable_seeking`, so nothing already on disk is ever rewritten), and [`LogFile::flush`]
//! ends the current chunk and hands it to the OS. A process killed at any moment therefore
//! leaves a file whose every earlier chunk is complete; [`crate::recover`] rewrites it with a
//! summary and footer.

use crate::counting_file::CountingFile;
use crate::json_payload::payload_to_json;
use crate::session::{session_metadata, LoadedAttachment, SessionInfo};
use crate::{LogRecord, MESSAGE_ENCODING_JSON, MESSAGE_ENCODING_RAW, SCHEMA_ENCODING_JSON};
use rigsim_schemas::registry::{all_schemas, SchemaInfo};
use rustc_hash::FxHashMap;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::SystemTime;

/// Topic of the logger's own undecodable-payload records.
pub const UNDECODABLE_TOPIC: &str = "rigsim-logger/undecodable";
/// Topic of the logger's own periodic counters (written at every stats interval).
pub const STATS_TOPIC: &str = "rigsim-logger/stats";
/// Metadata record with the session information.
pub const SESSION_METADATA: &str = "rigsim.session";
/// Metadata record, written when a file is closed, with messages lost in that file's time:
/// keys `dropped/<topic>` (logger queue full), `undecodable/<topic>`, `seq_gaps/<topic>`
/// (missing sender sequence numbers: lost before the logger), and `dropped_total`,
/// `undecodable_total`, `seq_gaps_total`.
pub const DROPS_METADATA: &str = "rigsim.logger.drops";
/// Prefix of raw channels' topics: `raw/<key>`.
pub const RAW_TOPIC_PREFIX: &str = "raw/";

/// Chunk compression.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum ChunkCompression {
    /// zstd level 1: fast, and about 10× smaller than the JSON text for rigsim messages.
    #[default]
    Zstd,
    Lz4,
    None,
}

/// How files are written.
#[derive(Debug, Clone)]
pub struct FileOptions {
    pub compression: ChunkCompression,
    /// Also write every payload's raw envelope on a `raw/<key>` channel (message encoding
    /// [`MESSAGE_ENCODING_RAW`]) for bit-exact replay.
    pub raw_channels: bool,
    /// A chunk also ends when it holds this many uncompressed bytes [bytes].
    pub chunk_size_bytes: u64,
}

impl Default for FileOptions {
    fn default() -> Self {
        Self {
            compression: ChunkCompression::Zstd,
            raw_channels: false,
            chunk_size_bytes: 4 << 20,
        }
    }
}

/// A payload the decoder refused, as written on [`UNDECODABLE_TOPIC`].
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "rigsim.logger.Undecodable")]
pub struct Undecodable {
    /// Key the payload arrived on.
    pub topic: String,
    /// Why the decoder refused it.
    pub error: String,
    /// Payload size [bytes].
    pub payload_len: u64,
    /// First (up to) 64 bytes of the payload, hexadecimal.
    pub payload_head_hex: String,
}

/// Counters since the file was opened, as written on [`STATS_TOPIC`], so that a file cut short
/// by a crash still says what was lost until shortly before the crash.
#[derive(Debug, Clone, Default, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "rigsim.logger.Stats")]
pub struct LoggerStats {
    /// Messages written per topic (key).
    pub written: BTreeMap<String, u64>,
    /// Messages dropped because the writer queue was full, per topic.
    pub dropped: BTreeMap<String, u64>,
    /// Payloads refused by the decoder, per topic.
    pub undecodable: BTreeMap<String, u64>,
    /// Messages missing upstream of the logger, per topic: forward jumps of the sender's
    /// `header.seq` (lost by the bus or the sender, never seen here).
    #[serde(default)]
    pub seq_gaps: BTreeMap<String, u64>,
}

#[derive(Debug, Clone, Copy)]
struct ChannelIds {
    json: u16,
    raw: Option<u16>,
}

#[derive(Debug, Default)]
struct TopicEntry {
    /// (rigsim schema id, channel ids); normally one entry.
    channels: Vec<(u16, ChannelIds)>,
    written: u64,
    undecodable: u64,
    /// Sender's next expected `header.seq` (None before the first message).
    next_seq: Option<u64>,
    seq_gaps: u64,
}

impl TopicEntry {
    /// Counts a forward jump of the sender's sequence number as missing messages; a backward
    /// jump (the sender restarted) just resynchronises.
    fn note_seq(&mut self, seq: u64) {
        if let Some(next) = self.next_seq {
            if seq > next {
                self.seq_gaps += seq - next;
            }
        }
        self.next_seq = Some(seq.wrapping_add(1));
    }
}

/// Totals of one closed file.
#[derive(Debug, Clone, Default)]
pub struct FileSummary {
    pub path: PathBuf,
    pub bytes: u64,
    pub written: BTreeMap<String, u64>,
    pub undecodable: BTreeMap<String, u64>,
    pub dropped: BTreeMap<String, u64>,
    pub seq_gaps: BTreeMap<String, u64>,
}

/// Why writing failed (I/O; a bad payload is never an error).
#[derive(Debug, thiserror::Error)]
pub enum LogFileError {
    #[error("cannot create log file {path}: {source}")]
    Create {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("writing log file {path}: {source}")]
    Write {
        path: PathBuf,
        source: mcap::McapError,
    },
}

/// One MCAP file being written.
pub struct LogFile {
    writer: mcap::Writer<CountingFile>,
    path: PathBuf,
    position: Arc<AtomicU64>,
    raw_channels: bool,
    known: Arc<Vec<SchemaInfo>>,
    /// rigsim schema id → MCAP schema id.
    schemas: HashMap<u16, u16>,
    /// Per topic; looked up for every message, hence the fast hash (SipHash was 5 % of the
    /// writer's time at 200 000 messages/s).
    topics: FxHashMap<String, TopicEntry>,
    undecodable_channel: Option<u16>,
    stats_channel: Option<u16>,
    json_buf: Vec<u8>,
    /// Receive time of the newest record [ns]; the time stamp of the logger's own records, so
    /// that they sort among the messages without reading a clock here.
    last_receive_ns: u64,
}

fn clamp_ns(t: i64) -> u64 {
    t.max(0) as u64
}

fn hex_head(bytes: &[u8]) -> String {
    bytes.iter().take(64).map(|b| format!("{b:02x}")).collect()
}

impl LogFile {
    /// Creates `path` (which must not exist) and writes the header, the session metadata and the
    /// attachments, then flushes them to disk.
    pub fn create(
        path: &Path,
        options: &FileOptions,
        session: &SessionInfo,
        attachments: &[LoadedAttachment],
        file_index: u32,
        opened: SystemTime,
    ) -> Result<Self, LogFileError> {
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|source| LogFileError::Create {
                path: path.to_path_buf(),
                source,
            })?;
        Self::from_file(
            file,
            path,
            options,
            session,
            attachments,
            file_index,
            opened,
        )
    }

    fn from_file(
        file: File,
        path: &Path,
        options: &FileOptions,
        session: &SessionInfo,
        attachments: &[LoadedAttachment],
        file_index: u32,
        opened: SystemTime,
    ) -> Result<Self, LogFileError> {
        let werr = |source| LogFileError::Write {
            path: path.to_path_buf(),
            source,
        };
        let sink = CountingFile::new(file);
        let position = sink.position_handle();
        let compression = match options.compression {
            ChunkCompression::Zstd => Some(mcap::Compression::Zstd),
            ChunkCompression::Lz4 => Some(mcap::Compression::Lz4),
            ChunkCompression::None => None,
        };
        let level = match options.compression {
            ChunkCompression::Zstd => 1,
            _ => 0,
        };
        let mut writer = mcap::WriteOptions::new()
            .profile("")
            .library(format!(
                "rigsim-logger/{} {}",
                env!("CARGO_PKG_VERSION"),
                mcap::LIBRARY_IDENTIFIER
            ))
            .compression(compression)
            .compression_level(level)
            // Compress on this thread: the worker pool of multi-threaded zstd costs more CPU at
            // the rig's few MB/s than it saves.
            .compression_threads(0)
            .chunk_size(Some(options.chunk_size_bytes))
            .disable_seeking(true)
            .create(sink)
            .map_err(werr)?;
        writer
            .write_metadata(&mcap::records::Metadata {
                name: SESSION_METADATA.to_string(),
                metadata: session_metadata(session, file_index, opened),
            })
            .map_err(werr)?;
        for a in attachments {
            writer
                .attach(&mcap::Attachment {
                    log_time: 0,
                    create_time: a.create_time_ns,
                    name: a.name.clone(),
                    media_type: a.media_type.clone(),
                    data: std::borrow::Cow::Borrowed(&a.data),
                })
                .map_err(werr)?;
        }
        writer.flush().map_err(werr)?;
        Ok(Self {
            writer,
            path: path.to_path_buf(),
            position,
            raw_channels: options.raw_channels,
            known: Arc::new(all_schemas()),
            schemas: HashMap::new(),
            topics: FxHashMap::default(),
            undecodable_channel: None,
            stats_channel: None,
            json_buf: Vec::with_capacity(4096),
            last_receive_ns: 0,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Bytes handed to the file so far (including the BufWriter's buffer) [bytes].
    pub fn bytes_written(&self) -> u64 {
        self.position.load(Ordering::Relaxed)
    }

    fn werr(&self, source: mcap::McapError) -> LogFileError {
        LogFileError::Write {
            path: self.path.clone(),
            source,
        }
    }

    fn own_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: schemars::Schema,
    ) -> Result<u16, mcap::McapError> {
        let text = serde_json::to_vec(&schema).expect("a JSON Schema serialises");
        let sid = self
            .writer
            .add_schema(schema_name, SCHEMA_ENCODING_JSON, &text)?;
        self.writer
            .add_channel(sid, topic, MESSAGE_ENCODING_JSON, &BTreeMap::new())
    }

    /// Channel ids of `key` for `schema_id`, creating them on first use; counts the message.
    fn channel_for(
        &mut self,
        key: &str,
        schema_id: u16,
        seq: u64,
    ) -> Result<ChannelIds, mcap::McapError> {
        if let Some(entry) = self.topics.get_mut(key) {
            if let Some(ids) = entry
                .channels
                .iter()
                .find(|(id, _)| *id == schema_id)
                .map(|(_, ids)| *ids)
            {
                entry.written += 1;
                entry.note_seq(seq);
                return Ok(ids);
            }
        }
        let info = self
            .known
            .iter()
            .find(|s| s.id == schema_id)
            .expect("payload_to_json only accepts known schema ids")
            .clone();
        let mcap_schema = match self.schemas.get(&schema_id) {
            Some(&id) => id,
            None => {
                let id = self.writer.add_schema(
                    info.name,
                    SCHEMA_ENCODING_JSON,
                    info.json_schema.as_bytes(),
                )?;
                self.schemas.insert(schema_id, id);
                id
            }
        };
        let mut meta = BTreeMap::new();
        meta.insert("rigsim_schema_id".to_string(), info.id.to_string());
        meta.insert(
            "rigsim_schema_version".to_string(),
            info.version.to_string(),
        );
        let json = self
            .writer
            .add_channel(mcap_schema, key, MESSAGE_ENCODING_JSON, &meta)?;
        let raw = if self.raw_channels {
            meta.insert(
                "payload".to_string(),
                "rigsim envelope as received (see rigsim_schemas::codec); the schema record is the JSON Schema of the decoded message".to_string(),
            );
            let topic = format!("{RAW_TOPIC_PREFIX}{key}");
            Some(
                self.writer
                    .add_channel(mcap_schema, &topic, MESSAGE_ENCODING_RAW, &meta)?,
            )
        } else {
            None
        };
        let ids = ChannelIds { json, raw };
        let entry = self.topics.entry(key.to_string()).or_default();
        entry.channels.push((schema_id, ids));
        entry.written += 1;
        entry.note_seq(seq);
        Ok(ids)
    }

    /// Writes one received payload. A payload that does not decode is counted and written as an
    /// [`Undecodable`] record; only an I/O failure is an error. Returns whether the payload
    /// decoded (false: it went to [`UNDECODABLE_TOPIC`]), so the caller can count it too.
    pub fn write(&mut self, rec: &LogRecord) -> Result<bool, LogFileError> {
        let log_time = clamp_ns(rec.received_mono_ns);
        self.last_receive_ns = self.last_receive_ns.max(log_time);
        let mut json = std::mem::take(&mut self.json_buf);
        let result = match payload_to_json(&rec.payload, &mut json) {
            Ok(info) => self
                .write_decoded(rec, log_time, info, &json)
                .map(|()| true),
            Err(e) => self
                .write_undecodable(rec, log_time, e.to_string())
                .map(|()| false),
        };
        self.json_buf = json;
        result.map_err(|e| self.werr(e))
    }

    fn write_decoded(
        &mut self,
        rec: &LogRecord,
        log_time: u64,
        info: crate::json_payload::DecodedInfo,
        json: &[u8],
    ) -> Result<(), mcap::McapError> {
        let ids = self.channel_for(&rec.key, info.schema_id, info.header.seq)?;
        let header = mcap::records::MessageHeader {
            channel_id: ids.json,
            // The sender's per-topic sequence number (low 32 bits), so gaps show in any reader.
            sequence: info.header.seq as u32,
            log_time,
            publish_time: clamp_ns(info.header.sent_mono_ns),
        };
        self.writer.write_to_known_channel(&header, json)?;
        if let Some(raw) = ids.raw {
            self.writer.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: raw,
                    ..header
                },
                &rec.payload,
            )?;
        }
        Ok(())
    }

    fn write_undecodable(
        &mut self,
        rec: &LogRecord,
        log_time: u64,
        error: String,
    ) -> Result<(), mcap::McapError> {
        self.topics.entry(rec.key.clone()).or_default().undecodable += 1;
        let channel = match self.undecodable_channel {
            Some(c) => c,
            None => {
                let c = self.own_channel(
                    UNDECODABLE_TOPIC,
                    "rigsim.logger.Undecodable",
                    schemars::schema_for!(Undecodable),
                )?;
                self.undecodable_channel = Some(c);
                c
            }
        };
        let body = Undecodable {
            topic: rec.key.clone(),
            error,
            payload_len: rec.payload.len() as u64,
            payload_head_hex: hex_head(&rec.payload),
        };
        let data = serde_json::to_vec(&body).expect("plain data serialises");
        self.writer.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: channel,
                sequence: 0,
                log_time,
                publish_time: log_time,
            },
            &data,
        )
    }

    /// Counters of this file so far; `dropped` is supplied by the caller (drops happen before a
    /// record reaches the file).
    pub fn stats(&self, dropped: &BTreeMap<String, u64>) -> LoggerStats {
        let mut s = LoggerStats {
            dropped: dropped.clone(),
            ..Default::default()
        };
        for (topic, e) in &self.topics {
            if e.written > 0 {
                s.written.insert(topic.clone(), e.written);
            }
            if e.undecodable > 0 {
                s.undecodable.insert(topic.clone(), e.undecodable);
            }
            if e.seq_gaps > 0 {
                s.seq_gaps.insert(topic.clone(), e.seq_gaps);
            }
        }
        s
    }

    /// Writes a [`LoggerStats`] record on [`STATS_TOPIC`].
    /// Skipped while nothing has arrived and nothing was dropped: the record takes the newest
    /// receive time, and a record at time 0 would stretch the file's time range back to boot.
    pub fn write_stats(&mut self, dropped: &BTreeMap<String, u64>) -> Result<(), LogFileError> {
        if self.last_receive_ns == 0 && dropped.is_empty() {
            return Ok(());
        }
        let stats = self.stats(dropped);
        let res = (|| {
            let channel = match self.stats_channel {
                Some(c) => c,
                None => {
                    let c = self.own_channel(
                        STATS_TOPIC,
                        "rigsim.logger.Stats",
                        schemars::schema_for!(LoggerStats),
                    )?;
                    self.stats_channel = Some(c);
                    c
                }
            };
            let data = serde_json::to_vec(&stats).expect("plain data serialises");
            let t = self.last_receive_ns;
            self.writer.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: channel,
                    sequence: 0,
                    log_time: t,
                    publish_time: t,
                },
                &data,
            )
        })();
        res.map_err(|e| self.werr(e))
    }

    /// Ends the current chunk and hands everything to the OS: after this returns, a killed
    /// process loses nothing written before.
    pub fn flush(&mut self) -> Result<(), LogFileError> {
        self.writer.flush().map_err(|e| self.werr(e))
    }

    /// Writes the final stats record, the [`DROPS_METADATA`] record, the summary and footer.
    pub fn finish(mut self, dropped: &BTreeMap<String, u64>) -> Result<FileSummary, LogFileError> {
        self.write_stats(dropped)?;
        let stats = self.stats(dropped);
        let mut meta = BTreeMap::new();
        for (t, n) in &stats.dropped {
            meta.insert(format!("dropped/{t}"), n.to_string());
        }
        for (t, n) in &stats.undecodable {
            meta.insert(format!("undecodable/{t}"), n.to_string());
        }
        for (t, n) in &stats.seq_gaps {
            meta.insert(format!("seq_gaps/{t}"), n.to_string());
        }
        meta.insert(
            "seq_gaps_total".into(),
            stats.seq_gaps.values().sum::<u64>().to_string(),
        );
        meta.insert(
            "dropped_total".into(),
            stats.dropped.values().sum::<u64>().to_string(),
        );
        meta.insert(
            "undecodable_total".into(),
            stats.undecodable.values().sum::<u64>().to_string(),
        );
        let md = mcap::records::Metadata {
            name: DROPS_METADATA.to_string(),
            metadata: meta,
        };
        self.writer.write_metadata(&md).map_err(|e| self.werr(e))?;
        self.writer.finish().map_err(|e| self.werr(e))?;
        let bytes = self.bytes_written();
        let LogFile { writer, path, .. } = self;
        writer
            .into_inner()
            .finish()
            .map_err(|e| LogFileError::Write {
                path: path.clone(),
                source: e.into(),
            })?;
        Ok(FileSummary {
            bytes,
            path,
            written: stats.written,
            undecodable: stats.undecodable,
            dropped: stats.dropped,
            seq_gaps: stats.seq_gaps,
        })
    }
}
