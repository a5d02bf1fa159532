//! USB HID report descriptors and report bit fields, for every rigsim node that talks to a HID
//! device (the FFB wheel's PID reports, the pedal board's axes and buttons).
//!
//! * [`item`]: the item walk (short and long items, data sizes);
//! * [`ReportDescriptor::parse`]: global state with Push/Pop, local usages and usage ranges,
//!   collections, report IDs, and the bit layout of every Input/Output/Feature field;
//! * [`Limits`]: every count a descriptor declares is bounded before it is used, and a refused
//!   descriptor gets a [`DescriptorError`] with the byte offset, the item and the bound;
//! * [`bits`]: bounds-checked reads and writes of report bit fields;
//! * [`hex`]: annotated hex text, the format of the descriptor fixtures.
//!
//! What the fields *mean* (PID effects, steering axes, pedal axes) stays with each node.

pub mod bits;
pub mod descriptor;
pub mod error;
pub mod hex;
pub mod item;
pub mod limits;
mod parser;
pub mod usage;

pub use bits::{get_bits, put_bits, sign_extend};
pub use descriptor::{flags, Collection, Field, ReportDescriptor, ReportKind};
pub use error::{DescriptorError, Problem};
pub use limits::{Limit, Limits};
pub use usage::{
    usage, usage_id, usage_page, Usage, PAGE_BUTTON, PAGE_GENERIC_DESKTOP, PAGE_PID,
    PAGE_SIMULATION,
};
