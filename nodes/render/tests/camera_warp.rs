//! `camera::view_projection` against the warp maps of the thesis room: the renderer's image
//! and the warp pass must agree on where every direction is drawn.

mod common;

use nalgebra::Vector4;
use rigsim_render::camera::view_projection;
use rigsim_render::Calibration;

#[test]
fn projection_lands_where_the_warp_samples_for_every_projector() {
    // Identity by construction, checked numerically: the warp map stores, per projector pixel,
    // `Frustum::project` of the direction eye → the pixel's screen point; the projection matrix
    // must put that direction at NDC (x, y) with u = (x + 1)/2, v = (1 − y)/2.
    let room = common::room();
    let cal = Calibration::compute(&room).expect("every projector lights the screen");
    let mut checked = 0;
    let mut worst = 0.0f64;
    for (k, region) in cal.regions.iter().enumerate() {
        let m = view_projection(&region.frustum, 0.05, 5000.0);
        for j in (0..region.height).step_by(37) {
            for i in (0..region.width).step_by(41) {
                let Some(p) = room.screen_point(k, f64::from(i) + 0.5, f64::from(j) + 0.5) else {
                    continue;
                };
                let [u, v] = region.warp[(j * region.width + i) as usize];
                assert!(
                    !u.is_nan(),
                    "{} ({i}, {j}) on the screen but NaN",
                    region.id
                );
                let d = p - room.eye;
                let c = m * Vector4::new(d.x as f32, d.y as f32, d.z as f32, 1.0);
                assert!(c.w > 0.0, "screen point behind the eye");
                let (x, y) = (f64::from(c.x / c.w), f64::from(c.y / c.w));
                let (pu, pv) = ((x + 1.0) / 2.0, (1.0 - y) / 2.0);
                let err = (pu - f64::from(u)).abs().max((pv - f64::from(v)).abs());
                worst = worst.max(err);
                assert!(
                    err < 1e-5,
                    "{} pixel ({i}, {j}): projection ({pu}, {pv}) vs warp ({u}, {v})",
                    region.id
                );
                // The screen (1.6 m away) lies between the near and far planes.
                let z = c.z / c.w;
                assert!((0.0..1.0).contains(&z), "depth {z}");
                checked += 1;
            }
        }
    }
    // 3 projectors × (32 × 22) samples, minus the columns off the screen.
    assert!(checked > 1000, "only {checked} samples on the screen");
    println!("{checked} screen points, worst (u, v) difference {worst:.2e}");
}
