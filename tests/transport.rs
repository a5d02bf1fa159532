//! Two real processes on loopback: a node publishing typed messages at 1 kHz and
//! `rigsim tap --json --count N`. The messages must arrive intact and in order.

mod common;
use common::*;
use rigsim::cli::synth::vehicle_state_at;
use rigsim_schemas::VehicleState;
use std::time::Duration;

#[test]
fn tap_receives_1khz_messages_intact_and_in_order() {
    let rig = unique_rig("tap");
    let hub = hub(&rig);
    let bus = child_bus_args(&hub);
    const N: usize = 2000;

    let mut tap = rigsim();
    tap.args([
        "tap",
        "vehicle/state",
        "--json",
        "--count",
        &N.to_string(),
        "--seconds",
        "60",
    ])
    .args(&bus);
    let mut tap = Proc::spawn(tap);
    // Let the tap's subscription reach the hub before the publisher starts.
    std::thread::sleep(Duration::from_millis(1500));

    let mut synth = rigsim();
    synth
        .args([
            "node", "synth", "--rate", "1000", "--count", "20000", "--topics", "vehicle",
        ])
        .args(&bus);
    let _synth = Proc::spawn(synth);

    let mut msgs: Vec<serde_json::Value> = Vec::new();
    while msgs.len() < N {
        let line = tap
            .next_stdout(Duration::from_secs(30))
            .expect("tap stopped printing");
        msgs.push(serde_json::from_str(&line).expect("tap --json prints one JSON object per line"));
    }
    let status = tap
        .wait_exit(Duration::from_secs(10))
        .expect("tap exits after --count");
    assert!(status.success());

    let mut gaps = 0;
    let mut prev_seq: Option<u64> = None;
    for m in &msgs {
        assert_eq!(m["topic"], format!("rigsim/{rig}/vehicle/state"));
        assert_eq!(m["type"], "rigsim.VehicleState");
        let got: VehicleState = serde_json::from_value(m["msg"].clone()).unwrap();
        // Intact: every field equals what the publisher generated for that tick.
        let mut want = vehicle_state_at(got.header.tick, 1000.0);
        want.header = got.header;
        assert_eq!(
            serde_json::to_value(&got).unwrap(),
            serde_json::to_value(&want).unwrap()
        );
        // In order: sequence numbers strictly increase.
        let seq = got.header.seq;
        if let Some(p) = prev_seq {
            assert!(seq > p, "out of order: {seq} after {p}");
            gaps += seq - p - 1;
        }
        prev_seq = Some(seq);
    }
    // Real-time delivery drops rather than queues under congestion; on loopback at 1 kHz the
    // loss must stay tiny even with VM stalls.
    assert!(gaps * 100 < N as u64, "{gaps} messages lost out of {N}");
}

#[test]
fn tap_counts_and_skips_foreign_and_wrong_schema_payloads() {
    let rig = unique_rig("bad");
    let hub = hub(&rig);
    let bus = child_bus_args(&hub);
    let mut tap = rigsim();
    tap.args([
        "tap",
        "vehicle/state",
        "--json",
        "--count",
        "3",
        "--seconds",
        "30",
    ])
    .args(&bus);
    let mut tap = Proc::spawn(tap);
    std::thread::sleep(Duration::from_millis(1500));

    let publ = hub.publisher::<VehicleState>().unwrap();
    publ.put_raw(b"not a rigsim message").unwrap();
    let mut corrupt = rigsim_schemas::encode(&vehicle_state_at(1, 1000.0));
    let last = corrupt.len() - 1;
    corrupt[last] ^= 0x40;
    publ.put_raw(&corrupt).unwrap();
    for i in 0..3 {
        let mut v = vehicle_state_at(i, 1000.0);
        publ.put(&mut v).unwrap();
    }
    let mut n = 0;
    while let Some(line) = tap.next_stdout(Duration::from_secs(20)) {
        let v: serde_json::Value = serde_json::from_str(&line).unwrap();
        assert_eq!(v["type"], "rigsim.VehicleState");
        n += 1;
        if n == 3 {
            break;
        }
    }
    assert_eq!(n, 3, "the three valid messages after the bad ones arrive");
    let summary = tap
        .wait_line(Duration::from_secs(10), |l| l.contains("undecodable,"))
        .expect("tap prints a summary");
    assert!(
        summary.contains("3 message(s) decoded, 2 undecodable"),
        "{summary}"
    );
    assert!(tap
        .wait_exit(Duration::from_secs(10))
        .expect("tap exits")
        .success());
}
