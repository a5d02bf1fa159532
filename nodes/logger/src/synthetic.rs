//! Synthetic rig traffic, for tests, the load test and the benchmark: every topic at the rig's
//! real rate, plausible values, deterministic in the tick number.
//!
//! Rates (issue 9, the rig at full rate): vehicle state, steering torque, wheel state and
//! driver inputs at 1 kHz; FFB status at 100 Hz; one node-health message per second. That is
//! [`MESSAGES_PER_SECOND`] = 4 101 messages/s.
//!
//! Every float field a message leaves at zero is given a signal of its own
//! ([`fill_unset_floats`]): a real rig sends every field with all its digits, changing every
//! tick, and the logger's cost (JSON text, compression) depends on that. Measured against a
//! `rigsim demo` recording: vehicle state 2 130 bytes of JSON, 183 bytes per message in the
//! zstd file over the demo's mix; zeros left as zeros gave the synthetic mix 65.

use crate::LogRecord;
use rigsim_schemas::{
    encode, DriverInputs, FfbStatus, Message, NodeHealth, SteeringTorque, TopicCounters, Topics,
    VehicleState, WheelState,
};

/// Messages per second of [`RigTraffic`].
pub const MESSAGES_PER_SECOND: u64 = 4 * 1000 + 100 + 1;

/// Generates the messages of one 1 ms tick at a time.
pub struct RigTraffic {
    topics: Topics,
    seq: [u64; 6],
}

impl RigTraffic {
    pub fn new(rig: &str) -> anyhow::Result<Self> {
        Ok(Self {
            topics: Topics::new(rig)?,
            seq: [0; 6],
        })
    }

    fn stamp<T: Message + serde::de::DeserializeOwned>(
        &mut self,
        slot: usize,
        key: String,
        msg: T,
        tick: u64,
        now_ns: i64,
        out: &mut Vec<LogRecord>,
    ) {
        let mut msg = fill_unset_floats(msg, tick as f64 * 1e-3);
        let h = msg.header_mut();
        h.seq = self.seq[slot];
        h.tick = tick;
        h.sim_time_ns = tick as i64 * 1_000_000;
        h.sent_mono_ns = now_ns;
        self.seq[slot] += 1;
        out.push(LogRecord {
            key,
            payload: encode(&msg),
            received_mono_ns: now_ns,
        });
    }

    /// Appends the records of tick `tick` (1 tick = 1 ms), stamped sent = received = `now_ns`.
    pub fn tick(&mut self, tick: u64, now_ns: i64, out: &mut Vec<LogRecord>) {
        let t = tick as f64 * 1e-3;
        let steer = 0.3 * (t * 0.5).sin();
        let mut vs = VehicleState {
            speed_mps: 40.0 + 5.0 * (t * 0.1).sin(),
            steering_wheel_angle_rad: steer,
            rack_travel_m: steer * 0.01,
            engine_rpm: 5000.0 + 1000.0 * (t * 0.2).sin(),
            gear: 4,
            throttle: 0.8,
            lap_distance_m: 40.0 * t,
            lap_time_s: t,
            ..Default::default()
        };
        vs.position_m = [40.0 * t, 5.0 * (t * 0.05).sin(), 0.0];
        vs.velocity_mps = [vs.speed_mps, 0.1 * steer, 0.0];
        for (i, c) in vs.corners.iter_mut().enumerate() {
            c.fz_n = 1500.0 + 100.0 * i as f64;
            c.fy_n = 2000.0 * steer;
            c.slip_angle_rad = -0.02 * steer;
            c.wheel_speed_rad_s = vs.speed_mps / 0.3;
        }
        self.stamp(0, self.topics.of::<VehicleState>(), vs, tick, now_ns, out);
        let st = SteeringTorque {
            column_torque_nm: 8.0 * steer,
            rack_force_n: 2000.0 * steer,
            aligning_part_nm: 5.0 * steer,
            trail_part_nm: 2.0 * steer,
            jacking_part_nm: 0.5 * steer,
            scrub_part_nm: 0.1,
            column_part_nm: 0.4,
            wheel_state_seq: tick,
            wheel_state_sent_mono_ns: now_ns,
            ..Default::default()
        };
        self.stamp(1, self.topics.of::<SteeringTorque>(), st, tick, now_ns, out);
        let ws = WheelState {
            angle_rad: steer,
            rate_rad_s: 0.15 * (t * 0.5).cos(),
            motor_torque_nm: 4.0 * steer,
            ..Default::default()
        };
        self.stamp(2, self.topics.of::<WheelState>(), ws, tick, now_ns, out);
        let di = DriverInputs {
            throttle: 0.8,
            brake_bar: 0.0,
            steer_target_rad: Some(steer),
            ..Default::default()
        };
        self.stamp(3, self.topics.of::<DriverInputs>(), di, tick, now_ns, out);
        if tick.is_multiple_of(10) {
            let fs = FfbStatus {
                requested_nm: 4.0 * steer,
                output_nm: 4.0 * steer,
                gain: 0.5,
                limit_nm: 20.0,
                ..Default::default()
            };
            self.stamp(4, self.topics.of::<FfbStatus>(), fs, tick, now_ns, out);
        }
        if tick.is_multiple_of(1000) {
            let nh = NodeHealth {
                node: "physics".into(),
                pid: 1234,
                uptime_s: t,
                topics: vec![TopicCounters {
                    topic: self.topics.of::<VehicleState>(),
                    sent: tick,
                    ..Default::default()
                }],
                ..Default::default()
            };
            self.stamp(5, self.topics.health("physics"), nh, tick, now_ns, out);
        }
    }
}

