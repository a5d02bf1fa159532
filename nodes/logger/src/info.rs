//! `rigsim log info`: what a file holds.

use crate::log_file::{LoggerStats, DROPS_METADATA, STATS_TOPIC};
use crate::scan::scan_records;
use mcap::records::Record;
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// One channel of a file.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicInfo {
    pub topic: String,
    pub message_encoding: String,
    /// Schema name, e.g. `rigsim.VehicleState` (empty without a schema).
    pub schema: String,
    pub count: u64,
    /// log_time of the first and last message [ns].
    pub first_ns: u64,
    pub last_ns: u64,
    /// (count − 1) / (last − first) [Hz]; 0 with fewer than two messages.
    pub rate_hz: f64,
}

/// Summary of one file.
#[derive(Debug, Clone, PartialEq)]
pub struct FileInfo {
    pub path: PathBuf,
    pub bytes: u64,
    /// Closed properly (footer present).
    pub complete: bool,
    /// Why reading stopped early, for a truncated file.
    pub truncation: Option<String>,
    /// First and last message log_time [ns].
    pub start_ns: u64,
    pub end_ns: u64,
    pub topics: Vec<TopicInfo>,
    /// Metadata records by name (a later record of the same name wins).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Attachment names and sizes [bytes].
    pub attachments: Vec<(String, u64)>,
    /// Messages dropped (queue full) and refused by the decoder, per topic: from the
    /// `rigsim.logger.drops` record of a closed file, else from the last stats record.
    pub dropped: BTreeMap<String, u64>,
    pub undecodable: BTreeMap<String, u64>,
    /// Missing sender sequence numbers per topic (lost before the logger).
    pub seq_gaps: BTreeMap<String, u64>,
}

impl FileInfo {
    /// Duration between the first and the last message [s].
    pub fn duration_s(&self) -> f64 {
        self.end_ns.saturating_sub(self.start_ns) as f64 * 1e-9
    }
    pub fn messages(&self) -> u64 {
        self.topics.iter().map(|t| t.count).sum()
    }
}

/// Reads the whole file (also a truncated one, up to the cut).
pub fn read_info(path: &Path) -> anyhow::Result<FileInfo> {
    struct Chan {
        topic: String,
        enc: String,
        schema_id: u16,
        count: u64,
        first: u64,
        last: u64,
    }
    let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
    let mut chans: BTreeMap<u16, Chan> = BTreeMap::new();
    let mut metadata = BTreeMap::new();
    let mut attachments = Vec::new();
    let mut last_stats: Option<Vec<u8>> = None;
    let end = scan_records(path, |rec| {
        match rec {
            Record::Schema { header, .. } => {
                schemas.insert(header.id, header.name);
            }
            Record::Channel(c) => {
                chans.entry(c.id).or_insert(Chan {
                    topic: c.topic,
                    enc: c.message_encoding,
                    schema_id: c.schema_id,
                    count: 0,
                    first: u64::MAX,
                    last: 0,
                });
            }
            Record::Message { header, data } => {
                if let Some(c) = chans.get_mut(&header.channel_id) {
                    c.count += 1;
                    c.first = c.first.min(header.log_time);
                    c.last = c.last.max(header.log_time);
                    if c.topic == STATS_TOPIC {
                        last_stats = Some(data.into_owned());
                    }
                }
            }
            Record::Metadata(m) => {
                metadata.insert(m.name, m.metadata);
            }
            Record::Attachment { header, data, .. } => {
                attachments.push((header.name, data.len() as u64))
            }
            _ => {}
        }
        Ok(())
    })?;
    let topics: Vec<TopicInfo> = chans
        .into_values()
        .map(|c| TopicInfo {
            schema: schemas.get(&c.schema_id).cloned().unwrap_or_default(),
            rate_hz: if c.count >= 2 && c.last > c.first {
                (c.count - 1) as f64 / ((c.last - c.first) as f64 * 1e-9)
            } else {
                0.0
            },
            first_ns: if c.count > 0 { c.first } else { 0 },
            last_ns: c.last,
            topic: c.topic,
            message_encoding: c.enc,
            count: c.count,
        })
        .collect();
    // The logger's own stats record is stamped with the newest receive time; leave it out of
    // the time range all the same.
    let counted = topics
        .iter()
        .filter(|t| t.count > 0 && t.topic != STATS_TOPIC);
    let start_ns = counted.clone().map(|t| t.first_ns).min().unwrap_or(0);
    let end_ns = counted.map(|t| t.last_ns).max().unwrap_or(0);
    let (mut dropped, mut undecodable, mut seq_gaps) =
        (BTreeMap::new(), BTreeMap::new(), BTreeMap::new());
    if let Some(d) = metadata.get(DROPS_METADATA) {
        for (k, v) in d {
            let n: u64 = v.parse().unwrap_or(0);
            if let Some(t) = k.strip_prefix("dropped/") {
                dropped.insert(t.to_string(), n);
            } else if let Some(t) = k.strip_prefix("undecodable/") {
                undecodable.insert(t.to_string(), n);
            } else if let Some(t) = k.strip_prefix("seq_gaps/") {
                seq_gaps.insert(t.to_string(), n);
            }
        }
    } else if let Some(s) = last_stats.and_then(|b| serde_json::from_slice::<LoggerStats>(&b).ok())
    {
        dropped = s.dropped;
        undecodable = s.undecodable;
        seq_gaps = s.seq_gaps;
    }
    Ok(FileInfo {
        path: path.to_path_buf(),
        bytes: end.file_bytes,
        complete: end.complete,
        truncation: end.error,
        start_ns,
        end_ns,
        topics,
        metadata,
        attachments,
        dropped,
        undecodable,
        seq_gaps,
    })
}

