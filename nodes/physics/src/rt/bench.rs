//! The loop benchmark behind `rigsim bench loop` (wall clock; not part of the pure logic): the
//! real model stepped at 1 kHz by the [`Ticker`] and, measured in the same call as the
//! platform's floor, a bare 1 ms sleep-then-spin loop doing nothing.

use super::sim::Sim;
use crate::inputs::Inputs;
use rigsim_bus::ticker::percentile;
use rigsim_bus::Ticker;
use std::time::{Duration, Instant};

/// Timing of one loop run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoopFigures {
    pub ticks: u64,
    /// |wake-up − deadline| percentiles [µs].
    pub period_error_p50_us: f64,
    pub period_error_p99_us: f64,
    pub period_error_p999_us: f64,
    pub period_error_max_us: f64,
    /// Ticks skipped after stalls.
    pub skipped_ticks: u64,
    /// Stalls (ticks that skipped at least one period).
    pub stalls: u64,
    /// Ticks that came less than half a period after the previous one right after a stall
    /// (a burst; the ticker's resynchronisation should keep this at 0).
    pub bursts: u64,
    /// Compute time of one model step p50 / p99 [µs] (0 for the bare loop).
    pub step_cost_p50_us: f64,
    pub step_cost_p99_us: f64,
}

/// Both loops.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoopBenchReport {
    pub model: LoopFigures,
    pub bare: LoopFigures,
}

fn run(seconds: f64, mut work: impl FnMut()) -> LoopFigures {
    let mut ticker = Ticker::kilohertz();
    let half = ticker.period() / 2;
    let end = Instant::now() + Duration::from_secs_f64(seconds);
    let (mut errors, mut costs) = (Vec::new(), Vec::new());
    let mut f = LoopFigures::default();
    let mut prev: Option<Instant> = None;
    let mut after_stall = false;
    while Instant::now() < end {
        let tick = ticker.wait();
        // The ticker's own wake-up instant: a timestamp taken here could land after a stall of
        // its own and make the next (correctly spaced) tick look like a burst.
        let woke = tick.woke;
        if let Some(p) = prev {
            if after_stall && woke - p < half {
                f.bursts += 1;
            }
        }
        after_stall = tick.skipped > 0;
        if tick.skipped > 0 {
            f.stalls += 1;
            f.skipped_ticks += tick.skipped;
        }
        prev = Some(woke);
        errors.push(tick.period_error_us);
        let t0 = Instant::now();
        work();
        costs.push(t0.elapsed().as_secs_f64() * 1e6);
        f.ticks += 1;
    }
    f.period_error_p50_us = percentile(&errors, 50.0);
    f.period_error_p99_us = percentile(&errors, 99.0);
    f.period_error_p999_us = percentile(&errors, 99.9);
    f.period_error_max_us = percentile(&errors, 100.0);
    f.step_cost_p50_us = percentile(&costs, 50.0);
    f.step_cost_p99_us = percentile(&costs, 99.0);
    f
}

/// Runs the model loop for `seconds`, then the bare loop for `seconds`. The model drives
/// straight down the track at a part throttle from a 20 m/s rolling start, resetting to the
/// grid every 20 s so it never runs off the end of a straight.
pub fn run_loop_bench(seconds: f64, sim: &mut Sim<'_>) -> LoopBenchReport {
    let inputs = Inputs::closed(0.0, 0.2, 0.0);
    let mut n = 0u64;
    let model = run(seconds, || {
        sim.step(&inputs);
        n += 1;
        if n.is_multiple_of(20_000) {
            sim.reset_to_grid();
        }
    });
    let bare = run(seconds, || {});
    LoopBenchReport { model, bare }
}
