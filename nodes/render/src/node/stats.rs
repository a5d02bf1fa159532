//! The frame statistics both outputs keep: loop timing for the health messages, frame times
//! and state-to-frame latencies for the summary.

use rigsim_bus::ticker::{loop_stats, percentile, Window};
use rigsim_bus::{mono_now_ns, Node, Received};
use rigsim_schemas::VehicleState;

use super::RenderSummary;

pub(super) struct Stats {
    period_err: Window,
    cost: Window,
    frame_ms: Vec<f64>,
    latency_ms: Vec<f64>,
    last_state: Option<(u64, i64)>,
    pub rendered: u64,
    first_ns: Option<i64>,
    last_ns: i64,
    last_health: i64,
    /// The display period [µs] (1 / --rate) reported as the loop's period.
    period_us: f64,
}

impl Stats {
    pub fn new(rate_hz: f64) -> Stats {
        Stats {
            period_err: Window::new(600),
            cost: Window::new(600),
            frame_ms: Vec::new(),
            latency_ms: Vec::new(),
            last_state: None,
            rendered: 0,
            first_ns: None,
            last_ns: 0,
            last_health: mono_now_ns(),
            period_us: 1e6 / rate_hz,
        }
    }

    /// A tick of the display loop, `period_error_us` late.
    pub fn tick(&mut self, period_error_us: f64) {
        self.period_err.push(period_error_us);
    }

    /// A frame of `state` ran from `start_ns` to `done_ns` (monotonic clock); every second the
    /// node's health carries the loop's timing and the state's age [ms].
    pub fn frame(
        &mut self,
        node: &Node,
        state: &Received<VehicleState>,
        start_ns: i64,
        done_ns: i64,
    ) {
        self.rendered += 1;
        self.first_ns.get_or_insert(start_ns);
        self.last_ns = done_ns;
        self.frame_ms.push((done_ns - start_ns) as f64 / 1e6);
        self.cost.push((done_ns - start_ns) as f64 / 1e3);
        // each state's arrival to the first frame that shows it
        let id = (state.msg.header.tick, state.received_mono_ns);
        if self.last_state != Some(id) {
            self.latency_ms
                .push((done_ns - state.received_mono_ns) as f64 / 1e6);
            self.last_state = Some(id);
        }
        if done_ns - self.last_health > 1_000_000_000 {
            let age_ms = (start_ns - state.received_mono_ns) as f64 / 1e6;
            let mut stats = loop_stats(&self.period_err, &self.cost, 0, 0, age_ms);
            stats.period_us = self.period_us;
            node.set_loop_stats(stats);
            self.last_health = done_ns;
        }
    }

    /// The summary's numbers (files and windows empty, for the caller to fill).
    pub fn summary(&self, adapter: String) -> RenderSummary {
        let seconds = self
            .first_ns
            .map_or(0.0, |f| (self.last_ns - f) as f64 / 1e9);
        RenderSummary {
            adapter,
            frames_rendered: self.rendered,
            seconds,
            rate_hz: if seconds > 0.0 {
                (self.rendered.saturating_sub(1)) as f64 / seconds
            } else {
                0.0
            },
            frame_ms_p50: percentile(&self.frame_ms, 50.0),
            frame_ms_p99: percentile(&self.frame_ms, 99.0),
            state_to_frame_ms_p50: percentile(&self.latency_ms, 50.0),
            state_to_frame_ms_p99: percentile(&self.latency_ms, 99.0),
            files: Vec::new(),
            windows: Vec::new(),
            frames_skipped: 0,
        }
    }
}
