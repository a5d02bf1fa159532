//! End-to-end latency through a real physics node: from a `WheelState` publish (the wheel's
//! encoder, here this process playing the wheel at 1 kHz) to the first `SteeringTorque` that
//! used it (the physics node copies the seq and send time of the `WheelState` it stepped with).
//! Expected floor: one bus hop, a wait for the node's next tick (0–1 ms, 0.5 ms on average),
//! the step, and the hop back — target p50 ≤ 1.5 ms (issue #6).

use crate::launch::file::{LaunchFile, NodeSpec, Restart};
use crate::launch::supervisor::Rig;
use anyhow::{bail, Result};
use rigsim_bus::ticker::percentile;
use rigsim_bus::{mono_now_ns, BusArgs, Ticker};
use rigsim_schemas::{SteeringTorque, WheelState};
use std::collections::HashSet;
use std::path::Path;
use std::time::{Duration, Instant};

/// Figures of one end-to-end run.
#[derive(Debug, Clone, PartialEq)]
pub struct E2eFigures {
    /// WheelState messages published.
    pub published: u64,
    /// Of those, how many came back in a SteeringTorque (the others were superseded by a newer
    /// WheelState before the node's tick, or lost on the bus).
    pub used: u64,
    pub p50_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
}

/// Starts `rigsim node physics` on a private rig, plays the wheel for `seconds`, stops it.
pub fn measure(seconds: f64, vehicle: &Path, track: &Path) -> Result<E2eFigures> {
    let rig_id = format!("bench-e2e-{}", std::process::id());
    let file = LaunchFile {
        rig: rig_id.clone(),
        bus: Default::default(),
        nodes: vec![NodeSpec {
            name: "physics".into(),
            node: Some("physics".into()),
            program: None,
            args: vec![
                "--vehicle".into(),
                vehicle.display().to_string(),
                "--track".into(),
                track.display().to_string(),
            ],
            restart: Restart::Never,
            bus_args: true,
            host: None,
        }],
        hosts: vec![],
        source: None,
    };
    // No `connect`: this process is the hub, on a free loopback port, and the node connects to it.
    let bus = BusArgs {
        rig: rig_id,
        listen: vec!["tcp/127.0.0.1:0".into()],
        connect: vec![],
        ..Default::default()
    };
    let mut rig = Rig::start(&file, &bus)?;
    let result = play_wheel(&mut rig, seconds);
    rig.stop();
    result
}

fn play_wheel(rig: &mut Rig, seconds: f64) -> Result<E2eFigures> {
    let wheel = rig.hub.publisher::<WheelState>()?;
    let torques = rig.hub.queue::<SteeringTorque>(100_000)?;
    // Wait until the node steps with our wheel (it is built and connected).
    let ready_by = Instant::now() + Duration::from_secs(60);
    loop {
        rig.supervise_once();
        wheel.put(&mut WheelState::default())?;
        if torques
            .recv_timeout(Duration::from_millis(5))
            .is_some_and(|r| r.msg.wheel_state_sent_mono_ns > 0)
        {
            break;
        }
        if Instant::now() > ready_by {
            bail!("the physics node did not answer a WheelState within 60 s");
        }
    }
    std::thread::sleep(Duration::from_millis(200));
    while torques.try_recv().is_some() {}

    let start_ns = mono_now_ns();
    let mut seen = HashSet::new();
    let mut lat_us = Vec::new();
    let mut take = |r: rigsim_bus::Received<SteeringTorque>| {
        let st = r.msg;
        if st.wheel_state_sent_mono_ns >= start_ns && seen.insert(st.wheel_state_seq) {
            lat_us.push((r.received_mono_ns - st.wheel_state_sent_mono_ns) as f64 * 1e-3);
        }
    };
    let mut ticker = Ticker::kilohertz();
    let until = Instant::now() + Duration::from_secs_f64(seconds);
    let mut published = 0u64;
    while Instant::now() < until {
        ticker.wait();
        wheel.put(&mut WheelState::default())?;
        published += 1;
        while let Some(r) = torques.try_recv() {
            take(r);
        }
    }
    std::thread::sleep(Duration::from_millis(100));
    while let Some(r) = torques.try_recv() {
        take(r);
    }
    if lat_us.is_empty() {
        bail!("no SteeringTorque carried one of the {published} WheelState messages");
    }
    Ok(E2eFigures {
        published,
        used: lat_us.len() as u64,
        p50_us: percentile(&lat_us, 50.0),
        p99_us: percentile(&lat_us, 99.0),
        max_us: lat_us.iter().cloned().fold(0.0, f64::max),
    })
}
