//! From ADC counts to volts to bar: the brake line pressure sensor's transfer function.

/// The board's analogue-to-digital converter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adc {
    /// Reference voltage = input at full scale [V] (5 V on a 5 V-supplied board).
    pub reference_v: f64,
    /// Number of codes: 4096 for a 12-bit converter [counts]. One count = reference_v / this.
    pub full_scale_counts: u32,
}

impl Adc {
    /// Sensor voltage for `counts` (0 = 0 V) [V].
    pub fn volts(&self, counts: f64) -> f64 {
        counts * self.reference_v / self.full_scale_counts as f64
    }

    /// Counts for a voltage [counts], the inverse of [`volts`](Self::volts).
    pub fn counts(&self, volts: f64) -> f64 {
        volts * self.full_scale_counts as f64 / self.reference_v
    }
}

/// A linear pressure transducer: output `zero_v` at 0 bar rising by `span_v` at `full_scale_bar`.
/// Ratiometric automotive sensors read 0.5 V at 0 bar and 4.5 V at full scale (span 4 V), so
/// 0 V means a broken wire, not 0 bar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureSensor {
    /// Output at 0 bar [V].
    pub zero_v: f64,
    /// Output rise from 0 bar to full scale [V].
    pub span_v: f64,
    /// Pressure at full-scale output [bar].
    pub full_scale_bar: f64,
}

impl PressureSensor {
    /// Line pressure for a sensor voltage [bar] (negative below the zero offset; the caller
    /// decides what that means).
    pub fn bar(&self, volts: f64) -> f64 {
        (volts - self.zero_v) / self.span_v * self.full_scale_bar
    }

    /// Sensor voltage at a pressure [V].
    pub fn volts(&self, bar: f64) -> f64 {
        self.zero_v + bar / self.full_scale_bar * self.span_v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ADC: Adc = Adc {
        reference_v: 5.0,
        full_scale_counts: 4096,
    };
    const SENSOR: PressureSensor = PressureSensor {
        zero_v: 0.5,
        span_v: 4.0,
        full_scale_bar: 160.0,
    };

    #[test]
    fn counts_to_volts_by_hand() {
        assert_eq!(ADC.volts(0.0), 0.0);
        assert_eq!(ADC.volts(2048.0), 2.5); // half of 4096 codes × 5 V
        assert_eq!(ADC.volts(4095.0), 4095.0 * 5.0 / 4096.0);
        assert_eq!(ADC.counts(2.5), 2048.0);
    }

    #[test]
    fn ratiometric_transfer_by_hand() {
        // 0.5 V = 0 bar, 4.5 V = 160 bar; 2.5 V is half the span = 80 bar.
        assert_eq!(SENSOR.bar(0.5), 0.0);
        assert_eq!(SENSOR.bar(4.5), 160.0);
        assert_eq!(SENSOR.bar(2.5), 80.0);
        // 110 bar (thesis §2.2.2 peak) = 0.5 + 110/160 × 4 = 3.25 V.
        assert!((SENSOR.volts(110.0) - 3.25).abs() < 1e-12);
        // Counts 2048 → 2.5 V → 80 bar.
        assert_eq!(SENSOR.bar(ADC.volts(2048.0)), 80.0);
        // 0 V is below the zero offset: negative, not 0 bar.
        assert!(SENSOR.bar(0.0) < 0.0);
    }
}
