//! USB HID PID 1.0 ("Device Class Definition for Physical Interface Devices") output and feature
//! reports for one constant-force effect, located in a parsed [`ReportDescriptor`] by usage — the
//! report IDs, bit positions and logical ranges are the device's own.
//!
//! Sequence used by the backend: Device Control "Enable Actuators" → (Create New Effect + Block
//! Load when the device allocates blocks, else block 1) → Set Effect (constant force,
//! [`EFFECT_DURATION_S`], X axis) → Effect Operation "Start" → Set Constant Force every tick and
//! "Start" again every [`EFFECT_REFRESH_S`] → on exit Device Control "Stop All Effects" +
//! "Disable Actuators".
//!
//! **Why a finite duration.** A PID device plays an effect until its duration runs out (PID 1.0
//! §5.5, Duration; the all-ones value means infinite). With an infinite effect a host that dies,
//! hangs or is SIGKILLed leaves the motor holding its last torque. So the effect lasts 100 ms from
//! its last Start, and the host restarts it every 10 ms while it runs: the device itself drops the
//! torque at most 100 ms after the host goes silent.
//!
//! **Direction.** The force's direction is the Set Effect Direction, a polar angle over one turn
//! of its logical range (PID 1.0 §5.5; the Linux driver uses 90° for wheels,
//! `PIDFF_FIXED_WHEEL_DIRECTION`). rigsim uses 90° for the device's positive direction. A device
//! with a signed Magnitude takes the sign in the magnitude; one with an unsigned Magnitude (logical
//! minimum ≥ 0) gets |magnitude| and the direction 270° for a negative force, sent in a new Set
//! Effect whenever the sign changes.

use rigsim_hid::{
    get_bits, put_bits, usage, Field, ReportDescriptor, ReportKind, PAGE_GENERIC_DESKTOP, PAGE_PID,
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

/// Duration of one effect start [s]: the longest the device keeps a torque without the host.
pub const EFFECT_DURATION_S: f64 = 0.1;
/// How often the host restarts the effect while it runs [s] (ten times per duration).
pub const EFFECT_REFRESH_S: f64 = 0.01;
/// Usage page Ordinal (HID Usage Tables §15): the Direction field's usage (Instance 1).
const PAGE_ORDINAL: u16 = 0x0A;

/// Direction of a constant force, as sent in Set Effect.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceDirection {
    /// The device's positive direction: polar 90°.
    Positive,
    /// Polar 270°: only used when the Magnitude is unsigned.
    Negative,
}

impl ForceDirection {
    /// Polar angle [deg].
    pub fn degrees(self) -> f64 {
        match self {
            ForceDirection::Positive => 90.0,
            ForceDirection::Negative => 270.0,
        }
    }
}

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
    #[error("the Set Constant Force Magnitude is unsigned (logical {0}..{1}) and the Set Effect report has no Direction: rigsim could not command a negative torque, so the device is refused")]
    UnsignedWithoutDirection(i32, i32),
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

/// `value` limited to the field's logical range; never panics, even on a descriptor whose
/// minimum lies above its maximum (then the maximum wins).
fn clamp_to_logical(f: &Field, value: i64) -> i64 {
    value.max(f.logical_min as i64).min(f.logical_max as i64)
}

