//! HID report-descriptor parser (Device Class Definition for HID 1.11, §6.2.2).
//!
//! Why our own: the pedal board (Leo Bodnar BU0836 style) is a plain joystick, but boards differ by
//! firmware in axis order, report size and whether report IDs are used, so nothing about offsets may
//! be assumed. This parser walks the short items (main, global, local — including Push/Pop and
//! report IDs), expands usages (single and Usage Minimum/Maximum) and lays out every *Input* main
//! item as fields with bit offsets. Output and Feature items are parsed (to keep the state right)
//! but not laid out: pedals only need input reports.

use std::collections::BTreeMap;
use thiserror::Error;

/// A 32-bit HID usage: usage page in the high 16 bits, usage id in the low 16 bits.
pub type Usage = u32;

/// Usage page Generic Desktop (HID Usage Tables 1.3, §4).
pub const PAGE_GENERIC_DESKTOP: u16 = 0x01;
/// Usage page Simulation Controls (§5).
pub const PAGE_SIMULATION: u16 = 0x02;
/// Usage page Button (§12).
pub const PAGE_BUTTON: u16 = 0x09;

/// Builds a 32-bit usage from page and id.
pub const fn usage(page: u16, id: u16) -> Usage {
    ((page as u32) << 16) | id as u32
}

/// Page of a 32-bit usage.
pub const fn usage_page(u: Usage) -> u16 {
    (u >> 16) as u16
}

/// Id of a 32-bit usage within its page.
pub const fn usage_id(u: Usage) -> u16 {
    (u & 0xFFFF) as u16
}

/// Why a descriptor was refused. Offsets are byte offsets into the descriptor.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum DescriptorError {
    #[error("report descriptor truncated at byte {offset}: item needs {needed} data byte(s), {left} left")]
    Truncated {
        offset: usize,
        needed: usize,
        left: usize,
    },
    #[error("report descriptor byte {offset}: Pop without a matching Push")]
    PopWithoutPush { offset: usize },
    #[error("report descriptor byte {offset}: End Collection without an open Collection")]
    UnbalancedEndCollection { offset: usize },
    #[error("report descriptor byte {offset}: Input item with report size {size} bits (expected 1..=32)")]
    BadReportSize { offset: usize, size: u32 },
    #[error("report descriptor byte {offset}: Report ID 0 is reserved (expected 1..=255)")]
    ReportIdZero { offset: usize },
    #[error(
        "report descriptor byte {offset}: Usage Minimum {min:#x} above Usage Maximum {max:#x}"
    )]
    UsageRange { offset: usize, min: u32, max: u32 },
    #[error("report descriptor byte {offset}: Usage Minimum/Maximum range of {len} usages is too large (max 1024)")]
    UsageRangeTooLarge { offset: usize, len: u32 },
    #[error("report descriptor: {0} collection(s) left open at the end")]
    UnclosedCollection(usize),
}

/// Flags of an Input main item (HID 1.11 §6.2.2.5), bit 0..2 and 6.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InputFlags {
    /// Bit 0 set: Constant (padding or fixed data), not Data.
    pub constant: bool,
    /// Bit 1 set: Variable (one field per usage), clear: Array (fields hold usage indices).
    pub variable: bool,
    /// Bit 2 set: Relative, clear: Absolute.
    pub relative: bool,
    /// Bit 6 set: the field has a null state (values outside logical min/max mean "no data").
    pub null_state: bool,
}

impl InputFlags {
    fn from_bits(bits: u32) -> Self {
        InputFlags {
            constant: bits & 0x01 != 0,
            variable: bits & 0x02 != 0,
            relative: bits & 0x04 != 0,
            null_state: bits & 0x40 != 0,
        }
    }
}

