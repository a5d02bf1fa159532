//! Gear choice by engine-speed thresholds. A shift request is a paddle press: held for
//! `shift_pulse_s` (the vehicle shifts on the press, as on the real paddles in
//! `DriverInputs::gear_up/gear_down`), then released; no new request until `shift_holdoff_s`
//! after the press, so the shift completes and the rpm settles first.

use crate::params::DriverParams;

#[derive(Debug, Clone, Default)]
pub struct GearShifter {
    /// Time of the last press, s, and which paddle (up, down).
    last_press: Option<(f64, bool, bool)>,
}

impl GearShifter {
    /// Paddle states (up, down) for this tick. `wants_drive`: the driver wants to move
    /// (from neutral it asks for first gear).
    pub fn step(
        &mut self,
        p: &DriverParams,
        gear: i32,
        rpm: f64,
        time_s: f64,
        wants_drive: bool,
    ) -> (bool, bool) {
        if let Some((t, up, down)) = self.last_press {
            let since = time_s - t;
            if (0.0..p.shift_pulse_s).contains(&since) {
                return (up, down);
            }
            if (0.0..p.shift_holdoff_s).contains(&since) {
                return (false, false);
            }
        }
        let up = (gear <= 0 && wants_drive) || (gear >= 1 && gear < p.gears && rpm > p.upshift_rpm);
        let down = !up && gear > 1 && rpm < p.downshift_rpm;
        if up || down {
            self.last_press = Some((time_s, up, down));
        }
        (up, down)
    }
}
