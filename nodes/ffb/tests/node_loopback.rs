//! The FFB node on a loopback bus with the mock wheel: torque in → WheelState and FfbStatus out,
//! and the watchdog trips (output 0) when the torque stops. Asserts states, not timings.
#![cfg(feature = "node")]

use rigsim_bus::{BusArgs, Node};
use rigsim_ffb::node::{run, NodeArgs};
use rigsim_schemas::{DriverInputs, FfbStatus, SteeringTorque, WatchdogState, WheelState};
use std::time::{Duration, Instant};

/// A hub in this process on a rig of its own (`tag` + the process id), and that rig's name.
fn hub(tag: &str) -> (Node, String) {
    let rig = format!("{tag}{}", std::process::id());
    let hub = Node::start(
        "test-hub",
        &BusArgs {
            rig: rig.clone(),
            listen: vec!["tcp/127.0.0.1:0".into()],
            connect: vec!["none".into()],
            ..Default::default()
        },
    )
    .unwrap();
    (hub, rig)
}

/// A hub in this process and the FFB node (mock wheel) on a thread, for `duration_s`.
fn start_mock_node(
    tag: &str,
    duration_s: f64,
) -> (Node, std::thread::JoinHandle<anyhow::Result<()>>) {
    let (hub, rig) = hub(tag);
    let node = start_mock_node_on(&hub, &rig, duration_s);
    (hub, node)
}

/// The FFB node (mock wheel) on a thread, connected to `hub` of rig `rig`, for `duration_s`.
fn start_mock_node_on(
    hub: &Node,
    rig: &str,
    duration_s: f64,
) -> std::thread::JoinHandle<anyhow::Result<()>> {
    let args = NodeArgs {
        bus: BusArgs::connecting_to(rig, &hub.locators()),
        config: None,
        mock: true,
        wheel_path: None,
        wheel_vid_pid: None,
        wheel_max_torque_nm: 16.0,
        wheel_socket: None,
        wheel_range_deg: 900.0,
        wheel_invert_torque: false,
        wheel_invert_angle: false,
        duration_s: Some(duration_s),
        // in the test process: no SCHED_FIFO for a test harness thread
        no_realtime: true,
    };
    std::thread::spawn(move || run(args))
}

#[test]
fn mock_node_follows_torque_and_watchdog_trips_when_it_stops() {
    let (hub, node) = start_mock_node("ffbtest", 6.0);

    let torque = hub.publisher::<SteeringTorque>().unwrap();
    let driver = hub.publisher::<DriverInputs>().unwrap();
    let status = hub.queue::<FfbStatus>(10_000).unwrap();
    let wheel = hub.latest::<WheelState>().unwrap();

    // 3 s of 8 Nm physics torque (sign check + 1 s fade-in happen in the first ~1.1 s).
    let start = Instant::now();
    let mut i = 0u64;
    while start.elapsed() < Duration::from_secs(3) {
        torque
            .put(&mut SteeringTorque {
                column_torque_nm: 8.0,
                ..Default::default()
            })
            .unwrap();
        if i.is_multiple_of(10) {
            driver
                .put(&mut DriverInputs {
                    steer_target_rad: Some(0.0),
                    ..Default::default()
                })
                .unwrap();
        }
        i += 1;
        std::thread::sleep(Duration::from_millis(1));
    }
    let mut seen_full = false;
    while let Some(s) = status.try_recv() {
        assert!(s.msg.output_nm.abs() <= s.msg.limit_nm);
        if s.msg.watchdog == WatchdogState::Ok && (s.msg.output_nm - 8.0).abs() < 1e-9 {
            seen_full = true;
        }
    }
    assert!(seen_full, "the node never reached the full 8 Nm");
    let w = wheel.get().expect("no WheelState from the node");
    assert!(
        w.msg.angle_rad > 0.0,
        "8 Nm anticlockwise against the hands must turn the wheel positive"
    );

    // Physics stops: after well over 20 + 50 ms the output must be zero and a trip counted.
    std::thread::sleep(Duration::from_millis(500));
    let mut last = None;
    while let Some(s) = status.try_recv() {
        last = Some(s.msg);
    }
    let last = last.expect("FfbStatus stopped");
    assert_eq!(last.watchdog, WatchdogState::Tripped);
    assert_eq!(last.output_nm, 0.0);
    assert!(last.watchdog_trips >= 1);
    node.join().unwrap().unwrap();
}

