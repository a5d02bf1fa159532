//! `rigsim demo`: the whole rig on one PC with no hardware — physics at 1 kHz, the autonomous
//! driver, the FFB node with a mock wheel, and the MCAP logger, as separate processes over zenoh
//! on loopback — then a summary.
//!
//! Pedals: the autonomous driver's feet work a simulated BU0836 pedal box — the driver publishes
//! its pedal demand on `driver/pedal-demand`, and the inputs node (`--follow`) turns it into
//! raw 12-bit reports and runs them through the real pedal processing, so the one source of
//! `DriverInputs` is the inputs node, as on the rig. With a human on real pedals, run
//! `rigsim node inputs` with the board and no driver node.

use crate::launch::file::{LaunchFile, NodeSpec, Restart};
use crate::launch::supervisor::{say, Rig};
use anyhow::{Context, Result};
use rigsim_bus::BusArgs;
use rigsim_schemas::{FfbStatus, NodeHealth, VehicleState};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

#[derive(clap::Args, Debug)]
pub struct DemoArgs {
    /// Longest run [s] (wall time). On a machine that stalls the physics (skipped ticks let
    /// sim time slip behind wall time) a lap takes longer than its lap time.
    #[arg(long, default_value_t = 150.0)]
    pub seconds: f64,
    /// Stop 3 s after this many laps are complete (0 = run the full `--seconds`).
    #[arg(long, default_value_t = 1)]
    pub laps: u32,
    /// Where the logger writes its MCAP file.
    #[arg(long, default_value = "logs")]
    pub log_dir: PathBuf,
    /// Vehicle directory.
    #[arg(long, default_value = "vehicles/f312")]
    pub vehicle: PathBuf,
    /// Track file.
    #[arg(long, default_value = "tracks/default.toml")]
    pub track: PathBuf,
    /// Start rolling at this speed [km/h]; 0 = a standing start on the grid (25 m behind the
    /// line, so lap 1 is timed from the launch).
    #[arg(long, default_value_t = 0.0)]
    pub start_speed: f64,
    /// Leave out the logger.
    #[arg(long)]
    pub no_log: bool,
    /// Leave out the render node (headless frames of the driver's view).
    #[arg(long)]
    pub no_render: bool,
    /// Where the render node writes its frames (default: LOG_DIR/frames).
    #[arg(long, value_name = "DIR")]
    pub render_out: Option<PathBuf>,
    /// The render node's display rate [Hz]: low by default, since without a GPU every frame
    /// is drawn on the CPU (Mesa's lavapipe) beside the rig.
    #[arg(long, value_name = "HZ", default_value_t = 10.0)]
    pub render_rate: f64,
    /// Frames the render node writes, then it stops.
    #[arg(long, value_name = "N", default_value_t = 4)]
    pub render_frames: u32,
    /// Seconds between the frames written.
    #[arg(long, value_name = "S", default_value_t = 20.0)]
    pub render_every: f64,
    #[command(flatten)]
    pub bus: BusArgs,
}

/// The demo's rig as a launch file, written into the log directory and attached to the session.
pub const DEMO_LAUNCH_FILE: &str = "demo-launch.toml";

/// How long the demo goes on after the last lap asked for [wall time].
const LAP_RUN_OUT: Duration = Duration::from_secs(3);

/// Topic suffix of the driver's pedal demand (read by the simulated pedal box).
const PEDAL_DEMAND: &str = "driver/pedal-demand";

fn node(name: &str, args: Vec<String>) -> NodeSpec {
    NodeSpec {
        name: name.into(),
        node: Some(name.into()),
        program: None,
        args,
        restart: Restart::OnFailure,
        bus_args: true,
        host: None,
    }
}