/// The value of a polar Direction field for `degrees`: one turn over the logical range.
pub fn direction_value(f: &Field, degrees: f64) -> i64 {
    let (lo, hi) = (f.logical_min as f64, f.logical_max as f64);
    clamp_to_logical(
        f,
        (lo + degrees.rem_euclid(360.0) / 360.0 * (hi - lo)).round() as i64,
    )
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
        let set_effect = me
            .field_with(
                ReportKind::Output,
                pid(u::ET_CONSTANT_FORCE),
                Some(pid(u::SET_EFFECT_REPORT)),
            )
            .ok_or(PidError::Missing(
                "Set Effect report (0x21) offering ET Constant Force (0x26)",
            ))?;
        if !me.magnitude_is_signed() && me.direction_field(set_effect.report_id).is_none() {
            return Err(PidError::UnsignedWithoutDirection(
                me.magnitude.logical_min,
                me.magnitude.logical_max,
            ));
        }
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

    /// The Set Constant Force Magnitude field.
    pub fn magnitude(&self) -> &Field {
        &self.magnitude
    }

    /// Whether the Magnitude carries the sign (logical minimum < 0).
    pub fn magnitude_is_signed(&self) -> bool {
        self.magnitude.logical_min < 0
    }

    /// The direction a force of this sign is sent with.
    pub fn direction_for(&self, fraction: f64) -> ForceDirection {
        if !self.magnitude_is_signed() && fraction < 0.0 {
            ForceDirection::Negative
        } else {
            ForceDirection::Positive
        }
    }

    /// The Direction field (first instance) of the Set Effect report `id`.
    pub fn direction_field(&self, id: u8) -> Option<&Field> {
        self.desc.fields_of(ReportKind::Output, id).find(|f| {
            !f.is_constant()
                && (f.in_collection(pid(u::DIRECTION)) || f.usages.contains(&pid(u::DIRECTION)))
                && f.usages
                    .first()
                    .is_some_and(|&x| x == usage(PAGE_ORDINAL, 1) || x == pid(u::DIRECTION))
        })
    }

    /// The Set Effect Duration field of report `id`.
    pub fn duration_field(&self, id: u8) -> Option<&Field> {
        self.desc
            .fields_of(ReportKind::Output, id)
            .find(|f| !f.is_constant() && f.usages.contains(&pid(u::DURATION)))
    }

    /// The torque at full Magnitude [Nm] when the descriptor declares it: a Physical Maximum
    /// with a torque unit on the Magnitude (HID 1.11 §6.2.2.7: SI Linear system, length² ·
    /// mass · time⁻², i.e. g·cm²/s² = 10⁻⁷ Nm, times 10^Unit Exponent). `None` otherwise (most
    /// devices declare no unit).
    pub fn declared_max_torque_nm(&self) -> Option<f64> {
        let f = &self.magnitude;
        // Nibbles: system 1 (SI Linear), length 2, mass 1, time −2 (0xE): 0xE121.
        if f.unit != 0xE121 || f.physical_max <= 0 {
            return None;
        }
        let nm = f.physical_max as f64 * 10f64.powi(f.unit_exponent) * 1e-7;
        (nm.is_finite() && nm > 0.0).then_some(nm)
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
                            clamp_to_logical(f, value),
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
            let v = get_bits(payload, f.bit_offset, f.bit_size, f.is_signed());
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

    /// Set Effect: constant force on block `block` lasting `duration_s` [s] from each Start
    /// (a duration that does not fit the field is capped at its logical maximum, never made
    /// infinite), full effect gain, X axis, polar direction `dir`.
    pub fn set_effect(&self, block: u8, duration_s: f64, dir: ForceDirection) -> Report {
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
        if let Some(d) = self.duration_field(r.id) {
            // PID times are in ms unless the field's Unit Exponent says otherwise (PID 1.0 §5.5).
            let exp = if d.unit == 0 { -3 } else { d.unit_exponent };
            let v = (duration_s.max(0.0) / 10f64.powi(exp)).round() as i64;
            // 0xFFFF would be "infinite" on a 16-bit field: stay strictly inside the range.
            d.write(&mut r.payload, 0, clamp_to_logical(d, v));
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
        if let Some(d) = self.direction_field(r.id) {
            d.write(&mut r.payload, 0, direction_value(d, dir.degrees()));
        }
        r
    }

    /// Effect Operation: (re)start block `block`, loop count 1; the effect then plays for its
    /// duration from now.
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
    /// device's positive direction). Devices with an unsigned magnitude get |fraction|; the sign
    /// then travels in the Set Effect direction ([`Self::direction_for`]).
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
        let v = clamp_to_logical(f, v.round() as i64);
        put_bits(&mut r.payload, f.bit_offset, f.bit_size, v);
        r
    }
}
