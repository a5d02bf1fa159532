//! A buffered file that knows how many bytes have been handed to it, for size rotation and for
//! the MCAP writer's position queries (which must not seek: seeking a `BufWriter` flushes it).

use std::fs::File;
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// Append-only writer; `Seek` answers position queries only.
pub struct CountingFile {
    inner: BufWriter<File>,
    pos: u64,
    shared_pos: Arc<AtomicU64>,
}

impl CountingFile {
    pub fn new(file: File) -> Self {
        Self {
            inner: BufWriter::with_capacity(256 * 1024, file),
            pos: 0,
            shared_pos: Arc::new(AtomicU64::new(0)),
        }
    }

    /// Flushes the buffer and waits until the OS has the data on disk (used once, at close).
    pub fn finish(self) -> io::Result<()> {
        let file = self.inner.into_inner().map_err(|e| e.into_error())?;
        file.sync_data()
    }

    /// Bytes written so far (buffered or not), readable after the writer has been moved away.
    pub fn position_handle(&self) -> Arc<AtomicU64> {
        self.shared_pos.clone()
    }
}

impl Write for CountingFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.pos += n as u64;
        self.shared_pos.store(self.pos, Ordering::Relaxed);
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

impl Seek for CountingFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        match pos {
            SeekFrom::Current(0) => Ok(self.pos),
            SeekFrom::End(0) => Ok(self.pos),
            SeekFrom::Start(p) if p == self.pos => Ok(self.pos),
            other => Err(io::Error::new(
                io::ErrorKind::Unsupported,
                format!("the log file is append-only; seek to {other:?} refused"),
            )),
        }
    }
}
