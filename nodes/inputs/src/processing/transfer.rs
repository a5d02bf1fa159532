//! The calibrated transfer of one pedal set, both ways: ADC counts → throttle 0..1 and brake line
//! pressure [bar] (what the processing publishes), and its inverse, demand → counts (what the
//! simulated pedal box sends). One struct, so the two directions cannot drift apart.

use crate::calibration::Calibration;
use crate::processing::pressure::{Adc, PressureSensor};
use crate::processing::shaping::Shaping;

/// Bisection steps when inverting a response curve (2^-50 of travel: far below one count).
const INVERT_STEPS: u32 = 50;

/// The converter, the sensors and the shaping of one calibration.
#[derive(Debug, Clone)]
pub struct PedalTransfer {
    pub adc: Adc,
    pub sensor: PressureSensor,
    /// Throttle sensor reading released / fully pressed [counts].
    released_counts: f64,
    pressed_counts: f64,
    /// Brake pressure published at full pedal [bar].
    max_bar: f64,
    throttle_shaping: Shaping,
    brake_shaping: Shaping,
}

impl PedalTransfer {
    pub fn new(cal: &Calibration) -> Self {
        PedalTransfer {
            adc: cal.adc(),
            sensor: cal.pressure_sensor(),
            released_counts: cal.throttle.released_counts,
            pressed_counts: cal.throttle.pressed_counts,
            max_bar: cal.brake.max_bar,
            throttle_shaping: cal.throttle_shaping(),
            brake_shaping: cal.brake_shaping(),
        }
    }

    /// Throttle travel 0..1 before shaping for a counts value (inverted when pressed < released).
    pub fn throttle_travel(&self, counts: f64) -> f64 {
        ((counts - self.released_counts) / (self.pressed_counts - self.released_counts))
            .clamp(0.0, 1.0)
    }

    /// Throttle 0..1 for a (filtered) throttle sensor reading [counts].
    pub fn throttle(&self, counts: f64) -> f64 {
        self.throttle_shaping.apply(self.throttle_travel(counts))
    }

    /// Line pressure the sensor reports for a (filtered) reading [counts → bar].
    pub fn sensor_bar(&self, counts: f64) -> f64 {
        self.sensor.bar(self.adc.volts(counts))
    }

    /// Published brake pressure [bar] for a sensor pressure [bar]: the shaping on
    /// pressure / max_bar, so at most max_bar.
    pub fn brake_bar(&self, sensor_bar: f64) -> f64 {
        self.brake_shaping.apply(sensor_bar / self.max_bar) * self.max_bar
    }

    /// Throttle sensor reading [counts, not rounded] for a demanded throttle 0..1: the shaping
    /// inverted, then the travel between the released and pressed readings.
    pub fn throttle_counts_for(&self, throttle: f64) -> f64 {
        let travel = invert_shaping(&self.throttle_shaping, throttle);
        self.released_counts + travel * (self.pressed_counts - self.released_counts)
    }

    /// Sensor pressure [bar] for a demanded published pressure [bar]: the shaping inverted
    /// below max_bar; at or above it the demand itself (what the sensor would see; the
    /// processing publishes max_bar); 0 for no or a nonsensical demand.
    pub fn sensor_bar_for(&self, brake_bar: f64) -> f64 {
        if !brake_bar.is_finite() || brake_bar <= 0.0 {
            0.0
        } else if brake_bar >= self.max_bar {
            brake_bar
        } else {
            invert_shaping(&self.brake_shaping, brake_bar / self.max_bar) * self.max_bar
        }
    }
}

/// The smallest travel `u` in 0..1 with `shaping.apply(u) >= want` (the shaping is
/// non-decreasing: dead zones, then a validated monotonic curve). 0 for `want <= 0`: a
/// released pedal rests at the start of its travel, not at the edge of the dead zone.
pub fn invert_shaping(shaping: &Shaping, want: f64) -> f64 {
    if want.is_nan() || want <= 0.0 {
        return 0.0;
    }
    if want >= shaping.apply(1.0) {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..INVERT_STEPS {
        let mid = 0.5 * (lo + hi);
        if shaping.apply(mid) < want {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::processing::curve::Curve;

    #[test]
    fn inverse_of_a_curve() {
        let sh = Shaping {
            dead_zone_low_frac: 0.05,
            dead_zone_high_frac: 0.1,
            curve: Curve::Gamma(1.5),
        };
        for want in [0.01, 0.2, 0.5, 0.99] {
            let u = invert_shaping(&sh, want);
            assert!((sh.apply(u) - want).abs() < 1e-12, "{want}");
        }
        assert_eq!(invert_shaping(&sh, 0.0), 0.0);
        assert_eq!(invert_shaping(&sh, 1.0), 1.0);
    }
}
