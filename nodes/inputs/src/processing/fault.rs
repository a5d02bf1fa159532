//! Out-of-range detection with a clear delay: a sensor fault is flagged on the first reading
//! outside its voltage window (never silently clamped), and cleared only after the readings have
//! been back in range for a while, so a loose connector does not flicker between live and fault.

/// Fault state of one analogue channel. Times are caller-supplied [ns] (monotonic or sim time).
#[derive(Debug, Clone)]
pub struct FaultDetector {
    below_v: f64,
    above_v: f64,
    clear_after_ns: i64,
    faulted: bool,
    in_range_since_ns: Option<i64>,
}

impl FaultDetector {
    /// Window `below_v..above_v` [V] (exclusive), `clear_after_ms` [ms].
    pub fn new(below_v: f64, above_v: f64, clear_after_ms: f64) -> Self {
        FaultDetector {
            below_v,
            above_v,
            clear_after_ns: (clear_after_ms * 1e6) as i64,
            faulted: false,
            in_range_since_ns: None,
        }
    }

    /// True when `volts` itself is outside the window.
    pub fn out_of_range(&self, volts: f64) -> bool {
        !(volts > self.below_v && volts < self.above_v)
    }

    /// Feeds a reading [V] at `now_ns`; returns whether the channel is faulted now.
    pub fn update(&mut self, now_ns: i64, volts: f64) -> bool {
        if self.out_of_range(volts) {
            self.faulted = true;
            self.in_range_since_ns = None;
        } else if self.faulted {
            let since = *self.in_range_since_ns.get_or_insert(now_ns);
            if now_ns - since >= self.clear_after_ns {
                self.faulted = false;
                self.in_range_since_ns = None;
            }
        }
        self.faulted
    }

    pub fn faulted(&self) -> bool {
        self.faulted
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: i64 = 1_000_000;

    #[test]
    fn flags_at_once_and_clears_after_the_delay() {
        let mut f = FaultDetector::new(0.25, 4.75, 100.0);
        assert!(!f.update(0, 0.5));
        assert!(f.update(MS, 0.0), "open wire reads 0 V: fault at once");
        assert!(
            f.update(2 * MS, 1.0),
            "back in range but not for 100 ms yet"
        );
        assert!(f.update(101 * MS, 1.0));
        assert!(!f.update(102 * MS, 1.0), "in range for 100 ms: cleared");
        assert!(f.update(103 * MS, 4.9), "short to supply");
        assert!(f.update(104 * MS, 4.75), "the edge itself is out of range");
    }
}
