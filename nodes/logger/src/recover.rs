//! Detecting files cut short by a crash and rewriting them readable.
//!
//! A closed file ends with a footer record and the MCAP magic; a file whose writer was killed
//! ends after its last complete chunk (or inside a chunk being written). [`recover`] reads
//! every complete record up to the cut ([`crate::scan`] semantics: whole, CRC-valid chunks only)
//! and writes them, with their original schema and channel ids, times and sequence numbers,
//! into a new file with a summary and footer. The new file is written under a temporary name in
//! the same directory and renamed over the target, so a crash during recovery leaves the
//! original untouched. By default the target is the original path (in place); `output` writes
//! elsewhere and keeps the original.

use crate::counting_file::CountingFile;
use crate::scan::scan_records;
use anyhow::{bail, Context};
use mcap::records::Record;
use std::collections::BTreeMap;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// Metadata record added to a recovered file.
pub const RECOVERED_METADATA: &str = "rigsim.logger.recovered";

/// What a quick look at the end of a file says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FileState {
    /// Starts with the MCAP magic and ends with a footer record and the magic.
    Complete,
    /// No footer: the writer did not close it (crash, SIGKILL, power loss).
    Truncated { reason: String },
    /// Not an MCAP file at all.
    NotMcap,
}

// Footer record = opcode 0x02, length 20, summary_start u64, summary_offset_start u64, crc u32.
const FOOTER_RECORD_LEN: usize = 1 + 8 + 20;

/// Reads only the first and last bytes of the file.
pub fn check(path: &Path) -> anyhow::Result<FileState> {
    let mut f =
        std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let len = f.metadata()?.len();
    let magic = mcap::MAGIC;
    let mut head = vec![0u8; magic.len()];
    if len < magic.len() as u64 || f.read_exact(&mut head).is_err() || head != magic {
        return Ok(FileState::NotMcap);
    }
    let tail_len = (FOOTER_RECORD_LEN + magic.len()) as u64;
    if len < magic.len() as u64 + tail_len {
        return Ok(FileState::Truncated {
            reason: format!("only {len} bytes, no footer"),
        });
    }
    f.seek(SeekFrom::End(-(tail_len as i64)))?;
    let mut tail = vec![0u8; tail_len as usize];
    f.read_exact(&mut tail)?;
    if &tail[FOOTER_RECORD_LEN..] != magic {
        return Ok(FileState::Truncated {
            reason: "no end magic (the writer did not close the file)".into(),
        });
    }
    if tail[0] != mcap::records::op::FOOTER || tail[1..9] != 20u64.to_le_bytes() {
        return Ok(FileState::Truncated {
            reason: "end magic without a footer record before it".into(),
        });
    }
    Ok(FileState::Complete)
}

/// `.mcap` files in `dir` that [`check`] finds truncated, with the reason.
pub fn scan_dir(dir: &Path) -> anyhow::Result<Vec<(PathBuf, String)>> {
    let mut out = Vec::new();
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(out),
        Err(e) => return Err(e).with_context(|| format!("cannot list {}", dir.display())),
    };
    for entry in entries {
        let path = entry?.path();
        if path.extension().and_then(|e| e.to_str()) != Some("mcap") {
            continue;
        }
        if let FileState::Truncated { reason } = check(&path)? {
            out.push((path, reason));
        }
    }
    out.sort();
    Ok(out)
}

/// What [`recover`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RecoverReport {
    /// The file written (the original path when recovering in place).
    pub output: PathBuf,
    /// The input was already complete; nothing was written.
    pub already_complete: bool,
    /// Why reading the input stopped.
    pub stop_reason: Option<String>,
    /// Input size [bytes].
    pub input_bytes: u64,
    pub messages: u64,
    pub channels: u64,
    pub attachments: u64,
    pub metadata: u64,
    /// log_time of the last message recovered [ns], if any.
    pub last_log_time_ns: Option<u64>,
}

/// Rewrites a truncated `input` readable, in place (`output = None`) or into `output`.
/// A complete input is left alone (`already_complete`).
pub fn recover(input: &Path, output: Option<&Path>) -> anyhow::Result<RecoverReport> {
    match check(input)? {
        FileState::NotMcap => bail!(
            "{} is not an MCAP file (no MCAP magic at the start)",
            input.display()
        ),
        FileState::Complete => {
            return Ok(RecoverReport {
                output: input.to_path_buf(),
                already_complete: true,
                input_bytes: std::fs::metadata(input)?.len(),
                ..Default::default()
            })
        }
        FileState::Truncated { .. } => {}
    }
    let target = output.unwrap_or(input).to_path_buf();
    let dir = target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let tmp = tempfile::Builder::new()
        .prefix(".recovering-")
        .suffix(".mcap")
        .tempfile_in(dir)
        .with_context(|| format!("cannot create a temporary file in {}", dir.display()))?;
    let file = tmp.reopen()?;
    let mut writer = mcap::WriteOptions::new()
        .library(format!(
            "rigsim-logger/{} recover",
            env!("CARGO_PKG_VERSION")
        ))
        .compression(Some(mcap::Compression::Zstd))
        .compression_level(1)
        .compression_threads(0)
        .disable_seeking(true)
        .create(CountingFile::new(file))?;
    let mut report = RecoverReport {
        output: target.clone(),
        ..Default::default()
    };
    let end = scan_records(input, |rec| {
        match rec {
            Record::Schema { header, data } => {
                writer.add_schema_with_id(header.id, &header.name, &header.encoding, &data)?;
            }
            Record::Channel(c) => {
                writer.add_channel_with_id(
                    c.id,
                    c.schema_id,
                    &c.topic,
                    &c.message_encoding,
                    &c.metadata,
                )?;
                report.channels += 1;
            }
            Record::Message { header, data } => {
                writer.write_to_known_channel(&header, &data)?;
                report.messages += 1;
                report.last_log_time_ns =
                    Some(report.last_log_time_ns.unwrap_or(0).max(header.log_time));
            }
            Record::Metadata(m) => {
                writer.write_metadata(&m)?;
                report.metadata += 1;
            }
            Record::Attachment { header, data, .. } => {
                writer.attach(&mcap::Attachment {
                    log_time: header.log_time,
                    create_time: header.create_time,
                    name: header.name,
                    media_type: header.media_type,
                    data,
                })?;
                report.attachments += 1;
            }
            // Indexes, statistics and the rest are rebuilt by the writer.
            _ => {}
        }
        Ok(())
    })?;
    report.input_bytes = end.file_bytes;
    report.stop_reason = end.error.clone();
    let mut meta = BTreeMap::new();
    meta.insert("original_bytes".to_string(), end.file_bytes.to_string());
    meta.insert(
        "stop_reason".to_string(),
        end.error.unwrap_or_else(|| "end of file".into()),
    );
    meta.insert(
        "messages_recovered".to_string(),
        report.messages.to_string(),
    );
    meta.insert(
        "note".to_string(),
        "file rebuilt after a crash; rigsim.logger.drops is missing, the last rigsim-logger/stats record has the counters up to then".to_string(),
    );
    writer.write_metadata(&mcap::records::Metadata {
        name: RECOVERED_METADATA.to_string(),
        metadata: meta,
    })?;
    writer.finish()?;
    writer
        .into_inner()
        .finish()
        .context("flushing the recovered file")?;
    tmp.persist(&target)
        .with_context(|| format!("cannot rename the recovered file to {}", target.display()))?;
    Ok(report)
}
