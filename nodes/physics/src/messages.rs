//! Conversion of the model state into the bus messages (`rigsim_schemas`). The header's `tick`
//! and `sim_time_ns` are filled from the model time; `seq` / `sent_mono_ns` are the publisher's.

use crate::model::{Model, ModelState};
use rigsim_schemas::{CornerState, Header, SteeringTorque, VehicleState};

fn header(s: &ModelState) -> Header {
    let ns = (s.t * 1e9).round() as i64;
    Header {
        tick: (ns / 1_000_000) as u64,
        sim_time_ns: ns,
        ..Header::default()
    }
}

impl Model {
    /// The state as a `VehicleState` (lap fields left at 0: the track is the node's business).
    pub fn to_vehicle_state(&self) -> VehicleState {
        let s = self.state();
        let mut corners = [CornerState::default(); 4];
        for (c, o) in corners.iter_mut().zip(&s.corners) {
            *c = CornerState {
                fz_n: o.fz,
                slip_angle_rad: o.alpha,
                slip_ratio: o.kappa,
                fx_n: o.fx,
                fy_n: o.fy,
                mz_nm: o.mz,
                suspension_travel_m: o.travel,
                camber_rad: o.gamma,
                steer_rad: o.steer,
                wheel_speed_rad_s: o.spin,
            };
        }
        VehicleState {
            header: header(s),
            position_m: s.position,
            orientation_rad: s.orientation,
            velocity_mps: s.velocity,
            angular_velocity_rad_s: s.angular_velocity,
            acceleration_mps2: s.acceleration,
            speed_mps: s.speed,
            steering_wheel_angle_rad: s.steering_wheel_rad,
            rack_travel_m: s.steering.rack_travel_m,
            corners,
            engine_rpm: s.engine_rpm,
            gear: s.gear,
            throttle: s.throttle,
            brake_bar: s.brake_bar,
            ..VehicleState::default()
        }
    }

    /// The steering torque and its parts as a `SteeringTorque` (wheel-state fields left at 0 for
    /// the node to fill).
    pub fn steering_torque(&self) -> SteeringTorque {
        let s = self.state();
        let st = &s.steering;
        SteeringTorque {
            header: header(s),
            column_torque_nm: st.column_torque_nm,
            rack_force_n: st.rack_force_n,
            aligning_part_nm: st.parts_nm.aligning,
            trail_part_nm: st.parts_nm.trail,
            jacking_part_nm: st.parts_nm.jacking,
            scrub_part_nm: st.parts_nm.scrub,
            column_part_nm: st.column_part_nm,
            ..SteeringTorque::default()
        }
    }
}