/// The demo's rig, as a launch file would describe it.
pub fn demo_launch(a: &DemoArgs) -> LaunchFile {
    let v = a.vehicle.display().to_string();
    let t = a.track.display().to_string();
    let mut nodes = Vec::new();
    if !a.no_log {
        nodes.push(node(
            "logger",
            vec![
                "--out-dir".into(),
                a.log_dir.display().to_string(),
                "--setup".into(),
                format!("{v}/setup.toml"),
                "--tyre".into(),
                format!("{v}/tyres/front.tir"),
                "--tyre".into(),
                format!("{v}/tyres/rear.tir"),
            ],
        ));
    }
    nodes.push(node(
        "physics",
        vec![
            "--vehicle".into(),
            v.clone(),
            "--track".into(),
            t.clone(),
            "--start-speed".into(),
            a.start_speed.to_string(),
        ],
    ));
    // The driver's feet press a simulated pedal box: its demand goes to `driver/pedal-demand`,
    // the inputs node turns it into 12-bit board reports and publishes the official
    // DriverInputs through the same decode/calibration/filter path as real pedals.
    nodes.push(node(
        "driver",
        vec![
            "--track".into(),
            t,
            "--mode".into(),
            "lap".into(),
            "--vehicle".into(),
            v.clone(),
            "--pedal-topic".into(),
            PEDAL_DEMAND.into(),
        ],
    ));
    nodes.push(node(
        "inputs",
        vec![
            "--follow".into(),
            PEDAL_DEMAND.into(),
            "--calibration".into(),
            "nodes/inputs/pedals.example.toml".into(),
        ],
    ));
    if !a.no_render {
        // Headless: a few frames of what the three projectors show, to files (no windows on a
        // desk PC without the room's projectors). Never restarted: without a Vulkan driver it
        // says why once and the rig runs on without it.
        let mut render = node(
            "render",
            vec![
                "--headless".into(),
                "--screen".into(),
                "rig/screen-f312-room.toml".into(),
                "--vehicle".into(),
                v.clone(),
                "--track".into(),
                a.track.display().to_string(),
                "--rate".into(),
                a.render_rate.to_string(),
                "--frames".into(),
                a.render_frames.to_string(),
                "--every".into(),
                a.render_every.to_string(),
                "--out".into(),
                render_out(a).display().to_string(),
            ],
        );
        render.restart = Restart::Never;
        nodes.push(render);
    }
    // The FFB gain calibrated for this car (`rigsim ffb calibrate` on a demo session; the file
    // says which), so the demo's clip share is the calibrated one, not gain 1.0's.
    nodes.push(node(
        "ffb",
        vec!["--mock".into(), "--config".into(), format!("{v}/ffb.toml")],
    ));
    LaunchFile {
        rig: a.bus.rig.clone(),
        bus: Default::default(),
        nodes,
        hosts: vec![],
        source: None,
    }
}

/// Where the demo's render node writes its frames.
pub fn render_out(a: &DemoArgs) -> PathBuf {
    a.render_out
        .clone()
        .unwrap_or_else(|| a.log_dir.join("frames"))
}

#[derive(Default)]
struct Summary {
    states: u64,
    max_ay_g: f64,
    max_speed_kmh: f64,
    laps: u32,
    best_lap_s: Option<f64>,
    lap_distance_m: f64,
    physics_p99_us: Option<f64>,
    physics_missed: u64,
    ffb: Option<FfbStatus>,
}

