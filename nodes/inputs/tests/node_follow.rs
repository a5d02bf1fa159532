//! The node in follow mode on a real (loopback) bus: this test plays the autonomous driver,
//! publishing pedal demands (`DriverInputs`) on `driver/pedal-demand`, and reads the official
//! `driver/inputs` the simulated pedal box publishes after the real pedal processing.

use rigsim_bus::{BusArgs, Node};
use rigsim_inputs::cli::SourceArgs;
use rigsim_inputs::node::{run, NodeArgs};
use rigsim_schemas::{DeviceStatus, DriverInputs, Header};
use std::time::{Duration, Instant};

const SUFFIX: &str = "driver/pedal-demand";

/// Half an ADC count in processed units for the default pedal config (pedals.example.toml):
/// throttle 0.5 / (3686 − 410) / 0.96; brake 0.5 × 5 V/4096 × 160 bar/4 V / 0.99.
const THROTTLE_Q: f64 = 0.5 / 3276.0 / 0.96;
const BRAKE_Q_BAR: f64 = 0.5 * 5.0 / 4096.0 * 40.0 / 0.99;

fn hub(rig: &str) -> Node {
    Node::start(
        "fake-driver",
        &BusArgs {
            rig: rig.into(),
            connect: vec!["none".into()],
            listen: vec!["tcp/127.0.0.1:0".into()],
            zenoh_config: None,
        },
    )
    .unwrap()
}

fn follow_args(hub: &Node, lockstep: bool, seconds: f64) -> NodeArgs {
    NodeArgs {
        bus: BusArgs::connecting_to(hub.topics().rig(), &hub.locators()),
        source: SourceArgs::default(),
        follow: Some(SUFFIX.into()),
        lockstep,
        seconds: Some(seconds),
    }
}

/// Demand of tick k: brake ramps 0 → 99 bar, throttle 0.5 → 0, steering target k mrad, and
/// the downshift paddle on ticks 20..30.
fn demand(k: u64) -> DriverInputs {
    DriverInputs {
        header: Header {
            tick: k,
            sim_time_ns: k as i64 * 1_000_000,
            ..Header::default()
        },
        throttle: 0.5 * (1.0 - k as f64 / 100.0),
        brake_bar: 0.99 * k as f64,
        gear_down: (20..30).contains(&k),
        steer_target_rad: Some(k as f64 * 1e-3),
        ..Default::default()
    }
}

#[test]
fn lockstep_follow_answers_each_demand_tick() {
    let rig = format!("inputs-follow-ls-{}", std::process::id());
    let driver = hub(&rig);
    let demand_pub = driver
        .publisher_on::<DriverInputs>(driver.topics().key(SUFFIX))
        .unwrap();
    let official = driver.queue::<DriverInputs>(4096).unwrap();
    let args = follow_args(&driver, true, 0.099);
    let node = std::thread::spawn(move || run(args));

    // Ticks 1..=100; each demand is re-sent until its answer arrives (the node may not be
    // subscribed yet, and best-effort samples may drop).
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut k = 1u64;
    let mut previous_brake = -1.0;
    let mut last = DriverInputs::default();
    while k <= 100 && Instant::now() < deadline {
        demand_pub.put(&mut demand(k)).unwrap();
        let until = Instant::now() + Duration::from_millis(200);
        while let Some(left) = until.checked_duration_since(Instant::now()) {
            let Some(r) = official.recv_timeout(left) else {
                break;
            };
            let m = r.msg;
            if m.header.tick != k {
                assert!(
                    m.header.tick < k,
                    "tick {} before {k} was asked",
                    m.header.tick
                );
                continue; // an answer to a re-sent earlier demand
            }
            let d = demand(k);
            assert_eq!(m.header.sim_time_ns, d.header.sim_time_ns);
            assert_eq!(m.device, DeviceStatus::Mock);
            assert_eq!(
                m.steer_target_rad, d.steer_target_rad,
                "hands passed through"
            );
            assert_eq!(
                m.gear_down, d.gear_down,
                "tick {k}: paddle through board button 2"
            );
            assert!(!m.gear_up);
            if k > 15 && k < 100 {
                // The 1 ms low-pass lags a ramp by one tick (filter.rs) once its start-up
                // transient (halving each tick from the first sample) is gone, plus half a count.
                // (Not at tick 100: throttle demand 0 is the released pedal at the start of its
                // travel, a jump from the ramp's last travel across the 2 % dead zone.)
                let want = demand(k - 1);
                assert!(
                    (m.throttle - want.throttle).abs() <= THROTTLE_Q + 1e-6,
                    "tick {k}: throttle {} vs {}",
                    m.throttle,
                    want.throttle
                );
                assert!(
                    (m.brake_bar - want.brake_bar).abs() <= BRAKE_Q_BAR + 1e-6,
                    "tick {k}: brake {} vs {}",
                    m.brake_bar,
                    want.brake_bar
                );
                assert!(m.brake_bar > previous_brake);
            }
            previous_brake = m.brake_bar;
            last = m;
            k += 1;
            break;
        }
    }
    assert_eq!(k, 101, "every demand tick 1..=100 answered");
    // A repeated demand tick is answered with the same output (no second filter step), and the
    // node then stops at --seconds (tick 101 is past 0.099 s of pedal time).
    demand_pub.put(&mut demand(100)).unwrap();
    let r = official
        .recv_timeout(Duration::from_secs(30))
        .expect("the repeated tick answered");
    assert_eq!(r.msg.header.tick, 100);
    assert_eq!(
        (r.msg.throttle, r.msg.brake_bar),
        (last.throttle, last.brake_bar),
        "same output"
    );
    while !node.is_finished() && Instant::now() < deadline + Duration::from_secs(30) {
        demand_pub.put(&mut demand(101)).unwrap();
        std::thread::sleep(Duration::from_millis(100));
    }
    node.join().unwrap().unwrap();
}

