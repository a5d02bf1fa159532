//! Two zenoh sessions in one process on loopback: typed delivery, counted rejection of bad
//! payloads, latest-value semantics, liveliness.

use rigsim_bus::{BusArgs, Node};
use rigsim_schemas::{encode, NodeHealth, SteeringTorque, VehicleState, WheelState};
use std::sync::atomic::Ordering::Relaxed;
use std::time::{Duration, Instant};
use zenoh::Wait;

fn rig(tag: &str) -> String {
    format!("bus{}-{tag}", std::process::id())
}

fn pair(tag: &str) -> (Node, Node) {
    let r = rig(tag);
    let a = Node::start(
        "alpha",
        &BusArgs {
            rig: r.clone(),
            connect: vec!["none".into()],
            listen: vec!["tcp/127.0.0.1:0".into()],
            zenoh_config: None,
        },
    )
    .unwrap();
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
    let mut v = VehicleState {
        speed_mps: 42.0,
        ..Default::default()
    };
    p.put(&mut v).unwrap();
    let got = q
        .recv_timeout(Duration::from_secs(10))
        .expect("valid message after the bad ones");
    assert_eq!(got.msg.speed_mps, 42.0);
    assert_eq!(
        got.msg.header.seq, 0,
        "the publisher numbers its typed messages from 0"
    );
    assert!(got.received_mono_ns >= got.msg.header.sent_mono_ns);
    let c = b.counters().topic(&b.topics().of::<VehicleState>());
    assert!(wait_until(Duration::from_secs(2), || c
        .undecodable
        .load(Relaxed)
        == 2));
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
        p.put(&mut SteeringTorque {
            column_torque_nm: i as f64,
            ..Default::default()
        })
        .unwrap();
    }
    assert!(wait_until(Duration::from_secs(5), || latest
        .get()
        .is_some_and(|m| m.msg.column_torque_nm == 9.0)));
    assert_eq!(latest.take_new().unwrap().msg.column_torque_nm, 9.0);
    assert!(
        latest.take_new().is_none(),
        "take_new returns each message once"
    );
    assert_eq!(
        latest.get().unwrap().msg.column_torque_nm,
        9.0,
        "get keeps returning the newest"
    );
    // A FIFO of 2 that nobody reads keeps the first 2 and counts the other 8 as dropped.
    let c = b.counters().topic(&b.topics().of::<SteeringTorque>());
    assert!(
        wait_until(Duration::from_secs(2), || c.dropped.load(Relaxed) == 8),
        "dropped {}",
        c.dropped.load(Relaxed)
    );
    assert_eq!(small.try_recv().unwrap().msg.column_torque_nm, 0.0);
}

#[test]
fn nodes_are_listed_by_liveliness_and_publish_health() {
    let (a, b) = pair("alive");
    let health = b
        .queue_on::<NodeHealth>(b.topics().health("alpha"), 10)
        .unwrap();
    assert!(wait_until(Duration::from_secs(5), || {
        let n = b.live_nodes().unwrap();
        n.contains(&"alpha".to_string()) && n.contains(&"beta".to_string())
    }));
    let h = health
        .recv_timeout(Duration::from_secs(5))
        .expect("health within its 1 s period");
    assert_eq!(h.msg.node, "alpha");
    assert_eq!(h.msg.pid, std::process::id());
    drop(a);
    assert!(
        wait_until(Duration::from_secs(5), || !b
            .live_nodes()
            .unwrap()
            .contains(&"alpha".to_string())),
        "a closed node leaves the list"
    );
}

