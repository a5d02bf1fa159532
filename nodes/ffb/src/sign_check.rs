//! Start-up sign check. rigsim's convention: positive torque turns the wheel anticlockwise and the
//! encoder then reads a positive (increasing) angle. A motor or encoder wired the other way round
//! would make every self-aligning torque push the wheel towards the lock — a runaway. So before any
//! physics torque is applied, the node commands a small positive torque and watches the encoder,
//! then the same torque negative (a device that gets only one direction right — e.g. an unsigned
//! PID magnitude sent without its direction — turns both ways positive):
//!
//! * positive torque: angle rises by `min_angle` → the negative phase starts from there;
//! * negative torque: angle falls by `min_angle` → **passed**, full gain may fade in;
//! * either phase moving the wrong way by `min_angle` → **failed: inverted**;
//! * a phase moving neither way within `timeout` (wheel held hard, at the end stop, motor off) →
//!   **failed: no motion**.
//!
//! A failure is fail-safe: the output stays at zero and the node reports it; [`SignCheck::restart`]
//! tries again (e.g. on a `SimControl::Reset`).

use crate::config::SignCheckConfig;

/// Outcome so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SignCheckState {
    /// Not started yet (no valid encoder reading so far).
    Waiting,
    /// Test torque applied for `elapsed_ms`, watching the angle from `start_angle_rad`; the
    /// positive phase first, then (`negative`) the negative one.
    Running {
        start_angle_rad: f64,
        elapsed_ms: f64,
        negative: bool,
    },
    /// Encoder moved positive under positive torque and negative under negative torque.
    Passed,
    /// Encoder moved against the test torque in one phase: motor or encoder reversed (or one
    /// direction of the device's torque is).
    FailedInverted,
    /// The wheel did not move far enough within the timeout.
    FailedNoMotion,
    /// Check switched off in the config.
    Skipped,
}

impl SignCheckState {
    /// True once full gain may be applied.
    pub fn allows_output(self) -> bool {
        matches!(self, SignCheckState::Passed | SignCheckState::Skipped)
    }
    /// True when the check failed (output held at zero).
    pub fn failed(self) -> bool {
        matches!(
            self,
            SignCheckState::FailedInverted | SignCheckState::FailedNoMotion
        )
    }
    /// True once the check has ended, passed, skipped or failed (it is neither waiting nor
    /// running).
    pub fn is_over(self) -> bool {
        self.allows_output() || self.failed()
    }
    /// A human-readable line for status and warnings.
    pub fn describe(self) -> String {
        match self {
            SignCheckState::Waiting => "sign check: waiting for the encoder".into(),
            SignCheckState::Running { elapsed_ms, negative, .. } => format!("sign check: running, {} torque ({elapsed_ms:.0} ms)", if negative { "negative" } else { "positive" }),
            SignCheckState::Passed => "sign check: passed".into(),
            SignCheckState::Skipped => "sign check: skipped (disabled in config)".into(),
            SignCheckState::FailedInverted => "sign check FAILED: a test torque turned the wheel the other way (motor, encoder or one torque direction reversed); output held at zero".into(),
            SignCheckState::FailedNoMotion => "sign check FAILED: wheel did not move under the test torque (held, at the stop, or motor off); output held at zero".into(),
        }
    }
}

/// The check's state machine. Time is passed in.
#[derive(Debug, Clone)]
pub struct SignCheck {
    cfg: SignCheckConfig,
    state: SignCheckState,
}

impl SignCheck {
    pub fn new(cfg: SignCheckConfig) -> Self {
        let state = if cfg.enabled {
            SignCheckState::Waiting
        } else {
            SignCheckState::Skipped
        };
        Self { cfg, state }
    }

    /// Starts over (after a failure, or after an e-stop interrupted it).
    pub fn restart(&mut self) {
        if !self.state.allows_output() {
            self.state = SignCheckState::Waiting;
        }
    }

    /// Interrupts a running check (e-stop): it starts again from the wheel's new position.
    pub fn interrupt(&mut self) {
        if matches!(self.state, SignCheckState::Running { .. }) {
            self.state = SignCheckState::Waiting;
        }
    }

    pub fn state(&self) -> SignCheckState {
        self.state
    }

    /// Advances by `dt_ms` with the current encoder angle; returns the test torque to command
    /// [Nm] (0 unless the check is running).
    pub fn step(&mut self, angle_rad: f64, dt_ms: f64) -> f64 {
        let dt = if dt_ms.is_finite() {
            dt_ms.clamp(0.0, MAX_CHECK_DT_MS)
        } else {
            0.0
        };
        match self.state {
            SignCheckState::Waiting if angle_rad.is_finite() => {
                self.state = SignCheckState::Running {
                    start_angle_rad: angle_rad,
                    elapsed_ms: 0.0,
                    negative: false,
                };
                self.cfg.torque_nm
            }
            SignCheckState::Running {
                start_angle_rad,
                elapsed_ms,
                negative,
            } => {
                let elapsed = elapsed_ms + dt;
                // Movement in the direction of this phase's torque.
                let sign = if negative { -1.0 } else { 1.0 };
                let moved = if angle_rad.is_finite() {
                    sign * (angle_rad - start_angle_rad)
                } else {
                    0.0
                };
                if moved >= self.cfg.min_angle_rad && !negative {
                    self.state = SignCheckState::Running {
                        start_angle_rad: angle_rad,
                        elapsed_ms: 0.0,
                        negative: true,
                    };
                    -self.cfg.torque_nm
                } else if moved >= self.cfg.min_angle_rad {
                    self.state = SignCheckState::Passed;
                    0.0
                } else if moved <= -self.cfg.min_angle_rad {
                    self.state = SignCheckState::FailedInverted;
                    0.0
                } else if elapsed >= self.cfg.timeout_ms {
                    self.state = SignCheckState::FailedNoMotion;
                    0.0
                } else {
                    self.state = SignCheckState::Running {
                        start_angle_rad,
                        elapsed_ms: elapsed,
                        negative,
                    };
                    sign * self.cfg.torque_nm
                }
            }
            _ => 0.0,
        }
    }
}

