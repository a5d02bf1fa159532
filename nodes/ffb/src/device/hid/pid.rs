//! USB HID PID 1.0 ("Device Class Definition for Physical Interface Devices") output and feature
//! reports for one constant-force effect, located in a parsed [`ReportDescriptor`] by usage — the
//! report IDs, bit positions and logical ranges are the device's own.
//!
//! Sequence used by the backend: Device Control "Enable Actuators" → (Create New Effect + Block
//! Load when the device allocates blocks, else block 1) → Set Effect (constant force, infinite
//! duration, X axis) → Effect Operation "Start" → Set Constant Force every tick → on exit
//! Device Control "Stop All Effects" + "Disable Actuators".

use super::descriptor::{
    put_bits, usage, Field, ReportDescriptor, ReportKind, PAGE_GENERIC_DESKTOP, PAGE_PID,
};

/// PID usages (PID 1.0 §5, usage page 0x0F).
pub mod usages {
    pub const SET_EFFECT_REPORT: u16 = 0x21;
    pub const EFFECT_BLOCK_INDEX: u16 = 0x22;
    pub const ET_CONSTANT_FORCE: u16 = 0x26;
    pub const DURATION: u16 = 0x50;
    pub const SAMPLE_PERIOD: u16 = 0x51;
    pub const GAIN: u16 = 0x52;
    pub const TRIGGER_BUTTON: u16 = 0x53;
    pub const AXES_ENABLE: u16 = 0x55;
    pub const DIRECTION_ENABLE: u16 = 0x56;
    pub const DIRECTION: u16 = 0x57;
    pub const MAGNITUDE: u16 = 0x70;
    pub const SET_CONSTANT_FORCE_REPORT: u16 = 0x73;
    pub const EFFECT_OPERATION_REPORT: u16 = 0x77;
    pub const OP_EFFECT_START: u16 = 0x79;
    pub const LOOP_COUNT: u16 = 0x7C;
    pub const DEVICE_GAIN_REPORT: u16 = 0x7D;
    pub const DEVICE_GAIN: u16 = 0x7E;
    pub const BLOCK_LOAD_REPORT: u16 = 0x89;
    pub const BLOCK_LOAD_STATUS: u16 = 0x8B;
    pub const BLOCK_LOAD_SUCCESS: u16 = 0x8C;
    pub const DC_ENABLE_ACTUATORS: u16 = 0x97;
    pub const DC_DISABLE_ACTUATORS: u16 = 0x98;
    pub const DC_STOP_ALL_EFFECTS: u16 = 0x99;
    pub const CREATE_NEW_EFFECT_REPORT: u16 = 0xAB;
}
use usages as u;

/// Device Control commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeviceControl {
    EnableActuators,
    DisableActuators,
    StopAllEffects,
}

/// A descriptor that lacks what constant-force output needs.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PidError {
    #[error("the device's report descriptor has no {0}: not a USB HID PID force-feedback device (a vendor protocol would be needed, see nodes/ffb/README.md)")]
    Missing(&'static str),
    #[error("Block Load report: {0}")]
    BlockLoad(String),
}

/// The PID reports of one device.
#[derive(Debug, Clone, PartialEq)]
pub struct PidReports {
    desc: ReportDescriptor,
    magnitude: Field,
}

/// A report being built: payload bits plus its ID.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub kind: ReportKind,
    pub id: u8,
    pub payload: Vec<u8>,
}

impl Report {
    /// Bytes for `hid_write` / `hid_send_feature_report`: the report ID first (0 when the
    /// device uses no IDs, as hidapi expects).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut v = Vec::with_capacity(self.payload.len() + 1);
        v.push(self.id);
        v.extend_from_slice(&self.payload);
        v
    }
}

fn pid(id: u16) -> u32 {
    usage(PAGE_PID, id)
}

impl PidReports {
    /// Locates the PID reports; errors when constant force cannot be driven.
    pub fn new(desc: ReportDescriptor) -> Result<Self, PidError> {
        let magnitude = desc
            .find_in(
                ReportKind::Output,
                pid(u::SET_CONSTANT_FORCE_REPORT),
                pid(u::MAGNITUDE),
            )
            .ok_or(PidError::Missing(
                "Set Constant Force report (0x73) with a Magnitude (0x70)",
            ))?
            .clone();
        let me = Self { desc, magnitude };
        me.field_with(
            ReportKind::Output,
            pid(u::ET_CONSTANT_FORCE),
            Some(pid(u::SET_EFFECT_REPORT)),
        )
        .ok_or(PidError::Missing(
            "Set Effect report (0x21) offering ET Constant Force (0x26)",
        ))?;
        me.field_with(ReportKind::Output, pid(u::OP_EFFECT_START), None)
            .ok_or(PidError::Missing(
                "Effect Operation report (0x77) with Op Effect Start (0x79)",
            ))?;
        me.field_with(ReportKind::Output, pid(u::DC_ENABLE_ACTUATORS), None)
            .ok_or(PidError::Missing(
                "Device Control report with DC Enable Actuators (0x97)",
            ))?;
        Ok(me)
    }

