//! A quiet link outlives zenoh's lease, and nothing sent on it is lost: a publisher that sends
//! a few small messages a second (control commands; between them only zenoh's keep-alives, a
//! few bytes every 2.5 s) to the logger process for longer than two 10 s leases.
//!
//! Why: the logger holds back small reads (`rigsim_logger::rx_coalesce`) and hands them to zenoh
//! at each opening of its sockets. Openings that closed before zenoh's receive thread collected
//! its readiness event delivered nothing, so such a link was not read for 10 s, expired and was
//! re-opened, and what the socket still held was thrown away with it (the logger's health test
//! failed in CI that way). No timing is asserted: the messages' count in the file is.

mod common;
use rigsim_logger::info::read_info;
use rigsim_schemas::{NodeHealth, SimCommand, SimControl};
use std::time::{Duration, Instant};

#[test]
fn a_quiet_link_outlives_the_lease_and_loses_nothing() {
    let rig = format!("quiet{}", std::process::id());
    let dir = tempfile::tempdir().unwrap();
    let (node, endpoint) = common::hub("quietpub", &rig);
    let topics = node.topics().clone();
    let health = node
        .queue_on::<NodeHealth>(topics.health("logger"), 256)
        .unwrap();
    let logger = common::LoggerProcess::start(&rig, &endpoint, dir.path());
    let control_key = topics.of::<SimControl>();
    let control = node.publisher::<SimControl>().unwrap();
    let mut msg = SimControl {
        header: Default::default(),
        command: SimCommand::Stop,
    };

    // Until the logger says it received one, its subscription may not have reached us yet.
    let mut sent_before_ready = 0u64;
    let until = Instant::now() + Duration::from_secs(60);
    loop {
        assert!(
            Instant::now() < until,
            "the logger never received {control_key}"
        );
        control.put(&mut msg).unwrap();
        sent_before_ready += 1;
        if common::wait_health(&health, &control_key, Duration::from_millis(1500), |c| {
            c.received > 0
        })
        .is_some()
        {
            break;
        }
    }

    // 25 s of a message every 1.25 s: two and a half leases of a link with little on it.
    let quiet = 20u64;
    for _ in 0..quiet {
        std::thread::sleep(Duration::from_millis(1250));
        control.put(&mut msg).unwrap();
    }
    // Up to two drain periods for the last one to reach the logger's queue.
    std::thread::sleep(Duration::from_secs(1));

    let info = read_info(&logger.stop()).unwrap();
    let written = info
        .topics
        .iter()
        .find(|t| t.topic == control_key)
        .map_or(0, |t| t.count);
    // Every message sent once the logger was subscribed is in the file (at least the one it
    // reported receiving), and nothing is there twice.
    assert!(
        (1 + quiet..=sent_before_ready + quiet).contains(&written),
        "{written} control messages in the file; sent {sent_before_ready} before the logger \
         was subscribed (at least the last of them reached it) and {quiet} after"
    );
    assert!(info.complete);
}