impl fmt::Display for FileInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "file:      {} ({} bytes)",
            self.path.display(),
            self.bytes
        )?;
        match &self.truncation {
            None => writeln!(f, "state:     complete")?,
            Some(why) => writeln!(
                f,
                "state:     TRUNCATED ({why}); `rigsim log recover` rewrites it readable"
            )?,
        }
        writeln!(
            f,
            "duration:  {:.3} s, {} messages",
            self.duration_s(),
            self.messages()
        )?;
        if let Some(s) = self.metadata.get(crate::SESSION_METADATA) {
            for key in [
                "rig",
                "rigsim_version",
                "git_commit",
                "setup_name",
                "launch_file",
                "opened_utc",
            ] {
                if let Some(v) = s.get(key) {
                    writeln!(f, "{:<10} {v}", format!("{key}:"))?;
                }
            }
        }
        writeln!(
            f,
            "{:<40} {:>10} {:>10} {:>9} {:>11} {:>8}  schema / encoding",
            "topic", "messages", "rate [Hz]", "dropped", "undecodable", "seq gaps"
        )?;
        for t in &self.topics {
            writeln!(
                f,
                "{:<40} {:>10} {:>10.1} {:>9} {:>11} {:>8}  {} / {}",
                t.topic,
                t.count,
                t.rate_hz,
                self.dropped.get(&t.topic).copied().unwrap_or(0),
                self.undecodable.get(&t.topic).copied().unwrap_or(0),
                self.seq_gaps.get(&t.topic).copied().unwrap_or(0),
                t.schema,
                t.message_encoding
            )?;
        }
        // Topics that lost messages but have no channel (every message dropped or undecodable).
        for (t, n) in &self.dropped {
            if !self.topics.iter().any(|c| &c.topic == t) {
                writeln!(
                    f,
                    "{t:<40} {:>10} {:>10} {n:>9} {:>11}  (no channel)",
                    0,
                    "-",
                    self.undecodable.get(t).copied().unwrap_or(0)
                )?;
            }
        }
        writeln!(
            f,
            "drops:     {} dropped by the logger (queue full), {} undecodable; {} missing upstream (sender sequence gaps)",
            self.dropped.values().sum::<u64>(),
            self.undecodable.values().sum::<u64>(),
            self.seq_gaps.values().sum::<u64>()
        )?;
        for (name, size) in &self.attachments {
            writeln!(f, "attached:  {name} ({size} bytes)")?;
        }
        Ok(())
    }
}
