//! Gear choice by engine-speed thresholds, with a hold-off so one shift completes before the
//! next is asked for. Requests are single-tick pulses.

use crate::params::DriverParams;

#[derive(Debug, Clone, Default)]
pub struct GearShifter {
    last_request_s: Option<f64>,
}

impl GearShifter {
    /// (shift_up, shift_down) for this tick. `wants_drive`: the driver wants to move
    /// (from neutral it asks for first gear).
    pub fn step(
        &mut self,
        p: &DriverParams,
        gear: i32,
        rpm: f64,
        time_s: f64,
        wants_drive: bool,
    ) -> (bool, bool) {
        if let Some(t) = self.last_request_s {
            if time_s - t < p.shift_holdoff_s && time_s >= t {
                return (false, false);
            }
        }
        let up = (gear <= 0 && wants_drive) || (gear >= 1 && gear < p.gears && rpm > p.upshift_rpm);
        let down = !up && gear > 1 && rpm < p.downshift_rpm;
        if up || down {
            self.last_request_s = Some(time_s);
        }
        (up, down)
    }
}
