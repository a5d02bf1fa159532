//! `rigsim bench render` (issue 20 §3, §4): the render node's timings — the CPU reference warp,
//! the GPU warp pass and a whole frame for the room's projectors — then the one-PC rig twice,
//! without and with the render node rendering headless at the display rate, with the 1 kHz
//! physics loop's statistics of both phases side by side and the render node's own figures
//! (rate, frame time, a vehicle state's arrival to the frame that shows it).

use crate::cli::demo::{demo_launch, DemoArgs};
use crate::launch::supervisor::Rig;
use anyhow::{Context, Result};
use rigsim_bus::ticker::percentile;
use rigsim_bus::BusArgs;
use rigsim_render::bench::{self, BenchScene};
use rigsim_render::frame_plan::FramePlan;
use rigsim_render::node::{RenderSummary, SUMMARY_FILE};
use rigsim_render::scene::CarGeometry;
use rigsim_render::{Calibration, Room};
use rigsim_schemas::NodeHealth;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(clap::Args, Debug)]
pub struct BenchRenderArgs {
    /// Rounds of each timed pass.
    #[arg(long, default_value_t = 30)]
    pub rounds: usize,
    /// Seconds of each rig phase (without, then with the render node).
    #[arg(long, default_value_t = 20.0)]
    pub seconds: f64,
    /// The render node's display rate in the second phase [Hz] (it renders as fast as it can
    /// up to this).
    #[arg(long, default_value_t = 60.0)]
    pub rate: f64,
    /// Only the pass timings, no rig.
    #[arg(long)]
    pub no_rig: bool,
    #[arg(long, default_value = "rig/screen-f312-room.toml")]
    pub screen: PathBuf,
    #[arg(long, default_value = "vehicles/f312")]
    pub vehicle: PathBuf,
    #[arg(long, default_value = "tracks/default.toml")]
    pub track: PathBuf,
}

/// The physics loop over one phase, from its 1 Hz health reports.
#[derive(Debug, Clone, Default)]
struct PhysicsPhase {
    reports: usize,
    period_error_p50_us: f64,
    period_error_p99_us: f64,
    period_error_worst_p99_us: f64,
    step_cost_p99_us: f64,
    missed_ticks: u64,
    late_ticks: u64,
}

pub fn run(a: BenchRenderArgs) -> Result<()> {
    let room = Room::load(&a.screen)?;
    let cal = Calibration::compute(&room).context("a projector lights no screen")?;
    let track = rigsim_track::Track::load(&a.track)
        .map_err(|e| anyhow::anyhow!("{}: {e}", a.track.display()))?;
    let plan = FramePlan::new(&cal, CarGeometry::load(&a.vehicle)?, 0.0);
    let scene = BenchScene::track(&track, &plan, 25.0, "the track 25 m before the line");
    let r0 = &cal.regions[0];
    println!("== render passes (medians of {} rounds) ==", a.rounds);
    println!(
        "{}",
        bench::run(&cal, &scene, r0.width, r0.height, a.rounds)
    );
    if a.no_rig {
        return Ok(());
    }

    println!();
    println!(
        "== the one-PC rig, {:.0} s without and {:.0} s with the render node ==",
        a.seconds, a.seconds
    );
    let without = phase_without_render(&a)?;
    let (with, summary) = phase_with_render(&a)?;
    println!("physics 1 kHz loop            without render    with render");
    let row = |what: &str, x: f64, y: f64| println!("{what:<30}{x:>10.1}{y:>17.1}");
    row(
        "period error p50 [µs]",
        without.period_error_p50_us,
        with.period_error_p50_us,
    );
    row(
        "period error p99 [µs]",
        without.period_error_p99_us,
        with.period_error_p99_us,
    );
    row(
        "worst second's p99 [µs]",
        without.period_error_worst_p99_us,
        with.period_error_worst_p99_us,
    );
    row(
        "step cost p99 [µs]",
        without.step_cost_p99_us,
        with.step_cost_p99_us,
    );
    row(
        "ticks skipped after stalls",
        without.missed_ticks as f64,
        with.missed_ticks as f64,
    );
    row(
        "late ticks (> half a period)",
        without.late_ticks as f64,
        with.late_ticks as f64,
    );
    println!(
        "(p50, p99, step cost: medians of the {}/{} one-second health reports; worst second, skipped and late ticks: over the phase)",
        without.reports, with.reports
    );
    println!(
        "render node: 3 outputs on {}, {} frames in {:.1} s = {:.1} Hz (asked {:.0}), frame p50 {:.1} ms p99 {:.1} ms; vehicle state arrival -> frame read back p50 {:.1} ms p99 {:.1} ms (the display's own latency comes on top)",
        summary.adapter,
        summary.frames_rendered,
        summary.seconds,
        summary.rate_hz,
        a.rate,
        summary.frame_ms_p50,
        summary.frame_ms_p99,
        summary.state_to_frame_ms_p50,
        summary.state_to_frame_ms_p99
    );
    Ok(())
}

