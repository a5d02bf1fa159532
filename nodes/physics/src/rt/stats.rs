//! Loop statistics of the 1 kHz loop, for `NodeHealth.loop_stats` and the exit summary.

use rigsim_bus::ticker::{loop_stats, percentile, Window};
use rigsim_schemas::LoopStats;

/// Samples kept for the whole-run percentiles of the exit summary (~17 min at 1 kHz); later
/// samples only enter the sliding window.
const RUN_SAMPLES_MAX: usize = 1_000_000;

/// Accumulates per-tick timing.
#[derive(Debug, Clone)]
pub struct LoopStatsAcc {
    period_us: f64,
    period_error: Window,
    step_cost: Window,
    run_period_error: Vec<f64>,
    pub ticks: u64,
    pub missed_ticks: u64,
    pub late_ticks: u64,
    pub input_age_ms: f64,
}

impl LoopStatsAcc {
    /// `period_us`: nominal period; `window`: samples in the sliding window (1000 = 1 s).
    pub fn new(period_us: f64, window: usize) -> Self {
        Self {
            period_us,
            period_error: Window::new(window),
            step_cost: Window::new(window),
            run_period_error: Vec::new(),
            ticks: 0,
            missed_ticks: 0,
            late_ticks: 0,
            input_age_ms: 0.0,
        }
    }

    /// One tick: wake-up error [µs], compute time [µs], ticks skipped before it, late flag.
    pub fn record(&mut self, period_error_us: f64, step_cost_us: f64, skipped: u64, late: bool) {
        self.ticks += 1;
        self.missed_ticks += skipped;
        self.late_ticks += late as u64;
        self.period_error.push(period_error_us);
        self.step_cost.push(step_cost_us);
        if self.run_period_error.len() < RUN_SAMPLES_MAX {
            self.run_period_error.push(period_error_us);
        }
    }

    /// The message for `NodeHealth` (percentiles over the sliding window; max since start).
    pub fn snapshot(&self) -> LoopStats {
        LoopStats {
            period_us: self.period_us,
            ..loop_stats(
                &self.period_error,
                &self.step_cost,
                self.missed_ticks,
                self.late_ticks,
                self.input_age_ms,
            )
        }
    }

    /// Percentile `p` of the period error over the whole run [µs].
    pub fn run_period_error_percentile(&self, p: f64) -> f64 {
        percentile(&self.run_period_error, p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_percentiles() {
        let mut s = LoopStatsAcc::new(1000.0, 100);
        for i in 1..=100 {
            s.record(
                i as f64,
                2.0 * i as f64,
                if i == 50 { 30 } else { 0 },
                i > 98,
            );
        }
        let l = s.snapshot();
        assert_eq!((s.ticks, l.missed_ticks, l.late_ticks), (100, 30, 2));
        // Nearest rank over 1..=100: p50 = 50, p99 = 99.
        assert_eq!(
            (
                l.period_error_p50_us,
                l.period_error_p99_us,
                l.period_error_max_us
            ),
            (50.0, 99.0, 100.0)
        );
        assert_eq!((l.step_cost_p50_us, l.step_cost_p99_us), (100.0, 198.0));
        assert_eq!(s.run_period_error_percentile(99.0), 99.0);
    }
}