/// `msg` with every float field outside its header that is exactly 0.0 set to a signal of its
/// own at time `t` [s]: positive, smooth, a different frequency and magnitude per field, so that
/// its decimal text has all its digits and changes every tick, as a real signal's does.
pub fn fill_unset_floats<T: serde::Serialize + serde::de::DeserializeOwned>(msg: T, t: f64) -> T {
    let mut v = serde_json::to_value(&msg).expect("a rigsim message converts to JSON");
    let mut field = 0u32;
    fill(&mut v, t, &mut field);
    serde_json::from_value(v).expect("a message with its floats changed converts back")
}

fn fill(v: &mut serde_json::Value, t: f64, field: &mut u32) {
    use serde_json::Value;
    match v {
        Value::Number(n) if n.is_f64() && n.as_f64() == Some(0.0) => {
            *field += 1;
            let k = f64::from(*field);
            let magnitude = 10f64.powi((*field % 5) as i32 - 2);
            let x = magnitude * (1.5 + (t * (0.3 + 0.17 * k) + 0.7 * k).sin());
            *v = Value::from(x);
        }
        Value::Array(items) => items.iter_mut().for_each(|x| fill(x, t, field)),
        Value::Object(fields) => fields
            .iter_mut()
            .filter(|(name, _)| name.as_str() != "header")
            .for_each(|(_, x)| fill(x, t, field)),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rigsim_schemas::registry::decode_any;

    #[test]
    fn unset_floats_get_signals_and_set_values_stay() {
        let mut out = Vec::new();
        let mut gen = RigTraffic::new("desk").unwrap();
        gen.tick(0, 0, &mut out);
        gen.tick(1, 1_000_000, &mut out);
        let vs: Vec<VehicleState> = out
            .iter()
            .filter(|r| r.key.ends_with("vehicle/state"))
            .map(|r| rigsim_schemas::codec::decode(&r.payload).unwrap())
            .collect();
        // Set by the generator: 40 + 5 sin(0) m/s at t = 0.
        assert_eq!(vs[0].speed_mps, 40.0);
        // Left at zero by the generator: now non-zero, and different one tick later.
        assert!(vs[0].corners[0].mz_nm > 0.0);
        assert_ne!(vs[0].corners[0].mz_nm, vs[1].corners[0].mz_nm);
        assert!(vs[0].orientation_rad.iter().all(|&x| x > 0.0));
        // Headers are not touched; every record still decodes as what it claims.
        assert_eq!(vs[1].header.seq, 1);
        for r in &out {
            decode_any(&r.payload).unwrap();
        }
    }
}
