//! Windows: one borderless fullscreen window per projector on its monitor, and the desk
//! preview, driven by winit's event loop on the main thread.
//!
//! Each frame: the views and the warp are recorded once; each projector's output is drawn 1:1
//! into its window's surface texture, the views scaled into the preview's; one submission, then
//! every texture presented. Surfaces present with Fifo (vsync), so a full swapchain holds the
//! loop to the monitors' rate; the ticker holds it to `--rate` at most.

use std::sync::Arc;
use std::time::Duration;

use anyhow::{anyhow, Result};
use rigsim_bus::{mono_now_ns, Latest, Node, Ticker};
use rigsim_schemas::VehicleState;
use winit::application::ApplicationHandler;
use winit::dpi::{LogicalSize, PhysicalPosition, PhysicalSize};
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Fullscreen, Window, WindowAttributes, WindowId};

use super::stats::Stats;
use super::{NodeArgs, RenderSummary, Setup, WindowSummary};
use crate::gpu::{vulkan_instance, Gpu, GpuMesh, Renderer};
use crate::scene::{world, SKY_LINEAR};
use crate::window::{self, monitors, Acquired, Blit, Explicit, Rect, WindowSurface};

/// Runs the windows until one is closed or the node is told to stop.
pub(super) fn run(
    args: &NodeArgs,
    setup: Setup,
    outputs: Option<Explicit>,
) -> Result<RenderSummary> {
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow!(
            "no window system for the render node's windows ({e}): run it in the render PC's X \
             session (DISPLAY set, e.g. DISPLAY=:0), or use --headless"
        )
    })?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let node = Node::start("render", &args.bus)?;
    let states = node.latest::<VehicleState>()?;
    let mut app = App {
        args: args.clone(),
        setup,
        outputs,
        node,
        states,
        ticker: Ticker::new(
            Duration::from_secs_f64(1.0 / args.rate),
            Duration::from_micros(200),
        ),
        stats: Stats::new(args.rate),
        live: None,
        error: None,
        skipped: 0,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| anyhow!("window event loop: {e}"))?;
    if let Some(e) = app.error {
        return Err(e);
    }
    let Some(live) = app.live else {
        return Err(anyhow!("the windows were never opened"));
    };
    let mut summary = app.stats.summary(live.renderer.adapter_name());
    summary.frames_skipped = app.skipped;
    summary.windows = live.windows.iter().map(|w| w.summary()).collect();
    Ok(summary)
}

struct App {
    args: NodeArgs,
    setup: Setup,
    outputs: Option<Explicit>,
    node: Node,
    states: Latest<VehicleState>,
    ticker: Ticker,
    stats: Stats,
    /// Everything made once the event loop runs (windows need it).
    live: Option<Live>,
    /// Why the node stopped, if it failed.
    error: Option<anyhow::Error>,
    skipped: u64,
}

/// The windows, their surfaces, and the renderer on a device that presents to them.
struct Live {
    renderer: Renderer,
    world: GpuMesh,
    car: Option<GpuMesh>,
    windows: Vec<Shown>,
}

/// One window and what it shows.
struct Shown {
    surface: WindowSurface,
    blit: Blit,
    what: Shows,
    monitor: Option<String>,
}

/// A projector window's projector (its index in the calibration) and monitor name.
type Placed = (usize, String);

enum Shows {
    /// A projector's output, 1:1 from the top left.
    Projector {
        name: String,
        source: window::blit::Source,
        width: u32,
        height: u32,
    },
    /// The channel views side by side, scaled to the window.
    Preview { sources: Vec<window::blit::Source> },
}

