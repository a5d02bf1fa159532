//! The render node (`rigsim node render`): subscribes to the vehicle state, renders the driver's
//! view at the display rate from the newest state (extrapolated by its age and the display
//! latency: [`FramePlan`]), warps and blends it for each projector, and — headless — writes
//! frames as PNG files. The GPU work is [`Renderer`]'s; the geometry is the pure library's.
//!
//! Headless (`--headless --frames N --out DIR`, this machine and CI on Mesa's lavapipe): every
//! frame is rendered and read back; frame k is written as `frame-k-<projector>.png` (what each
//! projector shows), `frame-k-views.png` (the unwarped channel views side by side, the desk
//! preview) and `frame-k-eye.png` (the screen seen from the eye, reconstructed from the three
//! outputs); after N frames the node writes `render-summary.json` and stops. Windows (one
//! fullscreen window per projector, a desk preview window) are not built yet.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{bail, Context, Result};
use rigsim_bus::ticker::{loop_stats, percentile, Window};
use rigsim_bus::{mono_now_ns, BusArgs, Node, Ticker};
use rigsim_schemas::VehicleState;

use crate::calibration::Calibration;
use crate::frame_plan::FramePlan;
use crate::frames::{panorama, write_png};
use crate::gpu::Renderer;
use crate::reconstruct::eye_view;
use crate::scene::{world, CarGeometry, SKY_LINEAR};

/// Assumed display latency (ms): a projector's input lag, from the frame leaving the GPU to
/// light on the screen, is typically one to two frames at 60 Hz; 33 ms (two frames) until the
/// room's projectors are measured (a photodiode on the screen against the frame's timestamp).
pub const DEFAULT_DISPLAY_LATENCY_MS: f64 = 33.0;

#[derive(clap::Args, Debug, Clone)]
pub struct NodeArgs {
    /// The room's screen file (eye, screen, projectors).
    #[arg(long, value_name = "FILE", default_value = "rig/screen-f312-room.toml")]
    pub screen: PathBuf,
    /// Vehicle directory (its cockpit.toml: the eye point, nose and front wheels).
    #[arg(long, value_name = "DIR", default_value = "vehicles/f312")]
    pub vehicle: PathBuf,
    /// Track file (the road, kerbs, boards).
    #[arg(long, value_name = "FILE", default_value = "tracks/default.toml")]
    pub track: PathBuf,
    /// Display rate [Hz]: frames are rendered at most this often.
    #[arg(long, value_name = "HZ", default_value_t = 60.0)]
    pub rate: f64,
    /// The display's own latency [ms] the pose is extrapolated by (beside the state's age).
    #[arg(long, value_name = "MS", default_value_t = DEFAULT_DISPLAY_LATENCY_MS)]
    pub display_latency_ms: f64,
    /// Each channel's rendered view [px] (width, height); the warp samples it about once per
    /// projector pixel, so the projectors' resolution is enough.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "W,H",
        default_value = "1280,800"
    )]
    pub view_size: Vec<u32>,
    /// Render without windows (the only output so far): frames go to files.
    #[arg(long)]
    pub headless: bool,
    /// Headless: frames to write, then stop.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub frames: u32,
    /// Headless: seconds between written frames (rendering goes on in between at --rate; 0:
    /// consecutive frames).
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub every: f64,
    /// Headless: where the frames go.
    #[arg(long, value_name = "DIR", default_value = "frames")]
    pub out: PathBuf,
    #[command(flatten)]
    pub bus: BusArgs,
}

