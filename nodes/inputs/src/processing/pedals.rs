//! The pedal pipeline, one call per 1 kHz tick: ADC counts → fault check → low-pass → throttle
//! travel 0..1 / brake bar → dead zones and curve → [`PedalOutput`], with the fallback policy when
//! the device is gone or a sensor is out of range. Pure: time is passed in.
//!
//! Status and values (what "never stale values flagged as live" means here):
//! - `Disconnected` (no reading this tick): throttle 0, brake per [`BrakeFallback`], no buttons.
//! - `Fault` (a channel out of its voltage window, see [`FaultDetector`]): throttle 0; brake per
//!   the fallback if the *brake* channel faulted, live if only the throttle did (the driver can
//!   still stop the car); buttons live (they are digital).
//! - `Live`: everything from this tick's reading.

use super::fallback::BrakeFallback;
use super::fault::FaultDetector;
use super::filter::LowPass;
use super::transfer::PedalTransfer;
use crate::calibration::Calibration;
use crate::hid::{AxisId, FieldMap, RawInputs};
use rigsim_schemas::{DeviceStatus, DriverInputs};

/// One reading of the pedal board in ADC counts (0 = 0 V), plus the buttons (bit 0 = button 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PedalReading {
    pub throttle_counts: i32,
    pub brake_counts: i32,
    pub buttons: u32,
}

/// Where the pedals are in a device's reports: the calibration's axis names resolved against the
/// device's field map.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Binding {
    pub throttle: AxisId,
    pub brake: AxisId,
    /// Logical minimum of each field: counts = raw − logical minimum (a signed −2048..2047 field
    /// is the same 12-bit converter as an unsigned 0..4095 one).
    throttle_offset: i32,
    brake_offset: i32,
}

impl Binding {
    /// Resolves the axes; the error lists the axes the device has.
    pub fn new(cal: &Calibration, map: &FieldMap) -> Result<Binding, String> {
        let find = |key: &str, id: AxisId| {
            map.axis(id).map(|a| a.field.logical_min).ok_or_else(|| {
                let have: Vec<String> = map.axes.iter().map(|a| a.id.to_string()).collect();
                format!(
                    "calibration {key} = {id}: the device has no such axis (it has: {})",
                    have.join(", ")
                )
            })
        };
        let throttle = cal.throttle_axis();
        let brake = cal.brake_axis();
        Ok(Binding {
            throttle,
            brake,
            throttle_offset: find("throttle.axis", throttle)?,
            brake_offset: find("brake.axis", brake)?,
        })
    }

    /// The pedal reading in a decoded state, or `None` until both axes have been reported.
    pub fn reading(&self, raw: &RawInputs) -> Option<PedalReading> {
        Some(PedalReading {
            throttle_counts: raw.axis(self.throttle)? - self.throttle_offset,
            brake_counts: raw.axis(self.brake)? - self.brake_offset,
            buttons: raw.buttons,
        })
    }
}

/// The processed pedals for one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PedalOutput {
    /// Throttle 0..1 [-].
    pub throttle: f64,
    /// Brake line pressure [bar].
    pub brake_bar: f64,
    pub gear_up: bool,
    pub gear_down: bool,
    /// Buttons held, bit 0 = button 1.
    pub buttons: u32,
    pub status: DeviceStatus,
    pub throttle_fault: bool,
    pub brake_fault: bool,
    /// Unfiltered sensor voltages this tick [V] (`None` when disconnected), for `monitor`.
    pub throttle_v: Option<f64>,
    pub brake_v: Option<f64>,
    /// Brake pressure before dead zones and curve, from the filtered signal [bar].
    pub brake_sensor_bar: Option<f64>,
}

impl PedalOutput {
    /// The bus message (header left default: the node stamps it).
    pub fn to_driver_inputs(&self) -> DriverInputs {
        DriverInputs {
            throttle: self.throttle,
            brake_bar: self.brake_bar,
            gear_up: self.gear_up,
            gear_down: self.gear_down,
            buttons: self.buttons,
            device: self.status,
            ..Default::default()
        }
    }
}

/// Calibrated processing of one pedal set.
#[derive(Debug, Clone)]
pub struct PedalProcessor {
    transfer: PedalTransfer,
    throttle_filter: LowPass,
    brake_filter: LowPass,
    throttle_fault: FaultDetector,
    brake_fault: FaultDetector,
    fallback: BrakeFallback,
    gear_up_mask: u32,
    gear_down_mask: u32,
}

/// Bit of board button `n` (1..=32) in the buttons word; 0 for no / an impossible button.
pub(crate) fn button_mask(n: u8) -> u32 {
    if (1..=32).contains(&n) {
        1 << (n - 1)
    } else {
        0
    }
}

