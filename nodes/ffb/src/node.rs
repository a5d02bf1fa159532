//! The FFB node: wires the pure signal path to the bus and the wheel.
//!
//! A 1 kHz absolute-deadline loop ([`rigsim_bus::Ticker`]: after a stall it resynchronises, it
//! never bursts through missed ticks). Each tick: newest `SteeringTorque` (dated by its own
//! header, [`crate::freshness`], for the watchdog; repeats and out-of-order samples refused),
//! `SimControl` (Stop = e-stop until Start; Reset retries a failed sign check),
//! `VehicleState.speed_mps` (parked fade) and, with `--mock`, `DriverInputs.steer_target_rad` for
//! the simulated hands → pipeline → device write. Publishes `WheelState` every tick and
//! `FfbStatus` every 10th tick (100 Hz; a Reliable topic, but its `put` only queues it for the
//! publisher's sending thread, so a stalled subscriber never holds this loop); prints the clip
//! report on exit.

use crate::device::hid::backend::parse_max_torque_nm;
use crate::device::hid::socket::SocketTransport;
use crate::device::hid::{HidWheel, HidWheelConfig, PidWheel};
use crate::device::mock::{MockWheel, MockWheelParams};
use crate::device::{WheelDevice, WheelSample};
use crate::freshness::{Freshness, Verdict};
use crate::{FfbConfig, FfbPipeline, TickInput, TorqueSample, WheelReading};
use anyhow::{bail, Context, Result};
use rigsim_bus::ticker::Window;
use rigsim_bus::{mono_now_ns, BusArgs, Node, Ticker};
use rigsim_schemas::{
    DeviceStatus, DriverInputs, FfbStatus, Header, SimCommand, SimControl, SteeringTorque,
    VehicleState, WatchdogState, WheelState,
};
use std::path::PathBuf;
use std::time::Instant;

/// Command-line arguments of `rigsim-ffb` / `rigsim node ffb`.
#[derive(clap::Args, Clone, Debug)]
pub struct NodeArgs {
    #[command(flatten)]
    pub bus: BusArgs,
    /// FFB config TOML (see nodes/ffb/ffb.toml); defaults when not given.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Use the simulated wheel; its hands follow `DriverInputs.steer_target_rad`.
    #[arg(long)]
    pub mock: bool,
    /// Real wheel: hidraw path, e.g. /dev/hidraw3.
    #[arg(long, value_name = "PATH")]
    pub wheel_path: Option<String>,
    /// Real wheel: USB vendor:product id in hex, e.g. 1dd2:1234.
    #[arg(long, value_name = "VVVV:PPPP")]
    pub wheel_vid_pid: Option<String>,
    /// Real wheel: motor torque at full PID magnitude [Nm], 0 < T ≤ 100; capped at the device's
    /// own maximum when its descriptor declares one.
    #[arg(long, default_value_t = 16.0, value_parser = parse_max_torque_nm)]
    pub wheel_max_torque_nm: f64,
    /// A simulated PID device on this Unix datagram socket instead of a USB wheel: the real PID
    /// report path (see device::hid::socket), for tests of the device side.
    #[arg(long, value_name = "PATH")]
    pub wheel_socket: Option<PathBuf>,
    /// Real wheel: lock-to-lock rotation the axis range spans [deg].
    #[arg(long, default_value_t = 900.0)]
    pub wheel_range_deg: f64,
    /// Real wheel: the device's positive force turns clockwise.
    #[arg(long)]
    pub wheel_invert_torque: bool,
    /// Real wheel: the device's axis increases clockwise.
    #[arg(long)]
    pub wheel_invert_angle: bool,
    /// Stop after this long [s] (tests, demos); runs until SIGINT/SIGTERM otherwise.
    #[arg(long, value_name = "SECONDS")]
    pub duration_s: Option<f64>,
    /// Don't ask for SCHED_FIFO priority for the 1 kHz loop.
    #[arg(long)]
    pub no_realtime: bool,
}

/// SCHED_FIFO priority of the FFB loop when permitted: one above the physics loop's (40), so
/// the device's output wins a CPU they share; below the kernel's IRQ threads at 50. At normal
/// priority, with two nice-0 CPU hogs on this 2-core VM, the loop skipped 12 242 and 11 698 of
/// 60 000 ticks in two 60 s demo runs (the physics loop at SCHED_FIFO: 14 and 17); at
/// SCHED_FIFO, 85 and 88, and a torque's receipt to its device write went from p99 3.9–5.0 ms
/// to 1.0 ms.
const RT_PRIORITY: i32 = 41;

