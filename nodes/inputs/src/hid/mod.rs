//! The HID path, device-free: report-descriptor parsing and input-report decoding. The hidapi
//! backend ([`crate::device::hid`]) feeds its bytes through exactly this code, and so do the tests.

pub mod descriptor;
pub mod fields;
pub mod hex;

pub use descriptor::{ReportDescriptor, Usage};
pub use fields::{AxisId, FieldMap, RawInputs, ReportError};
