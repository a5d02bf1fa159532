//! Pedal devices: the [`PedalDevice`] trait (raw HID reports and the report descriptor), the
//! hidapi backend, and [`PedalLink`], which opens a device, decodes its reports through
//! [`crate::hid`], and survives unplug/replug.

pub mod hid;
pub mod link;

pub use link::{LinkStatus, PedalLink};

use thiserror::Error;

/// Why a device could not be opened or read.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum DeviceError {
    #[error("no pedal device found: {0}")]
    NotFound(String),
    #[error("pedal device I/O: {0}")]
    Io(String),
    #[error("pedal device report descriptor: {0}")]
    Descriptor(String),
}

/// A raw HID device: its report descriptor and its input reports.
pub trait PedalDevice: Send {
    /// Human-readable identity (path, vid:pid, product) for logs.
    fn describe(&self) -> String;
    /// The raw report descriptor.
    fn report_descriptor(&mut self) -> Result<Vec<u8>, DeviceError>;
    /// Reads one input report into `buf` (first byte = report ID when the device uses IDs),
    /// waiting at most `timeout_ms` (0 = do not wait). `Ok(0)`: no report within the timeout.
    /// An error means the device is gone or broken; the caller drops it and reopens later.
    fn read_report(&mut self, buf: &mut [u8], timeout_ms: i32) -> Result<usize, DeviceError>;
}

/// Opens (or reopens) a device.
pub trait DeviceOpener: Send {
    fn open(&mut self) -> Result<Box<dyn PedalDevice>, DeviceError>;
}
