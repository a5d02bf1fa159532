use super::impl_message;
use crate::Header;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Steering torque as physics computes it, before any FFB scaling or clipping. Published every
/// physics tick.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SteeringTorque {
    pub header: Header,
    /// Torque the column applies to the driver's hands [Nm], positive = towards left
    /// (anticlockwise). Unclipped.
    pub column_torque_nm: f64,
    /// Total rack force [N], positive = rack pushed towards the left side of the car.
    pub rack_force_n: f64,
    /// Part of `column_torque_nm` from the tyres' aligning moments (pneumatic trail) [Nm].
    pub aligning_part_nm: f64,
    /// Part from lateral forces times mechanical trail [Nm].
    pub trail_part_nm: f64,
    /// Part from vertical loads through kingpin inclination and caster ("jacking") [Nm].
    pub jacking_part_nm: f64,
    /// Part from longitudinal forces times scrub radius [Nm].
    pub scrub_part_nm: f64,
    /// Column friction, damping and inertia [Nm].
    pub column_part_nm: f64,
    /// `header.seq` of the `WheelState` this torque was computed from (latency tracing).
    pub wheel_state_seq: u64,
    /// `header.sent_mono_ns` of that `WheelState` [ns] (end-to-end latency).
    pub wheel_state_sent_mono_ns: i64,
}
impl_message!(
    SteeringTorque,
    id = 4,
    version = 1,
    name = "rigsim.SteeringTorque",
    topic = "steering/torque",
    delivery = RealTime
);
