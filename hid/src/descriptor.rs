//! What a parsed report descriptor holds: one [`Field`] per main item with data, the collections,
//! and the payload length of every report; and the look-ups both nodes need (a field by usage,
//! optionally inside a collection; a report's length).

use crate::bits::{get_bits, put_bits};
use crate::usage::Usage;
use std::collections::BTreeMap;

/// Which of the three report kinds a main item belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ReportKind {
    Input,
    Output,
    Feature,
}

/// Main-item flag bits (HID 1.11 §6.2.2.5).
pub mod flags {
    /// Constant (padding or fixed data), else Data.
    pub const CONSTANT: u32 = 1 << 0;
    /// Variable (one value per usage), else Array (values are usage indices).
    pub const VARIABLE: u32 = 1 << 1;
    /// Relative, else Absolute.
    pub const RELATIVE: u32 = 1 << 2;
    /// Null State: values outside the logical range mean "no data".
    pub const NULL_STATE: u32 = 1 << 6;
}

/// One main item's data: `count` elements of `bit_size` bits each, in the report of
/// (`kind`, `report_id`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    pub kind: ReportKind,
    /// 0 when the descriptor uses no report IDs.
    pub report_id: u8,
    /// Bit offset of the first element in the report payload (after the report-ID byte).
    pub bit_offset: u32,
    /// Bits per element (the Report Size), 1..=the size limit.
    pub bit_size: u32,
    /// Elements (the Report Count), 1..=the count limit.
    pub count: u32,
    pub logical_min: i32,
    pub logical_max: i32,
    /// Physical extent in `unit` × 10^`unit_exponent` (both 0 when the descriptor gives none:
    /// then it equals the logical extent, HID 1.11 §6.2.2.7).
    pub physical_min: i32,
    pub physical_max: i32,
    /// The Unit item's raw value (system nibble, then one exponent nibble per base unit).
    pub unit: u32,
    pub unit_exponent: i32,
    /// Main-item flags, see [`flags`].
    pub flags: u32,
    /// Extended usages: for a variable field, one per element (the last repeats when there are
    /// fewer); for an array field, the usages its values select (value = logical_min + index).
    pub usages: Vec<Usage>,
    /// Usages of the enclosing collections, outermost first.
    pub collections: Vec<Usage>,
}

impl Field {
    pub fn is_constant(&self) -> bool {
        self.flags & flags::CONSTANT != 0
    }
    pub fn is_variable(&self) -> bool {
        self.flags & flags::VARIABLE != 0
    }
    pub fn is_relative(&self) -> bool {
        self.flags & flags::RELATIVE != 0
    }
    pub fn has_null_state(&self) -> bool {
        self.flags & flags::NULL_STATE != 0
    }
    /// Values are two's complement (logical minimum < 0), so they are sign-extended.
    pub fn is_signed(&self) -> bool {
        self.logical_min < 0
    }
    /// Usage of element `i` of a variable field (the last usage repeats).
    pub fn usage_of(&self, i: u32) -> Option<Usage> {
        let last = self.usages.len().checked_sub(1)?;
        Some(self.usages[(i as usize).min(last)])
    }
    /// Whether the field sits inside a collection with usage `u`.
    pub fn in_collection(&self, u: Usage) -> bool {
        self.collections.contains(&u)
    }
    /// Bit offset of element `i` in the payload, `None` past the last element.
    pub fn element_offset(&self, i: u32) -> Option<u32> {
        (i < self.count).then(|| self.bit_offset + i * self.bit_size)
    }
    /// Element `i` of `payload` (sign-extended when the field is signed); `None` when it is not
    /// there or wider than 32 bits.
    pub fn read(&self, payload: &[u8], i: u32) -> Option<i64> {
        get_bits(
            payload,
            self.element_offset(i)?,
            self.bit_size,
            self.is_signed(),
        )
    }
    /// Writes element `i` of `payload` (bits past the payload are dropped). Values are written
    /// as given, not clamped: the caller chooses (HID null values lie outside the range).
    pub fn write(&self, payload: &mut [u8], i: u32, value: i64) {
        if let Some(at) = self.element_offset(i) {
            put_bits(payload, at, self.bit_size, value);
        }
    }
    /// The physical extent, or the logical one when the descriptor declares none.
    pub fn physical_extent(&self) -> (i32, i32) {
        if self.physical_min == 0 && self.physical_max == 0 {
            (self.logical_min, self.logical_max)
        } else {
            (self.physical_min, self.physical_max)
        }
    }
}

/// A Collection main item.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Collection {
    /// The collection's usage (the first usage before it; 0 when none).
    pub usage: Usage,
    /// Collection type: 0 Physical, 1 Application, 2 Logical, 3 Report, ... (HID 1.11 §6.2.2.6).
    pub kind: u8,
    /// Nesting depth: 0 for a top-level (application) collection.
    pub depth: usize,
    /// Byte offset of the Collection item.
    pub offset: usize,
}

/// Everything parsed from one descriptor.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ReportDescriptor {
    /// Main items with data, in descriptor order (constants/padding included).
    pub fields: Vec<Field>,
    /// Collections in descriptor order.
    pub collections: Vec<Collection>,
    /// Whether any Report ID item appeared: every report then starts with its ID byte.
    pub uses_report_ids: bool,
    /// Payload length [bits] of each (kind, report id) declared, excluding the ID byte.
    pub report_bits: BTreeMap<(ReportKind, u8), u32>,
}

impl ReportDescriptor {
    /// The first non-constant field of `kind` whose usages include `u`.
    pub fn find(&self, kind: ReportKind, u: Usage) -> Option<&Field> {
        self.fields
            .iter()
            .find(|f| f.kind == kind && !f.is_constant() && f.usages.contains(&u))
    }

    /// Like [`Self::find`], only among fields inside a collection with usage `coll`.
    pub fn find_in(&self, kind: ReportKind, coll: Usage, u: Usage) -> Option<&Field> {
        self.fields.iter().find(|f| {
            f.kind == kind && !f.is_constant() && f.in_collection(coll) && f.usages.contains(&u)
        })
    }

    /// Report ID of the first report of `kind` with a field inside collection `coll`.
    pub fn report_of_collection(&self, kind: ReportKind, coll: Usage) -> Option<u8> {
        self.fields
            .iter()
            .find(|f| f.kind == kind && f.in_collection(coll))
            .map(|f| f.report_id)
    }

    /// Fields of one report, in declaration order.
    pub fn fields_of(&self, kind: ReportKind, id: u8) -> impl Iterator<Item = &Field> {
        self.fields
            .iter()
            .filter(move |f| f.kind == kind && f.report_id == id)
    }

    /// Report IDs declared for `kind` (0 when the descriptor uses none), ascending.
    pub fn report_ids(&self, kind: ReportKind) -> impl Iterator<Item = u8> + '_ {
        self.report_bits
            .keys()
            .filter(move |(k, _)| *k == kind)
            .map(|(_, id)| *id)
    }

    /// Payload length of a report [bytes], excluding the ID byte (0 when not declared).
    pub fn payload_len(&self, kind: ReportKind, id: u8) -> usize {
        self.report_bits
            .get(&(kind, id))
            .map_or(0, |b| b.div_ceil(8) as usize)
    }

    /// Usages of the top-level (application) collections, e.g. Generic Desktop / Joystick.
    pub fn applications(&self) -> Vec<Usage> {
        self.collections
            .iter()
            .filter(|c| c.depth == 0)
            .map(|c| c.usage)
            .collect()
    }
}
