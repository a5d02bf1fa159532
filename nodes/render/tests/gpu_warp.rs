//! The warp-and-blend pass on the GPU against the CPU reference (issue 20 §3): the same
//! rendered views through both, over all three projectors of the thesis room.
//! Needs a Vulkan adapter (lavapipe in CI: `apt-get install mesa-vulkan-drivers`).
#![cfg(feature = "gpu")]

mod common;

use std::time::Instant;

use nalgebra::Matrix4;
use rigsim_render::gpu::Renderer;
use rigsim_render::scene::{Mesh, Vertex};
use rigsim_render::warp_pass::warp_blend_cpu;
use rigsim_render::Calibration;

/// A test card in clip space (drawn with the identity matrix): 32 × 20 cells, each its own
/// quad with a different colour at each corner (smooth gradients inside, sharp steps between
/// cells), so the sampler is checked on both. Colours from a fixed integer hash.
fn test_card() -> Mesh {
    let (nx, ny) = (32, 20);
    let mut mesh = Mesh::default();
    let colour = |i: u32| {
        let h = i.wrapping_mul(2_654_435_761).rotate_left(13) ^ 0x9e37_79b9;
        let c = |s: u32| ((h >> s) & 0xff) as f32 / 255.0;
        [c(0), c(8), c(16)]
    };
    for j in 0..ny {
        for i in 0..nx {
            let x = |i: u32| -1.0 + 2.0 * i as f32 / nx as f32;
            let y = |j: u32| -1.0 + 2.0 * j as f32 / ny as f32;
            let base = mesh.vertices.len() as u32;
            for (k, (a, b)) in [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
                .into_iter()
                .enumerate()
            {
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

#[test]
fn gpu_warp_matches_the_cpu_reference_within_one_lsb_mean_and_four_max() {
    let t = Instant::now();
    let cal = Calibration::compute(&common::room()).expect("calibration");
    println!("calibration: {:.1} s", t.elapsed().as_secs_f64());
    let renderer = Renderer::new_headless(&cal, 1280, 800).unwrap_or_else(|e| panic!("{e}"));
    println!("adapter: {}", renderer.adapter_name());
    let card = renderer.upload(&test_card());
    let vps = vec![Matrix4::identity(); cal.regions.len()];
    renderer.render_views(&[&card], &vps);
    let views = renderer.read_views();
    let gpu = renderer.warp();
    assert_eq!(gpu.len(), 3);
    for ((region, view), g) in cal.regions.iter().zip(&views).zip(&gpu) {
        let c = warp_blend_cpu(view, region, cal.bit_depth);
        assert_eq!((g.width, g.height), (1280, 800));
        let (mut sum, mut max, mut n, mut lit, mut differ) = (0u64, 0u8, 0u64, 0u64, 0u64);
        for (pg, pc) in g.rgba8.chunks_exact(4).zip(c.rgba8.chunks_exact(4)) {
            assert_eq!(pg[3], 255);
            if pc[..3] != [0, 0, 0] {
                lit += 1;
            }
            for k in 0..3 {
                let d = pg[k].abs_diff(pc[k]);
                sum += u64::from(d);
                max = max.max(d);
                n += 1;
                if d > 0 {
                    differ += 1;
                }
            }
        }
        let mean = sum as f64 / n as f64;
        println!(
            "{}: mean |GPU − CPU| {mean:.4} LSB, max {max} LSB, {:.2} % of values differ, \
             {:.1} % of pixels lit",
            region.id,
            100.0 * differ as f64 / n as f64,
            100.0 * lit as f64 / (n / 3) as f64
        );
        // Not a comparison of two black images: the room's projectors light most of their
        // pixels (measured 61 % for the side ones, whose columns beyond the screen's end stay
        // black, and 84 % for the centre one); at least half is asked.
        assert!(lit * 2 > n / 3, "{}: only {lit} pixels lit", region.id);
        assert!(mean <= 1.0, "{}: mean {mean}", region.id);
        assert!(max <= 4, "{}: max {max}", region.id);
    }
    println!("whole test: {:.1} s", t.elapsed().as_secs_f64());
}
