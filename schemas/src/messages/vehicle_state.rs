use super::impl_message;
use crate::Header;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Corner index order used in every per-corner array: front-left, front-right, rear-left,
/// rear-right.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corner {
    FrontLeft = 0,
    FrontRight = 1,
    RearLeft = 2,
    RearRight = 3,
}

impl Corner {
    pub const ALL: [Corner; 4] = [
        Corner::FrontLeft,
        Corner::FrontRight,
        Corner::RearLeft,
        Corner::RearRight,
    ];
    /// Short name used in channel names: `fl`, `fr`, `rl`, `rr`.
    pub fn short(self) -> &'static str {
        ["fl", "fr", "rl", "rr"][self as usize]
    }
}

/// One tyre/suspension corner. Tyre forces in the wheel's ISO-W contact frame (x along the wheel
/// heading, y left, z up).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CornerState {
    /// Tyre vertical load [N] (≥ 0).
    pub fz_n: f64,
    /// Slip angle [rad]; ISO: positive slip angle gives negative lateral force.
    pub slip_angle_rad: f64,
    /// Longitudinal slip ratio [-], positive when driving.
    pub slip_ratio: f64,
    /// Longitudinal tyre force [N].
    pub fx_n: f64,
    /// Lateral tyre force [N].
    pub fy_n: f64,
    /// Aligning moment [Nm].
    pub mz_nm: f64,
    /// Suspension travel from static [m], positive = bump (wheel up relative to the body).
    pub suspension_travel_m: f64,
    /// Camber angle to the road [rad], ISO sign.
    pub camber_rad: f64,
    /// Road-wheel steer angle [rad], positive = left.
    pub steer_rad: f64,
    /// Wheel spin rate [rad/s].
    pub wheel_speed_rad_s: f64,
}

/// The whole vehicle state, published by physics every tick (1 kHz).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct VehicleState {
    pub header: Header,
    /// CG position in the track's world frame (x, y, z up) [m].
    pub position_m: [f64; 3],
    /// Body orientation: roll, pitch, yaw (ISO, intrinsic z-y-x) [rad].
    pub orientation_rad: [f64; 3],
    /// Velocity of the CG in body axes (vx forward, vy left, vz up) [m/s].
    pub velocity_mps: [f64; 3],
    /// Angular velocity in body axes (roll rate, pitch rate, yaw rate) [rad/s].
    pub angular_velocity_rad_s: [f64; 3],
    /// Acceleration of the CG in body axes (ax forward, ay lateral positive left, az) [m/s²].
    pub acceleration_mps2: [f64; 3],
    /// Speed over ground [m/s].
    pub speed_mps: f64,
    /// Steering-wheel angle used this tick [rad], positive = left.
    pub steering_wheel_angle_rad: f64,
    /// Rack travel [m], positive = rack towards the left.
    pub rack_travel_m: f64,
    /// Per corner (fl, fr, rl, rr).
    pub corners: [CornerState; 4],
    /// Engine speed [rpm].
    pub engine_rpm: f64,
    /// Engaged gear: −1 reverse, 0 neutral, 1..6.
    pub gear: i8,
    /// Throttle applied this tick, 0..1 [-].
    pub throttle: f64,
    /// Brake line pressure applied this tick [bar].
    pub brake_bar: f64,
    /// Distance along the track centreline from the start line [m].
    pub lap_distance_m: f64,
    /// Completed laps.
    pub lap: u32,
    /// Time into the current lap [s].
    pub lap_time_s: f64,
    /// Last completed lap time [s]; 0 before the first.
    pub last_lap_time_s: f64,
}
impl_message!(
    VehicleState,
    id = 3,
    version = 1,
    name = "rigsim.VehicleState",
    topic = "vehicle/state",
    delivery = RealTime
);
