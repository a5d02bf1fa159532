//! USB HID PID force-feedback wheels: [`descriptor`] (report-descriptor parser), [`pid`] (PID
//! output/feature report builders), [`input`] (steering axis and buttons from the input report),
//! [`backend`] (the device over hidapi).

pub mod backend;
pub mod descriptor;
pub mod input;
pub mod pid;

pub use backend::{HidWheel, HidWheelConfig};