    pub fn descriptor(&self) -> &ReportDescriptor {
        &self.desc
    }

    fn field_with(&self, kind: ReportKind, usage: u32, coll: Option<u32>) -> Option<&Field> {
        match coll {
            Some(c) => self.desc.find_in(kind, c, usage),
            None => self.desc.find(kind, usage),
        }
    }

    fn empty(&self, kind: ReportKind, id: u8) -> Report {
        Report {
            kind,
            id,
            payload: vec![0; self.desc.payload_len(kind, id)],
        }
    }

    /// Sets every element of `report` whose usage is `usage` (variable fields) to `value`, or
    /// selects `usage` in an array field. Returns whether a field took it.
    fn set(&self, r: &mut Report, usage: u32, value: i64) -> bool {
        let mut done = false;
        for f in self
            .desc
            .fields
            .iter()
            .filter(|f| f.kind == r.kind && f.report_id == r.id && !f.is_constant())
        {
            if f.is_variable() {
                for i in 0..f.count {
                    if f.usage_of(i) == Some(usage) {
                        put_bits(
                            &mut r.payload,
                            f.bit_offset + i * f.bit_size,
                            f.bit_size,
                            value.clamp(f.logical_min as i64, f.logical_max as i64),
                        );
                        done = true;
                    }
                }
            } else if let Some(idx) = f.usages.iter().position(|x| *x == usage) {
                put_bits(
                    &mut r.payload,
                    f.bit_offset,
                    f.bit_size,
                    f.logical_min as i64 + idx as i64,
                );
                done = true;
            }
        }
        done
    }

    /// Sets a variable field to a fraction (0..1) of its logical maximum.
    fn set_fraction(&self, r: &mut Report, usage: u32, fraction: f64) {
        if let Some(f) = self
            .desc
            .fields
            .iter()
            .find(|f| f.kind == r.kind && f.report_id == r.id && f.usages.contains(&usage))
        {
            let v = (fraction.clamp(0.0, 1.0) * f.logical_max as f64).round() as i64;
            self.set(r, usage, v);
        }
    }

    /// Device Control (enable/disable actuators, stop all effects).
    pub fn device_control(&self, c: DeviceControl) -> Report {
        let usage = pid(match c {
            DeviceControl::EnableActuators => u::DC_ENABLE_ACTUATORS,
            DeviceControl::DisableActuators => u::DC_DISABLE_ACTUATORS,
            DeviceControl::StopAllEffects => u::DC_STOP_ALL_EFFECTS,
        });
        let f = self
            .field_with(ReportKind::Output, pid(u::DC_ENABLE_ACTUATORS), None)
            .expect("checked in new");
        let mut r = self.empty(ReportKind::Output, f.report_id);
        self.set(&mut r, usage, 1);
        r
    }

    /// Device Gain (0..1 of full), when the device has the report.
    pub fn device_gain(&self, fraction: f64) -> Option<Report> {
        let f = self.field_with(ReportKind::Output, pid(u::DEVICE_GAIN), None)?;
        let mut r = self.empty(ReportKind::Output, f.report_id);
        self.set_fraction(&mut r, pid(u::DEVICE_GAIN), fraction);
        Some(r)
    }

    /// Create New Effect (feature) for a constant force, when the device allocates effect blocks.
    pub fn create_new_effect(&self) -> Option<Report> {
        let f = self.field_with(
            ReportKind::Feature,
            pid(u::ET_CONSTANT_FORCE),
            Some(pid(u::CREATE_NEW_EFFECT_REPORT)),
        )?;
        let mut r = self.empty(ReportKind::Feature, f.report_id);
        self.set(&mut r, pid(u::ET_CONSTANT_FORCE), 1);
        Some(r)
    }

    /// Report ID and length of the Block Load feature report, when present.
    pub fn block_load_report(&self) -> Option<(u8, usize)> {
        let f = self
            .field_with(ReportKind::Feature, pid(u::BLOCK_LOAD_STATUS), None)
            .or_else(|| self.field_with(ReportKind::Feature, pid(u::BLOCK_LOAD_SUCCESS), None))?;
        Some((
            f.report_id,
            self.desc.payload_len(ReportKind::Feature, f.report_id),
        ))
    }

