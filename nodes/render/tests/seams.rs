//! A straight horizontal line in the world lands continuously across each seam.
//!
//! For points Q along the line: each channel renders Q at (u, v) = its frustum's projection of
//! the direction eye → Q; the projector shows it at the pixel whose warp is (u, v) (inverse
//! warp of the map as the GPU samples it, bilinear). Where both neighbours show Q, the two
//! lit screen points must coincide: the jump is B's screen point projected into A's pixels
//! minus A's pixel, in A's pixels.

mod common;

use nalgebra::Point3;
use rigsim_render::warp::{channel_frustum, ScreenPoints, WarpMap};

#[test]
fn horizontal_lines_cross_the_seams_without_a_jump() {
    let room = common::room();
    let n = room.projectors.len();
    let frusta: Vec<_> = (0..n)
        .map(|k| channel_frustum(&room, &ScreenPoints::trace(&room, k)).unwrap())
        .collect();
    let warps: Vec<_> = (0..n)
        .map(|k| WarpMap::compute(&room, &ScreenPoints::trace(&room, k), &frusta[k]))
        .collect();
    let (left, centre, right) = (
        common::index(&room, "left"),
        common::index(&room, "centre"),
        common::index(&room, "right"),
    );
    // Two horizontal lines square to the car's axis, 3 m ahead of the eye: one on the floor
    // (seen 0.70 m below the eye) and one 0.95 m up; both cross the screen inside its height
    // at the seams (eye ray to the floor at 3.25 m meets the screen at 0.70 − 0.70·1.6/3.25 =
    // 0.355 m, to the upper line at 0.70 + 0.25·1.6/3.25 = 0.823 m).
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for z in [0.0, 0.95] {
        for (a, b, side) in [(centre, left, 1.0), (centre, right, -1.0)] {
            // Eye azimuths 18°..27°: across the 20°..25° overlap and beyond either end.
            for step in 0..=900 {
                let az = (18.0 + 9.0 * f64::from(step) / 900.0f64).to_radians() * side;
                let q = Point3::new(3.0, 3.0 * az.tan(), z);
                let d = q - room.eye;
                let shown = |k: usize| -> Option<(f64, f64, Point3<f64>)> {
                    let uv = frusta[k].project(&d)?;
                    let (x, y) = warps[k].inverse(uv)?;
                    Some((x, y, room.screen_point(k, x, y)?))
                };
                let (Some((xa, ya, sa)), Some((_, _, sb))) = (shown(a), shown(b)) else {
                    continue;
                };
                let (xb, yb) = room.projectors[a].project(&sb).unwrap();
                let jump = ((xb - xa).powi(2) + (yb - ya).powi(2)).sqrt();
                worst = worst.max(jump);
                checked += 1;
                // And both lie where the eye sees Q: on the eye's ray through Q.
                for s in [sa, sb] {
                    let e = (s - room.eye).normalize().cross(&d.normalize()).norm();
                    assert!(e < 1e-4, "{e}");
                }
            }
        }
    }
    // Both lines, both seams, ~5° of 9° of each sweep in the overlap.
    assert!(checked > 1500, "{checked}");
    println!("seam points {checked}; worst jump {worst:.5} px");
    assert!(worst <= 0.5, "{worst} px");
}
