use super::impl_message;
use crate::Header;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// State of the FFB safety watchdog.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub enum WatchdogState {
    /// Start-up: sign check with a small torque, then fade-in to full gain.
    #[default]
    Starting,
    /// Fresh torque is arriving; full output.
    Ok,
    /// No `SteeringTorque` for longer than the timeout: output ramping to zero.
    Fading,
    /// Output is zero because no data is arriving.
    Tripped,
    /// Emergency stop: output zero until released.
    EStop,
}

/// What the FFB node asked of the motor and why; published at 100 Hz or more.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FfbStatus {
    pub header: Header,
    /// Physics column torque times the gain, before the knee and limit [Nm].
    pub requested_nm: f64,
    /// Torque commanded to the motor [Nm]; never above `limit_nm` in magnitude.
    pub output_nm: f64,
    /// Gain from physics Nm to motor Nm [-].
    pub gain: f64,
    /// Configured device limit [Nm].
    pub limit_nm: f64,
    /// True while the requested torque is above the limit.
    pub clipping: bool,
    /// Share of time at the limit since the session started, 0..1 [-].
    pub clip_share: f64,
    /// Largest |requested_nm| seen this session [Nm].
    pub peak_requested_nm: f64,
    /// Watchdog state.
    pub watchdog: WatchdogState,
    /// Number of watchdog trips (data gaps) this session.
    pub watchdog_trips: u64,
    /// Gain that would bring clipping under 2.5 %, when clipping is above it.
    pub suggested_gain: Option<f64>,
}
impl_message!(
    FfbStatus,
    id = 5,
    version = 1,
    name = "rigsim.FfbStatus",
    topic = "ffb/status",
    delivery = Reliable
);
