//! A PID device on a Unix datagram socket: the FFB node's real PID report path
//! ([`super::backend::PidWheel`]) with its reports sent as datagrams instead of hidraw writes, to
//! a simulated PID device in another process (`--wheel-socket PATH`). There is no `/dev/uhid` on
//! every machine, and a device that must outlive a killed host cannot live inside it.
//!
//! Frames, one per datagram: an op byte, then the bytes hidapi would carry (report ID first).
//! Host → device: [`OP_DESCRIPTOR`] (request), [`OP_OUTPUT`], [`OP_SET_FEATURE`],
//! [`OP_GET_FEATURE`] (`[id]`). Device → host: [`OP_DESCRIPTOR`] + descriptor,
//! [`OP_GET_FEATURE`] + feature report, [`OP_INPUT`] + input report. Datagrams have no
//! connection to lose: when the host dies the device simply hears nothing more, as over USB.

use super::transport::PidTransport;
use anyhow::{bail, Context, Result};
use std::io::ErrorKind;
use std::os::unix::net::UnixDatagram;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

pub const OP_DESCRIPTOR: u8 = b'D';
pub const OP_OUTPUT: u8 = b'O';
pub const OP_SET_FEATURE: u8 = b'F';
pub const OP_GET_FEATURE: u8 = b'G';
pub const OP_INPUT: u8 = b'I';

/// How long the host waits for the device's answer to a request (descriptor, feature report).
const REPLY_TIMEOUT: Duration = Duration::from_secs(2);

/// The host end.
pub struct SocketTransport {
    sock: UnixDatagram,
    own_path: PathBuf,
    buf: Vec<u8>,
}

impl SocketTransport {
    /// Binds `<device_path>.host-<pid>` and connects to the device socket at `device_path`.
    pub fn connect(device_path: &Path) -> Result<Self> {
        let own_path = PathBuf::from(format!(
            "{}.host-{}",
            device_path.display(),
            std::process::id()
        ));
        let _ = std::fs::remove_file(&own_path);
        let sock = UnixDatagram::bind(&own_path)
            .with_context(|| format!("binding {}", own_path.display()))?;
        sock.connect(device_path).with_context(|| {
            format!(
                "connecting to the PID device socket {}",
                device_path.display()
            )
        })?;
        // Writes never wait: a device that stops reading costs a write error, not a stall.
        sock.set_nonblocking(true)?;
        Ok(Self {
            sock,
            own_path,
            buf: vec![0; 8192],
        })
    }

    fn send(&self, op: u8, bytes: &[u8]) -> Result<()> {
        let mut frame = Vec::with_capacity(bytes.len() + 1);
        frame.push(op);
        frame.extend_from_slice(bytes);
        self.sock.send(&frame).context("PID device socket")?;
        Ok(())
    }

    /// Sends a request and waits for the device's frame with the same op (input reports that
    /// arrive meanwhile are dropped: set-up happens before the wheel is read).
    fn request(&mut self, op: u8, bytes: &[u8]) -> Result<Vec<u8>> {
        self.send(op, bytes)?;
        let deadline = Instant::now() + REPLY_TIMEOUT;
        loop {
            match self.sock.recv(&mut self.buf) {
                Ok(n) if n > 0 && self.buf[0] == op => return Ok(self.buf[1..n].to_vec()),
                Ok(_) => {}
                Err(e) if e.kind() == ErrorKind::WouldBlock => {
                    if Instant::now() > deadline {
                        bail!("the PID device socket did not answer within {REPLY_TIMEOUT:?}");
                    }
                    std::thread::sleep(Duration::from_millis(1));
                }
                Err(e) => return Err(e).context("PID device socket"),
            }
        }
    }
}

impl PidTransport for SocketTransport {
    fn report_descriptor(&mut self) -> Result<Vec<u8>> {
        self.request(OP_DESCRIPTOR, &[])
    }
    fn write_output(&mut self, report: &[u8]) -> Result<()> {
        self.send(OP_OUTPUT, report)
    }
    fn send_feature(&mut self, report: &[u8]) -> Result<()> {
        self.send(OP_SET_FEATURE, report)
    }
    fn get_feature(&mut self, buf: &mut [u8]) -> Result<usize> {
        let id = *buf.first().context("empty feature buffer")?;
        let r = self.request(OP_GET_FEATURE, &[id])?;
        let n = r.len().min(buf.len());
        buf[..n].copy_from_slice(&r[..n]);
        Ok(n)
    }
    fn read_input(&mut self, buf: &mut [u8]) -> Result<usize> {
        loop {
            match self.sock.recv(&mut self.buf) {
                Ok(n) if n > 1 && self.buf[0] == OP_INPUT => {
                    let m = (n - 1).min(buf.len());
                    buf[..m].copy_from_slice(&self.buf[1..1 + m]);
                    return Ok(m);
                }
                Ok(_) => {}
                Err(e) if e.kind() == ErrorKind::WouldBlock => return Ok(0),
                Err(e) => return Err(e).context("PID device socket"),
            }
        }
    }
}

impl Drop for SocketTransport {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.own_path);
    }
}