impl PedalProcessor {
    /// `period_s`: the step period [s] (1e-3 at 1 kHz), used by the filters.
    pub fn new(cal: &Calibration, period_s: f64) -> Self {
        let f = &cal.fallback;
        PedalProcessor {
            transfer: PedalTransfer::new(cal),
            throttle_filter: LowPass::new(cal.throttle.filter_tau_ms * 1e-3, period_s),
            brake_filter: LowPass::new(cal.brake.filter_tau_ms * 1e-3, period_s),
            throttle_fault: FaultDetector::new(
                cal.throttle.fault_below_v,
                cal.throttle.fault_above_v,
                f.fault_clear_ms,
            ),
            brake_fault: FaultDetector::new(
                cal.brake.fault_below_v,
                cal.brake.fault_above_v,
                f.fault_clear_ms,
            ),
            fallback: BrakeFallback::new(f),
            gear_up_mask: button_mask(cal.buttons.gear_up),
            gear_down_mask: button_mask(cal.buttons.gear_down),
        }
    }

    /// One tick at `now_ns` with this tick's reading, or `None` when the device is not connected.
    pub fn step(&mut self, now_ns: i64, reading: Option<&PedalReading>) -> PedalOutput {
        let Some(r) = reading else {
            self.throttle_filter.reset();
            self.brake_filter.reset();
            return PedalOutput {
                brake_bar: self.fallback.lost(now_ns),
                status: DeviceStatus::Disconnected,
                throttle_fault: self.throttle_fault.faulted(),
                brake_fault: self.brake_fault.faulted(),
                ..Default::default()
            };
        };
        let tv = self.transfer.adc.volts(r.throttle_counts as f64);
        let bv = self.transfer.adc.volts(r.brake_counts as f64);
        let throttle_fault = self.throttle_fault.update(now_ns, tv);
        let brake_fault = self.brake_fault.update(now_ns, bv);

        let mut out = PedalOutput {
            gear_up: r.buttons & self.gear_up_mask != 0,
            gear_down: r.buttons & self.gear_down_mask != 0,
            buttons: r.buttons,
            throttle_fault,
            brake_fault,
            throttle_v: Some(tv),
            brake_v: Some(bv),
            status: if throttle_fault || brake_fault {
                DeviceStatus::Fault
            } else {
                DeviceStatus::Live
            },
            ..Default::default()
        };

        if throttle_fault || brake_fault {
            out.throttle = 0.0;
        }
        if throttle_fault {
            self.throttle_filter.reset(); // Start clean from the first good reading.
        } else {
            let c = self.throttle_filter.step(r.throttle_counts as f64);
            if !brake_fault {
                out.throttle = self.transfer.throttle(c);
            }
        }
        if brake_fault {
            self.brake_filter.reset();
            out.brake_bar = self.fallback.lost(now_ns);
        } else {
            let c = self.brake_filter.step(r.brake_counts as f64);
            let bar = self.transfer.sensor_bar(c);
            out.brake_sensor_bar = Some(bar);
            out.brake_bar = self.transfer.brake_bar(bar);
            self.fallback.live(out.brake_bar);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::Calibration;

    const MS: i64 = 1_000_000;

    /// No filter, no dead zones: values follow the hand calculation directly.
    fn plain() -> Calibration {
        let mut c = Calibration::default();
        c.throttle.filter_tau_ms = 0.0;
        c.brake.filter_tau_ms = 0.0;
        c.throttle.dead_zone_low_frac = 0.0;
        c.throttle.dead_zone_high_frac = 0.0;
        c.brake.dead_zone_low_frac = 0.0;
        c
    }

    fn reading(t: i32, b: i32) -> PedalReading {
        PedalReading {
            throttle_counts: t,
            brake_counts: b,
            buttons: 0,
        }
    }

    #[test]
    fn throttle_and_brake_by_hand() {
        let mut p = PedalProcessor::new(&plain(), 1e-3);
        // Throttle released 410, pressed 3686: halfway = 2048 counts → 0.5.
        // Brake 2662.4 counts = 3.25 V → (3.25 − 0.5)/4 × 160 = 110 bar; use 2048 counts = 2.5 V → 80 bar.
        let o = p.step(0, Some(&reading(2048, 2048)));
        assert_eq!(o.status, DeviceStatus::Live);
        assert!((o.throttle - 0.5).abs() < 1e-12, "{}", o.throttle);
        assert!((o.brake_bar - 80.0).abs() < 1e-9, "{}", o.brake_bar);
        // Above max_bar (110) is saturated: 4.0 V → 140 bar on the sensor, 110 published.
        let o = p.step(MS, Some(&reading(3900, 3277)));
        assert!((o.brake_sensor_bar.unwrap() - 140.0).abs() < 0.1);
        assert_eq!(o.brake_bar, 110.0);
        assert_eq!(o.throttle, 1.0, "past the pressed reading clamps to full");
    }

    #[test]
    fn inverted_throttle_sensor() {
        let mut c = plain();
        c.throttle.released_counts = 3686.0;
        c.throttle.pressed_counts = 410.0;
        let mut p = PedalProcessor::new(&c, 1e-3);
        // 1229 counts is 3/4 of the way from 3686 toward 410: (3686 − 1229)/(3686 − 410) = 0.75.
        let o = p.step(0, Some(&reading(1229, 410)));
        assert!((o.throttle - 0.75).abs() < 1e-3, "{}", o.throttle);
    }

    #[test]
    fn brake_dead_zone_in_bar() {
        let mut c = plain();
        c.brake.dead_zone_low_frac = 0.05; // 5.5 bar of 110
        let mut p = PedalProcessor::new(&c, 1e-3);
        let adc = c.adc();
        let s = c.pressure_sensor();
        let counts = |bar: f64| adc.counts(s.volts(bar)).round() as i32;
        assert_eq!(
            p.step(0, Some(&reading(410, counts(5.0)))).brake_bar,
            0.0,
            "5 bar is in the dead zone"
        );
        // 57.75 bar → u = 0.525 → (0.525 − 0.05)/0.95 = 0.5 → 55 bar (within one count ≈ 0.2 bar).
        let o = p.step(MS, Some(&reading(410, counts(57.75))));
        assert!((o.brake_bar - 55.0).abs() < 0.25, "{}", o.brake_bar);
    }

    #[test]
    fn sensor_fault_is_flagged_not_clamped() {
        let mut p = PedalProcessor::new(&plain(), 1e-3);
        p.step(0, Some(&reading(2048, 2048))); // 80 bar live
                                               // Brake wire open: 0 counts = 0 V < 0.25 V.
        let o = p.step(MS, Some(&reading(2048, 0)));
        assert_eq!(o.status, DeviceStatus::Fault);
        assert!(o.brake_fault && !o.throttle_fault);
        assert_eq!(o.throttle, 0.0, "throttle 0 on any fault");
        assert_eq!(
            o.brake_bar, 80.0,
            "brake held at the last live value, not clamped to 0 bar"
        );
        // Throttle wire shorted to supply (4095 counts = 4.9988 V > 4.9 V), brake healthy: brake stays live.
        let mut p = PedalProcessor::new(&plain(), 1e-3);
        let o = p.step(0, Some(&reading(4095, 2048)));
        assert_eq!(o.status, DeviceStatus::Fault);
        assert!(o.throttle_fault && !o.brake_fault);
        assert_eq!(o.throttle, 0.0);
        assert!((o.brake_bar - 80.0).abs() < 1e-9);
    }

    #[test]
    fn disconnect_publishes_fallbacks_never_live() {
        let mut p = PedalProcessor::new(&plain(), 1e-3);
        let mut r = reading(3686, 2048);
        r.buttons = 0b11;
        let o = p.step(0, Some(&r));
        assert!(o.gear_up && o.gear_down && o.throttle == 1.0);
        let o = p.step(MS, None);
        assert_eq!(o.status, DeviceStatus::Disconnected);
        assert_eq!((o.throttle, o.buttons, o.gear_up), (0.0, 0, false));
        assert!((o.brake_bar - 80.0).abs() < 1e-9, "held");
        // Default policy: hold 200 ms, then 50 bar/s toward 20 bar: at 1 ms + 400 ms → 80 − 10 = 70 bar.
        let o = p.step(401 * MS, None);
        assert!((o.brake_bar - 70.0).abs() < 1e-9, "{}", o.brake_bar);
        // Back: live at once. 819 counts × 5/4096 = 0.999756 V → (0.499756 / 4) × 160 = 19.9902 bar.
        let o = p.step(402 * MS, Some(&reading(410, 819)));
        assert_eq!(o.status, DeviceStatus::Live);
        assert!((o.brake_bar - 19.9902).abs() < 1e-4, "{}", o.brake_bar);
    }

    #[test]
    fn default_filter_lag_on_a_ramp_is_1_ms() {
        // Default tau = 1 ms. A brake ramp of 1 count per ms: the output lags the unfiltered
        // conversion by 1 count = 1 ms (filter.rs derivation).
        let mut c = Calibration::default();
        c.brake.dead_zone_low_frac = 0.0;
        let mut p = PedalProcessor::new(&c, 1e-3);
        let mut unfiltered = PedalProcessor::new(
            &Calibration {
                brake: crate::calibration::BrakeConfig {
                    filter_tau_ms: 0.0,
                    ..c.brake.clone()
                },
                ..c.clone()
            },
            1e-3,
        );
        let (mut a, mut b) = (0.0, 0.0);
        for k in 0..300 {
            let r = reading(2048, 1000 + k);
            a = p.step(k as i64 * MS, Some(&r)).brake_bar;
            b = unfiltered.step(k as i64 * MS, Some(&r)).brake_bar;
        }
        let bar_per_count =
            c.pressure_sensor().full_scale_bar / c.brake.sensor_span_v * c.adc.reference_v / 4096.0;
        let lag_ms = (b - a) / bar_per_count;
        assert!((lag_ms - 1.0).abs() < 1e-6, "{lag_ms}");
    }
}
