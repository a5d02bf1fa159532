//! `reconstruct::eye_view` on the thesis room: blended white is uniform white from the eye.

mod common;

use rigsim_render::reconstruct::eye_view;
use rigsim_render::{Calibration, Image};

/// Each projector's output for a uniform grey view of linear light `level` (1: white, where
/// the output is its alpha map itself), as 8-bit codes with the calibration's gamma.
fn alpha_frames(cal: &Calibration, level: f64) -> Vec<Image> {
    let full = f64::from((1u32 << cal.bit_depth) - 1);
    let g = cal.gamma;
    cal.regions
        .iter()
        .map(|r| {
            let mut im = Image::black(r.width, r.height);
            for (px, &a) in im.rgba8.chunks_exact_mut(4).zip(&r.alpha) {
                let lin = (f64::from(a) / full).powf(g) * level;
                let c = (lin.powf(1.0 / g) * 255.0).round() as u8;
                px[..3].copy_from_slice(&[c, c, c]);
            }
            im
        })
        .collect()
}

#[test]
fn white_through_the_alpha_maps_is_uniform_white() {
    // Physical law: light from overlapping projectors adds; the blend weights sum to one in
    // linear light, so a white view shows white everywhere on the screen. The ±2/255 allows the
    // 8-bit rounding of two encoded alpha values (each ±0.5 code, ×γ in linear light near white).
    let room = common::room();
    let cal = Calibration::compute(&room).unwrap();
    // White, and (so that an overshoot cannot hide in the clamp at 255) a grey of half the
    // light, code 255 · 0.5^(1/γ) = 186.1 for γ = 2.2.
    for (level, want) in [(1.0, 255.0), (0.5, 255.0 * 0.5f64.powf(1.0 / cal.gamma))] {
        let view = eye_view(&cal, &room, &alpha_frames(&cal, level), cal.gamma, 468, 80);
        let mut worst = 0.0f64;
        for px in view.rgba8.chunks_exact(4) {
            for &c in &px[..3] {
                worst = worst.max((f64::from(c) - want).abs());
            }
        }
        println!("level {level}: worst difference {worst:.2}/255 from {want:.1}");
        assert!(worst <= 2.0, "level {level}: {worst}/255 off {want}");
    }
}

#[test]
fn one_projector_lights_only_its_part() {
    // Hand: only the centre projector white (alpha 1 everywhere, not blended). From the eye it
    // lights ±25° about straight ahead (the screen file's half span h = 25°), so the panorama
    // is white at 0° and black at ±40° (inside the side projectors' share only).
    let room = common::room();
    let cal = Calibration::compute(&room).unwrap();
    let centre = common::index(&room, "centre");
    let frames: Vec<Image> = cal
        .regions
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let mut im = Image::black(r.width, r.height);
            if k == centre {
                im.rgba8.fill(255);
            }
            im
        })
        .collect();
    // 117 columns: column i at azimuth 58.5° − (i + 0.5)° from straight ahead (positive left).
    let view = eye_view(&cal, &room, &frames, cal.gamma, 117, 20);
    let at = |az_deg: f64| view.pixel((58.5 - az_deg - 0.5).round() as u32, 10)[0];
    assert_eq!(at(0.0), 255);
    assert_eq!(at(40.0), 0);
    assert_eq!(at(-40.0), 0);
}
