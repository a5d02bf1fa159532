//! `rigsim log replay`: a recording republished on the bus arrives, bit-exact, on the
//! replaying node's rig.

mod common;
use rigsim_bus::{BusArgs, Node};
use rigsim_logger::synthetic::RigTraffic;
use rigsim_logger::*;
use rigsim_schemas::{SteeringTorque, VehicleState};
use std::time::{Duration, Instant};

#[test]
fn replay_republishes_raw_envelopes_on_the_target_rig() {
    // A 0.5 s recording of rig "rec", raw channels on.
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = RecorderConfig::new(dir.path());
    cfg.file.raw_channels = true;
    let rec = Recorder::start(
        cfg,
        SessionInfo {
            rig: "rec".into(),
            ..Default::default()
        },
    )
    .unwrap();
    let mut gen = RigTraffic::new("rec").unwrap();
    let mut records = Vec::new();
    for tick in 0..500 {
        gen.tick(tick, 1_000_000_000 + tick as i64 * 1_000_000, &mut records);
    }
    let recorded_st: Vec<Vec<u8>> = records
        .iter()
        .filter(|r| r.key.ends_with("steering/torque"))
        .map(|r| r.payload.clone())
        .collect();
    for r in records {
        assert!(rec.push(r));
    }
    let path = rec.finish().unwrap().files[0].path.clone();

    let rig = format!("replay{}", std::process::id());
    let (hub, endpoint) = common::hub("sink", &rig);
    // Subscribers on the target rig; a Queue keeps what arrives, in order.
    let q_st = hub.queue::<SteeringTorque>(4096).unwrap();
    let q_vs = hub.queue::<VehicleState>(4096).unwrap();
    let player = Node::start("replay", &BusArgs::connecting_to(&rig, &[endpoint])).unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let t0 = Instant::now();
    let report = rigsim_logger::replay::replay(&player, &path, 5.0, false).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    // 500 ticks × 4 topics + 50 FFB + 1 health.
    assert_eq!(report.published, 2051);
    // 0.499 s of recording at 5× takes at least 0.1 s of wall time.
    assert!(wall >= 0.499 / 5.0, "{wall}");
    std::thread::sleep(Duration::from_millis(300));
    let mut got_st = Vec::new();
    while let Some(r) = q_st.try_recv() {
        got_st.push(rigsim_schemas::encode(&r.msg));
    }
    let mut n_vs = 0;
    while q_vs.try_recv().is_some() {
        n_vs += 1;
    }
    // Best-effort delivery may lose a few on a loaded machine; what arrives is exactly what was
    // recorded (same envelope bytes, header included), in order.
    assert!(
        got_st.len() >= 450 && n_vs >= 450,
        "{} steering, {n_vs} vehicle",
        got_st.len()
    );
    let mut i = 0;
    for g in &got_st {
        while i < recorded_st.len() && &recorded_st[i] != g {
            i += 1;
        }
        assert!(
            i < recorded_st.len(),
            "a replayed message that was not recorded (or out of order)"
        );
    }
}