/// One variable field of an input report: one value for one usage.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VariableField {
    pub usage: Usage,
    /// Bit offset from the first data byte (after the report ID byte, if any), LSB first.
    pub bit_offset: u32,
    /// Width [bits], 1..=32.
    pub bit_size: u32,
    pub logical_min: i32,
    pub logical_max: i32,
    /// Values are two's-complement (logical minimum < 0), so they are sign-extended.
    pub signed: bool,
    pub flags: InputFlags,
}

/// An array field: `count` slots of `bit_size` bits, each holding an index into `usages`
/// (logical minimum ↦ `usages[0]`); used for buttons on some boards.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArrayField {
    pub usages: Vec<Usage>,
    pub bit_offset: u32,
    pub bit_size: u32,
    pub count: u32,
    pub logical_min: i32,
    pub logical_max: i32,
    pub signed: bool,
}

/// All input fields of one report ID.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct InputReportLayout {
    /// 0 when the descriptor uses no report IDs (then reports carry no ID byte).
    pub report_id: u8,
    pub variables: Vec<VariableField>,
    pub arrays: Vec<ArrayField>,
    /// Data length [bits] after the report ID byte (data, constants and padding).
    pub bit_len: u32,
}

impl InputReportLayout {
    /// Data length [bytes] after the report ID byte.
    pub fn byte_len(&self) -> usize {
        self.bit_len.div_ceil(8) as usize
    }
}

/// The parsed descriptor: the input report layouts by report ID, and the application collections.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ReportDescriptor {
    /// Input report layouts by report ID (0 = no report IDs used).
    pub inputs: BTreeMap<u8, InputReportLayout>,
    /// True when any Report ID item appeared: every report then starts with its ID byte.
    pub uses_report_ids: bool,
    /// Usages of the top-level (application) collections, e.g. Generic Desktop / Joystick.
    pub applications: Vec<Usage>,
}

#[derive(Debug, Clone, Copy, Default)]
struct Globals {
    usage_page: u16,
    logical_min: i32,
    logical_max: i32,
    report_size: u32,
    report_count: u32,
    report_id: u8,
}

#[derive(Debug, Default)]
struct Locals {
    /// (usage, had_explicit_page): ids given with ≤ 2 data bytes get the usage page concatenated at
    /// the main item (HID 1.11 §6.2.2.8).
    usages: Vec<(u32, bool)>,
    usage_min: Option<(u32, bool)>,
}

fn unsigned(data: &[u8]) -> u32 {
    data.iter()
        .rev()
        .fold(0u32, |acc, &b| (acc << 8) | b as u32)
}

fn signed(data: &[u8]) -> i32 {
    match data.len() {
        0 => 0,
        1 => data[0] as i8 as i32,
        2 => i16::from_le_bytes([data[0], data[1]]) as i32,
        _ => i32::from_le_bytes([data[0], data[1], data[2], data[3]]),
    }
}