/// What the node did, written to `<out>/render-summary.json` when it stops (the demo prints it).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct RenderSummary {
    /// The GPU (or software driver) used.
    pub adapter: String,
    /// Frames rendered (written or not).
    pub frames_rendered: u64,
    /// Seconds from the first frame to the last.
    pub seconds: f64,
    /// Frames rendered per second.
    pub rate_hz: f64,
    /// Time of one whole frame (plan, views, warp, readback) [ms], p50 and p99.
    pub frame_ms_p50: f64,
    pub frame_ms_p99: f64,
    /// From a vehicle state's arrival to the end of the readback of the first frame that
    /// shows it [ms], p50 and p99 (the display's own latency comes on top).
    pub state_to_frame_ms_p50: f64,
    pub state_to_frame_ms_p99: f64,
    /// The files written, per frame: the projectors' outputs, the views, the eye's view.
    pub files: Vec<PathBuf>,
}

pub const SUMMARY_FILE: &str = "render-summary.json";

/// The render node's CPU niceness: below the rig's real-time nodes. Without a GPU, Mesa's
/// lavapipe draws on every core; at the default niceness it competed with the FFB node's loop
/// and the FFB watchdog tripped once in each of two demo runs (none without the render node).
/// Threads started later (lavapipe's, zenoh's) inherit it.
pub const RENDER_NICE: libc::c_int = 10;

