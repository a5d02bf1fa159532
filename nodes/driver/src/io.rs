//! What the driver sees each tick and what it commands. Plain data, SI units, ISO signs.

/// The driver's observation of the car, once per tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriverObservation {
    /// World position of the car's reference point (centre of gravity), m; x east, y north.
    pub x_m: f64,
    pub y_m: f64,
    /// Yaw (heading of the car's x axis), rad, counter-clockwise from +x.
    pub yaw_rad: f64,
    /// Speed over ground, m/s.
    pub speed_mps: f64,
    /// Yaw rate, rad/s, positive counter-clockwise (turning left).
    pub yaw_rate_radps: f64,
    /// Lateral acceleration in the vehicle frame, m/s², positive to the left.
    pub lat_accel_mps2: f64,
    /// Current gear: 0 neutral, 1.. forward (negative = reverse, never requested).
    pub gear: i32,
    /// Engine speed, rpm.
    pub engine_rpm: f64,
    /// Simulation time, s (the driver has no clock of its own).
    pub time_s: f64,
}

/// The driver's command for this tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriverCommand {
    /// Steering-wheel angle target, rad, positive = left (ISO, counter-clockwise seen from
    /// the driver). Road-wheel angle = this × `DriverParams::steering_ratio`.
    pub steering_wheel_angle_rad: f64,
    /// Throttle pedal, 0..1.
    pub throttle: f64,
    /// Brake line pressure, bar, 0..`DriverParams::brake_bar_max` (110 by default).
    pub brake_bar: f64,
    /// Upshift paddle held. One request = held for `DriverParams::shift_pulse_s` (shift on
    /// the press), then released for at least the rest of `shift_holdoff_s`.
    pub shift_up: bool,
    /// Downshift paddle held (same rule).
    pub shift_down: bool,
}

/// What the driver is aiming for (for logs and the demo summary).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriverStatus {
    /// Lap distance of the car, m, and its offset from the centreline, m (positive left).
    pub s_m: f64,
    pub lateral_offset_m: f64,
    /// Speed the driver is aiming for, m/s.
    pub target_speed_mps: f64,
    /// Road-wheel angle the steering law asked for, rad.
    pub road_wheel_angle_rad: f64,
    /// Path curvature the steering law aimed for, 1/m (0 in scripted open-loop steering).
    pub curvature_cmd_1pm: f64,
}
