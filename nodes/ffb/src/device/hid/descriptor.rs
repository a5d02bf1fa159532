//! A small USB HID report-descriptor parser (HID 1.11 §6.2.2): short items of the main, global and
//! local kinds, enough to locate the fields of the reports a force-feedback wheel declares — the
//! steering axis and buttons in its input report and the USB HID PID 1.0 output/feature reports
//! (usage page 0x0F). Report IDs and bit positions always come from the device's own descriptor,
//! never from a table.

use std::collections::BTreeMap;

/// Usage pages used here.
pub const PAGE_GENERIC_DESKTOP: u16 = 0x01;
pub const PAGE_SIMULATION: u16 = 0x02;
pub const PAGE_BUTTON: u16 = 0x09;
pub const PAGE_PID: u16 = 0x0F;

/// An extended usage: page in the high 16 bits, id in the low 16.
pub const fn usage(page: u16, id: u16) -> u32 {
    ((page as u32) << 16) | id as u32
}

/// Which of the three report kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ReportKind {
    Input,
    Output,
    Feature,
}

/// One main item's data field: `count` elements of `size` bits each.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    pub kind: ReportKind,
    pub report_id: u8,
    /// Bit offset of the first element in the report payload (after the report-ID byte).
    pub bit_offset: u32,
    pub bit_size: u32,
    pub count: u32,
    pub logical_min: i32,
    pub logical_max: i32,
    /// Main-item flags (bit 0 constant, bit 1 variable (else array), bit 2 relative, ...).
    pub flags: u32,
    /// Extended usages: for a variable field, one per element (the last repeats); for an array
    /// field, the usages its values select (value = logical_min + index).
    pub usages: Vec<u32>,
    /// Extended usages of the enclosing collections, outermost first.
    pub collections: Vec<u32>,
}

impl Field {
    pub fn is_constant(&self) -> bool {
        self.flags & 1 != 0
    }
    pub fn is_variable(&self) -> bool {
        self.flags & 2 != 0
    }
    /// Usage of element `i` of a variable field.
    pub fn usage_of(&self, i: u32) -> Option<u32> {
        if self.usages.is_empty() {
            None
        } else {
            Some(self.usages[(i as usize).min(self.usages.len() - 1)])
        }
    }
    /// Whether the field sits inside a collection with this usage.
    pub fn in_collection(&self, u: u32) -> bool {
        self.collections.contains(&u)
    }
}

/// Everything parsed from one descriptor.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReportDescriptor {
    pub fields: Vec<Field>,
    /// Whether the device uses report IDs (then every report starts with its ID byte).
    pub uses_report_ids: bool,
    /// Payload length in bytes of each (kind, id), excluding the ID byte.
    pub report_bytes: BTreeMap<(ReportKind, u8), usize>,
}

/// A descriptor the parser cannot make sense of.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DescriptorError {
    #[error("report descriptor: item at byte {0} runs past the end")]
    Truncated(usize),
    #[error("report descriptor: End Collection at byte {0} without a Collection")]
    UnbalancedEnd(usize),
    #[error("report descriptor: Pop at byte {0} without a Push")]
    UnbalancedPop(usize),
    #[error("report descriptor: Report Size {size} × Count {count} at byte {at} is not plausible")]
    BadSize { at: usize, size: u32, count: u32 },
    #[error("report descriptor: Report ID 0 at byte {0} (reserved)")]
    ReportIdZero(usize),
}

#[derive(Debug, Clone, Default)]
struct Globals {
    usage_page: u16,
    logical_min: i32,
    logical_max: i32,
    report_size: u32,
    report_id: u8,
    report_count: u32,
}

fn signed(data: u32, len: usize) -> i32 {
    match len {
        1 => data as u8 as i8 as i32,
        2 => data as u16 as i16 as i32,
        _ => data as i32,
    }
}