pub fn run(args: NodeArgs) -> Result<()> {
    if !args.headless {
        bail!("only --headless rendering (frames to files) is built so far; fullscreen projector windows and --preview are not");
    }
    if !(args.rate > 0.0 && args.rate <= 1000.0) {
        bail!(
            "--rate {}: expected a display rate in Hz, above 0 and at most 1000",
            args.rate
        );
    }
    if !(0.0..=1000.0).contains(&args.display_latency_ms) {
        bail!(
            "--display-latency-ms {}: expected 0 to 1000 ms",
            args.display_latency_ms
        );
    }
    let [view_w, view_h] = args.view_size[..] else {
        bail!(
            "--view-size {:?}: expected W,H in pixels, e.g. 1280,800",
            args.view_size
        );
    };
    if !(16..=8192).contains(&view_w) || !(16..=8192).contains(&view_h) {
        bail!("--view-size {view_w},{view_h}: expected 16 to 8192 px each");
    }
    // SAFETY: setpriority on this thread (Linux: who = 0 is the calling thread); a failure
    // only leaves the niceness as it was.
    if unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, RENDER_NICE) } != 0 {
        tracing::warn!("render: could not lower the CPU priority (nice {RENDER_NICE})");
    }
    let room = crate::screen_file::load(&args.screen)?;
    let cal = Calibration::compute(&room).with_context(|| {
        format!(
            "{}: a projector lights no screen at all",
            args.screen.display()
        )
    })?;
    let car = CarGeometry::load(&args.vehicle)?;
    let track = rigsim_track::Track::load(&args.track)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.track.display()))?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    // a summary left from an earlier run would be read as this one's
    let _ = std::fs::remove_file(args.out.join(SUMMARY_FILE));

    let plan = FramePlan::new(&cal, car, args.display_latency_ms / 1000.0);
    let mut renderer =
        Renderer::new_headless(&cal, view_w, view_h).map_err(|e| anyhow::anyhow!("{e}"))?;
    renderer.set_sky(SKY_LINEAR.map(f64::from));
    let world_gpu = renderer.upload(&world(&track));
    let node = Node::start("render", &args.bus)?;
    let states = node.latest::<VehicleState>()?;
    tracing::info!(
        "render: {} channels of {view_w}×{view_h} on {}, {} Hz, display latency {} ms, frames to {}",
        cal.regions.len(),
        renderer.adapter_name(),
        args.rate,
        args.display_latency_ms,
        args.out.display()
    );

    let mut ticker = Ticker::new(
        Duration::from_secs_f64(1.0 / args.rate),
        Duration::from_micros(200),
    );
    let (mut period_err, mut cost) = (Window::new(600), Window::new(600));
    let (mut frame_ms, mut latency_ms) = (Vec::new(), Vec::new());
    let mut car_gpu = None;
    let mut last_state_tick: Option<(u64, i64)> = None;
    let (mut rendered, mut written) = (0u64, 0u32);
    let (mut first_ns, mut last_ns, mut next_write_ns) = (None, 0i64, 0i64);
    let mut files = Vec::new();
    let mut last_health = mono_now_ns();
    while node.running() && written < args.frames {
        let tick = ticker.wait();
        period_err.push(tick.period_error_us);
        let Some(s) = states.get() else {
            continue;
        };
        let start = mono_now_ns();
        let age_s = (start - s.received_mono_ns) as f64 / 1e9;
        let f = plan.plan(&s.msg, age_s);
        let car_mesh = car_gpu.get_or_insert_with(|| renderer.upload(&f.car_world));
        car_mesh.update(&renderer.gpu, &f.car_world);
        let outputs = renderer.frame(&[&world_gpu, car_mesh], &f.view_projections);
        let done = mono_now_ns();
        rendered += 1;
        first_ns.get_or_insert(start);
        last_ns = done;
        frame_ms.push((done - start) as f64 / 1e6);
        cost.push((done - start) as f64 / 1e3);
        // each state's arrival to the first frame that shows it
        let id = (s.msg.header.tick, s.received_mono_ns);
        if last_state_tick != Some(id) {
            latency_ms.push((done - s.received_mono_ns) as f64 / 1e6);
            last_state_tick = Some(id);
        }
        if done >= next_write_ns {
            files.extend(write_frame(
                &args.out, written, &renderer, &cal, &room, &outputs,
            )?);
            written += 1;
            next_write_ns = done + (args.every * 1e9) as i64;
        }
        if done - last_health > 1_000_000_000 {
            let mut stats = loop_stats(&period_err, &cost, 0, 0, age_s * 1e3);
            stats.period_us = 1e6 / args.rate;
            node.set_loop_stats(stats);
            last_health = done;
        }
    }
    let seconds = first_ns.map_or(0.0, |f| (last_ns - f) as f64 / 1e9);
    let p = |v: &[f64], q: f64| percentile(v, q);
    let summary = RenderSummary {
        adapter: renderer.adapter_name(),
        frames_rendered: rendered,
        seconds,
        rate_hz: if seconds > 0.0 {
            (rendered.saturating_sub(1)) as f64 / seconds
        } else {
            0.0
        },
        frame_ms_p50: p(&frame_ms, 50.0),
        frame_ms_p99: p(&frame_ms, 99.0),
        state_to_frame_ms_p50: p(&latency_ms, 50.0),
        state_to_frame_ms_p99: p(&latency_ms, 99.0),
        files,
    };
    let path = args.out.join(SUMMARY_FILE);
    let tmp = args.out.join(format!("{SUMMARY_FILE}.tmp"));
    std::fs::write(&tmp, serde_json::to_string_pretty(&summary)?)
        .with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, &path).with_context(|| format!("writing {}", path.display()))?;
    tracing::info!(
        "render: {} frames in {:.1} s ({:.1} Hz, frame p50 {:.0} ms), {} written; {}",
        rendered,
        seconds,
        summary.rate_hz,
        summary.frame_ms_p50,
        written,
        path.display()
    );
    Ok(())
}

/// Writes frame `k`: each projector's output, the views side by side, and the screen seen
/// from the eye (reconstructed from the outputs). Returns the files.
fn write_frame(
    out: &Path,
    k: u32,
    renderer: &Renderer,
    cal: &Calibration,
    room: &crate::room::Room,
    outputs: &[crate::image::Image],
) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let mut put = |name: String, image: &crate::image::Image| -> Result<()> {
        let path = out.join(name);
        write_png(image, &path).with_context(|| format!("writing {}", path.display()))?;
        files.push(path);
        Ok(())
    };
    for (region, image) in cal.regions.iter().zip(outputs) {
        put(format!("frame-{k}-{}.png", region.id), image)?;
    }
    put(
        format!("frame-{k}-views.png"),
        &panorama(&renderer.read_views()),
    )?;
    put(
        format!("frame-{k}-eye.png"),
        &eye_view(cal, room, outputs, cal.gamma, 1600, 400),
    )?;
    Ok(files)
}
