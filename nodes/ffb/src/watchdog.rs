//! Data watchdog: when `SteeringTorque` stops arriving (physics crashed, the VM stalled, the network
//! dropped) the output must not hold the last torque forever. After `timeout` without fresh data the
//! output factor ramps linearly from its current value to 0 over `ramp` (so it is 0 at the latest
//! `timeout + ramp` after the last sample); when data returns it ramps back over `recover`, never
//! a step. Every fresh → stale transition counts as one trip.

use rigsim_schemas::WatchdogState;

/// Watchdog state. Times [ms].
#[derive(Debug, Clone)]
pub struct Watchdog {
    factor: f64,
    stale: bool,
    trips: u64,
}

impl Default for Watchdog {
    fn default() -> Self {
        // Starts at 0: the first data ramps in over `recover`, like data returning after a gap.
        Self {
            factor: 0.0,
            stale: false,
            trips: 0,
        }
    }
}

impl Watchdog {
    /// Advances by `dt_ms`. `age_ms` = time since the newest sample was received (None: nothing
    /// received yet). Returns the output factor in [0, 1].
    pub fn step(
        &mut self,
        age_ms: Option<f64>,
        dt_ms: f64,
        timeout_ms: f64,
        ramp_ms: f64,
        recover_ms: f64,
    ) -> f64 {
        let dt = if dt_ms.is_finite() {
            dt_ms.max(0.0)
        } else {
            0.0
        };
        let fresh = matches!(age_ms, Some(a) if a.is_finite() && a <= timeout_ms);
        if fresh {
            self.stale = false;
            self.factor = (self.factor + dt / recover_ms).min(1.0);
        } else {
            if !self.stale && age_ms.is_some() {
                self.trips += 1;
            }
            self.stale = age_ms.is_some();
            // Time already spent beyond the timeout in this step (a stall can overshoot it).
            let beyond = match age_ms {
                Some(a) if a.is_finite() => (a - timeout_ms).clamp(0.0, dt),
                _ => dt,
            };
            self.factor = (self.factor - beyond / ramp_ms).max(0.0);
        }
        self.factor
    }

    /// Current factor [0, 1].
    pub fn factor(&self) -> f64 {
        self.factor
    }

    /// Data gaps seen so far.
    pub fn trips(&self) -> u64 {
        self.trips
    }

    /// True while no fresh data arrives (after at least one sample was seen).
    pub fn is_stale(&self) -> bool {
        self.stale
    }

    /// Forces the factor to 0 (e-stop): output recovers over `recover` afterwards.
    pub fn drop_to_zero(&mut self) {
        self.factor = 0.0;
    }

    /// State to publish (when not e-stopped and not starting).
    pub fn state(&self) -> WatchdogState {
        if !self.stale {
            WatchdogState::Ok
        } else if self.factor > 0.0 {
            WatchdogState::Fading
        } else {
            WatchdogState::Tripped
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(wd: &mut Watchdog, ages: impl Iterator<Item = Option<f64>>) -> Vec<f64> {
        ages.map(|a| wd.step(a, 1.0, 20.0, 50.0, 200.0)).collect()
    }

    #[test]
    fn ramps_in_from_zero_then_full() {
        let mut wd = Watchdog::default();
        let f = run(&mut wd, (0..300).map(|_| Some(1.0)));
        // 1 ms steps over a 200 ms recovery: 0.005 per ms.
        assert!((f[0] - 0.005).abs() < 1e-12);
        assert_eq!(f[199], 1.0);
        assert_eq!(wd.state(), WatchdogState::Ok);
        assert_eq!(wd.trips(), 0);
    }

    #[test]
    fn gap_fades_to_zero_within_ramp_and_counts_one_trip() {
        let mut wd = Watchdog::default();
        run(&mut wd, (0..300).map(|_| Some(0.0)));
        // The last sample ages by 1 ms per tick.
        let f = run(&mut wd, (1..=100).map(|a| Some(a as f64)));
        assert_eq!(f[19], 1.0, "still full at exactly the 20 ms timeout");
        assert!(
            f[20] < 1.0 && f[20] > 0.97,
            "fading starts after the timeout"
        );
        // 20 ms timeout + 50 ms ramp: zero by age 70 ms.
        assert_eq!(f[69], 0.0);
        assert!(f.windows(2).all(|w| w[1] <= w[0]), "monotonic fade");
        assert_eq!(wd.trips(), 1);
        assert_eq!(wd.state(), WatchdogState::Tripped);
        // Data returns: smooth ramp back, no step.
        let back = run(&mut wd, (0..10).map(|_| Some(0.0)));
        assert!((back[0] - 0.005).abs() < 1e-12);
        assert_eq!(wd.state(), WatchdogState::Ok);
        // A second gap is a second trip.
        run(&mut wd, (21..30).map(|a| Some(a as f64)));
        assert_eq!(wd.trips(), 2);
    }

    #[test]
    fn stall_longer_than_ramp_gives_zero_at_once() {
        let mut wd = Watchdog::default();
        run(&mut wd, (0..300).map(|_| Some(0.0)));
        // One 300 ms step (the process was frozen): the sample is 300 ms old.
        assert_eq!(wd.step(Some(300.0), 300.0, 20.0, 50.0, 200.0), 0.0);
        assert_eq!(wd.trips(), 1);
    }

    #[test]
    fn nothing_received_is_zero_without_a_trip() {
        let mut wd = Watchdog::default();
        let f = run(&mut wd, (0..10).map(|_| None));
        assert!(f.iter().all(|&x| x == 0.0));
        assert_eq!(wd.trips(), 0);
    }
}
