//! The driver's side of the bus messages, without the bus: what it sees of a `VehicleState` and
//! the `DriverInputs` it answers with. The node ([`crate::node`], feature `node`) and every
//! offline run (the physics crate's `lap_drive`, the gap workflow, tests) convert through these,
//! so an offline lap is driven exactly as the lockstep nodes drive it.

use crate::{DriverCommand, DriverObservation};
use rigsim_schemas::{DriverInputs, Header, VehicleState};

/// The driver's view of a `VehicleState`.
pub fn observe(vs: &VehicleState) -> DriverObservation {
    DriverObservation {
        x_m: vs.position_m[0],
        y_m: vs.position_m[1],
        yaw_rad: vs.orientation_rad[2],
        speed_mps: vs.speed_mps,
        yaw_rate_radps: vs.angular_velocity_rad_s[2],
        lat_accel_mps2: vs.acceleration_mps2[1],
        gear: vs.gear as i32,
        engine_rpm: vs.engine_rpm,
        time_s: vs.header.sim_time_ns as f64 * 1e-9,
    }
}

/// The `DriverInputs` answering the state of `state_tick` (seq / send time: the publisher's).
pub fn inputs_for(cmd: &DriverCommand, state_tick: u64) -> DriverInputs {
    DriverInputs {
        header: Header {
            tick: state_tick + 1,
            sim_time_ns: (state_tick as i64 + 1) * 1_000_000,
            ..Header::default()
        },
        throttle: cmd.throttle,
        brake_bar: cmd.brake_bar,
        gear_up: cmd.shift_up,
        gear_down: cmd.shift_down,
        steer_target_rad: Some(cmd.steering_wheel_angle_rad),
        ..DriverInputs::default()
    }
}

/// Upshift engine speed [rpm] (assumed: under the F312 model's ~7 000 rpm limiter).
pub const UPSHIFT_RPM: f64 = 6600.0;
