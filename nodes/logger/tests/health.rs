//! The logger process reports the payloads it could not decode, per topic, in its own
//! `NodeHealth` (issue 2: per-topic undecodable counters; issue 9: the logger's health), and the
//! same counts are in the file it writes.
//!
//! No timing is asserted: the test waits (generously) for a health message whose counts have
//! caught up, then checks them exactly.

mod common;
use rigsim_logger::info::read_info;
use rigsim_schemas::{NodeHealth, SimControl, SteeringTorque, VehicleState};
use std::time::{Duration, Instant};

#[test]
fn undecodable_payloads_are_counted_per_topic_in_node_health_and_the_file() {
    let rig = format!("undec{}", std::process::id());
    let dir = tempfile::tempdir().unwrap();
    let (node, endpoint) = common::hub("undecpub", &rig);
    let topics = node.topics().clone();
    let health = node
        .queue_on::<NodeHealth>(topics.health("logger"), 256)
        .unwrap();

    let logger = common::LoggerProcess::start(&rig, &endpoint, dir.path());

    let vs_key = topics.of::<VehicleState>();
    let st_key = topics.of::<SteeringTorque>();
    // Reliable, blocking publishers (SimControl's delivery class) on the two data topics, so
    // that a loaded machine cannot drop the payloads this test counts.
    let vs_raw = node.publisher_on::<SimControl>(vs_key.clone()).unwrap();
    let st_raw = node.publisher_on::<SimControl>(st_key.clone()).unwrap();

    // One valid message until the logger reports it received something on the topic: its
    // subscription has reached us.
    let good = rigsim_schemas::encode(&VehicleState::default());
    let until = Instant::now() + Duration::from_secs(60);
    let mut good_sent = 0u64;
    loop {
        assert!(
            Instant::now() < until,
            "the logger never reported receiving {vs_key}"
        );
        vs_raw.put_raw(&good).unwrap();
        good_sent += 1;
        if common::wait_health(&health, &vs_key, Duration::from_millis(1500), |c| {
            c.received > 0
        })
        .is_some()
        {
            break;
        }
    }

    // Three undecodable payloads on vehicle/state: not an envelope, a corrupted envelope (bit
    // flip in the body: checksum mismatch), an envelope of an unknown schema id.
    let mut corrupt = good.clone();
    let last = corrupt.len() - 1;
    corrupt[last] ^= 0x40;
    let mut unknown = good.clone();
    unknown[2..4].copy_from_slice(&0xfff0u16.to_le_bytes());
    for p in [b"not a rigsim message".to_vec(), corrupt, unknown] {
        vs_raw.put_raw(&p).unwrap();
    }
    // Two on steering/torque (too short for an envelope, wrong version), and one valid one.
    let mut wrong_version = rigsim_schemas::encode(&SteeringTorque::default());
    wrong_version[4..6].copy_from_slice(&999u16.to_le_bytes());
    st_raw.put_raw(b"RS").unwrap();
    st_raw.put_raw(&wrong_version).unwrap();
    st_raw
        .put_raw(&rigsim_schemas::encode(&SteeringTorque::default()))
        .unwrap();

    let vs = common::wait_health(&health, &vs_key, Duration::from_secs(60), |c| {
        c.undecodable >= 3
    })
    .expect("the logger's health never counted 3 undecodable payloads on vehicle/state");
    let st = common::wait_health(&health, &st_key, Duration::from_secs(60), |c| {
        c.undecodable >= 2
    })
    .expect("the logger's health never counted 2 undecodable payloads on steering/torque");
    // Exactly the bad ones: the valid messages are not counted as undecodable.
    assert_eq!(vs.undecodable, 3, "{vs:?}");
    assert_eq!(st.undecodable, 2, "{st:?}");

    let info = read_info(&logger.stop()).unwrap();
    // The file agrees with the health message. Valid messages are written: the one on
    // steering/torque, and on vehicle/state those sent once the logger's subscription had
    // reached this session (the first ones may have gone out before it, to nobody).
    assert_eq!(
        info.undecodable.get(&vs_key),
        Some(&3),
        "{:?}",
        info.undecodable
    );
    assert_eq!(
        info.undecodable.get(&st_key),
        Some(&2),
        "{:?}",
        info.undecodable
    );
    let count = |k: &str| {
        info.topics
            .iter()
            .find(|t| t.topic == k)
            .map_or(0, |t| t.count)
    };
    assert!(
        (1..=good_sent).contains(&count(&vs_key)),
        "{} of {good_sent}",
        count(&vs_key)
    );
    assert_eq!(count(&st_key), 1);
}
