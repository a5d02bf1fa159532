//! Slew-rate limit: the commanded torque may change by at most `rate` Nm per millisecond.
//!
//! Why: a single-sample step (a kerb in the physics, a lost sample) would otherwise hit the driver's
//! hands as a full-scale impulse. The allowed step uses the time since the last call, but at most
//! [`MAX_SLEW_DT_MS`]: after a process stall the output must not jump by the whole stall's worth.

/// Longest interval counted for one slew step [ms].
pub const MAX_SLEW_DT_MS: f64 = 2.0;

/// Rate limiter state.
#[derive(Debug, Clone, Default)]
pub struct SlewLimiter {
    last_nm: f64,
}

impl SlewLimiter {
    /// Moves from the previous output towards `target_nm` by at most `rate_nm_per_ms`·dt.
    /// `rate_nm_per_ms` = 0 disables the limit. Non-finite targets count as 0.
    pub fn step(&mut self, target_nm: f64, dt_ms: f64, rate_nm_per_ms: f64) -> f64 {
        let target = if target_nm.is_finite() {
            target_nm
        } else {
            0.0
        };
        let out = if rate_nm_per_ms <= 0.0 {
            target
        } else {
            let dt = if dt_ms.is_finite() {
                dt_ms.clamp(0.0, MAX_SLEW_DT_MS)
            } else {
                0.0
            };
            let max_step = rate_nm_per_ms * dt;
            self.last_nm + (target - self.last_nm).clamp(-max_step, max_step)
        };
        self.last_nm = out;
        out
    }

    /// Forces the state (after an e-stop the output restarts from zero).
    pub fn reset(&mut self, value_nm: f64) {
        self.last_nm = if value_nm.is_finite() { value_nm } else { 0.0 };
    }

    /// Last output [Nm].
    pub fn last(&self) -> f64 {
        self.last_nm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_step_per_ms() {
        let mut s = SlewLimiter::default();
        // 2 Nm/ms over 1 ms: a 10 Nm step becomes 2, 4, 6, 8, 10, 10.
        let out: Vec<f64> = (0..6).map(|_| s.step(10.0, 1.0, 2.0)).collect();
        assert_eq!(out, vec![2.0, 4.0, 6.0, 8.0, 10.0, 10.0]);
        // Downwards too, 0.5 ms → 1 Nm per step.
        assert_eq!(s.step(0.0, 0.5, 2.0), 9.0);
    }

    #[test]
    fn stall_does_not_allow_a_jump() {
        let mut s = SlewLimiter::default();
        // A 500 ms stall counts as MAX_SLEW_DT_MS = 2 ms → 4 Nm at 2 Nm/ms.
        assert_eq!(s.step(16.0, 500.0, 2.0), 4.0);
    }

    #[test]
    fn zero_rate_is_off_and_nan_is_zero() {
        let mut s = SlewLimiter::default();
        assert_eq!(s.step(12.0, 1.0, 0.0), 12.0);
        assert_eq!(s.step(f64::NAN, 1.0, 0.0), 0.0);
        assert_eq!(s.step(5.0, f64::NAN, 2.0), 0.0);
    }
}
