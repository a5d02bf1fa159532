//! USB HID PID force-feedback wheels. Report descriptors are parsed by the shared `rigsim-hid`
//! crate; here: [`pid`] (PID output/feature report builders), [`input`] (steering axis and
//! buttons from the input report), [`backend`] (the wheel: the PID report path over a
//! [`transport::PidTransport`]), [`transport`] (hidapi for a real wheel), [`socket`] (a Unix
//! datagram socket to a simulated PID device in another process) and [`pid_device`] (that
//! simulated device: it decodes the reports and plays effects for their duration).

pub mod backend;
pub mod input;
pub mod pid;
pub mod pid_device;
pub mod socket;
pub mod transport;

pub use backend::{HidWheel, HidWheelConfig, PidWheel};
