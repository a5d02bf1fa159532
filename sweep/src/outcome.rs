//! How a run ended: success or spin (or a numerical divergence), from the true state tick by
//! tick.
//!
//! **Spin**: the body sideslip β = atan2(v_y, v_x) (CG velocity in body axes, ISO 8855) passes
//! the threshold. Sideslip is the angle between where the car points and where it goes; a car
//! that follows its path keeps it small (a few degrees at the limit at speed), one whose rear has
//! let go sees it grow without bound — the thesis's figure 6.12 ("the rear of the car loses grip,
//! spins": yaw angle growing exponentially while the lateral acceleration is lost). The default
//! threshold [`DEFAULT_SPIN_SIDESLIP_RAD`] is 10°: well past the rear tyres' peak slip angle
//! (about 6° for the F312's rear .tir at 1.2, 2.2 and 3.5 kN: `rigsim tyre curves
//! vehicles/f312/tyres/rear.tir`; at speed the rear slip angle is the body sideslip within
//! b·r/V, a fraction of a degree in a weave), so past it the rear axle is beyond its force peak
//! with no restoring moment left, and a prescribed-steering driver (the thesis's model, and
//! `manoeuvre.rs`) never catches it. Because
//! a spin's sideslip diverges, the verdict does not hinge on the exact number: a run either stays
//! within a few degrees or goes through 10° on its way to 90°. The table prints max |β| of every
//! run so the margin is visible. Sideslip is only judged above [`MIN_SPEED_MPS`], where it is
//! defined.
//!
//! **Off-track** needs track edges, so only lap runs judge it ([`crate::off_track`]); the
//! scripted manoeuvres run on an open, flat road with no edges.
//!
//! **Diverged**: a non-finite state: a numerical failure of the model, reported as such and never
//! counted as a vehicle behaviour.

use rigsim_schemas::{SweepLapSummary, SweepOutcome, SweepRunSummary};

/// Default spin threshold on |body sideslip| [rad] (10°; see the module doc).
pub const DEFAULT_SPIN_SIDESLIP_RAD: f64 = 10.0 * std::f64::consts::PI / 180.0;
/// Below this speed sideslip is not judged [m/s] (a car at walking pace has no meaningful
/// direction of travel).
pub const MIN_SPEED_MPS: f64 = 2.0;

/// What one tick shows: SI, body axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// [s].
    pub t: f64,
    /// CG velocity, body x and y [m/s].
    pub vx: f64,
    pub vy: f64,
    /// Lateral acceleration at the CG [m/s²].
    pub ay: f64,
    /// Yaw rate [rad/s].
    pub yaw_rate: f64,
}

/// Body sideslip β [rad]: atan2(v_y, v_x).
pub fn sideslip(vx: f64, vy: f64) -> f64 {
    vy.atan2(vx)
}

/// Follows a run tick by tick; ends it at the first spin or non-finite state.
#[derive(Debug, Clone)]
pub struct Tracker {
    spin_sideslip_rad: f64,
    outcome: SweepOutcome,
    /// Time of the last sample seen [s].
    pub last_t: f64,
    pub max_abs_ay: f64,
    pub max_abs_sideslip: f64,
    pub max_abs_yaw_rate: f64,
}

impl Tracker {
    pub fn new(spin_sideslip_rad: f64) -> Tracker {
        Tracker {
            spin_sideslip_rad,
            outcome: SweepOutcome::Success,
            last_t: 0.0,
            max_abs_ay: 0.0,
            max_abs_sideslip: 0.0,
            max_abs_yaw_rate: 0.0,
        }
    }

    /// Takes one tick; `false` once the run has ended (spin or divergence).
    pub fn observe(&mut self, s: &Sample) -> bool {
        if !matches!(self.outcome, SweepOutcome::Success) {
            return false;
        }
        self.last_t = s.t;
        if ![s.vx, s.vy, s.ay, s.yaw_rate].iter().all(|v| v.is_finite()) {
            self.outcome = SweepOutcome::Diverged { t_s: s.t };
            return false;
        }
        self.max_abs_ay = self.max_abs_ay.max(s.ay.abs());
        self.max_abs_yaw_rate = self.max_abs_yaw_rate.max(s.yaw_rate.abs());
        if s.vx.hypot(s.vy) >= MIN_SPEED_MPS {
            let beta = sideslip(s.vx, s.vy);
            self.max_abs_sideslip = self.max_abs_sideslip.max(beta.abs());
            if beta.abs() > self.spin_sideslip_rad {
                self.outcome = SweepOutcome::Spin {
                    t_s: s.t,
                    sideslip_rad: beta,
                };
                return false;
            }
        }
        true
    }

    pub fn outcome(&self) -> SweepOutcome {
        self.outcome
    }