pub fn run(a: DemoArgs) -> Result<()> {
    for p in [&a.vehicle, &a.track] {
        if !p.exists() {
            anyhow::bail!("{}: not found (run the demo from the rigsim repository root, or pass --vehicle/--track)", p.display());
        }
    }
    let mut file = demo_launch(&a);
    if !a.no_log {
        // What the demo runs, as a launch file, for the logger to attach to the session.
        std::fs::create_dir_all(&a.log_dir)
            .with_context(|| format!("creating {}", a.log_dir.display()))?;
        let path = a.log_dir.join(DEMO_LAUNCH_FILE);
        file.write(&path)?;
        file.source = Some(path);
    }
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone())?;
    }
    let mut rig = Rig::start(&file, &a.bus)?;
    let states = rig.hub.queue::<VehicleState>(20_000)?;
    let ffb = rig.hub.latest::<FfbStatus>()?;
    let health = rig
        .hub
        .queue_on::<NodeHealth>(rig.hub.topics().health("physics"), 100)?;
    let plan = if a.laps > 0 {
        format!(
            "until {} lap(s) are complete, at most {:.0} s",
            a.laps, a.seconds
        )
    } else {
        format!("for {:.0} s", a.seconds)
    };
    say(format!("demo running {plan} (Ctrl-C stops early); watch it live with: rigsim tap --rig {} vehicle/state --rates", file.rig));
    let mut until = Instant::now() + Duration::from_secs_f64(a.seconds);
    let mut laps_done = false;
    let mut s = Summary::default();
    let mut last_report = Instant::now();
    while !stop.load(std::sync::atomic::Ordering::Relaxed) && Instant::now() < until {
        rig.supervise_once();
        while let Some(v) = states.try_recv() {
            let v = v.msg;
            s.states += 1;
            s.max_ay_g = s.max_ay_g.max(v.acceleration_mps2[1].abs() / 9.80665);
            s.max_speed_kmh = s.max_speed_kmh.max(v.speed_mps * 3.6);
            if v.lap > s.laps && v.last_lap_time_s > 0.0 {
                s.best_lap_s = Some(
                    s.best_lap_s
                        .map_or(v.last_lap_time_s, |b: f64| b.min(v.last_lap_time_s)),
                );
                say(format!("lap {} in {:.2} s", v.lap, v.last_lap_time_s));
            }
            s.laps = s.laps.max(v.lap);
            if a.laps > 0 && s.laps >= a.laps && !laps_done {
                // A little past the line, so the log holds the lap's end.
                laps_done = true;
                until = until.min(Instant::now() + LAP_RUN_OUT);
            }
            s.lap_distance_m = v.lap_distance_m;
            if last_report.elapsed() > Duration::from_secs(10) {
                say(format!(
                    "t = {:.0} s, {:.0} km/h, lap distance {:.0} m, gear {}",
                    v.header.sim_time_ns as f64 / 1e9,
                    v.speed_mps * 3.6,
                    v.lap_distance_m,
                    v.gear
                ));
                last_report = Instant::now();
            }
        }
        while let Some(h) = health.try_recv() {
            if let Some(ls) = h.msg.loop_stats {
                s.physics_p99_us = Some(ls.period_error_p99_us);
                s.physics_missed = ls.missed_ticks;
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    s.ffb = ffb.get().map(|r| r.msg);
    drop(states);
    let outcomes = rig.stop();
    println!();
    println!("== rigsim demo summary ==");
    println!("vehicle states received   {}", s.states);
    match s.best_lap_s {
        Some(t) => println!("laps completed            {} (best {t:.2} s)", s.laps),
        None => println!(
            "laps completed            0 (lap distance reached {:.0} m)",
            s.lap_distance_m
        ),
    }
    println!("max lateral acceleration  {:.2} g", s.max_ay_g);
    println!("max speed                 {:.0} km/h", s.max_speed_kmh);
    match s.physics_p99_us {
        Some(p) => println!(
            "physics loop period error p99 {p:.0} µs, {} tick(s) skipped after stalls",
            s.physics_missed
        ),
        None => println!("physics loop timing       (no health message received)"),
    }
    match &s.ffb {
        Some(f) => println!("FFB clipping share        {:.2} % (peak requested {:.1} Nm, limit {:.1} Nm, {} watchdog trip(s))", f.clip_share * 100.0, f.peak_requested_nm, f.limit_nm, f.watchdog_trips),
        None => println!("FFB                       (no status received)"),
    }
    if !a.no_render {
        print_render(&render_out(&a));
    }
    for o in &outcomes {
        if o.restarts > 0 {
            println!("node {} restarted {} time(s)", o.name, o.restarts);
        }
    }
    if !a.no_log {
        match newest_mcap(&a.log_dir) {
            Some(path) => {
                println!("log file                  {}", path.display());
                match rigsim_logger::info::read_info(&path) {
                    Ok(info) => {
                        for t in &info.topics {
                            println!(
                                "  {:<40} {:>8} messages  {:>7.1} Hz",
                                t.topic, t.count, t.rate_hz
                            );
                        }
                    }
                    Err(e) => println!("  (could not read it: {e:#})"),
                }
            }
            None => println!(
                "log file                  (none found in {})",
                a.log_dir.display()
            ),
        }
    }
    Ok(())
}

/// The render node's summary, which it writes when it stops (it stops after its frames or
/// with the rig).
fn print_render(out: &std::path::Path) {
    let path = out.join(rigsim_render::node::SUMMARY_FILE);
    let summary = std::fs::read_to_string(&path)
        .ok()
        .and_then(|t| serde_json::from_str::<rigsim_render::node::RenderSummary>(&t).ok());
    match summary {
        Some(r) => {
            println!(
                "render                    {} frame(s) at {:.1} Hz on {} (frame p50 {:.0} ms; vehicle state to frame p50 {:.0} ms, p99 {:.0} ms)",
                r.frames_rendered,
                r.rate_hz,
                r.adapter,
                r.frame_ms_p50,
                r.state_to_frame_ms_p50,
                r.state_to_frame_ms_p99
            );
            println!(
                "render frames             {} file(s) in {} (frame-K-<projector>.png, frame-K-views.png, frame-K-eye.png)",
                r.files.len(),
                out.display()
            );
        }
        None => println!(
            "render                    (no summary in {}: see the render node's log above; without a Vulkan driver: apt-get install mesa-vulkan-drivers)",
            out.display()
        ),
    }
}

fn newest_mcap(dir: &std::path::Path) -> Option<PathBuf> {
    std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "mcap"))
        .max_by_key(|e| e.metadata().and_then(|m| m.modified()).ok())
        .map(|e| e.path())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        demo: DemoArgs,
    }

    /// `launch/desk.toml` is the one-PC rig `rigsim demo` runs (issue 16, item 6): the same
    /// nodes with the same arguments, and no synthetic traffic on the default rig.
    #[test]
    fn desk_toml_runs_the_demo_rig() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("launch/desk.toml");
        let desk = LaunchFile::load(&path).unwrap();
        let demo = demo_launch(&Cli::parse_from(["demo"]).demo);
        assert_eq!(desk.rig, demo.rig);
        let spec = |n: &NodeSpec| (n.name.clone(), n.node.clone(), n.args.clone(), n.restart);
        assert_eq!(
            desk.nodes.iter().map(spec).collect::<Vec<_>>(),
            demo.nodes.iter().map(spec).collect::<Vec<_>>()
        );
        assert!(desk
            .nodes
            .iter()
            .all(|n| n.node.as_deref() != Some("synth")));
    }
}
