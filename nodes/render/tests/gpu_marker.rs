//! End to end through the GPU: a marker at a known direction from the eye, drawn with the
//! camera's clip matrices, warped and blended, lights exactly the projector pixels whose screen
//! points lie in that direction (by the calibration's own screen points). This joins the
//! camera (`camera::world_to_clip`), the view pass, the warp pass and the warp maps.
//! Needs a Vulkan adapter (lavapipe in CI: `apt-get install mesa-vulkan-drivers`).
#![cfg(feature = "gpu")]

mod common;

use nalgebra::{Isometry3, Translation3, Vector3};
use rigsim_render::camera::world_to_clip;
use rigsim_render::gpu::Renderer;
use rigsim_render::scene::{Mesh, Vertex};
use rigsim_render::Calibration;

/// Distance of the marker from the eye (m) and its half size (m): a square of 0.1 m at 10 m
/// spans ± atan(0.05 / 10) = ± 0.286° about its centre.
const DIST_M: f64 = 10.0;
const HALF_M: f64 = 0.05;

/// A white square facing the eye, centred at azimuth `az` (left +) and elevation `el` (deg)
/// from `eye`, in the rig frame.
fn marker(eye: Vector3<f64>, az_deg: f64, el_deg: f64) -> Mesh {
    let (az, el) = (az_deg.to_radians(), el_deg.to_radians());
    let dir = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
    let e_az = Vector3::new(-az.sin(), az.cos(), 0.0);
    let e_el = dir.cross(&e_az);
    let c = eye + dir * DIST_M;
    let p = |a: f64, b: f64| {
        let q = c + e_az * (a * HALF_M) + e_el * (b * HALF_M);
        Vertex {
            position: [q.x as f32, q.y as f32, q.z as f32],
            colour: [1.0; 3],
        }
    };
    Mesh {
        vertices: vec![p(-1.0, -1.0), p(1.0, -1.0), p(1.0, 1.0), p(-1.0, 1.0)],
        indices: vec![0, 1, 2, 0, 2, 3],
    }
}

/// Azimuth and elevation (deg) of a screen point relative to the eye (rig axes).
fn direction(p: [f32; 3]) -> (f64, f64) {
    let (x, y, z) = (f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
    (y.atan2(x).to_degrees(), z.atan2(x.hypot(y)).to_degrees())
}

#[test]
fn a_marker_lights_the_projector_pixels_whose_screen_points_lie_in_its_direction() {
    let cal = Calibration::compute(&common::room()).expect("calibration");
    let eye = cal.eye.coords;
    // The eye frame has the rig's axes (x forward, y left, z up), at the eye.
    let eye_pose = Isometry3::from(Translation3::from(eye));
    let mut renderer = Renderer::new_headless(&cal, 1280, 800).unwrap_or_else(|e| panic!("{e}"));
    renderer.set_sky([0.0; 3]);
    let vps: Vec<_> = cal
        .regions
        .iter()
        .map(|r| world_to_clip(&eye_pose, &r.frustum, 0.05, 100.0))
        .collect();
    // Straight ahead (the centre projector only), and 25° left, in the overlap of the centre
    // and left projectors (the screen file's half span: 25°), slightly raised.
    for (az, el) in [(0.0, 0.0), (25.0, 5.0)] {
        let m = renderer.upload(&marker(eye, az, el));
        let outputs = renderer.frame(&[&m], &vps);
        // A lit pixel may be at most the half size plus about one projector pixel (0.04° here)
        // and the view's bilinear smear of one texel beyond the marker's edge: 0.286 + 0.1°.
        // A pixel within 0.286 − 0.1° of the centre lies wholly on the marker and must be lit
        // wherever its projector's blend weight is above zero.
        let (outer, inner) = (0.286 + 0.1, 0.286 - 0.1);
        let mut lit_by = Vec::new();
        for (r, out) in cal.regions.iter().zip(&outputs) {
            let mut lit = 0;
            for (i, px) in out.rgba8.chunks_exact(4).enumerate() {
                let p = r.points[i];
                let on = px[0] > 0;
                if p[0].is_nan() {
                    assert!(!on, "{}: pixel {i} off the screen is lit", r.id);
                    continue;
                }
                let (a, e) = direction(p);
                let off = (a - az).abs().max((e - el).abs());
                if on {
                    lit += 1;
                    assert!(
                        off <= outer,
                        "{}: pixel {i} lit at ({a:.3}°, {e:.3}°), marker at ({az}°, {el}°)",
                        r.id
                    );
                } else if off <= inner && r.alpha[i] > 0 {
                    panic!("{}: pixel {i} at ({a:.3}°, {e:.3}°) is dark", r.id);
                }
            }
            if lit > 0 {
                lit_by.push((r.id.clone(), lit));
            }
        }
        println!("marker at ({az}°, {el}°): lit pixels {lit_by:?}");
        let names: Vec<_> = lit_by.iter().map(|(n, _)| n.as_str()).collect();
        let want: &[&str] = if az == 0.0 {
            &["centre"]
        } else {
            &["left", "centre"]
        };
        assert_eq!(names, want, "which projectors show the marker");
    }
}
