//! From a parsed descriptor to what pedals need: named axes and numbered buttons, and the decoder
//! that turns one raw input report into their values.

use rigsim_hid::{
    get_bits, put_bits, usage, usage_id, usage_page, Field, ReportDescriptor, ReportKind, Usage,
    PAGE_BUTTON, PAGE_GENERIC_DESKTOP, PAGE_SIMULATION,
};
use std::collections::BTreeMap;
use std::fmt;
use thiserror::Error;

/// Axis usages the pedal board may report, with the names used in the calibration file.
const AXIS_NAMES: &[(Usage, &str)] = &[
    (usage(PAGE_GENERIC_DESKTOP, 0x30), "X"),
    (usage(PAGE_GENERIC_DESKTOP, 0x31), "Y"),
    (usage(PAGE_GENERIC_DESKTOP, 0x32), "Z"),
    (usage(PAGE_GENERIC_DESKTOP, 0x33), "Rx"),
    (usage(PAGE_GENERIC_DESKTOP, 0x34), "Ry"),
    (usage(PAGE_GENERIC_DESKTOP, 0x35), "Rz"),
    (usage(PAGE_GENERIC_DESKTOP, 0x36), "Slider"),
    (usage(PAGE_GENERIC_DESKTOP, 0x37), "Dial"),
    (usage(PAGE_GENERIC_DESKTOP, 0x38), "Wheel"),
    (usage(PAGE_SIMULATION, 0xBA), "Rudder"),
    (usage(PAGE_SIMULATION, 0xBB), "Throttle"),
    (usage(PAGE_SIMULATION, 0xC4), "Accelerator"),
    (usage(PAGE_SIMULATION, 0xC5), "Brake"),
    (usage(PAGE_SIMULATION, 0xC8), "Steering"),
];

/// An axis: its usage, and which occurrence of that usage it is (boards with two Sliders report
/// the usage twice). Written `X`, `Slider`, `Slider#2`, or `0x00010036` for an unnamed usage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct AxisId {
    pub usage: Usage,
    /// 1 for the first field with this usage, 2 for the second, ...
    pub instance: u8,
}

impl AxisId {
    pub fn new(usage: Usage) -> Self {
        AxisId { usage, instance: 1 }
    }

    /// Parses `X`, `rz`, `Slider#2` or a hex usage `0x00010036` (case-insensitive names).
    pub fn parse(s: &str) -> Option<AxisId> {
        let (name, instance) = match s.split_once('#') {
            Some((n, k)) => (n, k.trim().parse::<u8>().ok().filter(|&k| k >= 1)?),
            None => (s, 1),
        };
        let name = name.trim();
        let usage = if let Some(hex) = name.strip_prefix("0x").or_else(|| name.strip_prefix("0X")) {
            u32::from_str_radix(hex, 16).ok()?
        } else {
            AXIS_NAMES
                .iter()
                .find(|(_, n)| n.eq_ignore_ascii_case(name))?
                .0
        };
        Some(AxisId { usage, instance })
    }

    /// All axis names the parser knows, for error messages.
    pub fn known_names() -> String {
        AXIS_NAMES
            .iter()
            .map(|(_, n)| *n)
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl fmt::Display for AxisId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match AXIS_NAMES.iter().find(|(u, _)| *u == self.usage) {
            Some((_, n)) => write!(f, "{n}")?,
            None => write!(f, "{:#010x}", self.usage)?,
        }
        if self.instance > 1 {
            write!(f, "#{}", self.instance)?;
        }
        Ok(())
    }
}

/// One element of a variable input field: one value for one usage.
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
}

/// Where one axis sits in the reports.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AxisField {
    pub id: AxisId,
    pub report_id: u8,
    pub field: VariableField,
}

/// Where one button sits: a 1-bit variable field, or a slot of an array field.
#[derive(Debug, Clone, PartialEq, Eq)]
enum ButtonSource {
    Variable { report_id: u8, bit_offset: u32 },
}

/// Axes and buttons of a device, found from its report descriptor.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FieldMap {
    pub uses_report_ids: bool,
    /// Axes in descriptor order.
    pub axes: Vec<AxisField>,
    /// Variable buttons: button number (1-based, = usage id on the Button page) → where.
    buttons: BTreeMap<u16, ButtonSource>,
    /// Array fields of the Button page: (report id, field).
    button_arrays: Vec<(u8, Field)>,
    /// Data length [bytes] after the ID byte, per report ID.
    report_lengths: BTreeMap<u8, usize>,
}

/// Values of one decoded input report, in raw logical units (counts).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RawInputs {
    /// Axis values [counts], sign-extended where the field is signed.
    pub axes: BTreeMap<AxisId, i32>,
    /// Buttons held, bit 0 = button 1 (buttons above 32 are ignored).
    pub buttons: u32,
}

impl RawInputs {
    pub fn axis(&self, id: AxisId) -> Option<i32> {
        self.axes.get(&id).copied()
    }
}

