//! # rigsim-inputs — the pedals
//!
//! Throttle (120° rotary sensor, 0–5 V) and hydraulic brake line pressure (one pressure sensor in
//! the line, up to ≈110 bar) read through a 12-bit USB HID joystick board (Leo Bodnar BU0836
//! style), thesis §2.2.2.
//!
//! Pure library modules, tested without a device or a clock:
//! - [`hid`]: report-descriptor parser and input-report decoder.
//! - [`calibration`]: the calibration file (TOML, units in key names), load/validate/save.
//! - [`processing`]: counts → volts → bar / travel, dead zones, curves, low-pass, fault
//!   detection, the disconnect policy.
//! - [`source`]: mock profiles, replay, and follow mode — a simulated pedal box that turns
//!   another node's pedal demand into BU0836 reports and runs them through the real path.
pub mod calibrate;
pub mod calibration;
pub mod cli;
pub mod device;
pub mod hid;
pub mod monitor;
pub mod node;
pub mod processing;
pub mod source;

pub use calibration::Calibration;
pub use processing::{Binding, PedalOutput, PedalProcessor, PedalReading};
