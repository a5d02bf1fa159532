//! Why a report descriptor was refused: always the byte offset and the item, and for a broken
//! bound which one and its value.

use crate::limits::Limit;
use std::fmt;

/// A refused descriptor.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("report descriptor byte {offset} ({item}): {problem}")]
pub struct DescriptorError {
    /// Byte offset of the offending item's prefix (the descriptor length for problems found at
    /// its end).
    pub offset: usize,
    /// The item's name, e.g. "Report Count", or "end of descriptor".
    pub item: &'static str,
    pub problem: Problem,
}

/// What was wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Problem {
    /// The item's data runs past the end of the descriptor.
    Truncated {
        needed: usize,
        left: usize,
    },
    /// A declared value is above its bound.
    OverLimit {
        limit: Limit,
        value: u64,
        max: u64,
    },
    PopWithoutPush,
    EndCollectionWithoutCollection,
    /// Collections still open at the end.
    UnclosedCollections(usize),
    /// Report ID 0 is reserved, and IDs are one byte (HID 1.11 §6.2.2.7).
    BadReportId(u32),
    /// Usage Minimum above Usage Maximum.
    ReversedUsageRange {
        min: u32,
        max: u32,
    },
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::Truncated { needed, left } => {
                write!(
                    f,
                    "truncated: the item needs {needed} more byte(s), {left} left"
                )
            }
            Problem::OverLimit { limit, value, max } => {
                write!(f, "{} {value} is above the limit {max}", limit.describe())
            }
            Problem::PopWithoutPush => write!(f, "Pop without a matching Push"),
            Problem::EndCollectionWithoutCollection => {
                write!(f, "End Collection without an open Collection")
            }
            Problem::UnclosedCollections(n) => write!(f, "{n} collection(s) left open"),
            Problem::BadReportId(id) => {
                write!(f, "Report ID {id} (expected 1..=255; 0 is reserved)")
            }
            Problem::ReversedUsageRange { min, max } => {
                write!(f, "Usage Minimum {min:#x} is above Usage Maximum {max:#x}")
            }
        }
    }
}
