//! Steering metrics per segment class, measured and simulated side by side (issue 18 §4, as the
//! thesis's tables 6.1–6.6): steering sensitivity [deg/g] and steering torque gradient [Nm/g],
//! by the same robust fit as `rigsim metrics` ([`rigsim_physics::metrics::steering_metrics`]).

use crate::segment::Segment;
use rigsim_physics::channels::Channels;
use rigsim_physics::metrics::{steering_metrics, Selection, SteeringMetrics};
use serde::Serialize;

/// One segment class's metrics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassMetrics {
    pub class: String,
    /// `None` when a channel is missing or the fit fails (e.g. ay does not vary).
    pub measured: Option<SteeringMetrics>,
    pub simulated: Option<SteeringMetrics>,
}

/// The samples of `segments` of one side: (t [s], ay [g], steer_angle [deg], steer_torque [Nm]),
/// or `None` when the side lacks one of those channels. Also what the report's scatter plots.
pub fn samples(ch: &Channels, segments: &[&Segment]) -> Option<[Vec<f64>; 4]> {
    let cols = ["t", "ay", "steer_angle", "steer_torque"].map(|c| ch.column(c));
    let mut out: [Vec<f64>; 4] = Default::default();
    for (o, c) in out.iter_mut().zip(cols) {
        let c = c?;
        for s in segments {
            let last = s.last.min(c.len().saturating_sub(1));
            if s.first <= last {
                o.extend_from_slice(&c[s.first..=last]);
            }
        }
    }
    Some(out)
}

fn metrics_of(ch: &Channels, segments: &[&Segment], what: &str) -> Option<SteeringMetrics> {
    let [t, ay, sa, tq] = samples(ch, segments)?;
    steering_metrics(&t, &ay, &sa, &tq, Selection::default(), what).ok()
}

/// The metrics of every cornering class present in `segments` (straights and braking zones
/// have no lateral acceleration to fit against), in the order of the class names.
pub fn class_metrics(
    measured: &Channels,
    simulated: &Channels,
    segments: &[Segment],
) -> Vec<ClassMetrics> {
    let mut classes: Vec<&'static str> = segments
        .iter()
        .filter(|s| s.kind.is_cornering())
        .map(|s| s.kind.name())
        .collect();
    classes.sort();
    classes.dedup();
    classes
        .into_iter()
        .map(|class| {
            let segs: Vec<&Segment> = segments.iter().filter(|s| s.kind.name() == class).collect();
            ClassMetrics {
                class: class.to_string(),
                measured: metrics_of(measured, &segs, "measured"),
                simulated: metrics_of(simulated, &segs, "simulated"),
            }
        })
        .collect()
}