/// Parses a report descriptor.
pub fn parse(desc: &[u8]) -> Result<ReportDescriptor, DescriptorError> {
    let mut out = ReportDescriptor::default();
    let mut g = Globals::default();
    let mut stack: Vec<Globals> = Vec::new();
    let mut usages: Vec<u32> = Vec::new();
    let mut usage_min: Option<u32> = None;
    let mut collections: Vec<u32> = Vec::new();
    let mut offsets: BTreeMap<(ReportKind, u8), u32> = BTreeMap::new();
    let mut i = 0;
    while i < desc.len() {
        let at = i;
        let prefix = desc[i];
        if prefix == 0xFE {
            // Long item: [0xFE, size, tag, data...] — none defined for HID 1.11, skipped.
            let size = *desc.get(i + 1).ok_or(DescriptorError::Truncated(at))? as usize;
            i += 3 + size;
            if i > desc.len() {
                return Err(DescriptorError::Truncated(at));
            }
            continue;
        }
        let len = [0usize, 1, 2, 4][(prefix & 3) as usize];
        if i + 1 + len > desc.len() {
            return Err(DescriptorError::Truncated(at));
        }
        let mut data = 0u32;
        for (k, b) in desc[i + 1..i + 1 + len].iter().enumerate() {
            data |= (*b as u32) << (8 * k);
        }
        i += 1 + len;
        let kind = (prefix >> 2) & 3;
        let tag = prefix >> 4;
        let ext = |d: u32, g: &Globals| {
            if len == 4 {
                d
            } else {
                usage(g.usage_page, d as u16)
            }
        };
        match kind {
            0 => {
                // Main item.
                let report_kind = match tag {
                    0x8 => Some(ReportKind::Input),
                    0x9 => Some(ReportKind::Output),
                    0xB => Some(ReportKind::Feature),
                    _ => None,
                };
                match (tag, report_kind) {
                    (_, Some(rk)) => {
                        if g.report_size > 256 || g.report_count > 4096 {
                            return Err(DescriptorError::BadSize {
                                at,
                                size: g.report_size,
                                count: g.report_count,
                            });
                        }
                        let off = offsets.entry((rk, g.report_id)).or_insert(0);
                        let bits = g.report_size * g.report_count;
                        if bits > 0 {
                            out.fields.push(Field {
                                kind: rk,
                                report_id: g.report_id,
                                bit_offset: *off,
                                bit_size: g.report_size,
                                count: g.report_count,
                                logical_min: g.logical_min,
                                logical_max: g.logical_max,
                                flags: data,
                                usages: std::mem::take(&mut usages),
                                collections: collections.clone(),
                            });
                        }
                        *off += bits;
                        out.report_bytes
                            .insert((rk, g.report_id), off.div_ceil(8) as usize);
                    }
                    (0xA, _) => collections.push(usages.first().copied().unwrap_or(0)),
                    (0xC, _) => {
                        collections
                            .pop()
                            .ok_or(DescriptorError::UnbalancedEnd(at))?;
                    }
                    _ => {}
                }
                usages.clear();
                usage_min = None;
            }
            1 => match tag {
                0x0 => g.usage_page = data as u16,
                0x1 => g.logical_min = signed(data, len),
                // Logical Maximum is signed too, unless the minimum is ≥ 0 and the value only
                // fits unsigned (e.g. 0..255 written as one byte 0xFF).
                0x2 => {
                    g.logical_max = if g.logical_min >= 0 && signed(data, len) < 0 {
                        data as i32
                    } else {
                        signed(data, len)
                    }
                }
                0x7 => g.report_size = data,
                0x8 => {
                    if data == 0 {
                        return Err(DescriptorError::ReportIdZero(at));
                    }
                    g.report_id = data as u8;
                    out.uses_report_ids = true;
                }
                0x9 => g.report_count = data,
                0xA => stack.push(g.clone()),
                0xB => g = stack.pop().ok_or(DescriptorError::UnbalancedPop(at))?,
                _ => {} // physical min/max, unit exponent, unit: not needed
            },
            2 => match tag {
                0x0 => usages.push(ext(data, &g)),
                0x1 => usage_min = Some(ext(data, &g)),
                0x2 => {
                    if let Some(lo) = usage_min.take() {
                        let hi = ext(data, &g);
                        if hi >= lo && hi - lo < 4096 {
                            usages.extend(lo..=hi);
                        }
                    }
                }
                _ => {}
            },
            _ => {}
        }
    }
    if !collections.is_empty() {
        return Err(DescriptorError::Truncated(desc.len()));
    }
    Ok(out)
}

impl ReportDescriptor {
    /// The first non-constant field of `kind` whose usages include `u`.
    pub fn find(&self, kind: ReportKind, u: u32) -> Option<&Field> {
        self.fields
            .iter()
            .find(|f| f.kind == kind && !f.is_constant() && f.usages.contains(&u))
    }

    /// Like [`Self::find`], only among fields inside a collection with usage `coll`.
    pub fn find_in(&self, kind: ReportKind, coll: u32, u: u32) -> Option<&Field> {
        self.fields.iter().find(|f| {
            f.kind == kind && !f.is_constant() && f.in_collection(coll) && f.usages.contains(&u)
        })
    }

    /// Report ID of the report (of `kind`) that is the collection `coll` (e.g. PID Set Effect).
    pub fn report_of_collection(&self, kind: ReportKind, coll: u32) -> Option<u8> {
        self.fields
            .iter()
            .find(|f| f.kind == kind && f.in_collection(coll))
            .map(|f| f.report_id)
    }

    /// Payload length of a report [bytes], excluding the ID byte.
    pub fn payload_len(&self, kind: ReportKind, id: u8) -> usize {
        self.report_bytes.get(&(kind, id)).copied().unwrap_or(0)
    }
}

/// Writes `value` into `bits` bits at `bit_offset` of `buf` (little-endian bit order, HID §8.4).
pub fn put_bits(buf: &mut [u8], bit_offset: u32, bits: u32, value: i64) {
    let v = value as u64;
    for b in 0..bits {
        let pos = (bit_offset + b) as usize;
        let (byte, bit) = (pos / 8, pos % 8);
        if byte < buf.len() {
            if (v >> b) & 1 == 1 {
                buf[byte] |= 1 << bit;
            } else {
                buf[byte] &= !(1 << bit);
            }
        }
    }
}

/// Reads `bits` bits at `bit_offset`; sign-extended when `signed`.
pub fn get_bits(buf: &[u8], bit_offset: u32, bits: u32, signed: bool) -> Option<i64> {
    if bits == 0 || bits > 32 || ((bit_offset + bits) as usize).div_ceil(8) > buf.len() {
        return None;
    }
    let mut v: u64 = 0;
    for b in 0..bits {
        let pos = (bit_offset + b) as usize;
        if (buf[pos / 8] >> (pos % 8)) & 1 == 1 {
            v |= 1 << b;
        }
    }
    if signed && bits < 64 && (v >> (bits - 1)) & 1 == 1 {
        Some(v as i64 - (1i64 << bits))
    } else {
        Some(v as i64)
    }
}
