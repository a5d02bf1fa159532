//! A fixed-rate loop clock for real-time nodes (physics at 1 kHz, FFB, pedals).
//!
//! Deadlines are absolute (`start + n·period`), so there is no drift. Each wait sleeps until
//! shortly before the deadline and spins the rest, for sub-10 µs precision without burning a
//! whole core. After a stall longer than one period (a virtual machine can pause a process for
//! tens of milliseconds) the ticker does **not** run the missed ticks back-to-back — that would
//! slam the steering motor with a burst of steps — it resynchronises to "now", reports how many
//! ticks were skipped, and lets the caller's simulation time slip.

use std::time::{Duration, Instant};

/// What one wait found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// |actual wake-up − deadline| [µs].
    pub period_error_us: f64,
    /// Whole periods skipped because of a stall before this tick (0 normally).
    pub skipped: u64,
    /// True when the tick started more than half a period late (but was not skipped).
    pub late: bool,
    /// When the wait ended: the instant the ticker measured the error from and, after a stall,
    /// schedules the next deadline from (a caller's own `Instant::now()` after `wait` returns can
    /// be later by a stall of its own).
    pub woke: Instant,
}

/// Absolute-deadline periodic clock with sleep-then-spin waiting.
pub struct Ticker {
    period: Duration,
    next: Instant,
    spin: Duration,
}

impl Ticker {
    /// `period`: loop period. `spin`: how long before the deadline to stop sleeping and spin.
    pub fn new(period: Duration, spin: Duration) -> Self {
        reduce_timer_slack();
        Self {
            period,
            next: Instant::now() + period,
            spin,
        }
    }

    /// A 1 kHz ticker with a 100 µs spin margin.
    pub fn kilohertz() -> Self {
        Self::new(Duration::from_millis(1), Duration::from_micros(100))
    }

    pub fn period(&self) -> Duration {
        self.period
    }

    /// Waits for the next deadline.
    pub fn wait(&mut self) -> Tick {
        let now = Instant::now();
        if now + self.spin < self.next {
            std::thread::sleep(self.next - self.spin - now);
        }
        while Instant::now() < self.next {
            std::hint::spin_loop();
        }
        let woke = Instant::now();
        let lateness = woke - self.next;
        let mut tick = Tick {
            period_error_us: lateness.as_secs_f64() * 1e6,
            skipped: 0,
            late: false,
            woke,
        };
        if lateness >= self.period {
            // Stalled: skip the missed deadlines instead of bursting through them.
            tick.skipped = (lateness.as_nanos() / self.period.as_nanos()) as u64;
            self.next = woke + self.period;
        } else {
            tick.late = lateness > self.period / 2;
            self.next += self.period;
        }
        tick
    }
}

/// Asks Linux for 1 ns timer slack on this thread, so `sleep` wakes within microseconds rather
/// than the default 50 µs slack. Harmless where refused.
fn reduce_timer_slack() {
    // SAFETY: PR_SET_TIMERSLACK takes one integer argument and affects only this thread.
    unsafe {
        libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong, 0, 0, 0);
    }
}

/// Percentiles over a sliding window of samples (period errors, step costs).
#[derive(Debug, Clone)]
pub struct Window {
    samples: Vec<f64>,
    capacity: usize,
    pos: usize,
    max_ever: f64,
}

impl Window {
    pub fn new(capacity: usize) -> Self {
        Self {
            samples: Vec::with_capacity(capacity),
            capacity: capacity.max(1),
            pos: 0,
            max_ever: 0.0,
        }
    }

    pub fn push(&mut self, v: f64) {
        if self.samples.len() < self.capacity {
            self.samples.push(v);
        } else {
            self.samples[self.pos] = v;
        }
        self.pos = (self.pos + 1) % self.capacity;
        if v > self.max_ever {
            self.max_ever = v;
        }
    }

    /// Percentile `p` (0..=100) of the window, nearest-rank; 0 when empty.
    pub fn percentile(&self, p: f64) -> f64 {
        percentile(&self.samples, p)
    }

    /// Largest sample since creation.
    pub fn max_ever(&self) -> f64 {
        self.max_ever
    }

    pub fn len(&self) -> usize {
        self.samples.len()
    }

    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }
}

/// Nearest-rank percentile `p` (0..=100) of unsorted samples; 0 when empty.
pub fn percentile(samples: &[f64], p: f64) -> f64 {
    if samples.is_empty() {
        return 0.0;
    }
    let mut v: Vec<f64> = samples.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let rank = ((p / 100.0) * v.len() as f64).ceil() as usize;
    v[rank.clamp(1, v.len()) - 1]
}

/// The [`rigsim_schemas::LoopStats`] of a 1 kHz loop from its windows of period errors and step
/// costs [µs], shared by every node with a periodic loop. `input_age_ms`: age of the newest input
/// [ms]; NaN or infinity (no input yet) is published as `None`.
pub fn loop_stats(
    period_err: &Window,
    cost: &Window,
    missed_ticks: u64,
    late_ticks: u64,
    input_age_ms: f64,
) -> rigsim_schemas::LoopStats {
    rigsim_schemas::LoopStats {
        period_us: 1000.0,
        period_error_p50_us: period_err.percentile(50.0),
        period_error_p99_us: period_err.percentile(99.0),
        period_error_max_us: period_err.max_ever(),
        step_cost_p50_us: cost.percentile(50.0),
        step_cost_p99_us: cost.percentile(99.0),
        missed_ticks,
        late_ticks,
        // No input yet (NaN or infinity from the caller): none, not a number JSON cannot hold.
        input_age_ms: input_age_ms.is_finite().then_some(input_age_ms),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_by_nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(percentile(&v, 50.0), 50.0);
        assert_eq!(percentile(&v, 99.0), 99.0);
        assert_eq!(percentile(&v, 100.0), 100.0);
        assert_eq!(percentile(&[], 50.0), 0.0);
        let mut w = Window::new(3);
        for x in [5.0, 1.0, 2.0, 3.0] {
            w.push(x);
        }
        assert_eq!(w.percentile(100.0), 3.0); // 5.0 left the window
        assert_eq!(w.max_ever(), 5.0);
    }

    #[test]
    fn a_stall_is_skipped_not_burst() {
        let mut t = Ticker::new(Duration::from_millis(1), Duration::from_micros(50));
        t.wait();
        // Simulate a 30 ms pause of the process.
        std::thread::sleep(Duration::from_millis(30));
        let tick = t.wait();
        assert!(tick.skipped >= 28, "skipped {}", tick.skipped);
        // The next deadline is one period after the wake-up, not in the past: no burst. Checked
        // on the ticker's own wake-up instants, so it holds even if the VM pauses this test
        // again (that tick is then later still, and reports skips of its own).
        let next = t.wait();
        assert!(
            next.woke >= tick.woke + Duration::from_millis(1),
            "the tick after a stall came {:?} after it, less than one period",
            next.woke - tick.woke
        );
    }
}