impl Shown {
    fn summary(&self) -> WindowSummary {
        let w = &self.surface.window;
        let pos = w.inner_position().unwrap_or_default();
        let size = w.inner_size();
        WindowSummary {
            shows: match &self.what {
                Shows::Projector { name, .. } => name.clone(),
                Shows::Preview { .. } => "preview".into(),
            },
            monitor: self.monitor.clone(),
            x: pos.x,
            y: pos.y,
            width: size.width,
            height: size.height,
            format: format!("{:?}", self.surface.view_format),
        }
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.live.is_some() || self.error.is_some() {
            return;
        }
        match self.open(event_loop) {
            Ok(live) => self.live = Some(live),
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested | WindowEvent::Destroyed => {
                tracing::info!("render: a window was closed; stopping");
                event_loop.exit();
            }
            WindowEvent::Resized(size) => {
                if let Some(live) = &mut self.live {
                    let gpu = &live.renderer.gpu;
                    for w in &mut live.windows {
                        if w.surface.window.id() == id {
                            w.surface.resize(gpu, size.width, size.height);
                        }
                    }
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if !self.node.running() {
            event_loop.exit();
            return;
        }
        self.frame();
    }
}

impl App {
    /// Places the projector windows (and the preview), opens the device on them, uploads the
    /// world.
    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<Live> {
        let cal = &self.setup.cal;
        let mut windows: Vec<(Arc<Window>, Option<Placed>)> = Vec::new();
        if !self.args.no_projectors {
            let found = monitors::list(event_loop);
            let infos: Vec<_> = found.iter().map(|(m, _)| m.clone()).collect();
            let projectors: Vec<_> = cal
                .regions
                .iter()
                .map(|r| window::Projector {
                    name: r.id.clone(),
                    width: r.width,
                    height: r.height,
                })
                .collect();
            let chosen = window::assign(&projectors, &infos, self.outputs.as_ref())?;
            for (k, &i) in chosen.iter().enumerate() {
                let (m, handle) = &found[i];
                let attrs = WindowAttributes::default()
                    .with_title(format!("rigsim render: {}", cal.regions[k].id))
                    .with_decorations(false)
                    .with_resizable(false)
                    .with_position(PhysicalPosition::new(m.x, m.y))
                    .with_inner_size(PhysicalSize::new(m.width, m.height))
                    // A window manager makes it fullscreen on that monitor; without one
                    // (a bare X server) the position and size above already do.
                    .with_fullscreen(Some(Fullscreen::Borderless(Some(handle.clone()))));
                let w = event_loop
                    .create_window(attrs)
                    .map_err(|e| anyhow!("opening the window for {}: {e}", cal.regions[k].id))?;
                w.set_cursor_visible(false);
                tracing::info!("render: projector {} on monitor {m}", cal.regions[k].id);
                windows.push((Arc::new(w), Some((k, m.name.clone()))));
            }
        }
        if self.args.preview {
            let n = cal.regions.len() as f64;
            let aspect = n * f64::from(self.setup.view_w) / f64::from(self.setup.view_h);
            let attrs = WindowAttributes::default()
                .with_title("rigsim render: preview (the channel views, unwarped)")
                .with_resizable(true)
                .with_inner_size(LogicalSize::new(1200.0, (1200.0 / aspect).round()));
            let w = event_loop
                .create_window(attrs)
                .map_err(|e| anyhow!("opening the preview window: {e}"))?;
            windows.push((Arc::new(w), None));
        }

        let instance = vulkan_instance();
        let mut surfaces = Vec::new();
        for (w, _) in &windows {
            surfaces.push(
                instance
                    .create_surface(w.clone())
                    .map_err(|e| anyhow!("a Vulkan surface on the window: {e}"))?,
            );
        }
        let first = surfaces
            .first()
            .ok_or_else(|| anyhow!("no window to render into"))?;
        let gpu = Gpu::for_surface(&instance, first).map_err(|e| anyhow!("{e}"))?;
        let mut renderer = Renderer::with_gpu(gpu, cal, self.setup.view_w, self.setup.view_h);
        renderer.set_sky(SKY_LINEAR.map(f64::from));
        let world = renderer.upload(&world(&self.setup.track));

        let mut shown = Vec::new();
        for ((w, projector), surface) in windows.into_iter().zip(surfaces) {
            let surface =
                WindowSurface::new(&renderer.gpu, surface, w).map_err(anyhow::Error::msg)?;
            let device = &renderer.gpu.device;
            let blit = Blit::new(device, surface.view_format);
            let (what, monitor) = match projector {
                Some((k, monitor)) => {
                    let r = &cal.regions[k];
                    let size = surface.size();
                    if size != (r.width, r.height) {
                        tracing::warn!(
                            "render: projector {}'s window is {}×{}, its output {}×{} \
                             (the window manager did not make it fullscreen on {monitor}?)",
                            r.id,
                            size.0,
                            size.1,
                            r.width,
                            r.height
                        );
                    }
                    let out = renderer.output_textures()[k];
                    (
                        Shows::Projector {
                            name: r.id.clone(),
                            source: blit.source(device, out, true),
                            width: r.width,
                            height: r.height,
                        },
                        Some(monitor),
                    )
                }
                None => {
                    let sources = renderer
                        .view_textures()
                        .into_iter()
                        .map(|t| blit.source(device, t, false))
                        .collect();
                    (Shows::Preview { sources }, None)
                }
            };
            shown.push(Shown {
                surface,
                blit,
                what,
                monitor,
            });
        }
        tracing::info!(
            "render: {} windows ({} projectors{}) on {}, {} Hz at most (vsync), display latency \
             {} ms, summary to {}",
            shown.len(),
            if self.args.no_projectors {
                0
            } else {
                cal.regions.len()
            },
            if self.args.preview {
                " and the preview"
            } else {
                ""
            },
            renderer.adapter_name(),
            self.args.rate,
            self.args.display_latency_ms,
            self.args.out.display()
        );
        Ok(Live {
            renderer,
            world,
            car: None,
            windows: shown,
        })
    }

    /// One frame of the newest state into every window (none before the first state).
    fn frame(&mut self) {
        let Some(live) = &mut self.live else {
            return;
        };
        let tick = self.ticker.wait();
        self.stats.tick(tick.period_error_us);
        let Some(state) = self.states.get() else {
            return;
        };
        let start = mono_now_ns();
        let age_s = (start - state.received_mono_ns) as f64 / 1e9;
        let f = self.setup.plan.plan(&state.msg, age_s);
        let renderer = &live.renderer;
        let car = live
            .car
            .get_or_insert_with(|| renderer.upload(&f.car_world));
        car.update(&renderer.gpu, &f.car_world);
        let mut encoder = renderer.encoder();
        renderer.record_frame(&mut encoder, &[&live.world, car], &f.view_projections);
        let mut frames = Vec::new();
        for w in &mut live.windows {
            let (texture, view) = match w.surface.acquire(&renderer.gpu) {
                Acquired::Frame(t, v) => (t, v),
                Acquired::Skip(why) => {
                    self.skipped += 1;
                    tracing::debug!("render: a window skipped a frame ({why})");
                    continue;
                }
            };
            let size = w.surface.size();
            match &w.what {
                Shows::Projector {
                    source,
                    width,
                    height,
                    ..
                } => {
                    let rect = Rect {
                        x: 0.0,
                        y: 0.0,
                        width: *width as f32,
                        height: *height as f32,
                    };
                    w.blit.draw(&mut encoder, &view, size, &[(source, rect)]);
                }
                Shows::Preview { sources } => {
                    let rects = window::panorama_layout(
                        sources.len() as u32,
                        self.setup.view_w,
                        self.setup.view_h,
                        size,
                    );
                    let pairs: Vec<_> = sources.iter().zip(rects).collect();
                    w.blit.draw(&mut encoder, &view, size, &pairs);
                }
            }
            frames.push((texture, w.surface.window.clone()));
        }
        renderer.gpu.queue.submit([encoder.finish()]);
        for (texture, window) in frames {
            window.pre_present_notify();
            renderer.gpu.queue.present(texture);
        }
        let done = mono_now_ns();
        self.stats.frame(&self.node, &state, start, done);
    }
}
