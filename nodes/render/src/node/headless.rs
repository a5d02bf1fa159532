//! Headless: every frame rendered and read back, some written as PNG files (this machine and
//! CI, on Mesa's lavapipe).

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result};
use rigsim_bus::{mono_now_ns, Node, Ticker};
use rigsim_schemas::VehicleState;

use super::stats::Stats;
use super::{NodeArgs, RenderSummary, Setup};
use crate::calibration::Calibration;
use crate::frames::{panorama, write_png};
use crate::gpu::Renderer;
use crate::reconstruct::eye_view;
use crate::scene::{world, SKY_LINEAR};

/// Renders until `--frames` frames were written (or a signal), `--every` seconds apart.
pub(super) fn run(args: &NodeArgs, s: &Setup) -> Result<RenderSummary> {
    let mut renderer =
        Renderer::new_headless(&s.cal, s.view_w, s.view_h).map_err(|e| anyhow::anyhow!("{e}"))?;
    renderer.set_sky(SKY_LINEAR.map(f64::from));
    let world_gpu = renderer.upload(&world(&s.track));
    let node = Node::start("render", &args.bus)?;
    let states = node.latest::<VehicleState>()?;
    tracing::info!(
        "render: {} channels of {}×{} on {}, {} Hz, display latency {} ms, frames to {}",
        s.cal.regions.len(),
        s.view_w,
        s.view_h,
        renderer.adapter_name(),
        args.rate,
        args.display_latency_ms,
        args.out.display()
    );

    let mut ticker = Ticker::new(
        Duration::from_secs_f64(1.0 / args.rate),
        Duration::from_micros(200),
    );
    let mut stats = Stats::new(args.rate);
    let mut car_gpu = None;
    let (mut written, mut next_write_ns) = (0u32, 0i64);
    let mut files = Vec::new();
    while node.running() && written < args.frames {
        let tick = ticker.wait();
        stats.tick(tick.period_error_us);
        let Some(state) = states.get() else {
            continue;
        };
        let start = mono_now_ns();
        let age_s = (start - state.received_mono_ns) as f64 / 1e9;
        let f = s.plan.plan(&state.msg, age_s);
        let car_mesh = car_gpu.get_or_insert_with(|| renderer.upload(&f.car_world));
        car_mesh.update(&renderer.gpu, &f.car_world);
        let outputs = renderer.frame(&[&world_gpu, car_mesh], &f.view_projections);
        let done = mono_now_ns();
        stats.frame(&node, &state, start, done);
        if done >= next_write_ns {
            files.extend(write_frame(
                &args.out, written, &renderer, &s.cal, &s.room, &outputs,
            )?);
            written += 1;
            next_write_ns = done + (args.every * 1e9) as i64;
        }
    }
    let mut summary = stats.summary(renderer.adapter_name());
    summary.files = files;
    Ok(summary)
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
