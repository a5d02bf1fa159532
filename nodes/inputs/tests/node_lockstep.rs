//! The node on a real (loopback) bus in lockstep: this test plays the physics, answering each
//! tick's `DriverInputs` with that tick's `VehicleState`. The node must send ticks 1, 2, 3, ...
//! in order, each with the mock profile's value at (tick − 1) ms, and stop at `--seconds`.

use rigsim_bus::{BusArgs, Node};
use rigsim_inputs::cli::SourceArgs;
use rigsim_inputs::node::{run, NodeArgs};
use rigsim_inputs::source::MockProfile;
use rigsim_schemas::{DeviceStatus, DriverInputs, VehicleState};
use std::time::{Duration, Instant};

#[test]
fn lockstep_mock_ramp_tick_by_tick() {
    let rig = format!("inputs-lockstep-{}", std::process::id());
    let physics = Node::start(
        "fake-physics",
        &BusArgs {
            rig: rig.clone(),
            connect: vec!["none".into()],
            listen: vec!["tcp/127.0.0.1:0".into()],
            zenoh_config: None,
        },
    )
    .unwrap();
    let inputs = physics.queue::<DriverInputs>(4096).unwrap();
    let states = physics.publisher::<VehicleState>().unwrap();

    let spec = "ramp:throttle=0..1,brake_bar=80..0,duration_s=0.05";
    let args = NodeArgs {
        bus: BusArgs::connecting_to(&rig, &physics.locators()),
        source: SourceArgs {
            mock: Some(spec.into()),
            ..Default::default()
        },
        follow: None,
        lockstep: true,
        seconds: Some(0.05),
    };
    let node = std::thread::spawn(move || run(args));

    let profile = MockProfile::parse(spec).unwrap();
    let mut next = 1u64;
    let deadline = Instant::now() + Duration::from_secs(60);
    while next <= 51 && Instant::now() < deadline {
        let Some(r) = inputs.recv_timeout(Duration::from_millis(100)) else {
            continue;
        };
        let m = r.msg;
        if m.header.tick + 1 == next {
            // A re-send of the tick just answered (our reply may have been dropped): answer again.
            let mut s = VehicleState::default();
            s.header.tick = m.header.tick;
            states.put(&mut s).unwrap();
            continue;
        }
        assert_eq!(m.header.tick, next, "ticks in order, none skipped");
        assert_eq!(m.header.sim_time_ns, next as i64 * 1_000_000);
        assert_eq!(m.device, DeviceStatus::Mock);
        // Same computation path as the node (pedal time (k − 1) ms), so bit-identical ...
        let want = profile.sample(((next - 1) as i64 * 1_000_000) as f64 * 1e-9);
        assert_eq!((m.throttle, m.brake_bar), (want.throttle, want.brake_bar));
        // ... and by hand: throttle (k − 1)/50, brake 80 (1 − (k − 1)/50).
        let f = (next - 1) as f64 / 50.0;
        assert!((m.throttle - f).abs() < 1e-12 && (m.brake_bar - 80.0 * (1.0 - f)).abs() < 1e-9);
        let mut s = VehicleState::default();
        s.header.tick = next;
        states.put(&mut s).unwrap();
        next += 1;
    }
    assert_eq!(next, 52, "all 51 ticks (0..=50 ms) arrived");
    node.join().unwrap().unwrap();
    // Nothing after the end.
    assert!(inputs
        .recv_timeout(Duration::from_millis(300))
        .is_none_or(|r| r.msg.header.tick <= 51));
}
