use super::{impl_message, DeviceStatus};
use crate::Header;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The steering wheel as the FFB device reads it, published by the FFB node (or mock wheel).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct WheelState {
    pub header: Header,
    /// Steering-wheel angle from the encoder [rad], positive = left (anticlockwise), 0 = centre.
    pub angle_rad: f64,
    /// Steering-wheel angular rate [rad/s], positive = left.
    pub rate_rad_s: f64,
    /// Motor torque actually applied to the wheel [Nm], positive = towards left.
    pub motor_torque_nm: f64,
    /// Buttons on the wheel rim, one bit each.
    pub buttons: u32,
    /// State of the wheel device.
    pub device: DeviceStatus,
}
impl_message!(
    WheelState,
    id = 2,
    version = 1,
    name = "rigsim.WheelState",
    topic = "wheel/state",
    delivery = RealTime
);
