//! From the newest bus inputs to the model's [`Inputs`] for one tick.
//!
//! **Steering-wheel angle source**: the wheel's encoder (`WheelState.angle_rad`) whenever a
//! `WheelState` has ever arrived — the real wheel (or mock wheel) is the truth of where the rim
//! is. With no wheel node at all, the autonomous driver's `DriverInputs.steer_target_rad` is used
//! directly (its "hands" are then the rim), else 0 (straight ahead).
//!
//! **Stale inputs**: when the newest `DriverInputs` is older than [`StalePolicy::timeout_ns`]
//! (100 ms) — or none ever arrived — throttle is 0, the paddles are released and the brake is
//! *held* at `max(last brake pressure, hold_bar)` (hold_bar = 20 bar by default: enough to keep
//! a stopped F3 car from rolling, little enough not to lock the wheels at speed). Steering keeps
//! its source (the wheel encoder still reports the rim).

use crate::inputs::{Drive, DriverControls, Inputs};
use rigsim_schemas::DriverInputs;

/// Stale-input policy parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StalePolicy {
    /// Inputs older than this are stale [ns].
    pub timeout_ns: i64,
    /// Minimum brake pressure held while stale [bar].
    pub hold_bar: f64,
}

impl Default for StalePolicy {
    fn default() -> Self {
        Self {
            timeout_ns: 100_000_000,
            hold_bar: 20.0,
        }
    }
}

/// The inputs chosen for one tick and whether the driver's inputs were stale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chosen {
    pub inputs: Inputs,
    pub stale: bool,
}

/// Steering-wheel angle [rad] from the wheel encoder if any wheel ever reported, else the
/// driver's target, else 0.
pub fn steering_angle(wheel_angle_rad: Option<f64>, driver: Option<&DriverInputs>) -> f64 {
    wheel_angle_rad
        .or_else(|| driver.and_then(|d| d.steer_target_rad))
        .unwrap_or(0.0)
}

impl StalePolicy {
    /// Inputs for one tick. `driver`: the newest `DriverInputs` and its age [ns] (receive time
    /// to now in real time; ticks × 1 ms in lockstep); `None` if none ever arrived.
    pub fn choose(
        &self,
        driver: Option<(&DriverInputs, i64)>,
        wheel_angle_rad: Option<f64>,
    ) -> Chosen {
        let sw = steering_angle(wheel_angle_rad, driver.map(|d| d.0));
        match driver {
            Some((d, age)) if age <= self.timeout_ns => Chosen {
                inputs: Inputs {
                    steering_wheel_rad: sw,
                    drive: Drive::ClosedLoop(DriverControls {
                        throttle: d.throttle,
                        brake_bar: d.brake_bar,
                        gear_up: d.gear_up,
                        gear_down: d.gear_down,
                    }),
                },
                stale: false,
            },
            other => {
                let last_brake = other
                    .map(|d| d.0.brake_bar)
                    .filter(|b| b.is_finite())
                    .unwrap_or(0.0);
                Chosen {
                    inputs: Inputs::closed(sw, 0.0, last_brake.max(self.hold_bar)),
                    stale: true,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controls(c: &Chosen) -> DriverControls {
        match c.inputs.drive {
            Drive::ClosedLoop(c) => c,
            Drive::Prescribed(_) => panic!("closed loop expected"),
        }
    }

    #[test]
    fn fresh_inputs_pass_through() {
        let d = DriverInputs {
            throttle: 0.7,
            brake_bar: 3.0,
            gear_up: true,
            ..Default::default()
        };
        let c = StalePolicy::default().choose(Some((&d, 5_000_000)), None);
        assert!(!c.stale);
        assert_eq!(
            controls(&c),
            DriverControls {
                throttle: 0.7,
                brake_bar: 3.0,
                gear_up: true,
                gear_down: false
            }
        );
    }

    #[test]
    fn stale_inputs_cut_throttle_and_hold_the_larger_brake() {
        let p = StalePolicy::default();
        // 100 ms is still fresh, 100 ms + 1 ns is stale (the > 100 ms rule of the issue).
        let d = DriverInputs {
            throttle: 1.0,
            brake_bar: 5.0,
            gear_down: true,
            ..Default::default()
        };
        assert!(!p.choose(Some((&d, 100_000_000)), None).stale);
        let c = p.choose(Some((&d, 100_000_001)), None);
        assert!(c.stale);
        assert_eq!(
            controls(&c),
            DriverControls {
                throttle: 0.0,
                brake_bar: 20.0,
                gear_up: false,
                gear_down: false
            }
        );
        // A driver who was braking harder than the hold pressure keeps that pressure.
        let d = DriverInputs {
            brake_bar: 60.0,
            ..Default::default()
        };
        assert_eq!(
            controls(&p.choose(Some((&d, 200_000_000)), None)).brake_bar,
            60.0
        );
        // Never any inputs: stale, hold pressure.
        let c = p.choose(None, None);
        assert!(c.stale);
        assert_eq!(controls(&c).brake_bar, 20.0);
    }

    #[test]
    fn steering_prefers_the_wheel_encoder() {
        let d = DriverInputs {
            steer_target_rad: Some(0.3),
            ..Default::default()
        };
        assert_eq!(steering_angle(Some(-0.1), Some(&d)), -0.1);
        assert_eq!(steering_angle(None, Some(&d)), 0.3);
        assert_eq!(steering_angle(None, Some(&DriverInputs::default())), 0.0);
        assert_eq!(steering_angle(None, None), 0.0);
        // Stale driver inputs: the steering source is unchanged.
        let c = StalePolicy::default().choose(Some((&d, i64::MAX)), None);
        assert_eq!(c.inputs.steering_wheel_rad, 0.3);
    }
}
