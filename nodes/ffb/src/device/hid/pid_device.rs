//! A simulated USB HID PID device: it decodes the host's output and feature reports with the same
//! descriptor parser and PID field look-ups as the host, and plays constant-force effects the way
//! PID 1.0 §5 defines them — an effect plays from its Start for its Duration (all ones =
//! infinite), in its polar Direction (force along X = magnitude · sin(direction)), scaled by the
//! effect and device gains, and only while the actuators are enabled. Time is passed in [s].
//!
//! The device side of [`super::socket`] in tests (it must outlive a killed host), and a reference
//! for what the host's reports mean.

use super::pid::{usages as u, PidReports};
use rigsim_hid::{usage, Field, ReportDescriptor, ReportKind, PAGE_PID};
use std::collections::BTreeMap;

fn pid(id: u16) -> u32 {
    usage(PAGE_PID, id)
}

#[derive(Debug, Clone, Default)]
struct Effect {
    /// None = infinite.
    duration_s: Option<f64>,
    direction_deg: f64,
    gain: f64,
    /// Signed fraction of full magnitude.
    magnitude: f64,
    started_s: Option<f64>,
}

/// The simulated device.
pub struct PidDevice {
    descriptor: Vec<u8>,
    pid: PidReports,
    enabled: bool,
    device_gain: f64,
    effects: BTreeMap<u8, Effect>,
    next_block: u8,
    /// Output reports decoded, and ones it did not recognise.
    pub reports: u64,
    pub unknown_reports: u64,
}

impl PidDevice {
    /// A device with this report descriptor (it must describe a constant-force PID device).
    pub fn new(descriptor: &[u8]) -> anyhow::Result<Self> {
        let pid = PidReports::new(ReportDescriptor::parse(descriptor)?)?;
        Ok(Self {
            descriptor: descriptor.to_vec(),
            pid,
            enabled: false,
            device_gain: 1.0,
            effects: BTreeMap::new(),
            next_block: 1,
            reports: 0,
            unknown_reports: 0,
        })
    }

    pub fn descriptor(&self) -> &[u8] {
        &self.descriptor
    }

    fn desc(&self) -> &ReportDescriptor {
        self.pid.descriptor()
    }

    /// Value of the variable element with usage `x` in report (`kind`, `id`).
    fn var(&self, kind: ReportKind, id: u8, payload: &[u8], x: u32) -> Option<(i64, &Field)> {
        self.desc()
            .fields_of(kind, id)
            .filter(|f| f.is_variable() && !f.is_constant())
            .find_map(|f| {
                (0..f.count)
                    .find(|&i| f.usage_of(i) == Some(x))
                    .and_then(|i| Some((f.read(payload, i)?, f)))
            })
    }

    /// Usages selected by the array fields of report (`kind`, `id`).
    fn selected(&self, kind: ReportKind, id: u8, payload: &[u8]) -> Vec<u32> {
        self.desc()
            .fields_of(kind, id)
            .filter(|f| !f.is_variable() && !f.is_constant())
            .filter_map(|f| {
                let v = f.read(payload, 0)?;
                let i = usize::try_from(v - f.logical_min as i64).ok()?;
                f.usages.get(i).copied()
            })
            .collect()
    }

    fn fraction(v: i64, f: &Field) -> f64 {
        if f.logical_max > 0 {
            v as f64 / f.logical_max as f64
        } else {
            0.0
        }
    }

