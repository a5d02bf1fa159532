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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::Calibration;
    use crate::source::pedal_box::PedalBox;
    use crate::source::Pedals;
    use rigsim_schemas::{DeviceStatus, DriverInputs};

    const MS: i64 = 1_000_000;

    /// Issue 16, item 7: a board that stays plugged in but stops sending reports (no read error)
    /// is not live for ever: after `fallback.stale_ms` (default 250) its output is the disconnect
    /// policy's (throttle 0, status Disconnected), and the reported input age is the silence.
    #[test]
    fn a_board_that_stops_reporting_goes_stale_and_comes_back() {
        let cal = Calibration::default();
        assert_eq!(cal.fallback.stale_ms, 250.0, "the documented default");
        let wire = BoardWire::default();
        let pedal_box = PedalBox::new(&cal).unwrap();
        let demand = DriverInputs {
            throttle: 0.5,
            brake_bar: 30.0,
            ..Default::default()
        };
        let report = pedal_box.report(&pedal_box.reading(&demand));
        let mut pedals = Pedals::device(SimulatedBoard::new(wire.clone()), &cal);
        // 100 ms of reports, one per 1 ms tick.
        for t in 0..=100 {
            wire.send(report.clone());
            let out = pedals.tick(t * MS);
            assert_eq!(pedals.input_age_ms(t * MS), 0.0);
            if t == 100 {
                assert_ne!(out.status, DeviceStatus::Disconnected);
                assert!(out.throttle > 0.4, "{out:?}");
            }
        }
        // Silence, still plugged in: live up to 250 ms without a report...
        for t in 101..=350 {
            let out = pedals.tick(t * MS);
            assert_ne!(out.status, DeviceStatus::Disconnected, "at {t} ms");
        }
        assert_eq!(pedals.input_age_ms(350 * MS), 250.0);
        // ...not after.
        let out = pedals.tick(351 * MS);
        assert_eq!(out.status, DeviceStatus::Disconnected);
        assert_eq!(out.throttle, 0.0);
        assert_eq!(pedals.input_age_ms(351 * MS), 251.0);
        assert!(pedals.describe().contains("no report for 251 ms"));
        let events = pedals.take_events().join("\n");
        assert!(events.contains("pedals stale"), "{events}");
        // The brake follows the fallback policy: held 200 ms at the last live pressure, then
        // ramped at 50 bar/s toward 20 bar.
        let held = pedals.tick(500 * MS).brake_bar;
        assert!(
            (held - out.brake_bar).abs() < 1e-9,
            "{held} vs {}",
            out.brake_bar
        );
        // Reports again: live at once.
        wire.send(report);
        let out = pedals.tick(600 * MS);
        assert_ne!(out.status, DeviceStatus::Disconnected);
        assert_eq!(pedals.input_age_ms(600 * MS), 0.0);
        assert!(pedals.take_events().join("\n").contains("live again"));
    }
}
