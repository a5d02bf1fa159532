//! Render timings for `rigsim bench render` (issue 20 §3): the CPU reference warp for all
//! projectors, and with feature `gpu` the GPU warp pass and a whole frame. Figures only; nothing
//! here judges them.

use std::fmt;
use std::time::{Duration, Instant};

use nalgebra::Matrix4;
use rigsim_schemas::VehicleState;
use rigsim_track::Track;

use crate::calibration::Calibration;
use crate::frame_plan::FramePlan;
use crate::image::Image;
use crate::scene::{world, Mesh, Vertex};
use crate::warp_pass::CpuWarp;

/// A test card in clip space (draw it with the identity matrix): `nx × ny` cells over the
/// whole view, each its own quad with a different colour at each corner (gradients inside,
/// sharp steps between cells), colours from a fixed integer hash. Depth 0.5.
pub fn test_card(nx: u32, ny: u32) -> Mesh {
    let mut mesh = Mesh::default();
    let colour = |i: u32| {
        let h = i.wrapping_mul(2_654_435_761).rotate_left(13) ^ 0x9e37_79b9;
        let c = |s: u32| ((h >> s) & 0xff) as f32 / 255.0;
        [c(0), c(8), c(16)]
    };
    let x = |i: u32| -1.0 + 2.0 * i as f32 / nx as f32;
    let y = |j: u32| -1.0 + 2.0 * j as f32 / ny as f32;
    for j in 0..ny {
        for i in 0..nx {
            let base = mesh.vertices.len() as u32;
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            for (k, (a, b)) in corners.into_iter().enumerate() {
                mesh.vertices.push(Vertex {
                    position: [x(a), y(b), 0.5],
                    colour: colour((j * nx + i) * 4 + k as u32),
                });
            }
            mesh.indices
                .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    mesh
}

/// What the bench's frames draw: a static world, a per-frame mesh (rewritten every frame, as
/// the car is) and each channel's clip ← world matrix.
#[derive(Debug, Clone)]
pub struct BenchScene {
    /// e.g. "tracks/default.toml at rest 25 m before the line".
    pub what: String,
    pub world: Mesh,
    pub car: Mesh,
    pub view_projections: Vec<Matrix4<f32>>,
}

impl BenchScene {
    /// The track's world and the car from the driver's eye, at rest on the centreline
    /// `before_m` before the start line (CG 0.3 m above the road, level).
    pub fn track(track: &Track, plan: &FramePlan, before_m: f64, what: &str) -> BenchScene {
        let frame = plan.plan(&state_before_line(track, before_m), 0.0);
        BenchScene {
            what: what.into(),
            world: world(track),
            car: frame.car_world,
            view_projections: frame.view_projections,
        }
    }

    /// No track: [`test_card`] in clip space (identity matrices) for `channels` channels.
    pub fn test_card(channels: usize) -> BenchScene {
        BenchScene {
            what: "test card".into(),
            world: test_card(32, 20),
            car: test_card(4, 2),
            view_projections: vec![Matrix4::identity(); channels],
        }
    }
}

/// A car at rest on the centreline `before_m` before the start line, level, heading along the
/// track, CG 0.3 m above the road (about the F312's).
pub fn state_before_line(track: &Track, before_m: f64) -> VehicleState {
    let s = track.wrap_s(-before_m);
    let (x, y, heading) = track.point_at(s, 0.0);
    VehicleState {
        position_m: [x, y, track.elevation_at(s) + 0.3],
        orientation_rad: [0.0, 0.0, heading],
        lap_distance_m: s,
        ..Default::default()
    }
}

/// Median and fastest of a set of timings, and the CPU time the process spent per round.
#[derive(Debug, Clone, Copy)]
pub struct Timing {
    pub median: Duration,
    pub min: Duration,
    /// CPU time of all the process's threads (ours, rayon's, lavapipe's) per round, user +
    /// system: the work itself, which other programs on a shared machine do not inflate as
    /// they do the wall time. `None` where `/proc/self/stat` is not readable.
    pub cpu_per_round: Option<Duration>,
}

impl Timing {
    /// Runs `f` `rounds` times (after one untimed warm-up).
    pub fn measure(rounds: usize, mut f: impl FnMut()) -> Timing {
        f();
        let rounds = rounds.max(1);
        let cpu0 = process_cpu_s();
        let mut t: Vec<Duration> = (0..rounds)
            .map(|_| {
                let s = Instant::now();
                f();
                s.elapsed()
            })
            .collect();
        let cpu_per_round = match (cpu0, process_cpu_s()) {
            (Some(a), Some(b)) => Some(Duration::from_secs_f64((b - a) / rounds as f64)),
            _ => None,
        };
        t.sort();
        Timing {
            median: t[t.len() / 2],
            min: t[0],
            cpu_per_round,
        }
    }
}

/// User + system CPU time of this process (s), from `/proc/self/stat` (fields 14 and 15, in
/// clock ticks of 1/100 s, Linux's `USER_HZ` on every common architecture).
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) is in parentheses and may hold spaces: count after it.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i)?.parse::<f64>().ok();
    // rest starts at field 3, so field 14 is index 11.
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

