//! The render node (`rigsim node render`): subscribes to the vehicle state, renders the driver's
//! view at the display rate from the newest state (extrapolated by its age and the display
//! latency: [`FramePlan`]), warps and blends it for each projector, and shows it — in windows
//! or, headless, as PNG files. The GPU work is [`Renderer`]'s; the geometry is the pure
//! library's.
//!
//! Windows (the render PC, `rigsim node render`): one borderless fullscreen window per
//! projector of the screen file, each on its own monitor (by default the monitors left to right
//! in the screen file's order; `--outputs left=DP-1,centre=DP-2,right=HDMI-1` names them); a
//! monitor whose mode is not the projector's resolution is refused. Frames are presented with
//! vsync (wgpu's Fifo), so the display rate is the monitors', `--rate` at most. `--preview`
//! adds the desk preview, an ordinary window with the unwarped channel views side by side;
//! `--preview --no-projectors` opens only that (a desk without the projectors). Closing a
//! window, SIGINT or SIGTERM stops the node; it then writes `<out>/render-summary.json`.
//!
//! Headless (`--headless --frames N --out DIR`, this machine and CI on Mesa's lavapipe): every
//! frame is rendered and read back; frame k is written as `frame-k-<projector>.png` (what each
//! projector shows), `frame-k-views.png` (the unwarped channel views side by side, the desk
//! preview) and `frame-k-eye.png` (the screen seen from the eye, reconstructed from the three
//! outputs); after N frames the node writes `render-summary.json` and stops.

mod headless;
mod stats;
mod windowed;

use std::path::PathBuf;

use anyhow::{bail, Context, Result};

use crate::calibration::Calibration;
use crate::frame_plan::FramePlan;
use crate::room::Room;
use crate::scene::CarGeometry;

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
    /// Display rate [Hz]: frames are rendered at most this often (in windows, vsync also
    /// holds them to the monitors' rate).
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
    /// Render without windows: frames go to files (see --frames, --every, --out).
    #[arg(long)]
    pub headless: bool,
    /// Windows: which monitor shows which projector, PROJECTOR=MONITOR pairs with the screen
    /// file's projector names and the monitors' RandR names (`xrandr --listmonitors`), e.g.
    /// left=DP-1,centre=DP-2,right=HDMI-1. Default: the monitors left to right, in the screen
    /// file's order.
    #[arg(long, value_name = "P=M,...")]
    pub outputs: Option<String>,
    /// Windows: also open the desk preview, an ordinary window with the unwarped channel views
    /// side by side.
    #[arg(long)]
    pub preview: bool,
    /// Windows: no projector windows, only the desk preview (with --preview).
    #[arg(long)]
    pub no_projectors: bool,
    /// Headless: frames to write, then stop.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub frames: u32,
    /// Headless: seconds between written frames (rendering goes on in between at --rate; 0:
    /// consecutive frames).
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub every: f64,
    /// Where the frames (headless) and the summary (both) go.
    #[arg(long, value_name = "DIR", default_value = "frames")]
    pub out: PathBuf,
    #[command(flatten)]
    pub bus: rigsim_bus::BusArgs,
}

/// What the node did, written to `<out>/render-summary.json` when it stops (the demo prints it).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct RenderSummary {
    /// The GPU (or software driver) used.
    pub adapter: String,
    /// Frames rendered (written or shown, or not).
    pub frames_rendered: u64,
    /// Seconds from the first frame to the last.
    pub seconds: f64,
    /// Frames rendered per second.
    pub rate_hz: f64,
    /// Time of one whole frame [ms], p50 and p99: headless plan, views, warp, readback;
    /// windows plan, views, warp, and the frames' acquisition and presentation (which wait
    /// for vsync when the swapchain is full).
    pub frame_ms_p50: f64,
    pub frame_ms_p99: f64,
    /// From a vehicle state's arrival to the end of the first frame that shows it [ms], p50
    /// and p99: headless the end of its readback, windows its present call (scan-out and the
    /// display's own latency come on top).
    pub state_to_frame_ms_p50: f64,
    pub state_to_frame_ms_p99: f64,
    /// The files written, per frame: the projectors' outputs, the views, the eye's view
    /// (headless; none with windows).
    pub files: Vec<PathBuf>,
    /// The windows shown (none headless).
    #[serde(default)]
    pub windows: Vec<WindowSummary>,
    /// Windows: frames a window skipped (its surface timed out, was occluded, lost or
    /// outdated and reconfigured).
    #[serde(default)]
    pub frames_skipped: u64,
}

/// One window: where it was and what it showed.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct WindowSummary {
    /// The projector's name, or "preview".
    pub shows: String,
    /// The monitor it was placed on (projector windows).
    pub monitor: Option<String>,
    /// The window's inner area on the desktop [px] as winit last reported it.
    pub x: i32,
    pub y: i32,
    pub width: u32,
    pub height: u32,
    /// The surface's format, e.g. "Bgra8Unorm".
    pub format: String,
}

pub const SUMMARY_FILE: &str = "render-summary.json";

/// The render node's CPU niceness: below the rig's real-time nodes. Without a GPU, Mesa's
/// lavapipe draws on every core; at the default niceness it competed with the FFB node's loop
/// and the FFB watchdog tripped once in each of two demo runs (none without the render node).
/// Threads started later (lavapipe's, zenoh's) inherit it.
pub const RENDER_NICE: libc::c_int = 10;

/// What both outputs render from: the room, its calibration, the frame planner and the track.
pub(crate) struct Setup {
    pub room: Room,
    pub cal: Calibration,
    pub plan: FramePlan,
    pub track: rigsim_track::Track,
    pub view_w: u32,
    pub view_h: u32,
}

pub fn run(args: NodeArgs) -> Result<()> {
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
    if args.headless && (args.preview || args.no_projectors || args.outputs.is_some()) {
        bail!(
            "--preview, --no-projectors and --outputs are for windows: drop --headless (headless, \
             the preview is written as frame-K-views.png)"
        );
    }
    if args.no_projectors && !args.preview {
        bail!("--no-projectors opens no window at all: add --preview (the desk preview)");
    }
    if args.no_projectors && args.outputs.is_some() {
        bail!("--outputs places projector windows: it cannot go with --no-projectors");
    }
    let outputs = args
        .outputs
        .as_deref()
        .map(crate::window::parse_outputs)
        .transpose()
        .map_err(anyhow::Error::msg)?;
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
    let setup = Setup {
        room,
        cal,
        plan,
        track,
        view_w,
        view_h,
    };
    let summary = if args.headless {
        headless::run(&args, &setup)?
    } else {
        windowed::run(&args, setup, outputs)?
    };
    write_summary(&args.out, &summary)
}

/// Writes the summary atomically (a reader never sees half of it).
fn write_summary(out: &std::path::Path, summary: &RenderSummary) -> Result<()> {
    let path = out.join(SUMMARY_FILE);
    let tmp = out.join(format!("{SUMMARY_FILE}.tmp"));
    std::fs::write(&tmp, serde_json::to_string_pretty(summary)?)
        .with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, &path).with_context(|| format!("writing {}", path.display()))?;
    tracing::info!(
        "render: {} frames in {:.1} s ({:.1} Hz, frame p50 {:.0} ms), {} files, {} windows; {}",
        summary.frames_rendered,
        summary.seconds,
        summary.rate_hz,
        summary.frame_ms_p50,
        summary.files.len(),
        summary.windows.len(),
        path.display()
    );
    Ok(())
}