/// A wildcard raw queue declares each key it sees so that zenoh caches the key's route; the
/// declaration must not change what arrives: every message once, in order, before and after.
#[test]
fn raw_queue_declares_seen_keys_and_still_delivers_each_message_once() {
    let (a, b) = pair("rawdecl");
    let t = b.topics().clone();
    let q = b.raw_queue(&t.all(), 10_000).unwrap();
    let second = b.raw_queue(&t.all(), 10_000).unwrap();
    let (pv, ps, pw) = (
        a.publisher::<VehicleState>().unwrap(),
        a.publisher::<SteeringTorque>().unwrap(),
        a.publisher::<WheelState>().unwrap(),
    );
    let keys = [
        t.of::<VehicleState>(),
        t.of::<SteeringTorque>(),
        t.of::<WheelState>(),
    ];
    std::thread::sleep(Duration::from_millis(500));
    let publish_round = || {
        pv.put(&mut VehicleState::default()).unwrap();
        ps.put(&mut SteeringTorque::default()).unwrap();
        pw.put(&mut WheelState::default()).unwrap();
    };
    // Seq numbers seen per key, for both queues.
    let mut seen: [Vec<Vec<u64>>; 2] = [vec![vec![]; 3], vec![vec![]; 3]];
    let drain = |seen: &mut [Vec<Vec<u64>>; 2]| {
        for (i, queue) in [&q, &second].into_iter().enumerate() {
            while let Some(s) = queue.try_recv() {
                if let Some(k) = keys.iter().position(|k| *k == s.key) {
                    let h = rigsim_schemas::registry::decode_any(&s.payload)
                        .expect("a rigsim envelope")
                        .header;
                    seen[i][k].push(h.seq);
                }
            }
        }
    };
    publish_round();
    assert!(wait_until(Duration::from_secs(10), || {
        drain(&mut seen);
        seen.iter()
            .all(|per_key| per_key.iter().all(|v| v.len() == 1))
    }));
    assert!(
        q.declared_keys() >= 3,
        "the three data keys are declared once seen ({} declared)",
        q.declared_keys()
    );
    for _ in 1..50 {
        publish_round();
    }
    assert!(wait_until(Duration::from_secs(10), || {
        drain(&mut seen);
        seen.iter()
            .all(|per_key| per_key.iter().all(|v| v.len() >= 50))
    }));
    std::thread::sleep(Duration::from_millis(300));
    drain(&mut seen);
    let expected: Vec<u64> = (0..50).collect();
    for (i, per_key) in seen.iter().enumerate() {
        for (k, seqs) in per_key.iter().enumerate() {
            assert_eq!(
                seqs, &expected,
                "queue {i}, key {}: every message once and in order",
                keys[k]
            );
        }
    }
}

/// The declaration happens for the first sample of a key that gets through to the queue: a key
/// whose first sample was dropped (queue full) is declared when a later one gets through.
#[test]
fn raw_queue_declares_a_key_whose_first_sample_was_dropped() {
    let (a, b) = pair("rawdrop");
    let t = b.topics().clone();
    // `*/state` (vehicle/state, wheel/state): not the nodes' health messages, which would take
    // the queue's one place.
    let q = b.raw_queue(&t.user_selector("*/state"), 1).unwrap();
    let (pv, ps) = (
        a.publisher::<VehicleState>().unwrap(),
        a.publisher::<WheelState>().unwrap(),
    );
    std::thread::sleep(Duration::from_millis(500));
    let (cv, cs) = (
        b.counters().topic(&t.of::<VehicleState>()),
        b.counters().topic(&t.of::<WheelState>()),
    );
    pv.put(&mut VehicleState::default()).unwrap();
    assert!(wait_until(Duration::from_secs(10), || cv
        .received
        .load(Relaxed)
        == 1));
    // The queue of one is full: this one is dropped.
    ps.put(&mut WheelState::default()).unwrap();
    assert!(wait_until(Duration::from_secs(10), || cs
        .dropped
        .load(Relaxed)
        == 1));
    assert_eq!(
        q.declared_keys(),
        0,
        "nothing is declared before it is taken"
    );
    assert_eq!(q.try_recv().unwrap().key, t.of::<VehicleState>());
    assert_eq!(q.declared_keys(), 1);
    ps.put(&mut WheelState::default()).unwrap();
    assert!(wait_until(Duration::from_secs(10), || cs
        .received
        .load(Relaxed)
        == 1));
    assert_eq!(q.try_recv().unwrap().key, t.of::<WheelState>());
    assert_eq!(
        q.declared_keys(),
        2,
        "the key whose first sample was dropped is declared with its first delivered one"
    );
}