fn parse_vid_pid(s: &str) -> Result<(u16, u16)> {
    let (v, p) = s
        .split_once(':')
        .with_context(|| format!("--wheel-vid-pid {s:?}: expected VVVV:PPPP in hex"))?;
    let v = u16::from_str_radix(v, 16)
        .with_context(|| format!("--wheel-vid-pid {s:?}: vendor id is not hex"))?;
    let p = u16::from_str_radix(p, 16)
        .with_context(|| format!("--wheel-vid-pid {s:?}: product id is not hex"))?;
    Ok((v, p))
}

enum Wheel {
    Mock(MockWheel),
    Hid(Box<HidWheel>),
    Socket(Box<PidWheel<SocketTransport>>),
}

impl Wheel {
    fn dev(&mut self) -> &mut dyn WheelDevice {
        match self {
            Wheel::Mock(w) => w,
            Wheel::Hid(w) => w.as_mut(),
            Wheel::Socket(w) => w.as_mut(),
        }
    }
}

fn open_wheel(args: &NodeArgs, cfg: &FfbConfig) -> Result<Wheel> {
    if args.mock {
        return Ok(Wheel::Mock(MockWheel::new(MockWheelParams {
            max_torque_nm: cfg.limit_nm,
            ..Default::default()
        })));
    }
    let vid_pid = args
        .wheel_vid_pid
        .as_deref()
        .map(parse_vid_pid)
        .transpose()?;
    let wcfg = HidWheelConfig {
        path: args.wheel_path.clone(),
        vid_pid,
        max_torque_nm: args.wheel_max_torque_nm,
        rotation_range_deg: args.wheel_range_deg,
        torque_sign: if args.wheel_invert_torque { -1.0 } else { 1.0 },
        angle_sign: if args.wheel_invert_angle { -1.0 } else { 1.0 },
    };
    let (wheel, limit) = if let Some(p) = &args.wheel_socket {
        let w = PidWheel::new(SocketTransport::connect(p)?, wcfg)?;
        let l = w.limit_nm();
        (Wheel::Socket(Box::new(w)), l)
    } else {
        if args.wheel_path.is_none() && vid_pid.is_none() {
            bail!("no wheel: give --mock, --wheel-path /dev/hidrawN or --wheel-vid-pid VVVV:PPPP");
        }
        let w = HidWheel::open(wcfg)?;
        let l = w.limit_nm();
        (Wheel::Hid(Box::new(w)), l)
    };
    if limit < args.wheel_max_torque_nm {
        tracing::warn!(
            "ffb: --wheel-max-torque-nm {} capped at the device's declared maximum {limit:.2} Nm",
            args.wheel_max_torque_nm
        );
    }
    Ok(wheel)
}

