//! `rigsim log replay`: a recording republished on the bus arrives, bit-exact, on the
//! replaying node's rig; what commands a rig (steering torque, control, driver inputs, wheel
//! state) only with `--with-commands` (issue 16, item 6).

mod common;
use rigsim_bus::{BusArgs, Node};
use rigsim_logger::replay::ReplayOptions;
use rigsim_logger::synthetic::RigTraffic;
use rigsim_logger::*;
use rigsim_schemas::{
    DriverInputs, FfbStatus, SimControl, SteeringTorque, VehicleState, WheelState,
};
use std::time::{Duration, Instant};

/// A 0.5 s recording of rig "rec" (every topic of [`RigTraffic`], raw channels on, plus one
/// SimControl) in `dir`: its path and the recorded SteeringTorque envelopes.
fn record(dir: &std::path::Path) -> (std::path::PathBuf, Vec<Vec<u8>>) {
    let mut cfg = RecorderConfig::new(dir);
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
    records.push(LogRecord {
        key: "rigsim/rec/control".into(),
        payload: rigsim_schemas::encode(&SimControl {
            header: Default::default(),
            command: rigsim_schemas::SimCommand::Stop,
        }),
        received_mono_ns: 1_400_000_000,
    });
    for r in records {
        assert!(rec.push(r));
    }
    (rec.finish().unwrap().files[0].path.clone(), recorded_st)
}

#[test]
fn replay_with_commands_republishes_raw_envelopes_on_the_target_rig() {
    let dir = tempfile::tempdir().unwrap();
    let (path, recorded_st) = record(dir.path());

    let rig = format!("replay{}", std::process::id());
    let (hub, endpoint) = common::hub("sink", &rig);
    // Subscribers on the target rig; a Queue keeps what arrives, in order.
    let q_st = hub.queue::<SteeringTorque>(4096).unwrap();
    let q_vs = hub.queue::<VehicleState>(4096).unwrap();
    let player = Node::start("replay", &BusArgs::connecting_to(&rig, &[endpoint])).unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let t0 = Instant::now();
    let options = ReplayOptions {
        speed: 5.0,
        commands: true,
        ..Default::default()
    };
    let report = rigsim_logger::replay::replay(&player, &path, options).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    // 500 ticks × 4 topics + 50 FFB + 1 health + 1 control.
    assert_eq!(report.published, 2052);
    assert!(report.withheld_topics.is_empty());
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

#[test]
fn replay_by_default_publishes_telemetry_only_never_torque_or_commands() {
    let dir = tempfile::tempdir().unwrap();
    let (path, _) = record(dir.path());
    let rig = format!("telemetry{}", std::process::id());
    let (hub, endpoint) = common::hub("sink", &rig);
    let q_st = hub.queue::<SteeringTorque>(4096).unwrap();
    let q_ctl = hub.queue::<SimControl>(64).unwrap();
    let q_di = hub.queue::<DriverInputs>(4096).unwrap();
    let q_ws = hub.queue::<WheelState>(4096).unwrap();
    let q_vs = hub.queue::<VehicleState>(4096).unwrap();
    let q_ffb = hub.queue::<FfbStatus>(4096).unwrap();
    let player = Node::start("replay", &BusArgs::connecting_to(&rig, &[endpoint])).unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let options = ReplayOptions {
        speed: 5.0,
        ..Default::default()
    };
    let report = rigsim_logger::replay::replay(&player, &path, options).unwrap();
    // Telemetry: 500 VehicleState + 50 FfbStatus + 1 NodeHealth; the 500 each of
    // SteeringTorque, WheelState and DriverInputs and the one SimControl are withheld.
    assert_eq!(report.published, 551);
    let mut withheld = report.withheld_topics.clone();
    withheld.sort();
    assert_eq!(
        withheld,
        ["control", "driver/inputs", "steering/torque", "wheel/state"]
            .map(|s| format!("rigsim/{rig}/{s}"))
    );
    std::thread::sleep(Duration::from_millis(500));
    // The telemetry arrived (so the bus worked) and none of the commands did.
    let count_vs = std::iter::from_fn(|| q_vs.try_recv()).count();
    let count_ffb = std::iter::from_fn(|| q_ffb.try_recv()).count();
    assert!(
        count_vs >= 450 && count_ffb >= 45,
        "{count_vs} vehicle, {count_ffb} ffb"
    );
    assert!(q_st.try_recv().is_none(), "a SteeringTorque was replayed");
    assert!(q_ctl.try_recv().is_none(), "a SimControl was replayed");
    assert!(q_di.try_recv().is_none(), "a DriverInputs was replayed");
    assert!(q_ws.try_recv().is_none(), "a WheelState was replayed");
}