impl ReportDescriptor {
    /// Parses a raw report descriptor (as returned by `HidDevice::get_report_descriptor` or read
    /// from sysfs `report_descriptor`).
    pub fn parse(bytes: &[u8]) -> Result<Self, DescriptorError> {
        let mut out = ReportDescriptor::default();
        let mut g = Globals::default();
        let mut stack: Vec<Globals> = Vec::new();
        let mut l = Locals::default();
        let mut collection_depth = 0usize;
        let mut i = 0usize;
        while i < bytes.len() {
            let offset = i;
            let prefix = bytes[i];
            i += 1;
            if prefix == 0xFE {
                // Long item: bDataSize, bLongItemTag, data. None are defined; skip.
                if i + 2 > bytes.len() {
                    return Err(DescriptorError::Truncated {
                        offset,
                        needed: 2,
                        left: bytes.len() - i,
                    });
                }
                let size = bytes[i] as usize;
                i += 2;
                if i + size > bytes.len() {
                    return Err(DescriptorError::Truncated {
                        offset,
                        needed: size,
                        left: bytes.len() - i,
                    });
                }
                i += size;
                continue;
            }
            let size = match prefix & 0x03 {
                3 => 4,
                n => n as usize,
            };
            if i + size > bytes.len() {
                return Err(DescriptorError::Truncated {
                    offset,
                    needed: size,
                    left: bytes.len() - i,
                });
            }
            let data = &bytes[i..i + size];
            i += size;
            let tag = prefix >> 4;
            match (prefix >> 2) & 0x03 {
                // Main items.
                0 => {
                    match tag {
                        0x8 => out.add_input(offset, &g, &l, unsigned(data))?,
                        0xA => {
                            if collection_depth == 0 {
                                let app = resolve(&l, g.usage_page).into_iter().next().unwrap_or(0);
                                out.applications.push(app);
                            }
                            collection_depth += 1;
                        }
                        0xC => {
                            collection_depth = collection_depth
                                .checked_sub(1)
                                .ok_or(DescriptorError::UnbalancedEndCollection { offset })?;
                        }
                        _ => {} // Output (0x9), Feature (0xB): not laid out.
                    }
                    l = Locals::default(); // Local items apply to the next main item only.
                }
                // Global items.
                1 => match tag {
                    0x0 => g.usage_page = unsigned(data) as u16,
                    0x1 => g.logical_min = signed(data),
                    0x2 => {
                        // A maximum such as 0xFF in one byte means 255 when the minimum is not
                        // negative (same reading as the Linux HID core).
                        g.logical_max = if g.logical_min < 0 {
                            signed(data)
                        } else {
                            unsigned(data) as i32
                        };
                    }
                    0x7 => g.report_size = unsigned(data),
                    0x8 => {
                        let id = unsigned(data);
                        if id == 0 || id > 255 {
                            return Err(DescriptorError::ReportIdZero { offset });
                        }
                        g.report_id = id as u8;
                        out.uses_report_ids = true;
                    }
                    0x9 => g.report_count = unsigned(data),
                    0xA => stack.push(g),
                    0xB => {
                        g = stack
                            .pop()
                            .ok_or(DescriptorError::PopWithoutPush { offset })?
                    }
                    _ => {} // Physical min/max, unit, unit exponent: not needed for counts.
                },
                // Local items.
                2 => {
                    let explicit_page = size == 4;
                    match tag {
                        0x0 => l.usages.push((unsigned(data), explicit_page)),
                        0x1 => l.usage_min = Some((unsigned(data), explicit_page)),
                        0x2 => {
                            let (min, min_page) = l.usage_min.take().unwrap_or((0, false));
                            let max = unsigned(data);
                            let (min_full, max_full) = if explicit_page || min_page {
                                (min, max)
                            } else {
                                (min & 0xFFFF, max & 0xFFFF)
                            };
                            if min_full > max_full {
                                return Err(DescriptorError::UsageRange {
                                    offset,
                                    min: min_full,
                                    max: max_full,
                                });
                            }
                            let len = max_full - min_full + 1;
                            if len > 1024 {
                                return Err(DescriptorError::UsageRangeTooLarge { offset, len });
                            }
                            for u in min_full..=max_full {
                                l.usages.push((u, explicit_page || min_page));
                            }
                        }
                        _ => {} // Designators, strings, delimiters.
                    }
                }
                _ => {} // Reserved item type: skip.
            }
        }
        if collection_depth != 0 {
            return Err(DescriptorError::UnclosedCollection(collection_depth));
        }
        Ok(out)
    }