/// Longest interval counted towards the check's timeout in one step [ms]. A loop held up by a
/// loaded or paused machine must not time the check out in a few steps: the wheel has had no
/// more readings to show its motion (and the mock wheel, which moves one tick per loop, has not
/// moved at all), so a stall would fail a good wheel and leave the rig without force feedback
/// until a Reset. Capped, the timeout is at least `timeout_ms / 2` loop steps, each with a
/// fresh reading; the test torque stays small (1 N·m) however long that takes.
pub const MAX_CHECK_DT_MS: f64 = 2.0;

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> SignCheckConfig {
        SignCheckConfig {
            enabled: true,
            torque_nm: 1.0,
            min_angle_rad: 0.02,
            timeout_ms: 100.0,
        }
    }

    #[test]
    fn passes_when_wheel_follows_both_directions() {
        let mut sc = SignCheck::new(cfg());
        assert_eq!(sc.step(0.5, 1.0), 1.0);
        assert_eq!(sc.step(0.51, 1.0), 1.0);
        // +0.021 rad ≥ 0.02: the negative phase starts from 0.521.
        assert_eq!(sc.step(0.521, 1.0), -1.0);
        assert!(!sc.state().allows_output());
        assert_eq!(sc.step(0.51, 1.0), -1.0);
        // −0.021 rad from 0.521: passed.
        assert_eq!(sc.step(0.50, 1.0), 0.0);
        assert_eq!(sc.state(), SignCheckState::Passed);
        assert!(sc.state().allows_output());
    }

    /// A device whose negative torque comes out positive (an unsigned PID magnitude without
    /// its direction) passes a positive-only check; this one fails it. Before: Passed after
    /// the positive phase alone.
    #[test]
    fn fails_when_negative_torque_turns_the_wheel_positive() {
        let mut sc = SignCheck::new(cfg());
        sc.step(0.0, 1.0);
        assert_eq!(sc.step(0.03, 1.0), -1.0, "positive phase passed");
        assert_eq!(sc.step(0.04, 1.0), -1.0);
        assert_eq!(sc.step(0.06, 1.0), 0.0);
        assert_eq!(sc.state(), SignCheckState::FailedInverted);
    }

    #[test]
    fn negative_phase_without_motion_times_out() {
        let mut sc = SignCheck::new(cfg());
        sc.step(0.0, 1.0);
        sc.step(0.03, 1.0);
        let mut last = -1.0;
        for _ in 0..=100 {
            last = sc.step(0.03, 1.0);
        }
        assert_eq!(last, 0.0);
        assert_eq!(sc.state(), SignCheckState::FailedNoMotion);
    }

    #[test]
    fn fails_inverted_when_wheel_moves_negative() {
        let mut sc = SignCheck::new(cfg());
        sc.step(0.0, 1.0);
        assert_eq!(sc.step(-0.03, 1.0), 0.0);
        assert_eq!(sc.state(), SignCheckState::FailedInverted);
        // Fail safe: stays failed and at zero.
        assert_eq!(sc.step(1.0, 1.0), 0.0);
        assert!(sc.state().failed());
        sc.restart();
        assert_eq!(sc.state(), SignCheckState::Waiting);
    }

    /// The demo's CI failure: under load the FFB loop ran late, the wall-clock time since the
    /// check began passed its 1 s timeout while the (tick-driven) mock wheel had barely moved,
    /// and a good wheel failed with no motion. Stalls of any length count 2 ms each.
    #[test]
    fn a_stalled_loop_does_not_time_the_check_out() {
        let mut sc = SignCheck::new(cfg()); // timeout 100 ms
        assert_eq!(sc.step(0.0, 1.0), 1.0);
        // Ten steps 500 ms apart (5 s of wall time): 10 × 2 ms = 20 ms counted, still running.
        for _ in 0..10 {
            assert_eq!(sc.step(0.005, 500.0), 1.0);
        }
        // The wheel then shows its motion both ways: passed.
        assert_eq!(sc.step(0.03, 500.0), -1.0);
        assert_eq!(sc.step(0.0, 500.0), 0.0);
        assert_eq!(sc.state(), SignCheckState::Passed);
        // And a wheel that never moves still fails, after timeout / 2 = 50 steps.
        let mut sc = SignCheck::new(cfg());
        sc.step(0.0, 1.0);
        for k in 1..=50 {
            let t = sc.step(0.0, 500.0);
            assert_eq!(t == 0.0, k == 50, "step {k}: {t}");
        }
        assert_eq!(sc.state(), SignCheckState::FailedNoMotion);
    }

    #[test]
    fn fails_no_motion_after_timeout() {
        let mut sc = SignCheck::new(cfg());
        let mut last = 1.0;
        for _ in 0..=100 {
            last = sc.step(0.0, 1.0);
        }
        assert_eq!(last, 0.0);
        assert_eq!(sc.state(), SignCheckState::FailedNoMotion);
    }

    #[test]
    fn waits_for_a_finite_encoder_and_can_be_skipped() {
        let mut sc = SignCheck::new(cfg());
        assert_eq!(sc.step(f64::NAN, 1.0), 0.0);
        assert_eq!(sc.state(), SignCheckState::Waiting);
        let sc = SignCheck::new(SignCheckConfig {
            enabled: false,
            ..cfg()
        });
        assert!(sc.state().allows_output());
    }
}
