//! The state machine over the items (HID 1.11 §6.2.2): global state with Push/Pop, local state
//! reset after each main item, collections, report IDs and the running bit offset of every
//! report. Every count is checked against [`Limits`] before it sizes anything.
//!
//! Usage pages follow the Linux HID core (`hid_concatenate_last_usage_page`): a 1- or 2-byte
//! usage takes the usage page in effect when it is declared, and a Usage Page item after the
//! last usages of a main item (e.g. `09 30 05 01 81 02`) applies to those trailing usages.

use crate::descriptor::{Collection, Field, ReportDescriptor, ReportKind};
use crate::error::{DescriptorError, Problem};
use crate::item::{items, Item, ItemType};
use crate::limits::{Limit, Limits};
use crate::usage::{usage, usage_page, Usage};

#[derive(Debug, Clone, Copy, Default)]
struct Globals {
    usage_page: u16,
    logical_min: i32,
    logical_max: i32,
    physical_min: i32,
    physical_max: i32,
    unit_exponent: i32,
    unit: u32,
    report_size: u32,
    report_id: u8,
    report_count: u32,
}

#[derive(Debug, Default)]
struct Locals {
    /// (usage, given as a 4-byte extended usage).
    usages: Vec<(Usage, bool)>,
    /// Usage Minimum (data, data size).
    usage_min: Option<(u32, usize)>,
}

struct Parser<'l> {
    limits: &'l Limits,
    out: ReportDescriptor,
    g: Globals,
    stack: Vec<Globals>,
    l: Locals,
    /// Usages of the open collections, outermost first.
    open: Vec<Usage>,
    total_usages: usize,
    total_elements: u64,
}

fn err(item: &Item, problem: Problem) -> DescriptorError {
    DescriptorError {
        offset: item.offset,
        item: item.name(),
        problem,
    }
}

fn over(item: &Item, limit: Limit, value: u64, limits: &Limits) -> DescriptorError {
    err(
        item,
        Problem::OverLimit {
            limit,
            value,
            max: limit.value_in(limits),
        },
    )
}

impl ReportDescriptor {
    /// Parses a report descriptor with the default [`Limits`].
    pub fn parse(desc: &[u8]) -> Result<Self, DescriptorError> {
        Self::parse_with(desc, &Limits::default())
    }

    /// Parses a report descriptor, refusing anything beyond `limits`.
    pub fn parse_with(desc: &[u8], limits: &Limits) -> Result<Self, DescriptorError> {
        if desc.len() > limits.descriptor_len {
            return Err(DescriptorError {
                offset: limits.descriptor_len,
                item: "descriptor",
                problem: Problem::OverLimit {
                    limit: Limit::DescriptorLen,
                    value: desc.len() as u64,
                    max: limits.descriptor_len as u64,
                },
            });
        }
        let mut p = Parser {
            limits,
            out: ReportDescriptor::default(),
            g: Globals::default(),
            stack: Vec::new(),
            l: Locals::default(),
            open: Vec::new(),
            total_usages: 0,
            total_elements: 0,
        };
        for item in items(desc) {
            let item = item?;
            match item.kind {
                ItemType::Main => p.main(&item)?,
                ItemType::Global => p.global(&item)?,
                ItemType::Local => p.local(&item)?,
                ItemType::Reserved => {}
            }
        }
        if !p.open.is_empty() {
            return Err(DescriptorError {
                offset: desc.len(),
                item: "end of descriptor",
                problem: Problem::UnclosedCollections(p.open.len()),
            });
        }
        Ok(p.out)
    }
}

