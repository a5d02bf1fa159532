//! `rigsim node synth`: a synthetic publisher of rig-rate traffic.
//!
//! Publishes real message types with deterministic, plausible content (a car on a 100 m circle)
//! at a fixed rate. Used by the transport tests, the logger's load test and for trying the tools
//! (`tap`, `nodes`, the launcher) without the physics.

use anyhow::{bail, Result};
use rigsim_bus::{BusArgs, Node, Ticker};
use rigsim_schemas::{
    DeviceStatus, DriverInputs, FfbStatus, SteeringTorque, VehicleState, WheelState,
};
use std::time::Duration;

#[derive(clap::Args, Debug)]
pub struct SynthArgs {
    /// Messages per second on each 1 kHz topic [Hz].
    #[arg(long, default_value_t = 1000.0)]
    pub rate: f64,
    /// Stop after this many ticks (default: run until stopped).
    #[arg(long)]
    pub count: Option<u64>,
    /// Topics to publish, comma separated: vehicle, steering, wheel, driver, ffb (ffb at rate/10).
    #[arg(long, value_delimiter = ',', default_value = "vehicle")]
    pub topics: Vec<String>,
    /// Node name (several synth nodes can run at once).
    #[arg(long, default_value = "synth")]
    pub name: String,
    #[command(flatten)]
    pub bus: BusArgs,
}

/// The rig id of synthetic test traffic (`launch/synth-test.toml`): one no FFB node listens on
/// unless started with `--rig synth-test`.
pub const TEST_RIG: &str = "synth-test";

/// Topics a live rig acts on: the FFB node puts `steering` on its motor, the physics steps on
/// `wheel` (the wheel angle) and `driver` (pedals). Never published on the default rig.
const COMMAND_TOPICS: &[&str] = &["steering", "wheel", "driver"];

/// Deterministic VehicleState of tick `n` at rate `hz`: a car at 30 m/s on a 100 m circle.
pub fn vehicle_state_at(n: u64, hz: f64) -> VehicleState {
    let t = n as f64 / hz;
    let (speed, radius) = (30.0, 100.0);
    let yaw = speed / radius * t;
    let mut v = VehicleState::default();
    v.header.tick = n;
    v.header.sim_time_ns = (t * 1e9) as i64;
    v.position_m = [radius * yaw.sin(), radius * (1.0 - yaw.cos()), 0.3];
    v.orientation_rad = [0.01, 0.0, yaw];
    v.velocity_mps = [speed, 0.0, 0.0];
    v.angular_velocity_rad_s = [0.0, 0.0, speed / radius];
    v.acceleration_mps2 = [0.0, speed * speed / radius, 0.0];
    v.speed_mps = speed;
    v.steering_wheel_angle_rad = 0.2;
    v.gear = 4;
    v.engine_rpm = 6000.0;
    v.lap_distance_m = (speed * t) % (2.0 * std::f64::consts::PI * radius);
    for (i, c) in v.corners.iter_mut().enumerate() {
        c.fz_n = 1300.0 + 100.0 * i as f64;
        c.wheel_speed_rad_s = speed / 0.27;
    }
    v
}

pub fn run(args: SynthArgs) -> Result<()> {
    if !(args.rate > 0.0 && args.rate <= 100_000.0) {
        bail!(
            "--rate {}: expected a rate in Hz between 0 and 100000",
            args.rate
        );
    }
    for t in &args.topics {
        if !["vehicle", "steering", "wheel", "driver", "ffb"].contains(&t.as_str()) {
            bail!(
                "--topics: unknown topic {t:?}; expected vehicle, steering, wheel, driver or ffb"
            );
        }
    }
    let commands: Vec<&str> = args
        .topics
        .iter()
        .map(String::as_str)
        .filter(|t| COMMAND_TOPICS.contains(t))
        .collect();
    if args.bus.rig == rigsim_schemas::topics::DEFAULT_RIG && !commands.is_empty() {
        bail!(
            "--topics {}: synthetic {} on the default rig {:?} would command a live rig (an FFB node there puts the synthetic steering torque on its motor); run test traffic on a test rig: --rig {TEST_RIG} (launch/synth-test.toml)",
            args.topics.join(","),
            commands.join(", "),
            rigsim_schemas::topics::DEFAULT_RIG
        );
    }
    let node = Node::start(&args.name, &args.bus)?;
    let has = |t: &str| args.topics.iter().any(|x| x == t);
    let vehicle = if has("vehicle") {
        Some(node.publisher::<VehicleState>()?)
    } else {
        None
    };
    let steering = if has("steering") {
        Some(node.publisher::<SteeringTorque>()?)
    } else {
        None
    };
    let wheel = if has("wheel") {
        Some(node.publisher::<WheelState>()?)
    } else {
        None
    };
    let driver = if has("driver") {
        Some(node.publisher::<DriverInputs>()?)
    } else {
        None
    };
    let ffb = if has("ffb") {
        Some(node.publisher::<FfbStatus>()?)
    } else {
        None
    };
    // Give subscribers a moment to be matched before the first message.
    std::thread::sleep(Duration::from_millis(300));
    let mut ticker = Ticker::new(
        Duration::from_secs_f64(1.0 / args.rate),
        Duration::from_micros(100),
    );
    let mut n = 0u64;
    while node.running() && args.count.is_none_or(|c| n < c) {
        ticker.wait();
        let mut vs = vehicle_state_at(n, args.rate);
        let h = vs.header;
        if let Some(p) = &vehicle {
            p.put(&mut vs)?;
        }
        if let Some(p) = &steering {
            p.put(&mut SteeringTorque {
                header: h,
                column_torque_nm: 8.0 * (n as f64 * 0.01).sin(),
                ..Default::default()
            })?;
        }
        if let Some(p) = &wheel {
            p.put(&mut WheelState {
                header: h,
                angle_rad: 0.2,
                device: DeviceStatus::Mock,
                ..Default::default()
            })?;
        }
        if let Some(p) = &driver {
            p.put(&mut DriverInputs {
                header: h,
                throttle: 0.5,
                device: DeviceStatus::Mock,
                ..Default::default()
            })?;
        }
        if let Some(p) = &ffb {
            if n.is_multiple_of(10) {
                p.put(&mut FfbStatus {
                    header: h,
                    limit_nm: 16.0,
                    gain: 1.0,
                    ..Default::default()
                })?;
            }
        }
        n += 1;
    }
    // Let the last messages leave before the session closes.
    std::thread::sleep(Duration::from_millis(200));
    eprintln!("synth: published {n} tick(s)");
    Ok(())
}
