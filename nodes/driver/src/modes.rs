//! What the driver is asked to do: lap the track, or one of the thesis's open/closed-loop
//! manoeuvres. Angles in the manoeuvres are STEERING-WHEEL angles in degrees (as a test
//! driver would be told), positive = left.

/// Driving task.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DriverMode {
    /// Follow the line (centreline + `line_offset_m`) at the speed profile's speed.
    Lap,
    /// Hold `speed_mps`; from `start_time_s` steer a sinusoid of `amplitude_deg` (steering
    /// wheel) at `frequency_hz`, starting at zero angle going left. Before the start: follow
    /// the line to get up to speed.
    Weave {
        speed_mps: f64,
        amplitude_deg: f64,
        frequency_hz: f64,
        start_time_s: f64,
    },
    /// Hold `speed_mps` and a circle of `radius_m` (signed, positive = left): steering from
    /// the kinematic angle plus PI feedback on path curvature (yaw rate / speed). Does not
    /// need the track.
    ConstantRadius { speed_mps: f64, radius_m: f64 },
    /// Follow the line at `speed_mps` until `step_time_s`, then ramp the steering wheel to
    /// `angle_deg` at `rate_degps` and hold it, with the throttle frozen at its value at the
    /// step (open loop, as in a step-steer test).
    StepSteer {
        speed_mps: f64,
        step_time_s: f64,
        angle_deg: f64,
        rate_degps: f64,
    },
}

/// A mode value that cannot be driven.
#[derive(Debug, thiserror::Error)]
#[error("driver mode: `{field}` = {value}: expected {expected}")]
pub struct ModeError {
    pub field: &'static str,
    pub value: f64,
    pub expected: &'static str,
}

impl DriverMode {
    pub fn validate(&self) -> Result<(), ModeError> {
        let check = |field: &'static str, value: f64, ok: bool, expected: &'static str| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(ModeError {
                    field,
                    value,
                    expected,
                })
            }
        };
        match *self {
            DriverMode::Lap => Ok(()),
            DriverMode::Weave {
                speed_mps,
                amplitude_deg,
                frequency_hz,
                start_time_s,
            } => {
                check("speed_mps", speed_mps, speed_mps > 0.0, "a speed > 0 m/s")?;
                check(
                    "amplitude_deg",
                    amplitude_deg,
                    amplitude_deg.abs() <= 360.0,
                    "|amplitude| ≤ 360 deg",
                )?;
                check(
                    "frequency_hz",
                    frequency_hz,
                    frequency_hz > 0.0 && frequency_hz <= 10.0,
                    "0 < f ≤ 10 Hz",
                )?;
                check(
                    "start_time_s",
                    start_time_s,
                    start_time_s >= 0.0,
                    "a time ≥ 0 s",
                )
            }
            DriverMode::ConstantRadius {
                speed_mps,
                radius_m,
            } => {
                check("speed_mps", speed_mps, speed_mps > 0.0, "a speed > 0 m/s")?;
                check(
                    "radius_m",
                    radius_m,
                    radius_m.abs() >= 5.0,
                    "|radius| ≥ 5 m (signed, positive = left)",
                )
            }
            DriverMode::StepSteer {
                speed_mps,
                step_time_s,
                angle_deg,
                rate_degps,
            } => {
                check("speed_mps", speed_mps, speed_mps > 0.0, "a speed > 0 m/s")?;
                check(
                    "step_time_s",
                    step_time_s,
                    step_time_s >= 0.0,
                    "a time ≥ 0 s",
                )?;
                check(
                    "angle_deg",
                    angle_deg,
                    angle_deg.abs() <= 360.0,
                    "|angle| ≤ 360 deg",
                )?;
                check(
                    "rate_degps",
                    rate_degps,
                    rate_degps > 0.0,
                    "a rate > 0 deg/s",
                )
            }
        }
    }
}