    /// Parses a Block Load report payload (without the ID byte): the allocated block index.
    pub fn parse_block_load(&self, payload: &[u8]) -> Result<u8, PidError> {
        let (id, _) = self
            .block_load_report()
            .ok_or(PidError::BlockLoad("device has none".into()))?;
        let fields = self
            .desc
            .fields
            .iter()
            .filter(|f| f.kind == ReportKind::Feature && f.report_id == id);
        let (mut index, mut ok) = (None, None);
        for f in fields {
            let v =
                super::descriptor::get_bits(payload, f.bit_offset, f.bit_size, f.logical_min < 0);
            if f.usages.contains(&pid(u::EFFECT_BLOCK_INDEX)) && f.is_variable() {
                index = v;
            } else if f.usages.contains(&pid(u::BLOCK_LOAD_SUCCESS)) {
                let sel = v
                    .map(|v| v - f.logical_min as i64)
                    .and_then(|i| f.usages.get(i as usize).copied());
                ok = Some(sel == Some(pid(u::BLOCK_LOAD_SUCCESS)));
            }
        }
        match (index, ok) {
            (Some(i), Some(true) | None) if i > 0 && i < 256 => Ok(i as u8),
            (_, Some(false)) => Err(PidError::BlockLoad(
                "device reports the effect could not be loaded (full or error)".into(),
            )),
            _ => Err(PidError::BlockLoad("no valid Effect Block Index".into())),
        }
    }

    /// Set Effect: constant force on block `block`, infinite duration, full effect gain, X axis.
    pub fn set_effect(&self, block: u8) -> Report {
        let f = self
            .field_with(
                ReportKind::Output,
                pid(u::ET_CONSTANT_FORCE),
                Some(pid(u::SET_EFFECT_REPORT)),
            )
            .expect("checked in new");
        let mut r = self.empty(ReportKind::Output, f.report_id);
        self.set(&mut r, pid(u::EFFECT_BLOCK_INDEX), block as i64);
        self.set(&mut r, pid(u::ET_CONSTANT_FORCE), 1);
        // Infinite duration: the all-ones value 0xFFFF, as Linux hid-pidff and DirectInput's
        // INFINITE use (written raw; it lies outside the logical range on purpose).
        if let Some(d) = self.desc.fields.iter().find(|f| {
            f.kind == r.kind && f.report_id == r.id && f.usages.contains(&pid(u::DURATION))
        }) {
            put_bits(&mut r.payload, d.bit_offset, d.bit_size, 0xFFFF);
        }
        self.set(&mut r, pid(u::SAMPLE_PERIOD), 0);
        self.set_fraction(&mut r, pid(u::GAIN), 1.0);
        // Trigger Button 0 = no trigger (the HID null value below a 1-based range), written raw.
        if let Some(t) = self.desc.fields.iter().find(|f| {
            f.kind == r.kind && f.report_id == r.id && f.usages.contains(&pid(u::TRIGGER_BUTTON))
        }) {
            put_bits(&mut r.payload, t.bit_offset, t.bit_size, 0);
        }
        // Axes Enable: the X (steering) axis.
        self.set(&mut r, usage(PAGE_GENERIC_DESKTOP, 0x30), 1);
        self.set(&mut r, pid(u::DIRECTION_ENABLE), 1);
        // Direction 0; the sign of the force is carried by the signed magnitude.
        r
    }

    /// Effect Operation: start block `block` (loop count 1; the effect is infinite anyway).
    pub fn start_effect(&self, block: u8) -> Report {
        let f = self
            .field_with(ReportKind::Output, pid(u::OP_EFFECT_START), None)
            .expect("checked in new");
        let mut r = self.empty(ReportKind::Output, f.report_id);
        self.set(&mut r, pid(u::EFFECT_BLOCK_INDEX), block as i64);
        self.set(&mut r, pid(u::OP_EFFECT_START), 1);
        self.set(&mut r, pid(u::LOOP_COUNT), 1);
        r
    }

    /// Set Constant Force on block `block`: `fraction` of full scale in −1..1 (positive = the
    /// device's positive direction). Devices with an unsigned magnitude get |fraction|.
    pub fn constant_force(&self, block: u8, fraction: f64) -> Report {
        let f = &self.magnitude;
        let mut r = self.empty(ReportKind::Output, f.report_id);
        self.set(&mut r, pid(u::EFFECT_BLOCK_INDEX), block as i64);
        let x = if fraction.is_finite() {
            fraction.clamp(-1.0, 1.0)
        } else {
            0.0
        };
        let v = if f.logical_min < 0 {
            x * f.logical_max as f64
        } else {
            x.abs() * f.logical_max as f64
        };
        let v = (v.round() as i64).clamp(f.logical_min as i64, f.logical_max as i64);
        put_bits(&mut r.payload, f.bit_offset, f.bit_size, v);
        r
    }
}
