//! The one low-pass filter on pedal signals.
//!
//! First-order IIR, `y[n] = y[n-1] + a (x[n] - y[n-1])` with `a = T / (tau + T)` (T = sample
//! period). Following a ramp, its steady-state lag is exactly `tau` (derivation in
//! [`LowPass::ramp_lag_s`]), so the configured time constant *is* the added lag; the calibration
//! loader refuses `tau > 2 ms`, which keeps the added lag at 1 kHz within 2 ms (two samples).
//! Its −3 dB corner for tau = 1 ms is 1/(2π·1 ms) ≈ 159 Hz: it removes ADC flicker, not the driver.

/// First-order low-pass on a scalar (counts, volts: any unit, kept).
#[derive(Debug, Clone)]
pub struct LowPass {
    a: f64,
    y: Option<f64>,
}

impl LowPass {
    /// `tau_s` time constant [s] (0 = pass-through), `period_s` sample period [s].
    pub fn new(tau_s: f64, period_s: f64) -> Self {
        LowPass {
            a: period_s / (tau_s.max(0.0) + period_s),
            y: None,
        }
    }

    /// Feeds one sample, returns the filtered value. The first sample after [`reset`](Self::reset)
    /// passes unchanged (no ramp up from 0 after a reconnect).
    pub fn step(&mut self, x: f64) -> f64 {
        let y = match self.y {
            None => x,
            Some(y) => y + self.a * (x - y),
        };
        self.y = Some(y);
        y
    }

    pub fn reset(&mut self) {
        self.y = None;
    }

    /// Steady-state lag behind a ramp [s]. With e = x − y and a ramp of r per sample,
    /// e[n] = (1 − a)(e[n−1] + r) → e = r (1 − a)/a, i.e. (1 − a)/a = tau/T samples = tau seconds.
    pub fn ramp_lag_s(tau_s: f64) -> f64 {
        tau_s.max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Measures the lag on a ramp by simulation and compares with the closed form (tau).
    #[test]
    fn lag_on_a_ramp_equals_tau_and_stays_within_2_ms() {
        let period = 1e-3; // 1 kHz
        for tau in [0.0, 0.5e-3, 1e-3, 2e-3] {
            let mut f = LowPass::new(tau, period);
            f.step(0.0);
            let rate = 1000.0; // counts per second
            let mut y = 0.0;
            let mut x = 0.0;
            for n in 1..=200 {
                x = rate * n as f64 * period;
                y = f.step(x);
            }
            let lag_s = (x - y) / rate;
            assert!(
                (lag_s - LowPass::ramp_lag_s(tau)).abs() < 1e-9,
                "tau {tau}: lag {lag_s}"
            );
            assert!(lag_s <= 2e-3 + 1e-12);
        }
    }

    #[test]
    fn first_sample_passes_and_step_settles() {
        let mut f = LowPass::new(1e-3, 1e-3); // a = 0.5
        assert_eq!(f.step(100.0), 100.0);
        assert_eq!(f.step(200.0), 150.0); // 100 + 0.5 * 100
        assert_eq!(f.step(200.0), 175.0);
        f.reset();
        assert_eq!(f.step(7.0), 7.0);
    }
}
