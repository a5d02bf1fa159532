//! Load: a publisher at the rig's full rate (vehicle state, steering torque, wheel state and
//! driver inputs at 1 kHz, FFB status at 100 Hz, node health at 1 Hz) → the logger process,
//! which must write every message: the file's counts equal the published counts, zero drops.
//!
//! `rig_rate_10_s_logger_drops_nothing` runs by default and checks the logger's part: nothing
//! dropped in the logger, and every published message either written or counted as missing
//! upstream (a gap in the sender's `header.seq`, i.e. lost by the bus before the logger saw it);
//! it prints the bus loss. `rig_rate_60_s_zero_loss_end_to_end` is issue 9's criterion
//! (every message in the file, 60 s) and runs with `-- --ignored`.
//!
//! Why the default test does not assert zero bus loss: the 1 kHz topics are real-time (drop on
//! congestion, by design: the publisher must never wait), so the bus loses messages whenever
//! the publisher's zenoh tx task is starved for longer than its queue holds (about 1 s of rig
//! traffic since the real-time topics are batched, see `rigsim_bus::Publisher`). That does not
//! happen on a rig PC or on this VM under a few builds (0 lost in 60 s at load average 5-9),
//! but a CI machine running every test binary at once can starve any thread for that long, and
//! then a drop is the bus doing its job, not a logger fault. The logger's own guarantee — its
//! queues never drop at rig rate — holds under any load, and is what the default test asserts.
//! Before the real-time topics were batched (express: one message per tx batch), the 60 s test
//! lost 2.7 % of vehicle/state (6 457 messages over all topics) at load average 2-9.

mod common;
use rigsim_logger::info::read_info;
use rigsim_schemas::{DriverInputs, FfbStatus, SteeringTorque, VehicleState, WheelState};
use std::time::{Duration, Instant};

fn run_load(seconds: u64, strict_end_to_end: bool) {
    let rig = format!("load{}", std::process::id());
    let dir = tempfile::tempdir().unwrap();
    let (node, endpoint) = common::hub("loadpub", &rig);

    let logger = common::LoggerProcess::start(&rig, &endpoint, dir.path());
    // Let the logger's subscription reach this session before the first put.
    std::thread::sleep(Duration::from_secs(1));

    let vs = node.publisher::<VehicleState>().unwrap();
    let st = node.publisher::<SteeringTorque>().unwrap();
    let ws = node.publisher::<WheelState>().unwrap();
    let di = node.publisher::<DriverInputs>().unwrap();
    let fs = node.publisher::<FfbStatus>().unwrap();
    let (mut m_vs, mut m_st, mut m_ws, mut m_di, mut m_fs) = (
        VehicleState::default(),
        SteeringTorque::default(),
        WheelState::default(),
        DriverInputs::default(),
        FfbStatus::default(),
    );
    let start = Instant::now();
    for tick in 0..seconds * 1000 {
        let due = start + Duration::from_millis(tick);
        if let Some(w) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(w);
        }
        m_vs.speed_mps = tick as f64 * 0.01;
        vs.put(&mut m_vs).unwrap();
        st.put(&mut m_st).unwrap();
        ws.put(&mut m_ws).unwrap();
        di.put(&mut m_di).unwrap();
        if tick % 10 == 0 {
            fs.put(&mut m_fs).unwrap();
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    std::thread::sleep(Duration::from_secs(1));
    let info = read_info(&logger.stop()).unwrap();
    print!("{info}");
    assert!(info.complete);
    let topics = node.topics();
    let n = seconds * 1000;
    for (key, want) in [
        (topics.of::<VehicleState>(), n),
        (topics.of::<SteeringTorque>(), n),
        (topics.of::<WheelState>(), n),
        (topics.of::<DriverInputs>(), n),
        (topics.of::<FfbStatus>(), n / 10),
    ] {
        let got = info
            .topics
            .iter()
            .find(|t| t.topic == key)
            .map_or(0, |t| t.count);
        let gaps = info.seq_gaps.get(&key).copied().unwrap_or(0);
        if gaps > 0 {
            println!("!!! BUS LOSS: {key}: {gaps} of {want} published messages never reached the logger ({:.2} %)", 100.0 * gaps as f64 / want as f64);
        }
        if strict_end_to_end {
            assert_eq!(got, want, "{key}: {got} of {want} recorded");
        } else {
            assert_eq!(
                got + gaps,
                want,
                "{key}: {got} recorded + {gaps} counted missing of {want} published"
            );
        }
    }
    let health = info
        .topics
        .iter()
        .find(|t| t.topic == topics.health("loadpub"))
        .map_or(0, |t| t.count);
    assert!(
        health + 1 >= seconds,
        "{health} health messages in {seconds} s"
    );
    assert_eq!(info.dropped.values().sum::<u64>(), 0, "{:?}", info.dropped);
    println!("{seconds} s at rig rate published in {elapsed:.2} s wall: 0 dropped by the logger");
}

#[test]
fn rig_rate_10_s_logger_drops_nothing() {
    run_load(10, false);
}

#[test]
#[ignore = "60 s; run with --ignored"]
fn rig_rate_60_s_zero_loss_end_to_end() {
    run_load(60, true);
}