impl Parser<'_> {
    fn global(&mut self, it: &Item) -> Result<(), DescriptorError> {
        let g = &mut self.g;
        match it.tag {
            0x0 => g.usage_page = it.data as u16,
            0x1 => g.logical_min = it.signed(),
            // Logical Maximum is unsigned when the minimum is not negative (0..255 written as the
            // one byte 0xFF), as the Linux HID core reads it.
            0x2 => {
                g.logical_max = if g.logical_min < 0 {
                    it.signed()
                } else {
                    it.data as i32
                }
            }
            0x3 => g.physical_min = it.signed(),
            0x4 => {
                g.physical_max = if g.physical_min < 0 {
                    it.signed()
                } else {
                    it.data as i32
                }
            }
            // A one-byte exponent is a signed nibble (HID 1.11 §6.2.2.7: 0x8..0xF = −8..−1).
            0x5 => {
                g.unit_exponent = if it.size == 1 && it.data < 16 {
                    ((it.data << 28) as i32) >> 28
                } else {
                    it.signed()
                }
            }
            0x6 => g.unit = it.data,
            0x7 => {
                if it.data > self.limits.report_size_bits {
                    return Err(over(it, Limit::ReportSize, it.data as u64, self.limits));
                }
                g.report_size = it.data;
            }
            0x8 => {
                if it.data == 0 || it.data > 255 {
                    return Err(err(it, Problem::BadReportId(it.data)));
                }
                g.report_id = it.data as u8;
                self.out.uses_report_ids = true;
            }
            0x9 => {
                if it.data > self.limits.report_count {
                    return Err(over(it, Limit::ReportCount, it.data as u64, self.limits));
                }
                g.report_count = it.data;
            }
            0xA => {
                if self.stack.len() >= self.limits.push_depth {
                    let depth = self.stack.len() as u64 + 1;
                    return Err(over(it, Limit::PushDepth, depth, self.limits));
                }
                self.stack.push(*g);
            }
            0xB => {
                *g = self
                    .stack
                    .pop()
                    .ok_or_else(|| err(it, Problem::PopWithoutPush))?
            }
            _ => {}
        }
        Ok(())
    }

    fn add_usages(&mut self, it: &Item, n: u64) -> Result<(), DescriptorError> {
        let now = self.l.usages.len() as u64 + n;
        if now > self.limits.usages_per_item as u64 {
            return Err(over(it, Limit::UsagesPerItem, now, self.limits));
        }
        Ok(())
    }

    fn local(&mut self, it: &Item) -> Result<(), DescriptorError> {
        let page = self.g.usage_page;
        match it.tag {
            0x0 => {
                self.add_usages(it, 1)?;
                let u = if it.size == 4 {
                    (it.data, true)
                } else {
                    (usage(page, it.data as u16), false)
                };
                self.l.usages.push(u);
            }
            0x1 => self.l.usage_min = Some((it.data, it.size)),
            0x2 => {
                // A missing Usage Minimum is 0, as in the Linux HID core.
                let (min, min_size) = self.l.usage_min.take().unwrap_or((0, 0));
                let extended = it.size == 4 || min_size == 4;
                // A 4-byte bound names its page; the other bound shares it. Otherwise both take
                // the current usage page.
                let high = if it.size == 4 {
                    it.data & 0xFFFF_0000
                } else if min_size == 4 {
                    min & 0xFFFF_0000
                } else {
                    (page as u32) << 16
                };
                let lo = if min_size == 4 {
                    min
                } else {
                    high | (min & 0xFFFF)
                };
                let hi = if it.size == 4 {
                    it.data
                } else {
                    high | (it.data & 0xFFFF)
                };
                if lo > hi {
                    return Err(err(it, Problem::ReversedUsageRange { min: lo, max: hi }));
                }
                let n = (hi - lo) as u64 + 1;
                if n > self.limits.usage_range as u64 {
                    return Err(over(it, Limit::UsageRange, n, self.limits));
                }
                self.add_usages(it, n)?;
                self.l.usages.extend((lo..=hi).map(|u| (u, extended)));
            }
            _ => {} // Designators, strings, delimiters: not needed.
        }
        Ok(())
    }

    /// The local usages with the trailing-page rule of the module doc applied.
    fn take_usages(&mut self) -> Vec<Usage> {
        let page = self.g.usage_page;
        let mut v = std::mem::take(&mut self.l.usages);
        for (u, extended) in v.iter_mut().rev() {
            if *extended {
                continue;
            }
            if usage_page(*u) == page {
                break;
            }
            *u = usage(page, *u as u16);
        }
        v.into_iter().map(|(u, _)| u).collect()
    }

    fn main(&mut self, it: &Item) -> Result<(), DescriptorError> {
        let kind = match it.tag {
            0x8 => Some(ReportKind::Input),
            0x9 => Some(ReportKind::Output),
            0xB => Some(ReportKind::Feature),
            _ => None,
        };
        let usages = self.take_usages();
        self.l = Locals::default(); // Local items apply to the next main item only.
        match (it.tag, kind) {
            (_, Some(kind)) => self.field(it, kind, usages),
            (0xA, _) => {
                if self.open.len() >= self.limits.collection_depth {
                    let depth = self.open.len() as u64 + 1;
                    return Err(over(it, Limit::CollectionDepth, depth, self.limits));
                }
                if self.out.collections.len() >= self.limits.collections {
                    let n = self.out.collections.len() as u64 + 1;
                    return Err(over(it, Limit::Collections, n, self.limits));
                }
                let u = usages.first().copied().unwrap_or(0);
                self.out.collections.push(Collection {
                    usage: u,
                    kind: it.data as u8,
                    depth: self.open.len(),
                    offset: it.offset,
                });
                self.open.push(u);
                Ok(())
            }
            (0xC, _) => {
                self.open
                    .pop()
                    .ok_or_else(|| err(it, Problem::EndCollectionWithoutCollection))?;
                Ok(())
            }
            _ => Ok(()),
        }
    }

    fn field(
        &mut self,
        it: &Item,
        kind: ReportKind,
        usages: Vec<Usage>,
    ) -> Result<(), DescriptorError> {
        let g = self.g;
        let limits = self.limits;
        let off = self.out.report_bits.entry((kind, g.report_id)).or_insert(0);
        // Both factors are within their limits (≤ 256 × 12288), so this cannot overflow.
        let bits = g.report_size * g.report_count;
        let end = *off as u64 + bits as u64;
        let max_bits = limits.report_len_bytes as u64 * 8;
        if end > max_bits {
            return Err(over(it, Limit::ReportLen, end.div_ceil(8), limits));
        }
        let bit_offset = *off;
        *off = end as u32;
        if bits == 0 {
            return Ok(());
        }
        if self.out.fields.len() >= limits.fields {
            let n = self.out.fields.len() as u64 + 1;
            return Err(over(it, Limit::Fields, n, limits));
        }
        let total = self.total_usages + usages.len();
        if total > limits.total_usages {
            return Err(over(it, Limit::TotalUsages, total as u64, limits));
        }
        if it.data & crate::descriptor::flags::CONSTANT == 0 {
            let elements = self.total_elements + g.report_count as u64;
            if elements > limits.total_elements {
                return Err(over(it, Limit::TotalElements, elements, limits));
            }
            self.total_elements = elements;
        }
        self.total_usages = total;
        self.out.fields.push(Field {
            kind,
            report_id: g.report_id,
            bit_offset,
            bit_size: g.report_size,
            count: g.report_count,
            logical_min: g.logical_min,
            logical_max: g.logical_max,
            physical_min: g.physical_min,
            physical_max: g.physical_max,
            unit: g.unit,
            unit_exponent: g.unit_exponent,
            flags: it.data,
            usages,
            collections: self.open.clone(),
        });
        Ok(())
    }
}