/// Runs the node until shutdown (or `--duration-s`).
pub fn run(args: NodeArgs) -> Result<()> {
    let cfg = match &args.config {
        Some(p) => FfbConfig::load(p)?,
        None => FfbConfig::default(),
    };
    let mut pipeline = FfbPipeline::new(cfg.clone())?;
    let mut wheel = open_wheel(&args, &cfg)?;
    let node = Node::start("ffb", &args.bus)?;
    let torque_in = node.latest::<SteeringTorque>()?;
    let vehicle_in = node.latest::<VehicleState>()?;
    let driver_in = node.latest::<DriverInputs>()?;
    let control_in = node.queue::<SimControl>(64)?;
    let wheel_out = node.publisher::<WheelState>()?;
    let status_out = node.publisher::<FfbStatus>()?;
    wheel.dev().set_enabled(true)?;
    tracing::info!(
        "ffb: {} wheel, gain {}, limit {} Nm",
        if args.mock { "mock" } else { "HID" },
        cfg.gain,
        cfg.limit_nm
    );

    // After the bus is up: threads started later inherit the policy, and zenoh's must not.
    if !args.no_realtime {
        match rigsim_bus::sched::set_realtime_priority(RT_PRIORITY) {
            Ok(()) => tracing::info!("ffb loop at SCHED_FIFO priority {RT_PRIORITY}"),
            Err(e) => tracing::info!("ffb loop at normal priority ({e})"),
        }
    }
    let started = Instant::now();
    let mut ticker = Ticker::kilohertz();
    let (mut period_err, mut cost) = (Window::new(1000), Window::new(1000));
    // Receipt of a new SteeringTorque → its torque written to the device [µs].
    let mut latency = Window::new(10_000);
    let mut last_torque_seq: Option<u64> = None;
    let mut freshness = Freshness::default();
    // The newest accepted torque's send time on this node's clock [ns] (for `input_age_ms`).
    let mut torque_sent_ns: Option<i64> = None;
    let (mut missed, mut late) = (0u64, 0u64);
    let mut estop = false;
    let mut tick: u64 = 0;
    let mut last_sample = WheelSample {
        angle_rad: 0.0,
        rate_rad_s: 0.0,
        buttons: 0,
        motor_torque_nm: 0.0,
        status: DeviceStatus::Disconnected,
    };
    let mut device_errors = 0u64;
    let mut sign_check_reported = false;

    while node.running()
        && args
            .duration_s
            .is_none_or(|d| started.elapsed().as_secs_f64() < d)
    {
        let t = ticker.wait();
        let t0 = Instant::now();
        period_err.push(t.period_error_us);
        missed += t.skipped;
        late += t.late as u64;

        while let Some(c) = control_in.try_recv() {
            match c.msg.command {
                SimCommand::Stop => estop = true,
                SimCommand::Start => estop = false,
                SimCommand::Reset => pipeline.retry_sign_check(),
                _ => {}
            }
        }
        if let Wheel::Mock(m) = &mut wheel {
            let target = driver_in.get().and_then(|d| d.msg.steer_target_rad);
            m.set_driver_hands(pipeline.last().sign_check.is_over(), target);
        }
        let now = mono_now_ns();
        let torque = torque_in.get();
        // Only a sample newer than any before reaches the pipeline (which keeps the last one and
        // lets it age); its age counts from when it was sent, not from when it arrived.
        let new_torque = torque.as_ref().and_then(|r| {
            match freshness.judge(&r.msg.header, r.received_mono_ns) {
                Verdict::New { sent_ns } => {
                    torque_sent_ns = Some(sent_ns);
                    Some(TorqueSample {
                        column_torque_nm: r.msg.column_torque_nm,
                        received_ns: sent_ns,
                    })
                }
                Verdict::Seen | Verdict::Refused => None,
            }
        });
        let sample = match wheel.dev().read() {
            Ok(s) => Some(s),
            Err(e) => {
                device_errors += 1;
                if device_errors % 1000 == 1 {
                    tracing::warn!("ffb: wheel read failed ({device_errors} so far): {e}");
                }
                None
            }
        };
        let reading = sample.map(|s| WheelReading {
            angle_rad: s.angle_rad,
            rate_rad_s: s.rate_rad_s,
            buttons: s.buttons,
        });
        let out = pipeline.tick(&TickInput {
            now_ns: now,
            torque: new_torque,
            // No reading: a NaN angle keeps the sign check waiting and the end stops off; an
            // unreadable device also gets e-stopped below.
            wheel: reading.unwrap_or(WheelReading {
                angle_rad: f64::NAN,
                rate_rad_s: 0.0,
                buttons: 0,
            }),
            speed_mps: vehicle_in.get().map(|v| v.msg.speed_mps),
            estop: estop || sample.is_none(),
        });
        // The check's outcome, once each time it is reached (a Reset or an e-stop restarts it):
        // a wheel without force feedback says why in the node's log, not only in its health.
        let check_over = out.sign_check.is_over();
        if check_over && !sign_check_reported {
            if out.sign_check.failed() {
                tracing::warn!("ffb: {}", out.sign_check.describe());
            } else {
                tracing::info!("ffb: {}", out.sign_check.describe());
            }
        }
        sign_check_reported = check_over;
        match wheel.dev().write_torque(out.motor_nm) {
            Ok(()) => {
                if let Some(r) = &torque {
                    if last_torque_seq != Some(r.msg.header.seq) {
                        last_torque_seq = Some(r.msg.header.seq);
                        latency.push((mono_now_ns() - r.received_mono_ns) as f64 * 1e-3);
                    }
                }
            }
            Err(e) => {
                device_errors += 1;
                if device_errors % 1000 == 1 {
                    tracing::warn!("ffb: wheel write failed ({device_errors} so far): {e}");
                }
            }
        }
        // The mock integrates exactly one tick of simulated time per loop: deterministic.
        wheel.dev().advance(1e-3);
        if let Some(s) = sample {
            last_sample = s;
        }

        let header = Header {
            tick,
            ..Default::default()
        };
        let mut ws = WheelState {
            header,
            angle_rad: last_sample.angle_rad,
            rate_rad_s: last_sample.rate_rad_s,
            motor_torque_nm: out.motor_nm,
            buttons: last_sample.buttons,
            device: if sample.is_some() {
                wheel.dev().status()
            } else {
                DeviceStatus::Disconnected
            },
        };
        wheel_out.put(&mut ws)?;
        if tick.is_multiple_of(10) {
            let mut st = pipeline.status();
            st.header = header;
            status_out.put(&mut st)?;
        }
        cost.push(t0.elapsed().as_secs_f64() * 1e6);
        if tick.is_multiple_of(1000) {
            node.set_loop_stats(rigsim_bus::ticker::loop_stats(
                &period_err,
                &cost,
                missed,
                late,
                torque_sent_ns.map_or(f64::NAN, |t| (now - t) as f64 * 1e-6),
            ));
            let mut warnings = Vec::new();
            if out.sign_check.failed() {
                warnings.push(out.sign_check.describe());
            }
            match out.watchdog {
                WatchdogState::Fading | WatchdogState::Tripped => {
                    warnings.push(format!("no SteeringTorque: output {:?}", out.watchdog))
                }
                WatchdogState::EStop => warnings.push("e-stop: output zero".into()),
                _ => {}
            }
            if sample.is_none() {
                warnings.push("wheel device unreadable: output zero".into());
            }
            node.set_warnings(warnings);
        }
        tick += 1;
    }

    // The clean exit's one job: the motor holds no torque. What the device reports after the
    // zero write is printed, so a test (and a user) can see it happened.
    let zeroed = wheel
        .dev()
        .write_torque(0.0)
        .and_then(|()| wheel.dev().read());
    let _ = wheel.dev().set_enabled(false);
    match zeroed {
        Ok(s) => println!("ffb: wheel torque on exit: {:.3} Nm", s.motor_torque_nm),
        Err(e) => println!("ffb: wheel torque on exit: unknown ({e:#})"),
    }
    let report = pipeline.clip_report();
    println!("{report}");
    println!(
        "  watchdog trips: {}, non-finite torque samples: {}, {}",
        pipeline.watchdog_trips(),
        pipeline.non_finite_inputs(),
        pipeline.last().sign_check.describe()
    );
    println!(
        "  SteeringTorque refused as repeated or out of order: {}, publisher restarts: {}",
        freshness.refused(),
        freshness.epochs()
    );
    println!("  loop: {tick} ticks, {missed} skipped after stalls, {late} late");
    if !latency.is_empty() {
        println!(
            "  SteeringTorque receipt -> device write: p50 {:.0} us, p99 {:.0} us, max {:.0} us (last {} samples)",
            latency.percentile(50.0),
            latency.percentile(99.0),
            latency.max_ever(),
            latency.len()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{parse_vid_pid, NodeArgs};
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        node: NodeArgs,
    }

    /// `--wheel-max-torque-nm` NaN, ≤ 0, infinite or absurd is a clear command-line error, not a
    /// panic at the first torque (before: accepted, and NaN made `clamp` panic in the loop).
    #[test]
    fn wheel_max_torque_is_validated_on_the_command_line() {
        let parse = |v: &str| {
            Cli::try_parse_from([
                "ffb".to_string(),
                "--mock".into(),
                format!("--wheel-max-torque-nm={v}"),
            ])
        };
        for bad in ["nan", "NaN", "0", "-3", "inf", "1e6", "16Nm"] {
            let e = parse(bad)
                .err()
                .unwrap_or_else(|| panic!("{bad} accepted"))
                .to_string();
            assert!(
                e.contains("--wheel-max-torque-nm") && e.contains("Nm"),
                "{bad}: {e}"
            );
        }
        assert_eq!(parse("25").ok().unwrap().node.wheel_max_torque_nm, 25.0);
    }

    #[test]
    fn vid_pid_parsing() {
        assert_eq!(parse_vid_pid("1dd2:00ff").unwrap(), (0x1dd2, 0x00ff));
        assert!(parse_vid_pid("1dd2")
            .unwrap_err()
            .to_string()
            .contains("VVVV:PPPP"));
        assert!(parse_vid_pid("xyz:1").is_err());
    }
}