    /// An output report as the host writes it (report ID first, 0 without IDs) at `now_s`.
    pub fn output_report(&mut self, report: &[u8], now_s: f64) {
        self.reports += 1;
        let Some((&id, payload)) = report.split_first() else {
            return;
        };
        let kind = ReportKind::Output;
        let block = self
            .var(kind, id, payload, pid(u::EFFECT_BLOCK_INDEX))
            .map(|(v, _)| v as u8);
        let sel = self.selected(kind, id, payload);
        if let Some((m, f)) = self.var(kind, id, payload, pid(u::MAGNITUDE)) {
            let m = Self::fraction(m, f);
            self.effects
                .entry(block.unwrap_or(1))
                .or_default()
                .magnitude = m;
        } else if sel.contains(&pid(u::ET_CONSTANT_FORCE)) {
            let duration_s = self
                .pid
                .duration_field(id)
                .and_then(|f| Some((f.read(payload, 0)?, f)))
                .and_then(|(v, f)| {
                    let all_ones = (1i64 << f.bit_size.min(32)) - 1;
                    let exp = if f.unit == 0 { -3 } else { f.unit_exponent };
                    (v != all_ones && v != -1).then(|| v as f64 * 10f64.powi(exp))
                });
            let direction_deg = self
                .pid
                .direction_field(id)
                .and_then(|f| Some((f.read(payload, 0)?, f)))
                .map_or(0.0, |(v, f)| {
                    let span = (f.logical_max - f.logical_min).max(1) as f64;
                    (v - f.logical_min as i64) as f64 / span * 360.0
                });
            let gain = self
                .var(kind, id, payload, pid(u::GAIN))
                .map_or(1.0, |(v, f)| Self::fraction(v, f));
            let e = self.effects.entry(block.unwrap_or(1)).or_default();
            e.duration_s = duration_s;
            e.direction_deg = direction_deg;
            e.gain = gain;
        } else if sel.contains(&pid(u::OP_EFFECT_START)) {
            self.effects
                .entry(block.unwrap_or(1))
                .or_default()
                .started_s = Some(now_s);
        } else if sel.contains(&pid(0x7A)) {
            // Op Effect Start Solo: this one plays, every other stops.
            for (b, e) in self.effects.iter_mut() {
                e.started_s = (Some(*b) == block).then_some(now_s);
            }
        } else if sel.contains(&pid(0x7B)) {
            if let Some(e) = block.and_then(|b| self.effects.get_mut(&b)) {
                e.started_s = None;
            }
        } else if sel.contains(&pid(u::DC_ENABLE_ACTUATORS)) {
            self.enabled = true;
        } else if sel.contains(&pid(u::DC_DISABLE_ACTUATORS)) {
            self.enabled = false;
        } else if sel.contains(&pid(u::DC_STOP_ALL_EFFECTS)) {
            self.effects.values_mut().for_each(|e| e.started_s = None);
        } else if let Some((g, f)) = self.var(kind, id, payload, pid(u::DEVICE_GAIN)) {
            self.device_gain = Self::fraction(g, f);
        } else {
            self.unknown_reports += 1;
        }
    }

    /// A feature report the host sets (Create New Effect allocates the next block).
    pub fn set_feature(&mut self, report: &[u8]) {
        if let Some((&id, payload)) = report.split_first() {
            if self
                .selected(ReportKind::Feature, id, payload)
                .contains(&pid(u::ET_CONSTANT_FORCE))
            {
                self.effects.insert(self.next_block, Effect::default());
            }
        }
    }

    /// The feature report `id` the host reads: Block Load answers the last allocated block
    /// with Block Load Success.
    pub fn get_feature(&mut self, id: u8) -> Vec<u8> {
        let len = self.desc().payload_len(ReportKind::Feature, id);
        let mut payload = vec![0u8; len];
        for f in self.desc().fields_of(ReportKind::Feature, id) {
            if f.is_variable() && f.usages.contains(&pid(u::EFFECT_BLOCK_INDEX)) {
                f.write(&mut payload, 0, self.next_block as i64);
            } else if let Some(i) = f
                .usages
                .iter()
                .position(|&x| x == pid(u::BLOCK_LOAD_SUCCESS))
            {
                f.write(&mut payload, 0, f.logical_min as i64 + i as i64);
            }
        }
        if self.effects.contains_key(&self.next_block) {
            self.next_block = self.next_block.saturating_add(1);
        }
        let mut out = vec![id];
        out.extend_from_slice(&payload);
        out
    }

    /// The force the motor applies at `now_s`: a signed fraction of full scale, −1..1.
    pub fn force_fraction(&self, now_s: f64) -> f64 {
        if !self.enabled {
            return 0.0;
        }
        let sum: f64 = self
            .effects
            .values()
            .filter(|e| {
                e.started_s
                    .is_some_and(|t0| now_s >= t0 && e.duration_s.is_none_or(|d| now_s - t0 < d))
            })
            .map(|e| e.magnitude * e.direction_deg.to_radians().sin() * e.gain)
            .sum();
        (sum * self.device_gain).clamp(-1.0, 1.0)
    }
}
