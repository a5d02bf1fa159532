//! The simulated pedal box's sensors and converter: a demanded throttle and brake line pressure
//! (what the autonomous driver's feet ask for) → the 12-bit ADC counts and the HID input report
//! a BU0836-style board with the rig's sensors would send. It is the inverse of the calibration
//! (throttle travel between the released and pressed readings, the pressure sensor's transfer
//! function, dead zones and curve), so that the real processing path
//! ([`crate::processing::PedalProcessor`]) turns the report back into the demand, up to the
//! converter's quantisation and the low-pass filter.
//!
//! Physical limits kept on purpose: counts are whole codes within 0..full scale; the pressure
//! sensor's output stays within its span (zero_v ..= zero_v + span_v, i.e. 0 ..= full-scale bar),
//! so a demand the sensor cannot measure saturates instead of looking like a wiring fault.

use crate::calibration::Calibration;
use crate::hid::hex::parse_hex;
use crate::hid::{AxisId, FieldMap, RawInputs, ReportDescriptor};
use crate::processing::pedals::button_mask;
use crate::processing::transfer::PedalTransfer;
use crate::processing::PedalReading;
use rigsim_schemas::DriverInputs;

/// Report descriptor of the simulated board: the BU0836-style joystick (8 × 12-bit axes in
/// 16-bit fields, 32 buttons, no report IDs) written out from the HID spec in the test data.
pub const BOARD_DESCRIPTOR_HEX: &str = include_str!("../../tests/data/bu0836-joystick.desc.hex");

/// Demand → counts → report, for one pedal calibration.
#[derive(Debug, Clone)]
pub struct PedalBox {
    transfer: PedalTransfer,
    gear_up_mask: u32,
    gear_down_mask: u32,
    map: FieldMap,
    throttle_axis: AxisId,
    brake_axis: AxisId,
    /// Logical minimum of each axis field: raw value = counts + this.
    throttle_min: i32,
    brake_min: i32,
}

impl PedalBox {
    /// The pedal box for `cal`. Refused (with what is wrong) when the calibration names an axis
    /// the simulated board does not have, or has no paddle buttons (the driver's gear requests
    /// travel as board buttons, like the rig's paddles).
    pub fn new(cal: &Calibration) -> Result<PedalBox, String> {
        let bytes = parse_hex(BOARD_DESCRIPTOR_HEX)
            .map_err(|e| format!("simulated board descriptor: {e}"))?;
        let desc = ReportDescriptor::parse(&bytes)
            .map_err(|e| format!("simulated board descriptor: {e}"))?;
        let map = FieldMap::from_descriptor(&desc);
        let find = |key: &str, id: AxisId| {
            map.axis(id).map(|a| a.field.logical_min).ok_or_else(|| {
                let have: Vec<String> = map.axes.iter().map(|a| a.id.to_string()).collect();
                format!(
                    "pedal config {key} = {id}: the simulated BU0836 board has no such axis (it has: {})",
                    have.join(", ")
                )
            })
        };
        let (throttle_axis, brake_axis) = (cal.throttle_axis(), cal.brake_axis());
        let throttle_min = find("throttle.axis", throttle_axis)?;
        let brake_min = find("brake.axis", brake_axis)?;
        let b = &cal.buttons;
        if button_mask(b.gear_up) == 0 || button_mask(b.gear_down) == 0 {
            return Err(format!(
                "pedal config [buttons] gear_up = {}, gear_down = {}: the simulated pedal box sends the driver's gear requests as board buttons; expected button numbers 1..=32",
                b.gear_up, b.gear_down
            ));
        }
        Ok(PedalBox {
            transfer: PedalTransfer::new(cal),
            gear_up_mask: button_mask(b.gear_up),
            gear_down_mask: button_mask(b.gear_down),
            map,
            throttle_axis,
            brake_axis,
            throttle_min,
            brake_min,
        })
    }

    /// Whole ADC codes for a sensor voltage [V], within the converter's range.
    fn code(&self, volts: f64) -> i32 {
        let adc = &self.transfer.adc;
        let top = adc.full_scale_counts as f64 - 1.0;
        adc.counts(volts).round().clamp(0.0, top) as i32
    }

    /// Throttle sensor counts for a demanded throttle 0..1 (the shaping inverted, then the
    /// travel between the released and pressed readings; an inverted sensor works the same).
    pub fn throttle_counts(&self, throttle: f64) -> i32 {
        let c = self.transfer.throttle_counts_for(throttle);
        self.code(self.transfer.adc.volts(c))
    }