impl fmt::Display for Timing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "median {:.2} ms (min {:.2} ms)",
            self.median.as_secs_f64() * 1e3,
            self.min.as_secs_f64() * 1e3
        )?;
        if let Some(c) = self.cpu_per_round {
            write!(f, ", CPU time {:.1} ms a round", c.as_secs_f64() * 1e3)?;
        }
        Ok(())
    }
}

/// The figures of one run.
#[derive(Debug, Clone)]
pub struct RenderBench {
    /// What the GPU frames drew, with its triangle count.
    pub scene: String,
    /// Projectors × their resolution, e.g. "3 × 1280 × 800".
    pub outputs: String,
    /// Channel view resolution (px).
    pub view: (u32, u32),
    /// rayon's threads for the CPU pass.
    pub threads: usize,
    /// CPU reference warp and blend, all projectors.
    pub cpu_warp: Timing,
    /// The GPU figures, or why there are none.
    pub gpu: Result<GpuBench, String>,
}

/// GPU figures.
#[derive(Debug, Clone)]
pub struct GpuBench {
    pub adapter: String,
    /// The warp pass for all projectors, submitted and waited for, no readback.
    pub warp: Timing,
    /// The warp pass with the projectors' outputs read back.
    pub warp_readback: Timing,
    /// A whole frame: a per-frame mesh rewritten, all views drawn, warp, readback.
    pub frame: Timing,
}

impl fmt::Display for RenderBench {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "outputs {}, views {} × {} px, scene {}",
            self.outputs, self.view.0, self.view.1, self.scene
        )?;
        writeln!(
            f,
            "CPU warp+blend, all outputs ({} threads): {}",
            self.threads, self.cpu_warp
        )?;
        match &self.gpu {
            Ok(g) => {
                writeln!(f, "GPU adapter: {}", g.adapter)?;
                writeln!(f, "GPU warp pass, all outputs: {}", g.warp)?;
                writeln!(f, "GPU warp pass + readback: {}", g.warp_readback)?;
                write!(f, "GPU whole frame (views + warp + readback): {}", g.frame)
            }
            Err(e) => write!(f, "GPU: none ({e})"),
        }
    }
}