/// The demo's rig without its logger (and without the render node unless `render`), on a
/// private rig id.
fn rig_file(
    a: &BenchRenderArgs,
    render_out: Option<&std::path::Path>,
) -> crate::launch::file::LaunchFile {
    let demo = DemoArgs {
        seconds: a.seconds,
        laps: 0,
        log_dir: PathBuf::from("logs"),
        vehicle: a.vehicle.clone(),
        track: a.track.clone(),
        start_speed: 0.0,
        no_log: true,
        no_render: render_out.is_none(),
        render_out: render_out.map(|p| p.to_path_buf()),
        render_rate: a.rate,
        render_frames: 2,
        render_every: a.seconds,
        bus: BusArgs {
            rig: format!("bench-render-{}", std::process::id()),
            ..Default::default()
        },
    };
    demo_launch(&demo)
}

fn phase_without_render(a: &BenchRenderArgs) -> Result<PhysicsPhase> {
    let file = rig_file(a, None);
    run_phase(a, &file, None)
}

fn phase_with_render(a: &BenchRenderArgs) -> Result<(PhysicsPhase, RenderSummary)> {
    let out = std::env::temp_dir().join(format!("rigsim-bench-render-{}", std::process::id()));
    let file = rig_file(a, Some(&out));
    let path = out.join(SUMMARY_FILE);
    let p = run_phase(a, &file, Some(&path));
    let summary = std::fs::read_to_string(&path);
    let _ = std::fs::remove_dir_all(&out);
    let p = p?;
    let text = summary.with_context(|| {
        format!(
            "{}: the render node wrote no summary (did it start? see its log above)",
            path.display()
        )
    })?;
    Ok((p, serde_json::from_str(&text)?))
}

fn run_phase(
    a: &BenchRenderArgs,
    file: &crate::launch::file::LaunchFile,
    render_summary: Option<&std::path::Path>,
) -> Result<PhysicsPhase> {
    let bus = BusArgs {
        rig: file.rig.clone(),
        listen: vec!["tcp/127.0.0.1:0".into()],
        ..Default::default()
    };
    let mut rig = Rig::start(file, &bus)?;
    let health = rig
        .hub
        .queue_on::<NodeHealth>(rig.hub.topics().health("physics"), 1000)?;
    // the first reports cover the nodes' start (building the world mesh, the GPU device)
    let settle = Instant::now() + Duration::from_secs(5);
    let until = settle + Duration::from_secs_f64(a.seconds);
    let (mut p50, mut p99, mut cost) = (Vec::new(), Vec::new(), Vec::new());
    let (mut first, mut last) = (None, None);
    while Instant::now() < until {
        rig.supervise_once();
        while let Some(h) = health.try_recv() {
            let Some(ls) = h.msg.loop_stats else { continue };
            if Instant::now() < settle {
                continue;
            }
            p50.push(ls.period_error_p50_us);
            p99.push(ls.period_error_p99_us);
            cost.push(ls.step_cost_p99_us);
            first.get_or_insert((ls.missed_ticks, ls.late_ticks));
            last = Some((ls.missed_ticks, ls.late_ticks));
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    // the render node stops after its last frame (at the phase's end) and writes its summary
    if let Some(path) = render_summary {
        let by = Instant::now() + Duration::from_secs(20);
        while Instant::now() < by && !path.exists() {
            rig.supervise_once();
            std::thread::sleep(Duration::from_millis(100));
        }
    }
    rig.stop();
    let (f, l) = (first.unwrap_or_default(), last.unwrap_or_default());
    Ok(PhysicsPhase {
        reports: p99.len(),
        period_error_p50_us: percentile(&p50, 50.0),
        period_error_p99_us: percentile(&p99, 50.0),
        period_error_worst_p99_us: p99.iter().cloned().fold(0.0, f64::max),
        step_cost_p99_us: percentile(&cost, 50.0),
        missed_ticks: l.0 - f.0,
        late_ticks: l.1 - f.1,
    })
}
