//! The HID path, device-free: descriptors are parsed by the shared `rigsim-hid` crate (limits and
//! errors included); [`fields`] is the pedals' reading of them — named axes, numbered buttons —
//! and the input-report decoder. The hidapi backend ([`crate::device::hid`]) feeds its bytes
//! through exactly this code, and so do the tests.

pub mod fields;

pub use fields::{AxisId, FieldMap, RawInputs, ReportError, VariableField};
pub use rigsim_hid::{hex, DescriptorError, ReportDescriptor, Usage};