    /// Pressure sensor counts for a demanded line pressure [bar]: the shaping inverted on
    /// pressure / max_bar (a demand above max_bar is what the sensor sees; the processing
    /// publishes max_bar), then the transfer function, the output kept within the sensor's span.
    pub fn brake_counts(&self, brake_bar: f64) -> i32 {
        let bar = self.transfer.sensor_bar_for(brake_bar);
        let s = &self.transfer.sensor;
        let volts = s.volts(bar).clamp(s.zero_v, s.zero_v + s.span_v);
        self.code(volts)
    }

    /// The board's reading for a demand: both sensors in counts, the paddles (and any other
    /// buttons of the demand) as buttons.
    pub fn reading(&self, demand: &DriverInputs) -> PedalReading {
        let mut buttons = demand.buttons;
        if demand.gear_up {
            buttons |= self.gear_up_mask;
        }
        if demand.gear_down {
            buttons |= self.gear_down_mask;
        }
        PedalReading {
            throttle_counts: self.throttle_counts(demand.throttle),
            brake_counts: self.brake_counts(demand.brake_bar),
            buttons,
        }
    }

    /// The board's input report for a reading (other axes at 0 counts).
    pub fn report(&self, r: &PedalReading) -> Vec<u8> {
        let mut raw = RawInputs {
            buttons: r.buttons,
            ..Default::default()
        };
        raw.axes
            .insert(self.throttle_axis, r.throttle_counts + self.throttle_min);
        raw.axes
            .insert(self.brake_axis, r.brake_counts + self.brake_min);
        self.map
            .encode(0, &raw)
            .expect("the board's one report (no report IDs)")
    }

    /// The field map the board's reports follow (what a host finds in its descriptor).
    pub fn field_map(&self) -> &FieldMap {
        &self.map
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::processing::Binding;

    #[test]
    fn counts_by_hand_for_the_default_calibration() {
        // pedals.example.toml = the defaults: throttle 410..3686 counts, dead zones 2 % each;
        // brake sensor 0.5 V + 4 V per 160 bar, 12-bit on 5 V, 1 % low dead zone of 110 bar.
        let b = PedalBox::new(&Calibration::default()).unwrap();
        assert_eq!(b.throttle_counts(0.0), 410, "released");
        assert_eq!(b.throttle_counts(1.0), 3686, "fully pressed");
        // 0.5 → travel 0.02 + 0.5 × 0.96 = 0.5 → 410 + 0.5 × 3276 = 2048 counts.
        assert_eq!(b.throttle_counts(0.5), 2048);
        // 0 bar → 0.5 V → 409.6 → 410 counts.
        assert_eq!(b.brake_counts(0.0), 410);
        // 80 bar → u = 80/110 → travel 0.01 + u × 0.99 = 0.730 → 80.3 bar on the sensor
        // → 0.5 + 80.3/160 × 4 = 2.5075 V → 2054.1 → 2054 counts.
        assert_eq!(b.brake_counts(80.0), 2054);
        // 500 bar: the sensor saturates at its 4.5 V full scale (3686.4 → 3686 counts), no fault.
        assert_eq!(b.brake_counts(500.0), 3686);
    }

    #[test]
    fn reports_decode_to_the_reading() {
        let cal = Calibration::default();
        let b = PedalBox::new(&cal).unwrap();
        let d = DriverInputs {
            throttle: 0.3,
            brake_bar: 42.0,
            gear_down: true,
            ..Default::default()
        };
        let r = b.reading(&d);
        assert_eq!(
            r.buttons, 0b10,
            "downshift = button 2 (pedals.example.toml)"
        );
        let bind = Binding::new(&cal, b.field_map()).unwrap();
        let back = bind
            .reading(&b.field_map().decode(&b.report(&r)).unwrap())
            .unwrap();
        assert_eq!(back, r);
    }

    #[test]
    fn refuses_axes_the_board_lacks_and_missing_paddles() {
        let mut cal = Calibration::default();
        cal.brake.axis = "Brake".into();
        let e = PedalBox::new(&cal).unwrap_err();
        assert!(
            e.contains("brake.axis = Brake") && e.contains("X, Y, Z"),
            "{e}"
        );
        let mut cal = Calibration::default();
        cal.buttons.gear_up = 0;
        let e = PedalBox::new(&cal).unwrap_err();
        assert!(e.contains("gear_up = 0"), "{e}");
    }
}
