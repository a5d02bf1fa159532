//! Reading every record of a file front to back, including a file cut short by a crash.

use anyhow::Context;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::io::Read;
use std::path::Path;

/// How a scan ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ScanEnd {
    /// True when the file ended with its footer and end magic, as a closed file does.
    pub complete: bool,
    /// Why reading stopped early (truncation, corrupt chunk), if it did.
    pub error: Option<String>,
    /// File size [bytes].
    pub file_bytes: u64,
}

/// Calls `on_record` with every record in file order; the records inside chunks are given
/// one by one, and a chunk is given only when it is complete and its CRC checks out (so a chunk
/// torn by a crash contributes nothing half-read). Stops at the first record that cannot be read
/// and says why in [`ScanEnd::error`]; an I/O error opening or reading the file is an `Err`.
pub fn scan_records(
    path: &Path,
    mut on_record: impl FnMut(mcap::records::Record<'_>) -> anyhow::Result<()>,
) -> anyhow::Result<ScanEnd> {
    let mut file =
        std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let file_bytes = file.metadata().map(|m| m.len()).unwrap_or(0);
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_prevalidate_chunk_crcs(true)
            // No rigsim record comes near this; a corrupt length is refused, not allocated.
            .with_record_length_limit(1 << 30),
    );
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(n)) => {
                let buf = reader.insert(n.max(256 * 1024));
                let got = file
                    .read(buf)
                    .with_context(|| format!("reading {}", path.display()))?;
                reader.notify_read(got);
            }
            Ok(LinearReadEvent::Record { data, opcode }) => {
                match mcap::parse_record(opcode, data) {
                    Ok(rec) => on_record(rec)?,
                    Err(e) => {
                        return Ok(ScanEnd {
                            complete: false,
                            error: Some(format!("bad record: {e}")),
                            file_bytes,
                        })
                    }
                }
            }
            Err(e) => {
                return Ok(ScanEnd {
                    complete: false,
                    error: Some(e.to_string()),
                    file_bytes,
                })
            }
        }
    }
    Ok(ScanEnd {
        complete: true,
        error: None,
        file_bytes,
    })
}