#[test]
fn real_time_follow_tracks_a_steady_demand_and_drops_a_lost_one() {
    let rig = format!("inputs-follow-rt-{}", std::process::id());
    let driver = hub(&rig);
    let demand_pub = driver
        .publisher_on::<DriverInputs>(driver.topics().key(SUFFIX))
        .unwrap();
    let official = driver.latest::<DriverInputs>().unwrap();
    let args = follow_args(&driver, false, 600.0);
    let node = std::thread::spawn(move || run(args));

    // Keep a steady demand coming (every ~1 ms) until the official topic shows it processed.
    let d = DriverInputs {
        throttle: 0.25,
        brake_bar: 42.0,
        steer_target_rad: Some(0.1),
        ..Default::default()
    };
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut seen = None;
    while Instant::now() < deadline && seen.is_none() {
        demand_pub.put(&mut d.clone()).unwrap();
        std::thread::sleep(Duration::from_millis(1));
        if let Some(r) = official.get() {
            if r.msg.device == DeviceStatus::Mock
                && (r.msg.brake_bar - 42.0).abs() <= BRAKE_Q_BAR + 1e-6
            {
                seen = Some(r.msg);
            }
        }
    }
    let m = seen.expect("the processed demand never appeared on driver/inputs");
    assert!(
        (m.throttle - 0.25).abs() <= THROTTLE_Q + 1e-6,
        "{}",
        m.throttle
    );
    assert_eq!(m.steer_target_rad, Some(0.1));

    // The demand stops: after the 100 ms demand timeout the board counts as unplugged:
    // Disconnected, throttle 0, brake on the fallback (held, then ramping to 20 bar).
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut lost = None;
    while Instant::now() < deadline && lost.is_none() {
        std::thread::sleep(Duration::from_millis(20));
        if let Some(r) = official.get() {
            if r.msg.device == DeviceStatus::Disconnected {
                lost = Some(r.msg);
            }
        }
    }
    let m = lost.expect("a lost demand never showed as a disconnected board");
    assert_eq!(m.throttle, 0.0);
    assert!(
        m.brake_bar >= 20.0 - 1e-9 && m.brake_bar <= 42.0 + BRAKE_Q_BAR,
        "fallback brake {}",
        m.brake_bar
    );
    assert_eq!(m.steer_target_rad, None);
    drop(node); // the node thread ends with the test process
}

/// Issue 16, item 7: the node's health reports the real age of its input (here the pedal
/// demand): small while demands arrive every 10 ms, growing once they stop (it was always 0).
#[test]
fn health_reports_the_real_input_age() {
    use rigsim_schemas::NodeHealth;
    let rig = format!("inputs-age-{}", std::process::id());
    let driver = hub(&rig);
    let demand_pub = driver
        .publisher_on::<DriverInputs>(driver.topics().key(SUFFIX))
        .unwrap();
    let health = driver
        .queue_on::<NodeHealth>(driver.topics().health("inputs"), 64)
        .unwrap();
    let args = follow_args(&driver, false, 30.0);
    let node = std::thread::spawn(move || run(args));
    let age = |h: &NodeHealth| h.loop_stats.as_ref().and_then(|l| l.input_age_ms);

    // Demands every 10 ms until a health message says the input is fresh: at most 10 ms plus
    // a bus hop old, < 100 ms even on a loaded machine.
    let until = Instant::now() + Duration::from_secs(20);
    let mut fresh = None;
    let mut k = 0;
    while fresh.is_none() {
        assert!(Instant::now() < until, "no health with a fresh input age");
        k += 1;
        demand_pub.put(&mut demand(k % 100)).unwrap();
        std::thread::sleep(Duration::from_millis(10));
        while let Some(h) = health.try_recv() {
            fresh = fresh.or(age(&h.msg).filter(|a| *a < 100.0));
        }
    }
    // No more demands: the age grows with the silence (the last message of a health period
    // is at least a second after it began).
    let stopped = Instant::now();
    let mut stale = None;
    while stale.is_none() {
        assert!(
            stopped.elapsed() < Duration::from_secs(20),
            "no health with the input age of the silence"
        );
        if let Some(h) = health.recv_timeout(Duration::from_millis(200)) {
            stale = age(&h.msg).filter(|a| *a >= 1000.0);
        }
    }
    let (fresh, stale) = (fresh.unwrap(), stale.unwrap());
    // It cannot be older than the silence itself.
    assert!(
        stale <= stopped.elapsed().as_secs_f64() * 1e3 + 50.0,
        "{stale} ms"
    );
    eprintln!("input age: {fresh:.1} ms while fed, {stale:.0} ms after the demands stopped");
    driver.request_shutdown();
    drop(node);
}
