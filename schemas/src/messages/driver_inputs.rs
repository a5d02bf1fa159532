use super::{impl_message, DeviceStatus};
use crate::Header;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// What the driver's feet and hands ask of the car (pedals, paddles, buttons), published at 1 kHz
/// by the inputs node (pedals) or by the autonomous driver.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DriverInputs {
    pub header: Header,
    /// Throttle pedal position, 0 (released) to 1 (fully pressed) [-].
    pub throttle: f64,
    /// Hydraulic brake line pressure [bar], 0 to about 110. The rig measures pressure directly
    /// (thesis §2.2.2), so this is pressure, not pedal travel.
    pub brake_bar: f64,
    /// Upshift paddle held.
    pub gear_up: bool,
    /// Downshift paddle held.
    pub gear_down: bool,
    /// Other buttons, one bit each (bit 0 = button 1).
    pub buttons: u32,
    /// State of the pedal device.
    pub device: DeviceStatus,
    /// Steering-wheel angle the (autonomous) driver's hands aim for [rad], positive = left
    /// (anticlockwise seen by the driver). Drives a mock wheel's "hands"; `None` from real pedals.
    pub steer_target_rad: Option<f64>,
}
impl_message!(
    DriverInputs,
    id = 1,
    version = 1,
    name = "rigsim.DriverInputs",
    topic = "driver/inputs",
    delivery = RealTime
);
