//! Longitudinal consistency of a model on the measured pedals (issue 19: say honestly when
//! nothing known explains the data).
//!
//! The gap channels (steering torque, lateral acceleration, yaw rate) say little about the
//! forces along the car, and an effect the library does not have there (more drag, less
//! power, more rolling resistance) changes the speed the car holds on the same pedals, and so
//! the lateral responses. A lateral candidate can then absorb the lateral part and be named
//! for it. The pedals tell: on [`Drive::TrimmedPedals`] the replay drives on the measured
//! throttle plus a small speed trim, and its simulated `throttle` [%] is what the model used.
//! A right model follows the measured speed with no trim; a model with too little drag needs
//! less throttle than the car had, every time it holds speed.
//!
//! The check: on the held-out pieces, off the brake (measured pressure at most
//! [`TRIM_BRAKE_ON_BAR`]) and where the trimmed throttle was not clamped at 0 or 100 %, the mean
//! of (simulated − measured) throttle per piece; across pieces their mean and its standard
//! error. The model is inconsistent when the mean is beyond both 2.58 standard errors (99 %)
//! and [`TRIM_FLOOR_PCT`].

use super::session::{Fold, Session};
use crate::replay::{Drive, TRIM_BRAKE_ON_BAR};
use rigsim_physics::channels::Channels;
use serde::Serialize;

/// A mean trim below this is within what a right model may need [% of full throttle].
/// Measured: on the replay of a right model the mean trim is within ±0.02 % (20 null laps,
/// standard error ≈ 0.013 %; the 76 correct fits of the identification matrix); a drag 1.5
/// times the model's needs −6.7 % on a 140 km/h sine sweep and −10.6 ± 2.0 % on a lap. The
/// floor is set far above the replay's own (assumed: a real logger's throttle potentiometer
/// and the engine's torque map are not known to better than about 1 %), so only a real force
/// along the car fails the check.
pub const TRIM_FLOOR_PCT: f64 = 1.0;
/// Samples a piece needs off the brake and unclamped to count (0.5 s at 200 Hz).
pub const MIN_SAMPLES: usize = 100;

/// The pedal check of one model.
#[derive(Debug, Clone, Serialize)]
pub struct PedalCheck {
    /// Mean over pieces of (simulated − measured) throttle [%]: what the model needed added
    /// to the measured throttle to follow the measured speed (negative: it needed less).
    pub trim_pct: f64,
    /// Standard error of that mean across pieces [%].
    pub se_pct: f64,
    /// The bound it is held to: max(2.58·se, [`TRIM_FLOOR_PCT`]) [%].
    pub bound_pct: f64,
    /// Held-out pieces that counted, and their seconds off the brake.
    pub pieces: usize,
    pub seconds: f64,
    pub consistent: bool,
}

/// The pedal check of `simulated` (replayed on `session`); `None` when the session is not
/// replayed on its pedals (speed following has no pedal to compare) or fewer than three
/// held-out pieces have [`MIN_SAMPLES`] off the brake.
pub fn pedal_check(session: &Session, simulated: &Channels) -> Option<PedalCheck> {
    if session.drive != Drive::TrimmedPedals {
        return None;
    }
    let m_thr = session.measured.column("throttle")?;
    let m_brk = session.measured.column("brake_pressure")?;
    let s_thr = simulated.column("throttle")?;
    let mut per_piece = Vec::new();
    let mut samples = 0usize;
    for (a, b) in session.ranges(Fold::HeldOut) {
        let d: Vec<f64> = (a..=b)
            .filter(|&i| m_brk[i] <= TRIM_BRAKE_ON_BAR && s_thr[i] > 0.0 && s_thr[i] < 100.0)
            .map(|i| s_thr[i] - m_thr[i])
            .collect();
        if d.len() >= MIN_SAMPLES {
            samples += d.len();
            per_piece.push(d.iter().sum::<f64>() / d.len() as f64);
        }
    }
    let n = per_piece.len();
    if n < 3 {
        return None;
    }
    let mean = per_piece.iter().sum::<f64>() / n as f64;
    let var = per_piece.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let se = (var / n as f64).sqrt();
    let bound = (2.58 * se).max(TRIM_FLOOR_PCT);
    Some(PedalCheck {
        trim_pct: mean,
        se_pct: se,
        bound_pct: bound,
        pieces: n,
        seconds: samples as f64 * session.dt,
        consistent: mean.abs() <= bound,
    })
}

impl PedalCheck {
    /// In words, for the verdict's "where".
    pub fn describe(&self) -> String {
        format!(
            "the model needs {:.1} % {} throttle than measured (± {:.2} %, {} held-out pieces, \
             {:.0} s off the brake) to hold the measured speed: a force along the car that the \
             model lacks (drag, power or rolling resistance; none of them in the effect library)",
            self.trim_pct.abs(),
            if self.trim_pct < 0.0 { "less" } else { "more" },
            self.se_pct,
            self.pieces,
            self.seconds
        )
    }
}