/// The autonomous driver steers from its first message, and `rigsim demo` starts it before the
/// FFB node: its hands (the mock's, 40 Nm/rad) pulled the wheel to the driver's target while the
/// start-up sign check's 1 Nm test torque was on, the check read the motion as a reversed motor
/// and held the output at zero for the whole session (the cause of a CI failure of
/// tests/ffb_rig.rs, and of demos without force feedback). The node's mock hands now rest during
/// the check and steer only after it: with a driver holding 0.2 rad from before the node starts,
/// the check passes, the 8 Nm physics torque comes through, and the wheel then settles where
/// the hands' spring balances it: 8 Nm = 40 Nm/rad × (θ − 0.2 rad) → θ = 0.4 rad. (Before:
/// FailedInverted, output 0 throughout.)
#[test]
fn a_driver_already_steering_when_the_node_starts_does_not_fail_its_sign_check() {
    let (hub, rig) = hub("ffbsteer");
    let torque = hub.publisher::<SteeringTorque>().unwrap();
    let driver = hub.publisher::<DriverInputs>().unwrap();
    let status = hub.queue::<FfbStatus>(10_000).unwrap();
    let wheel = hub.latest::<WheelState>().unwrap();
    let publish = || {
        torque
            .put(&mut SteeringTorque {
                column_torque_nm: 8.0,
                ..Default::default()
            })
            .unwrap();
        driver
            .put(&mut DriverInputs {
                steer_target_rad: Some(0.2),
                ..Default::default()
            })
            .unwrap();
        std::thread::sleep(Duration::from_millis(1));
    };
    for _ in 0..100 {
        publish();
    }
    let node = start_mock_node_on(&hub, &rig, 4.0);
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(3) {
        publish();
    }
    let mut seen_full = false;
    while let Some(s) = status.try_recv() {
        assert!(s.msg.output_nm.abs() <= s.msg.limit_nm);
        seen_full |= s.msg.watchdog == WatchdogState::Ok && (s.msg.output_nm - 8.0).abs() < 1e-9;
    }
    assert!(seen_full, "the node never reached the full 8 Nm");
    let angle = wheel
        .get()
        .expect("no WheelState from the node")
        .msg
        .angle_rad;
    assert!((angle - 0.4).abs() < 0.01, "wheel at {angle} rad");
    node.join().unwrap().unwrap();
}

/// Issue 16 §1 (freshness): the node dates a torque by its own header, not by its arrival.
/// 1. Torques stamped 300 ms in the past (as after a stalled link), arriving every millisecond
///    with increasing sequence numbers: never fresh — the watchdog never reports Ok and the
///    physics torque never reaches the wheel. (Judged by arrival, they were fresh: Ok at 8 Nm.)
/// 2. The same stream, stamped now: Ok at the full 8 Nm (the node works).
/// 3. The last message re-delivered every millisecond (a repeated sequence number): no longer
///    fresh, the watchdog trips and the output goes to zero.
#[test]
fn torque_is_fresh_by_its_header_not_by_its_arrival() {
    let (hub, node) = start_mock_node("ffbfresh", 8.0);
    let torque = hub.publisher::<SteeringTorque>().unwrap();
    let driver = hub.publisher::<DriverInputs>().unwrap();
    let status = hub.queue::<FfbStatus>(10_000).unwrap();

    let mut seq = 0u64;
    // Publishes for `secs`, each message stamped `age_ns` in the past (or the same bytes again).
    let mut phase = |secs: f64, age_ns: Option<i64>, last: &mut Vec<u8>| {
        let start = Instant::now();
        while start.elapsed().as_secs_f64() < secs {
            if let Some(age) = age_ns {
                let mut m = SteeringTorque {
                    column_torque_nm: 8.0,
                    ..Default::default()
                };
                m.header.seq = seq;
                m.header.sent_mono_ns = rigsim_bus::mono_now_ns() - age;
                seq += 1;
                *last = rigsim_schemas::encode(&m);
            }
            torque.put_raw(last).unwrap();
            if seq.is_multiple_of(10) {
                driver
                    .put(&mut DriverInputs {
                        steer_target_rad: Some(0.0),
                        ..Default::default()
                    })
                    .unwrap();
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let mut got = Vec::new();
        while let Some(s) = status.try_recv() {
            got.push(s.msg);
        }
        got
    };
    let mut last = Vec::new();
    let old = phase(2.5, Some(300_000_000), &mut last);
    let fresh = phase(2.5, Some(0), &mut last);
    let repeated = phase(1.0, None, &mut last);
    node.join().unwrap().unwrap();

    assert!(old.len() > 50, "only {} FfbStatus in 2.5 s", old.len());
    let max_old = old.iter().map(|s| s.output_nm.abs()).fold(0.0, f64::max);
    println!(
        "300 ms old torques: {} statuses, watchdog Ok in {}, largest output {max_old:.3} Nm",
        old.len(),
        old.iter()
            .filter(|s| s.watchdog == WatchdogState::Ok)
            .count()
    );
    assert!(
        old.iter().all(|s| s.watchdog != WatchdogState::Ok),
        "a 300 ms old torque was taken as fresh"
    );
    // Only the start-up sign check's small test torque (default 1 Nm), never the 8 Nm.
    assert!(
        max_old <= 1.0 + 1e-9,
        "old torque reached the wheel: {max_old} Nm"
    );
    assert!(
        fresh
            .iter()
            .any(|s| s.watchdog == WatchdogState::Ok && (s.output_nm - 8.0).abs() < 1e-9),
        "fresh torque never reached the full 8 Nm"
    );
    let tail = repeated.last().expect("FfbStatus stopped");
    assert_eq!(
        tail.watchdog,
        WatchdogState::Tripped,
        "a repeated message kept the torque alive"
    );
    assert_eq!(tail.output_nm, 0.0);
}
