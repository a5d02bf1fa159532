//! The motor never outlives its host: the FFB node (the real `rigsim-ffb` binary) drives a
//! simulated PID device over its real PID report path (`--wheel-socket`), the device lives in
//! this test process, and the node is SIGKILLed mid-torque. No clean-up runs in a killed process,
//! so only the effect's finite duration (100 ms, restarted by the node every 10 ms) can stop the
//! torque; the device plays effects as PID 1.0 defines them ([`PidDevice`]).
//!
//! Before the fix (Set Effect with the infinite duration 0xFFFF) the device kept 8 Nm for ever.
#![cfg(feature = "node")]

use rigsim_bus::{BusArgs, Node};
use rigsim_ffb::device::hid::pid_device::PidDevice;
use rigsim_ffb::device::hid::socket::{
    OP_DESCRIPTOR, OP_GET_FEATURE, OP_INPUT, OP_OUTPUT, OP_SET_FEATURE,
};
use rigsim_ffb::device::mock::{MockWheel, MockWheelParams};
use rigsim_ffb::device::WheelDevice;
use rigsim_schemas::SteeringTorque;
use std::os::unix::net::UnixDatagram;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Full-scale torque of the simulated device [Nm] (the node's default --wheel-max-torque-nm).
const FULL_NM: f64 = 16.0;

/// The simulated PID wheel: answers the host, decodes its reports, plays the effect on a mock
/// wheel (hands on at 0 rad, so the node's sign check sees the wheel follow both directions) and
/// sends the X axis back every 1 ms. Records (time since `t0` [s], motor torque [Nm]).
fn device(
    sock: UnixDatagram,
    t0: Instant,
    stop: Arc<AtomicBool>,
    log: Arc<Mutex<Vec<(f64, f64)>>>,
) {
    let desc = rigsim_hid::hex::parse_hex(include_str!("data/pid_wheel_descriptor.hex")).unwrap();
    let mut dev = PidDevice::new(&desc).unwrap();
    let mut wheel = MockWheel::new(MockWheelParams::default());
    wheel.set_enabled(true).unwrap();
    wheel.set_hands_target(Some(0.0));
    sock.set_read_timeout(Some(Duration::from_millis(1)))
        .unwrap();
    let mut host: Option<PathBuf> = None;
    let mut buf = [0u8; 512];
    let mut last_step = 0.0;
    while !stop.load(Ordering::Relaxed) {
        if let Ok((n, from)) = sock.recv_from(&mut buf) {
            let now = t0.elapsed().as_secs_f64();
            host = from.as_pathname().map(PathBuf::from).or(host);
            let (op, body) = (buf[0], &buf[1..n]);
            let reply = |frame: Vec<u8>| {
                if let Some(h) = &host {
                    let _ = sock.send_to(&frame, h);
                }
            };
            match op {
                OP_DESCRIPTOR => reply([&[OP_DESCRIPTOR], dev.descriptor()].concat()),
                OP_OUTPUT => dev.output_report(body, now),
                OP_SET_FEATURE => dev.set_feature(body),
                OP_GET_FEATURE => reply([vec![OP_GET_FEATURE], dev.get_feature(body[0])].concat()),
                _ => {}
            }
        }
        let now = t0.elapsed().as_secs_f64();
        while now - last_step >= 1e-3 {
            last_step += 1e-3;
            let torque = dev.force_fraction(last_step) * FULL_NM;
            wheel.write_torque(torque).unwrap();
            wheel.step(1e-3);
            log.lock().unwrap().push((last_step, torque));
            // Input report 3: X, 16 bits signed over ±450° (the node's default 900° range).
            let a = wheel.read().unwrap().angle_rad;
            let x = (a / 450f64.to_radians() * 32767.5 - 0.5)
                .round()
                .clamp(-32768.0, 32767.0);
            let x = (x as i16).to_le_bytes();
            if let Some(h) = &host {
                let _ = sock.send_to(&[OP_INPUT, 3, x[0], x[1], 0], h);
            }
        }
    }
}

#[test]
fn sigkilled_node_leaves_no_torque_on_the_pid_device() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("wheel.sock");
    let sock = UnixDatagram::bind(&path).unwrap();
    let t0 = Instant::now();
    let stop = Arc::new(AtomicBool::new(false));
    let log = Arc::new(Mutex::new(Vec::new()));
    let dev = {
        let (stop, log) = (stop.clone(), log.clone());
        std::thread::spawn(move || device(sock, t0, stop, log))
    };

    let rig = format!("ffbkill{}", std::process::id());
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
    let bus = BusArgs::connecting_to(&rig, &hub.locators());
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_rigsim-ffb"))
        .args(bus.to_cli_args())
        .arg("--wheel-socket")
        .arg(&path)
        .spawn()
        .unwrap();

    // 8 Nm physics torque at 1 kHz until the device plays it (sign check, then a 1 s fade-in).
    let torque = hub.publisher::<SteeringTorque>().unwrap();
    let last = |log: &Mutex<Vec<(f64, f64)>>| log.lock().unwrap().last().copied();
    let deadline = Instant::now() + Duration::from_secs(30);
    let put_8_nm = || {
        torque
            .put(&mut SteeringTorque {
                column_torque_nm: 8.0,
                ..Default::default()
            })
            .unwrap();
        std::thread::sleep(Duration::from_millis(1));
    };
    loop {
        put_8_nm();
        if last(&log).is_some_and(|(_, t)| (t - 8.0).abs() < 1e-3) {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the device never played 8 Nm; last {:?}",
            last(&log)
        );
    }
    // Mid-torque: the node is killed while it commands 8 Nm (the physics torque keeps coming).
    for _ in 0..200 {
        put_8_nm();
    }
    child.kill().unwrap(); // SIGKILL
    let killed = t0.elapsed().as_secs_f64();
    child.wait().unwrap();
    std::thread::sleep(Duration::from_millis(400));
    stop.store(true, Ordering::Relaxed);
    dev.join().unwrap();

    let log = log.lock().unwrap();
    let before = log.iter().rev().find(|(t, _)| *t < killed).unwrap();
    assert!(
        (before.1 - 8.0).abs() < 1e-3,
        "torque at the kill: {before:?}"
    );
    let zero_at = log
        .iter()
        .find(|(t, nm)| *t >= killed && *nm == 0.0)
        .map(|(t, _)| t - killed)
        .expect("the device still holds torque 400 ms after the host was killed");
    println!("torque 8 Nm → 0 in {:.1} ms after SIGKILL", zero_at * 1e3);
    // The bound is the 100 ms effect duration from the node's last Start (before the kill);
    // 50 ms more for this test's own device thread receiving the last datagrams late on a VM.
    assert!(
        zero_at <= 0.150,
        "zero only {:.1} ms after the kill",
        zero_at * 1e3
    );
    let after: Vec<_> = log.iter().filter(|(t, _)| *t >= killed + zero_at).collect();
    assert!(
        after.iter().all(|(_, nm)| *nm == 0.0),
        "torque came back without a host"
    );
}