/// Issue 16 §2: a Reliable `put` never waits on the bus. The subscriber's zenoh receive thread is
/// held (its callback blocks, as a stopped process stops reading), so the link fills and zenoh's
/// blocking put would hold the caller for up to `wait_before_close` (5 s) per message. Every put
/// here returns while the reader is still held; once the link's queues are full the publisher's
/// own queue drops its oldest messages and counts them; when the reader resumes, the newest
/// message still arrives.
#[test]
fn reliable_put_never_waits_for_a_blocked_reader() {
    use rigsim_bus::reliable_sender::RELIABLE_QUEUE_LEN;
    let (a, b) = pair("blocked");
    let key = a.topics().health("big");
    let (release_tx, release_rx) = flume::bounded::<()>(1);
    let got = std::sync::Arc::new(std::sync::Mutex::new(Vec::<NodeHealth>::new()));
    let g = got.clone();
    let _sub = b
        .session()
        .declare_subscriber(key.clone())
        .callback(move |s| {
            // Held until released: nothing more is read from this link meanwhile.
            let _ = release_rx.recv_timeout(Duration::from_secs(60));
            if let Ok(m) = rigsim_schemas::decode::<NodeHealth>(&s.payload().to_bytes()) {
                g.lock().unwrap().push(m);
            }
        })
        .wait()
        .unwrap();
    let p = a.publisher_on::<NodeHealth>(key.clone()).unwrap();
    std::thread::sleep(Duration::from_millis(500));

    // 30 kB each: far more than the sockets, zenoh's queues and the publisher's queue hold.
    let n = 4 * RELIABLE_QUEUE_LEN as u64 + 2000;
    let started = Instant::now();
    for i in 0..n {
        let mut m = NodeHealth {
            uptime_s: i as f64,
            warnings: vec!["x".repeat(30_000)],
            ..Default::default()
        };
        p.put(&mut m).unwrap();
    }
    let took = started.elapsed();
    let counter = a.counters().topic(&key);
    let dropped = counter.dropped.load(Relaxed);
    println!(
        "{n} puts of 30 kB with the reader held: {took:?} ({:.1} us each), {dropped} dropped, {} queued",
        took.as_secs_f64() * 1e6 / n as f64,
        p.queued()
    );
    assert!(
        got.lock().unwrap().len() <= 1,
        "the reader was held, yet it read"
    );
    assert!(
        dropped > 0,
        "the publisher's queue should have dropped and counted"
    );
    assert!(p.queued() <= RELIABLE_QUEUE_LEN);

    // The reader resumes: the newest message (drop-oldest) arrives.
    drop(release_tx);
    let last = (n - 1) as f64;
    assert!(
        wait_until(Duration::from_secs(30), || got
            .lock()
            .unwrap()
            .iter()
            .any(|m| m.uptime_s == last)),
        "the newest message never arrived"
    );
}

/// A Reliable message put just before its publisher is dropped is still sent (a tool that sends
/// one `SimControl` and exits).
#[test]
fn reliable_messages_are_flushed_when_the_publisher_is_dropped() {
    let (a, b) = pair("flush");
    let key = a.topics().health("flush");
    let q = b.queue_on::<NodeHealth>(key.clone(), 100).unwrap();
    let p = a.publisher_on::<NodeHealth>(key).unwrap();
    std::thread::sleep(Duration::from_millis(500));
    p.put(&mut NodeHealth {
        node: "last words".into(),
        ..Default::default()
    })
    .unwrap();
    drop(p);
    let got = q
        .recv_timeout(Duration::from_secs(10))
        .expect("the queued message was not sent");
    assert_eq!(got.msg.node, "last words");
}
