//! The FFB node on a loopback bus with the mock wheel: torque in → WheelState and FfbStatus out,
//! and the watchdog trips (output 0) when the torque stops. Asserts states, not timings.
#![cfg(feature = "node")]

use rigsim_bus::{BusArgs, Node};
use rigsim_ffb::node::{run, NodeArgs};
use rigsim_schemas::{DriverInputs, FfbStatus, SteeringTorque, WatchdogState, WheelState};
use std::time::{Duration, Instant};

#[test]
fn mock_node_follows_torque_and_watchdog_trips_when_it_stops() {
    let rig = format!("ffbtest{}", std::process::id());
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
    let locators = hub.locators();
    let args = NodeArgs {
        bus: BusArgs::connecting_to(&rig, &locators),
        config: None,
        mock: true,
        wheel_path: None,
        wheel_vid_pid: None,
        wheel_max_torque_nm: 16.0,
        wheel_socket: None,
        wheel_range_deg: 900.0,
        wheel_invert_torque: false,
        wheel_invert_angle: false,
        duration_s: Some(6.0),
    };
    let node = std::thread::spawn(move || run(args));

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
        if i % 10 == 0 {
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
