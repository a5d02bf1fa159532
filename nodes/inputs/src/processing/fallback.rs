//! The last-safe brake policy: what `brake_bar` is while no live reading exists (device
//! unplugged, or the brake sensor faulted). Throttle is always 0 then.
//!
//! Policy: hold the last live pressure for `hold_ms` (≤ 200 ms), then ramp linearly at
//! `ramp_bar_per_s` to `safe_hold_bar` and hold that until live readings return.
//!
//! Why: a USB hiccup or re-enumeration lasts tens to a few hundred ms. Dropping the brake to 0 at
//! once would release the car mid-braking-zone — a pitch jolt the driver feels and a car that runs
//! on into the run-off. Holding forever would lock in a stale value. So the short hold bridges the
//! glitch (the message says `Disconnected`, never `Live`, all along), and after it the car is
//! brought to a gentle, controlled stop: with no pedals nobody controls its speed, and a car
//! standing still at `safe_hold_bar` is the safe state of a simulator. `safe_hold_bar = 0` gives
//! the "coast" policy instead.

use crate::calibration::FallbackConfig;

/// Tracks the last live brake pressure and computes the fallback pressure while not live.
#[derive(Debug, Clone)]
pub struct BrakeFallback {
    hold_ns: i64,
    ramp_bar_per_s: f64,
    safe_hold_bar: f64,
    last_live_bar: f64,
    lost_since_ns: Option<i64>,
}

impl BrakeFallback {
    pub fn new(cfg: &FallbackConfig) -> Self {
        BrakeFallback {
            hold_ns: (cfg.hold_ms * 1e6) as i64,
            ramp_bar_per_s: cfg.ramp_bar_per_s,
            safe_hold_bar: cfg.safe_hold_bar,
            last_live_bar: 0.0,
            lost_since_ns: None,
        }
    }

    /// Records a live pressure [bar]; ends any loss.
    pub fn live(&mut self, bar: f64) {
        self.last_live_bar = bar;
        self.lost_since_ns = None;
    }

    /// Pressure to publish at `now_ns` while not live [bar]. The loss starts at the first call.
    pub fn lost(&mut self, now_ns: i64) -> f64 {
        let since = *self.lost_since_ns.get_or_insert(now_ns);
        let t_ns = now_ns - since;
        if t_ns <= self.hold_ns {
            return self.last_live_bar;
        }
        let ramped = self.ramp_bar_per_s * (t_ns - self.hold_ns) as f64 * 1e-9;
        let from = self.last_live_bar;
        let to = self.safe_hold_bar;
        if from > to {
            (from - ramped).max(to)
        } else {
            (from + ramped).min(to)
        }
    }

    /// True while a loss is in progress.
    pub fn is_lost(&self) -> bool {
        self.lost_since_ns.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: i64 = 1_000_000;

    fn policy() -> BrakeFallback {
        BrakeFallback::new(&FallbackConfig {
            hold_ms: 200.0,
            ramp_bar_per_s: 50.0,
            safe_hold_bar: 20.0,
            ..Default::default()
        })
    }

    #[test]
    fn holds_then_ramps_down_to_the_safe_pressure() {
        let mut f = policy();
        f.live(80.0);
        let t0 = 1_000 * MS;
        assert_eq!(f.lost(t0), 80.0);
        assert_eq!(f.lost(t0 + 200 * MS), 80.0, "held for 200 ms");
        // 100 ms into the ramp at 50 bar/s: 80 − 5 = 75 bar.
        assert!((f.lost(t0 + 300 * MS) - 75.0).abs() < 1e-9);
        // (80 − 20) / 50 = 1.2 s of ramp, so at 200 ms + 1.2 s it has arrived and stays.
        assert!((f.lost(t0 + 1_400 * MS) - 20.0).abs() < 1e-9);
        assert_eq!(f.lost(t0 + 10_000 * MS), 20.0);
        // Live again: the live value wins at once; a new loss starts a new hold.
        f.live(10.0);
        assert!(!f.is_lost());
        assert_eq!(f.lost(t0 + 20_000 * MS), 10.0);
    }

    #[test]
    fn ramps_up_from_a_released_brake() {
        let mut f = policy();
        f.live(0.0);
        assert_eq!(f.lost(0), 0.0);
        // 200 ms into the ramp: 0 + 50 × 0.2 = 10 bar; after 0.4 s of ramp: 20 bar, held.
        assert!((f.lost(400 * MS) - 10.0).abs() < 1e-9);
        assert_eq!(f.lost(700 * MS), 20.0);
    }

    #[test]
    fn coast_policy_with_zero_safe_pressure() {
        let mut f = BrakeFallback::new(&FallbackConfig {
            hold_ms: 0.0,
            ramp_bar_per_s: 100.0,
            safe_hold_bar: 0.0,
            ..Default::default()
        });
        f.live(50.0);
        assert_eq!(f.lost(0), 50.0);
        assert!((f.lost(100 * MS) - 40.0).abs() < 1e-9);
        assert_eq!(f.lost(1_000 * MS), 0.0);
    }
}