    fn add_input(
        &mut self,
        offset: usize,
        g: &Globals,
        l: &Locals,
        bits: u32,
    ) -> Result<(), DescriptorError> {
        let flags = InputFlags::from_bits(bits);
        let id = g.report_id;
        let report = self.inputs.entry(id).or_insert_with(|| InputReportLayout {
            report_id: id,
            ..Default::default()
        });
        let total = g.report_size.saturating_mul(g.report_count);
        if flags.constant || total == 0 {
            report.bit_len += total; // Padding.
            return Ok(());
        }
        if g.report_size == 0 || g.report_size > 32 {
            return Err(DescriptorError::BadReportSize {
                offset,
                size: g.report_size,
            });
        }
        let usages = resolve(l, g.usage_page);
        let signed = g.logical_min < 0;
        if flags.variable {
            for k in 0..g.report_count {
                // Fewer usages than fields: the last usage repeats (HID 1.11 §6.2.2.8).
                let Some(&usage) = usages.get(k as usize).or(usages.last()) else {
                    break;
                };
                report.variables.push(VariableField {
                    usage,
                    bit_offset: report.bit_len + k * g.report_size,
                    bit_size: g.report_size,
                    logical_min: g.logical_min,
                    logical_max: g.logical_max,
                    signed,
                    flags,
                });
            }
        } else {
            report.arrays.push(ArrayField {
                usages,
                bit_offset: report.bit_len,
                bit_size: g.report_size,
                count: g.report_count,
                logical_min: g.logical_min,
                logical_max: g.logical_max,
                signed,
            });
        }
        report.bit_len += total;
        Ok(())
    }
}

fn resolve(l: &Locals, page: u16) -> Vec<Usage> {
    l.usages
        .iter()
        .map(|&(u, explicit)| {
            if explicit {
                u
            } else {
                usage(page, (u & 0xFFFF) as u16)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signed_logical_max_reading_follows_minimum() {
        // Logical Min 0, Logical Max 0xFF (one byte) = 255 (unsigned reading), not -1.
        let d = [
            0x05, 0x01, 0x09, 0x30, 0x15, 0x00, 0x25, 0xFF, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02,
        ];
        let r = ReportDescriptor::parse(&d).unwrap();
        let f = &r.inputs[&0].variables[0];
        assert_eq!((f.logical_min, f.logical_max, f.signed), (0, 255, false));
        // Logical Min -127 (0x81), Logical Max 127: signed field.
        let d = [
            0x05, 0x01, 0x09, 0x30, 0x15, 0x81, 0x25, 0x7F, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02,
        ];
        let r = ReportDescriptor::parse(&d).unwrap();
        let f = &r.inputs[&0].variables[0];
        assert_eq!((f.logical_min, f.logical_max, f.signed), (-127, 127, true));
    }

    #[test]
    fn pop_without_push_is_an_error_with_offset() {
        let d = [0x05, 0x01, 0xB4];
        assert_eq!(
            ReportDescriptor::parse(&d),
            Err(DescriptorError::PopWithoutPush { offset: 2 })
        );
    }

    #[test]
    fn truncated_item_is_an_error() {
        // Logical Maximum with a 2-byte data size but only one byte left.
        let d = [0x05, 0x01, 0x26, 0xFF];
        assert_eq!(
            ReportDescriptor::parse(&d),
            Err(DescriptorError::Truncated {
                offset: 2,
                needed: 2,
                left: 1
            })
        );
    }

    #[test]
    fn unclosed_collection_is_an_error() {
        let d = [0x05, 0x01, 0x09, 0x04, 0xA1, 0x01];
        assert_eq!(
            ReportDescriptor::parse(&d),
            Err(DescriptorError::UnclosedCollection(1))
        );
    }

    #[test]
    fn extended_usage_keeps_its_own_page() {
        // Usage page Generic Desktop, then a 4-byte usage naming Simulation Controls / Brake (0x0002_00C5).
        let d = [
            0x05, 0x01, 0x0B, 0xC5, 0x00, 0x02, 0x00, 0x15, 0x00, 0x26, 0xFF, 0x0F, 0x75, 0x0C,
            0x95, 0x01, 0x81, 0x02,
        ];
        let r = ReportDescriptor::parse(&d).unwrap();
        assert_eq!(
            r.inputs[&0].variables[0].usage,
            usage(PAGE_SIMULATION, 0xC5)
        );
    }
}
