//! The simulated pedal board as a device: it implements the same [`DeviceOpener`] /
//! [`PedalDevice`] traits as the hidapi backend, so [`crate::device::PedalLink`] opens it, reads
//! its report descriptor, binds the calibration's axes and decodes its reports exactly as it
//! does a real BU0836 — including unplug and replug.
//!
//! The owner ([`super::follow::Follower`]) drives the board's "wire" through a [`BoardWire`]:
//! `send(report)` queues the next input report (one per tick; an unread older one is replaced, as
//! a HID device's newest report wins), `unplug()` makes the next read fail and opens refuse until
//! the next `send`.

use super::pedal_box::BOARD_DESCRIPTOR_HEX;
use crate::device::{DeviceError, DeviceOpener, PedalDevice};
use crate::hid::hex::parse_hex;
use std::sync::{Arc, Mutex};

#[derive(Debug, Default)]
struct Wire {
    plugged: bool,
    report: Option<Vec<u8>>,
}

/// The owner's end of the board: what it sends next, or that it is unplugged.
#[derive(Debug, Clone, Default)]
pub struct BoardWire(Arc<Mutex<Wire>>);

impl BoardWire {
    /// Plugs the board in (if it was not) and queues `report` for the next read.
    pub fn send(&self, report: Vec<u8>) {
        let mut w = self.0.lock().expect("board wire");
        w.plugged = true;
        w.report = Some(report);
    }

    /// Unplugs the board: the open device's next read fails, opens fail until [`send`](Self::send).
    pub fn unplug(&self) {
        let mut w = self.0.lock().expect("board wire");
        w.plugged = false;
        w.report = None;
    }
}

/// Opens the simulated board (while it is plugged in).
pub struct SimulatedBoard {
    wire: BoardWire,
}

impl SimulatedBoard {
    pub fn new(wire: BoardWire) -> Self {
        SimulatedBoard { wire }
    }
}

struct OpenBoard {
    wire: BoardWire,
}

const DESCRIBE: &str = "simulated BU0836 pedal box (following a pedal demand)";

impl DeviceOpener for SimulatedBoard {
    fn open(&mut self) -> Result<Box<dyn PedalDevice>, DeviceError> {
        if self.wire.0.lock().expect("board wire").plugged {
            Ok(Box::new(OpenBoard {
                wire: self.wire.clone(),
            }))
        } else {
            Err(DeviceError::NotFound(format!(
                "{DESCRIBE}: no pedal demand"
            )))
        }
    }
}

impl PedalDevice for OpenBoard {
    fn describe(&self) -> String {
        DESCRIBE.into()
    }

    fn report_descriptor(&mut self) -> Result<Vec<u8>, DeviceError> {
        parse_hex(BOARD_DESCRIPTOR_HEX).map_err(|e| DeviceError::Descriptor(e.to_string()))
    }

    fn read_report(&mut self, buf: &mut [u8], _timeout_ms: i32) -> Result<usize, DeviceError> {
        let mut w = self.wire.0.lock().expect("board wire");
        if !w.plugged {
            return Err(DeviceError::Io(
                "pedal demand lost (simulated unplug)".into(),
            ));
        }
        match w.report.take() {
            None => Ok(0),
            Some(r) => {
                let n = r.len().min(buf.len());
                buf[..n].copy_from_slice(&r[..n]);
                Ok(n)
            }
        }
    }
}
