//! The warp-and-blend pass on the GPU against the CPU reference (issue 20 §3): the same
//! rendered views through both, over all three projectors of the thesis room.
//! Needs a Vulkan adapter (lavapipe in CI: `apt-get install mesa-vulkan-drivers`).
#![cfg(feature = "gpu")]

mod common;

use std::time::Instant;

use nalgebra::Matrix4;
use rigsim_render::bench::test_card;
use rigsim_render::gpu::Renderer;
use rigsim_render::warp_pass::warp_blend_cpu;
use rigsim_render::Calibration;

#[test]
fn gpu_warp_matches_the_cpu_reference_within_one_lsb_mean_and_four_max() {
    gpu_matches_cpu(common::room());
}

/// The same with black-level lift on (the room has it off): the lifted pixels go through
/// step 5 of the pass (decode, add β in light, encode) on both.
#[test]
fn with_black_level_lift_the_gpu_warp_matches_the_cpu_reference_too() {
    let mut room = common::room();
    room.blend.black_level_lift = true;
    gpu_matches_cpu(room);
}

fn gpu_matches_cpu(room: rigsim_render::Room) {
    let t = Instant::now();
    let cal = Calibration::compute(&room).expect("calibration");
    if let Some(beta) = &cal.regions[1].beta {
        // Where the centre projector is the only one (most of it), β > 0.
        let lifted = beta.iter().filter(|&&b| b > 0).count();
        println!("centre: β > 0 on {lifted} of {} pixels", beta.len());
        assert!(lifted * 2 > beta.len(), "the lift is exercised");
    }
    println!("calibration: {:.1} s", t.elapsed().as_secs_f64());
    // Views of 1000 × 700, not the projectors' 1280 × 800: the pass must scale by the view's
    // size, and a row of 4000 bytes is no multiple of 256, so the views' readback must undo
    // the row padding (or the CPU pass would see sheared views).
    let renderer = Renderer::new_headless(&cal, 1000, 700).unwrap_or_else(|e| panic!("{e}"));
    println!("adapter: {}", renderer.adapter_name());
    // The card's 32 × 20 cells (1280 triangles): gradients inside each, sharp steps between
    // them, so the sampler is checked on both.
    let card = renderer.upload(&test_card(32, 20));
    let vps = vec![Matrix4::identity(); cal.regions.len()];
    renderer.render_views(&[&card], &vps);
    let views = renderer.read_views();
    assert_eq!((views[0].width, views[0].height), (1000, 700));
    let gpu = renderer.warp();
    assert_eq!(gpu.len(), 3);
    // The whole frame in one submission (views, warp, readback) gives the same images as the
    // steps one at a time.
    assert!(
        renderer.frame(&[&card], &vps) == gpu,
        "frame() differs from render_views + warp"
    );
    for ((region, view), g) in cal.regions.iter().zip(&views).zip(&gpu) {
        let c = warp_blend_cpu(view, region, cal.bit_depth, cal.gamma);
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