/// Why a report could not be decoded.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum ReportError {
    #[error("empty input report")]
    Empty,
    #[error("input report with ID {0}, which the report descriptor does not declare")]
    UnknownReportId(u8),
    #[error("input report ID {report_id}: {got} data byte(s), descriptor declares {expected}")]
    TooShort {
        report_id: u8,
        got: usize,
        expected: usize,
    },
}

/// Element value at `bit_offset` (the decoder checked the report length first, so a field
/// inside the declared report is always there; a field wider than 32 bits reads 0).
fn field_value(data: &[u8], bit_offset: u32, bit_size: u32, signed: bool) -> i32 {
    get_bits(data, bit_offset, bit_size, signed).unwrap_or(0) as i32
}

impl FieldMap {
    /// Collects axes (known axis usages, and any other multi-bit variable field of the Generic
    /// Desktop or Simulation Controls pages) and buttons (Button page) from a descriptor.
    pub fn from_descriptor(d: &ReportDescriptor) -> FieldMap {
        let mut map = FieldMap {
            uses_report_ids: d.uses_report_ids,
            ..Default::default()
        };
        let mut seen: BTreeMap<Usage, u8> = BTreeMap::new();
        for rid in d.report_ids(ReportKind::Input) {
            map.report_lengths
                .insert(rid, d.payload_len(ReportKind::Input, rid));
            // Fields wider than 32 bits carry no value the pedals could use.
            for f in d
                .fields_of(ReportKind::Input, rid)
                .filter(|f| !f.is_constant() && f.bit_size <= 32)
            {
                if !f.is_variable() {
                    if f.usages.iter().any(|&u| usage_page(u) == PAGE_BUTTON) {
                        map.button_arrays.push((rid, f.clone()));
                    }
                    continue;
                }
                // One element per usage; fewer usages than elements: the last repeats (HID 1.11
                // §6.2.2.8). `count` is bounded by the parser's limits.
                for k in 0..f.count {
                    let Some(usage) = f.usage_of(k) else { break };
                    let bit_offset = f.bit_offset + k * f.bit_size;
                    let page = usage_page(usage);
                    if page == PAGE_BUTTON {
                        if f.bit_size == 1 {
                            map.buttons.insert(
                                usage_id(usage),
                                ButtonSource::Variable {
                                    report_id: rid,
                                    bit_offset,
                                },
                            );
                        }
                    } else if (page == PAGE_GENERIC_DESKTOP || page == PAGE_SIMULATION)
                        && f.bit_size > 1
                    {
                        let n = seen.entry(usage).or_insert(0);
                        *n = n.saturating_add(1);
                        map.axes.push(AxisField {
                            id: AxisId {
                                usage,
                                instance: *n,
                            },
                            report_id: rid,
                            field: VariableField {
                                usage,
                                bit_offset,
                                bit_size: f.bit_size,
                                logical_min: f.logical_min,
                                logical_max: f.logical_max,
                                signed: f.is_signed(),
                            },
                        });
                    }
                }
            }
        }
        map
    }

    /// The axis with this id, if the device has it.
    pub fn axis(&self, id: AxisId) -> Option<&AxisField> {
        self.axes.iter().find(|a| a.id == id)
    }

    /// Number of buttons found (variable buttons plus the distinct usages of button arrays).
    pub fn button_count(&self) -> usize {
        let mut all: Vec<u16> = self.buttons.keys().copied().collect();
        for (_, a) in &self.button_arrays {
            all.extend(
                a.usages
                    .iter()
                    .filter(|&&u| usage_page(u) == PAGE_BUTTON)
                    .map(|&u| usage_id(u)),
            );
        }
        all.sort_unstable();
        all.dedup();
        all.len()
    }

    /// One line per axis and a button count, for `monitor` and logs.
    pub fn summary(&self) -> String {
        let axes: Vec<String> = self
            .axes
            .iter()
            .map(|a| {
                format!(
                    "{} (report {}, bit {}, {} bits, {}..{})",
                    a.id,
                    a.report_id,
                    a.field.bit_offset,
                    a.field.bit_size,
                    a.field.logical_min,
                    a.field.logical_max
                )
            })
            .collect();
        format!(
            "axes: {}; buttons: {}",
            if axes.is_empty() {
                "none".into()
            } else {
                axes.join(", ")
            },
            self.button_count()
        )
    }