    /// The run's summary from what this tracker saw, with `outcome` (this tracker's, or a lap's
    /// off-track verdict), the steering metrics `(sensitivity [deg/g], torque gradient [Nm/g])`
    /// of a completed manoeuvre, the digest of the run's channels and a lap's summary.
    pub fn summary(
        &self,
        outcome: SweepOutcome,
        metrics: Option<(f64, f64)>,
        channels_digest: u64,
        lap: Option<SweepLapSummary>,
    ) -> SweepRunSummary {
        SweepRunSummary {
            outcome,
            simulated_s: self.last_t,
            max_abs_ay_mps2: self.max_abs_ay,
            max_abs_sideslip_rad: self.max_abs_sideslip,
            max_abs_yaw_rate_rad_s: self.max_abs_yaw_rate,
            steering_sensitivity_deg_per_g: metrics.map(|m| m.0),
            steering_torque_gradient_nm_per_g: metrics.map(|m| m.1),
            channels_digest,
            lap,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, vx: f64, vy: f64) -> Sample {
        Sample {
            t,
            vx,
            vy,
            ay: 0.0,
            yaw_rate: 0.0,
        }
    }

    /// A straight run at 58.33 m/s (210 km/h) with no lateral velocity: β = 0 throughout.
    #[test]
    fn straight_run_is_success() {
        let mut tr = Tracker::new(DEFAULT_SPIN_SIDESLIP_RAD);
        for k in 0..10_000 {
            assert!(tr.observe(&sample(k as f64 * 1e-3, 58.33, 0.0)));
        }
        assert_eq!(tr.outcome(), SweepOutcome::Success);
        assert_eq!(tr.max_abs_sideslip, 0.0);
    }

    /// Lateral velocity growing by 1 m/s per second at v_x = 50 m/s: β = atan(t / 50). By hand,
    /// tan 10° = 0.176327, so β passes 10° when v_y = 50 · 0.176327 = 8.816 m/s, i.e. at
    /// t = 8.816 s; the first 1 ms sample past it is t = 8.817 s (v_y = 8.817, β = 10.0006°).
    #[test]
    fn growing_sideslip_is_a_spin_when_it_passes_the_threshold() {
        let mut tr = Tracker::new(DEFAULT_SPIN_SIDESLIP_RAD);
        let mut k = 0;
        while tr.observe(&sample(k as f64 * 1e-3, 50.0, k as f64 * 1e-3)) {
            k += 1;
            assert!(k < 20_000, "never classified a spin");
        }
        let SweepOutcome::Spin { t_s, sideslip_rad } = tr.outcome() else {
            panic!("expected a spin, got {:?}", tr.outcome());
        };
        assert!((t_s - 8.817).abs() < 1e-9, "spin at {t_s} s");
        assert!(sideslip_rad.to_degrees() > 10.0 && sideslip_rad.to_degrees() < 10.001);
        // the run ends there: later samples are not taken
        assert!(!tr.observe(&sample(9.0, 50.0, 0.0)));
        assert!((tr.last_t - 8.817).abs() < 1e-9);
    }

    /// Sliding to the right is a spin as well (|β|), and a car going backwards has β = 180°.
    #[test]
    fn either_side_and_reversed_travel_are_spins() {
        let mut tr = Tracker::new(DEFAULT_SPIN_SIDESLIP_RAD);
        // v_y = −10 m/s at v_x = 50: β = −atan(0.2) = −11.3°
        assert!(!tr.observe(&sample(1.0, 50.0, -10.0)));
        assert!(
            matches!(tr.outcome(), SweepOutcome::Spin { sideslip_rad, .. } if sideslip_rad < 0.0)
        );
        let mut back = Tracker::new(DEFAULT_SPIN_SIDESLIP_RAD);
        assert!(!back.observe(&sample(1.0, -5.0, 0.0)));
    }

    /// At 1 m/s (below MIN_SPEED_MPS) a 45° velocity direction is not judged; a NaN ends the run
    /// as a divergence, not as a spin.
    #[test]
    fn low_speed_is_not_judged_and_nan_is_divergence() {
        let mut tr = Tracker::new(DEFAULT_SPIN_SIDESLIP_RAD);
        assert!(tr.observe(&sample(0.5, 0.7, 0.7)));
        assert!(!tr.observe(&sample(0.6, f64::NAN, 0.0)));
        assert_eq!(tr.outcome(), SweepOutcome::Diverged { t_s: 0.6 });
    }

    /// The maxima: |ay| and |yaw rate| of the samples seen.
    #[test]
    fn maxima_are_of_absolute_values() {
        let mut tr = Tracker::new(DEFAULT_SPIN_SIDESLIP_RAD);
        for (ay, r) in [(3.0, 0.1), (-14.0, -0.4), (9.0, 0.2)] {
            tr.observe(&Sample {
                t: 0.0,
                vx: 50.0,
                vy: 0.0,
                ay,
                yaw_rate: r,
            });
        }
        assert_eq!(tr.max_abs_ay, 14.0);
        assert_eq!(tr.max_abs_yaw_rate, 0.4);
    }
}
