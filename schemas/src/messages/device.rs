use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// State of the hardware (or stand-in) behind a message.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub enum DeviceStatus {
    /// A real device, reading normally.
    Live,
    /// A simulated device (mock pedals, mock wheel, autonomous driver).
    #[default]
    Mock,
    /// Values replayed from a recording.
    Replay,
    /// The device is gone; values are the documented safe fallbacks, not live readings.
    Disconnected,
    /// The device answers but a reading is out of range (sensor fault); values are fallbacks.
    Fault,
}