/// Times the passes for `calibration` with channel views of `view_w × view_h`, `rounds` times
/// each. The CPU pass warps a synthetic view (its time does not depend on the content); the
/// GPU frames draw `scene`.
pub fn run(
    calibration: &Calibration,
    scene: &BenchScene,
    view_w: u32,
    view_h: u32,
    rounds: usize,
) -> RenderBench {
    let view = gradient(view_w, view_h);
    // Into images kept between frames, as a frame loop would.
    let mut outs: Vec<Image> = calibration
        .regions
        .iter()
        .map(|r| Image::black(r.width, r.height))
        .collect();
    // Prepared once (the maps are static), applied every frame.
    let warps: Vec<CpuWarp> = calibration
        .regions
        .iter()
        .map(|r| CpuWarp::new(r, calibration.bit_depth, calibration.gamma, view_w, view_h))
        .collect();
    let cpu_warp = Timing::measure(rounds, || {
        for (w, out) in warps.iter().zip(&mut outs) {
            w.apply(&view, out);
        }
        std::hint::black_box(&outs);
    });
    let r0 = &calibration.regions[0];
    RenderBench {
        scene: format!(
            "{} ({} + {} triangles)",
            scene.what,
            scene.world.triangles(),
            scene.car.triangles()
        ),
        outputs: format!(
            "{} × {} × {}",
            calibration.regions.len(),
            r0.width,
            r0.height
        ),
        view: (view_w, view_h),
        threads: rayon::current_num_threads(),
        cpu_warp,
        gpu: gpu_bench(calibration, scene, view_w, view_h, rounds),
    }
}

#[cfg(feature = "gpu")]
fn gpu_bench(
    calibration: &Calibration,
    scene: &BenchScene,
    view_w: u32,
    view_h: u32,
    rounds: usize,
) -> Result<GpuBench, String> {
    let mut renderer = crate::gpu::Renderer::new_headless(calibration, view_w, view_h)
        .map_err(|e| e.to_string())?;
    renderer.set_sky(crate::scene::SKY_LINEAR.map(f64::from));
    let world = renderer.upload(&scene.world);
    let mut car = renderer.upload(&scene.car);
    let vps = &scene.view_projections;
    renderer.render_views(&[&world, &car], vps);
    let warp = Timing::measure(rounds, || renderer.warp_no_readback());
    let warp_readback = Timing::measure(rounds, || {
        std::hint::black_box(renderer.warp());
    });
    let frame = Timing::measure(rounds, || {
        car.update(&renderer.gpu, &scene.car);
        std::hint::black_box(renderer.frame(&[&world, &car], vps));
    });
    Ok(GpuBench {
        adapter: renderer.adapter_name(),
        warp,
        warp_readback,
        frame,
    })
}

#[cfg(not(feature = "gpu"))]
fn gpu_bench(
    _: &Calibration,
    _: &BenchScene,
    _: u32,
    _: u32,
    _: usize,
) -> Result<GpuBench, String> {
    Err("built without feature `gpu`".into())
}

/// A smooth colour ramp, `w × h`.
fn gradient(w: u32, h: u32) -> Image {
    let mut im = Image::black(w, h);
    for (i, px) in im.rgba8.chunks_exact_mut(4).enumerate() {
        let (x, y) = (i as u32 % w, i as u32 / w);
        px[0] = (x * 255 / w.max(1)) as u8;
        px[1] = (y * 255 / h.max(1)) as u8;
        px[2] = ((x + y) % 256) as u8;
    }
    im
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_busy_loop_shows_its_cpu_time() {
        // 30 rounds of 20 ms of spinning: about 20 ms of CPU time a round on an idle machine.
        // Only "more than none" is asserted: the figure counts every thread of the process
        // (other tests run beside this one) and a loaded machine gives the spinning thread
        // less than its wall time; at even a tenth of a core, 600 ms of spinning is 6 ticks.
        let t = Timing::measure(30, || {
            let s = Instant::now();
            while s.elapsed() < Duration::from_millis(20) {
                std::hint::spin_loop();
            }
        });
        let cpu = t.cpu_per_round.expect("/proc/self/stat parsed");
        println!("CPU time a round: {cpu:?}");
        assert!(cpu > Duration::ZERO);
        assert!(t.min >= Duration::from_millis(20));
    }
}
