//! Two zenoh sessions in one process on loopback: typed delivery, counted rejection of bad
//! payloads, latest-value semantics, liveliness.

use rigsim_bus::{BusArgs, Node};
use rigsim_schemas::{encode, NodeHealth, SteeringTorque, VehicleState, WheelState};
use std::sync::atomic::Ordering::Relaxed;
use std::time::{Duration, Instant};

fn rig(tag: &str) -> String {
    format!("bus{}-{tag}", std::process::id())
}

fn pair(tag: &str) -> (Node, Node) {
    let r = rig(tag);
    let a = Node::start("alpha", &BusArgs { rig: r.clone(), connect: vec!["none".into()], listen: vec!["tcp/127.0.0.1:0".into()], zenoh_config: None }).unwrap();
    let b = Node::start("beta", &BusArgs::connecting_to(&r, &a.locators())).unwrap();
    (a, b)
}

fn wait_until(timeout: Duration, mut f: impl FnMut() -> bool) -> bool {
    let until = Instant::now() + timeout;
    while Instant::now() < until {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    false
}

#[test]
fn typed_messages_arrive_and_bad_payloads_are_counted_not_decoded() {
    let (a, b) = pair("typed");
    let q = b.queue::<VehicleState>(100).unwrap();
    let p = a.publisher::<VehicleState>().unwrap();
    std::thread::sleep(Duration::from_millis(500));

    p.put_raw(b"garbage").unwrap();
    p.put_raw(&encode(&WheelState::default())).unwrap(); // another schema on this topic
    let mut v = VehicleState { speed_mps: 42.0, ..Default::default() };
    p.put(&mut v).unwrap();
    let got = q.recv_timeout(Duration::from_secs(10)).expect("valid message after the bad ones");
    assert_eq!(got.msg.speed_mps, 42.0);
    assert_eq!(got.msg.header.seq, 0, "the publisher numbers its typed messages from 0");
    assert!(got.received_mono_ns >= got.msg.header.sent_mono_ns);
    let c = b.counters().topic(&b.topics().of::<VehicleState>());
    assert!(wait_until(Duration::from_secs(2), || c.undecodable.load(Relaxed) == 2));
    assert_eq!(c.received.load(Relaxed), 1);
}

#[test]
fn latest_keeps_only_the_newest_and_queue_counts_overflow() {
    let (a, b) = pair("latest");
    let latest = b.latest::<SteeringTorque>().unwrap();
    let small = b.queue::<SteeringTorque>(2).unwrap();
    let p = a.publisher::<SteeringTorque>().unwrap();
    std::thread::sleep(Duration::from_millis(500));
    assert!(latest.take_new().is_none());
    for i in 0..10 {
        p.put(&mut SteeringTorque { column_torque_nm: i as f64, ..Default::default() }).unwrap();
    }
    assert!(wait_until(Duration::from_secs(5), || latest.get().is_some_and(|m| m.msg.column_torque_nm == 9.0)));
    assert_eq!(latest.take_new().unwrap().msg.column_torque_nm, 9.0);
    assert!(latest.take_new().is_none(), "take_new returns each message once");
    assert_eq!(latest.get().unwrap().msg.column_torque_nm, 9.0, "get keeps returning the newest");
    // A FIFO of 2 that nobody reads keeps the first 2 and counts the other 8 as dropped.
    let c = b.counters().topic(&b.topics().of::<SteeringTorque>());
    assert!(wait_until(Duration::from_secs(2), || c.dropped.load(Relaxed) == 8), "dropped {}", c.dropped.load(Relaxed));
    assert_eq!(small.try_recv().unwrap().msg.column_torque_nm, 0.0);
}

#[test]
fn nodes_are_listed_by_liveliness_and_publish_health() {
    let (a, b) = pair("alive");
    let health = b.queue_on::<NodeHealth>(b.topics().health("alpha"), 10).unwrap();
    assert!(wait_until(Duration::from_secs(5), || {
        let n = b.live_nodes().unwrap();
        n.contains(&"alpha".to_string()) && n.contains(&"beta".to_string())
    }));
    let h = health.recv_timeout(Duration::from_secs(5)).expect("health within its 1 s period");
    assert_eq!(h.msg.node, "alpha");
    assert_eq!(h.msg.pid, std::process::id());
    drop(a);
    assert!(wait_until(Duration::from_secs(5), || !b.live_nodes().unwrap().contains(&"alpha".to_string())), "a closed node leaves the list");
}
