//! The wheel's input report: steering angle and rim buttons, located by usage in the descriptor.

use rigsim_hid::{
    get_bits, usage, Field, ReportDescriptor, ReportKind, PAGE_BUTTON, PAGE_GENERIC_DESKTOP,
    PAGE_SIMULATION,
};

/// Where the steering axis and buttons sit in the input report(s).
#[derive(Debug, Clone, PartialEq)]
pub struct InputLayout {
    pub axis: Field,
    pub buttons: Vec<Field>,
    pub uses_report_ids: bool,
}

impl InputLayout {
    /// The steering axis is Simulation Controls "Steering" (0x02/0xC8) when declared, else
    /// Generic Desktop X (0x01/0x30), as wheels that present as joysticks do.
    pub fn new(desc: &ReportDescriptor) -> Option<Self> {
        let axis = desc
            .find(ReportKind::Input, usage(PAGE_SIMULATION, 0xC8))
            .or_else(|| desc.find(ReportKind::Input, usage(PAGE_GENERIC_DESKTOP, 0x30)))?
            .clone();
        let buttons = desc
            .fields
            .iter()
            .filter(|f| {
                f.kind == ReportKind::Input
                    && f.is_variable()
                    && f.bit_size == 1
                    && f.usages.iter().any(|u| u >> 16 == PAGE_BUTTON as u32)
            })
            .cloned()
            .collect();
        Some(Self {
            axis,
            buttons,
            uses_report_ids: desc.uses_report_ids,
        })
    }

    /// Splits a report as hidapi returns it (ID byte first when the device uses IDs) into
    /// (id, payload).
    fn split<'a>(&self, report: &'a [u8]) -> Option<(u8, &'a [u8])> {
        if self.uses_report_ids {
            report.split_first().map(|(id, p)| (*id, p))
        } else {
            Some((0, report))
        }
    }

    /// Steering angle [rad] from an input report: the logical range maps linearly onto
    /// ±`rotation_range_rad`/2, centre at mid-range. None when the report is not the axis report.
    pub fn angle_rad(&self, report: &[u8], rotation_range_rad: f64) -> Option<f64> {
        let (id, payload) = self.split(report)?;
        let f = &self.axis;
        if id != f.report_id {
            return None;
        }
        let raw = get_bits(payload, f.bit_offset, f.bit_size, f.is_signed())? as f64;
        let (lo, hi) = (f.logical_min as f64, f.logical_max as f64);
        let centre = 0.5 * (lo + hi);
        let half = 0.5 * (hi - lo);
        (half > 0.0).then(|| (raw - centre) / half * 0.5 * rotation_range_rad)
    }

    /// Rim buttons (Button n → bit n−1) from an input report with the same ID as the axis.
    pub fn buttons(&self, report: &[u8]) -> u32 {
        let Some((id, payload)) = self.split(report) else {
            return 0;
        };
        let mut out = 0u32;
        for f in self.buttons.iter().filter(|f| f.report_id == id) {
            for i in 0..f.count {
                let Some(u) = f.usage_of(i) else { continue };
                let n = u & 0xFFFF;
                if (1..=32).contains(&n) && get_bits(payload, f.bit_offset + i, 1, false) == Some(1)
                {
                    out |= 1 << (n - 1);
                }
            }
        }
        out
    }
}
