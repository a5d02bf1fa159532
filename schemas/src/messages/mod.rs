//! Every message type on the bus, one file each.

mod bench_probe;
mod device;
mod driver_inputs;
mod ffb_status;
mod node_health;
mod sim_control;
mod steering_torque;
mod sweep;
mod vehicle_state;
mod wheel_state;

pub use bench_probe::BenchProbe;
pub use device::DeviceStatus;
pub use driver_inputs::DriverInputs;
pub use ffb_status::{FfbStatus, WatchdogState};
pub use node_health::{LoopStats, NodeHealth, TopicCounters};
pub use sim_control::{SimCommand, SimControl};
pub use steering_torque::SteeringTorque;
pub use sweep::{
    SweepJob, SweepJobSpec, SweepLapSummary, SweepManoeuvre, SweepOutcome, SweepParam, SweepReply,
    SweepResult, SweepRunSummary, SweepSetting, SweepTrack,
};
pub use vehicle_state::{Corner, CornerState, VehicleState};
pub use wheel_state::WheelState;

/// Implements [`crate::Message`] for a struct whose first field is `header: Header`.
macro_rules! impl_message {
    ($t:ty, id = $id:expr, version = $v:expr, name = $name:expr, topic = $topic:expr, delivery = $d:ident) => {
        impl $crate::Message for $t {
            const SCHEMA_ID: u16 = $id;
            const SCHEMA_VERSION: u16 = $v;
            const NAME: &'static str = $name;
            const TOPIC: &'static str = $topic;
            const DELIVERY: $crate::Delivery = $crate::Delivery::$d;
            fn header(&self) -> &$crate::Header {
                &self.header
            }
            fn header_mut(&mut self) -> &mut $crate::Header {
                &mut self.header
            }
        }
    };
}
pub(crate) use impl_message;