    /// Decodes one input report as hidapi returns it (first byte = report ID when the descriptor
    /// uses report IDs) and merges its values into `state`: a device with several report IDs sends
    /// each separately, and values of the others stay as they were.
    pub fn decode_into(&self, report: &[u8], state: &mut RawInputs) -> Result<u8, ReportError> {
        let (rid, data) = if self.uses_report_ids {
            let (&rid, rest) = report.split_first().ok_or(ReportError::Empty)?;
            (rid, rest)
        } else {
            if report.is_empty() {
                return Err(ReportError::Empty);
            }
            (0, report)
        };
        let expected = *self
            .report_lengths
            .get(&rid)
            .ok_or(ReportError::UnknownReportId(rid))?;
        if data.len() < expected {
            return Err(ReportError::TooShort {
                report_id: rid,
                got: data.len(),
                expected,
            });
        }
        for a in self.axes.iter().filter(|a| a.report_id == rid) {
            let f = &a.field;
            state
                .axes
                .insert(a.id, field_value(data, f.bit_offset, f.bit_size, f.signed));
        }
        for (&n, src) in &self.buttons {
            let ButtonSource::Variable {
                report_id,
                bit_offset,
            } = src;
            if *report_id == rid && (1..=32).contains(&n) {
                let bit = 1u32 << (n - 1);
                if field_value(data, *bit_offset, 1, false) == 1 {
                    state.buttons |= bit;
                } else {
                    state.buttons &= !bit;
                }
            }
        }
        for (report_id, a) in &self.button_arrays {
            if *report_id != rid {
                continue;
            }
            // An array lists the buttons held now: clear all buttons it can name, then set.
            for &u in &a.usages {
                let n = usage_id(u);
                if usage_page(u) == PAGE_BUTTON && (1..=32).contains(&n) {
                    state.buttons &= !(1u32 << (n - 1));
                }
            }
            for slot in 0..a.count {
                let v = field_value(
                    data,
                    a.bit_offset + slot * a.bit_size,
                    a.bit_size,
                    a.is_signed(),
                );
                if v < a.logical_min || v > a.logical_max {
                    continue; // Out of range = empty slot.
                }
                if let Some(&u) = a.usages.get((v as i64 - a.logical_min as i64) as usize) {
                    let n = usage_id(u);
                    if usage_page(u) == PAGE_BUTTON && (1..=32).contains(&n) {
                        state.buttons |= 1u32 << (n - 1);
                    }
                }
            }
        }
        Ok(rid)
    }

    /// Axis values as ADC counts: raw − logical minimum (so a signed −2048..2047 field reads
    /// 0..4095 like an unsigned one).
    pub fn counts(&self, raw: &RawInputs) -> BTreeMap<AxisId, i32> {
        self.axes
            .iter()
            .filter_map(|a| Some((a.id, raw.axis(a.id)?.saturating_sub(a.field.logical_min))))
            .collect()
    }

    /// Decodes one report into a fresh state.
    pub fn decode(&self, report: &[u8]) -> Result<RawInputs, ReportError> {
        let mut s = RawInputs::default();
        self.decode_into(report, &mut s)?;
        Ok(s)
    }

    /// The input report with ID `report_id` (0 without report IDs) that a device in `state` would
    /// send, as hidapi returns it (ID byte first when the descriptor uses IDs): the inverse of
    /// [`decode_into`](Self::decode_into) for the axes and buttons of that report. Axes missing
    /// from `state` read 0; values are written in the field's width (two's complement when
    /// signed). For the simulated pedal board (`source::pedal_box`) and tests.
    pub fn encode(&self, report_id: u8, state: &RawInputs) -> Result<Vec<u8>, ReportError> {
        let len = *self
            .report_lengths
            .get(&report_id)
            .ok_or(ReportError::UnknownReportId(report_id))?;
        let mut data = vec![0u8; len];
        for a in self.axes.iter().filter(|a| a.report_id == report_id) {
            let v = state.axis(a.id).unwrap_or(0);
            put_bits(&mut data, a.field.bit_offset, a.field.bit_size, v as i64);
        }
        for (&n, src) in &self.buttons {
            let ButtonSource::Variable {
                report_id: rid,
                bit_offset,
            } = src;
            if *rid == report_id && (1..=32).contains(&n) {
                put_bits(
                    &mut data,
                    *bit_offset,
                    1,
                    ((state.buttons >> (n - 1)) & 1) as i64,
                );
            }
        }
        for (rid, a) in &self.button_arrays {
            if *rid != report_id {
                continue;
            }
            // Fill slots with the held buttons this array can name; empty slots hold a value
            // outside the logical range (logical minimum − 1, the usual "no button" code).
            let held = a.usages.iter().enumerate().filter(|(_, &u)| {
                let n = usage_id(u);
                usage_page(u) == PAGE_BUTTON
                    && (1..=32).contains(&n)
                    && state.buttons & (1 << (n - 1)) != 0
            });
            let mut slots = held.map(|(k, _)| a.logical_min as i64 + k as i64);
            for slot in 0..a.count {
                let v = slots.next().unwrap_or(a.logical_min as i64 - 1);
                put_bits(&mut data, a.bit_offset + slot * a.bit_size, a.bit_size, v);
            }
        }
        if self.uses_report_ids {
            data.insert(0, report_id);
        }
        Ok(data)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_names_round_trip() {
        for name in ["X", "Y", "Rz", "Slider", "Dial", "Brake", "Slider#2"] {
            assert_eq!(AxisId::parse(name).unwrap().to_string(), name);
        }
        assert_eq!(AxisId::parse("rz"), AxisId::parse("Rz"));
        assert_eq!(AxisId::parse("0x00010036"), AxisId::parse("Slider"));
        assert_eq!(AxisId::parse("Pedal"), None);
        assert_eq!(AxisId::parse("X#0"), None);
    }
}
