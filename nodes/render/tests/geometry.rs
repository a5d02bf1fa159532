//! The thesis room's geometry against hand calculations.

mod common;

use nalgebra::Vector3;
use rigsim_render::warp::{channel_frustum, ScreenPoints};

/// Where a horizontal ray from (px, 0) with left-tangent `a` (direction (1, a)) meets the
/// circle of radius R about the origin: solve (px + t)² + (a t)² = R², larger root.
fn circle_hit(px: f64, a: f64, r: f64) -> (f64, f64) {
    let (qa, qb, qc) = (1.0 + a * a, 2.0 * px, px * px - r * r);
    let t = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    (px + t, a * t)
}

#[test]
fn centre_pixel_of_the_centre_projector_by_hand() {
    // Centre projector at (0.774, 0, 1.24), level, throw ratio 0.5, 1280×800, offset 0.645
    // image heights, hung upside down in ceiling mode. The image centre (640, 400) is straight
    // ahead horizontally, with vertical tangent −0.645·(800/1280)/0.5 = −0.80625. Ahead, the
    // wall is at x = 1.6, 0.826 m away: z = 1.24 − 0.80625·0.826 = 0.5740375 m.
    let room = common::room();
    let k = common::index(&room, "centre");
    let p = room.screen_point(k, 640.0, 400.0).unwrap();
    assert!((p.x - 1.6).abs() < 1e-12 && p.y.abs() < 1e-12, "{p}");
    assert!((p.z - (1.24 - 0.80625 * 0.826)).abs() < 1e-12, "{p}");
    // Seen from the eye (0, 0, 0.70): straight ahead, (0.70 − 0.5740375)/1.6 below: −4.501°.
    let d = p - room.eye;
    assert!(d.y.abs() < 1e-12);
    assert!(
        ((d.z / d.x).atan().to_degrees() - (-0.125_962_5f64 / 1.6).atan().to_degrees()).abs()
            < 1e-9
    );
}

#[test]
fn upside_down_projectors_show_the_framebuffer_upright() {
    // Ceiling mode undoes the inverted mount: framebuffer row 0 lights the top, column 0 the
    // driver's left (+y), for every projector.
    let room = common::room();
    for (k, p) in room.projectors.iter().enumerate() {
        let top = room
            .screen
            .intersect_inside(&p.position, &p.ray_direction(640.0, 0.0))
            .unwrap()
            .1;
        let bottom = room
            .screen
            .intersect_inside(&p.position, &p.ray_direction(640.0, 800.0))
            .unwrap()
            .1;
        assert!(top.z > bottom.z, "{k}");
        let left = room
            .screen
            .intersect_inside(&p.position, &p.ray_direction(0.0, 400.0))
            .unwrap()
            .1;
        let right = room
            .screen
            .intersect_inside(&p.position, &p.ray_direction(1280.0, 400.0))
            .unwrap()
            .1;
        assert!(room.eye_azimuth(&left) > room.eye_azimuth(&right), "{k}");
    }
}

#[test]
fn neighbours_overlap_by_ten_percent() {
    // Each projector's side edge has left-tangent ±1/(2·0.5) = ±1; by hand (circle_hit) the
    // centre projector's edges meet the wall at azimuth ±24.997°, so each image spans 49.99°,
    // and the side images (yaw ±45°) start at 45 − 24.997 = 20.003°: 4.99° of overlap, 10.0 %
    // of an image (thesis §2.2.4: 10 %).
    let (x, y) = circle_hit(0.774, 1.0, 1.6);
    let edge = y.atan2(x).to_degrees();
    assert!((edge - 25.0).abs() < 0.01, "{edge}");
    let room = common::room();
    let az = |name: &str, col: f64| {
        let k = common::index(&room, name);
        let p = &room.projectors[k];
        let hit = room
            .screen
            .intersect_inside(&p.position, &p.ray_direction(col, 400.0))
            .unwrap()
            .1;
        room.eye_azimuth(&hit).to_degrees()
    };
    let centre_span = az("centre", 0.0) - az("centre", 1280.0);
    assert!((centre_span - 2.0 * edge).abs() < 1e-6, "{centre_span}");
    for (side, overlap) in [
        ("left", az("centre", 0.0) - az("left", 1280.0)),
        ("right", az("right", 0.0) - az("centre", 1280.0)),
    ] {
        let side_span = az(side, 0.0) - az(side, 1280.0);
        let fraction = overlap / side_span;
        assert!(
            (fraction - 0.10).abs() < 0.002,
            "{side}: overlap {overlap}° of {side_span}°"
        );
    }
}

#[test]
fn every_screen_point_in_the_field_is_lit() {
    // 0.1° × 1 cm over ±58.5° and 0.28..1.08 m, ends included: all lit by ≥ 1 projector.
    let room = common::room();
    assert_eq!(room.coverage_gap(10.0, 81), None);
    // The field's edges are on the screen and lit by the side projectors only.
    for (az, name) in [(58.5f64, "left"), (-58.5, "right")] {
        let p = room.field_point(az.to_radians(), 0.68).unwrap();
        let cov = room.covering(&p);
        assert_eq!(cov.len(), 1);
        assert_eq!(room.projectors[cov[0].0].name, name);
    }
}

#[test]
fn channel_frustums_by_hand() {
    let room = common::room();
    // Centre channel: yaw 0 by symmetry. Horizontally the outermost lit pixel centres
    // (x = 0.5 and 1279.5) have left-tangents ±(1 − 1/1280); their hits (circle_hit) give the
    // half-width. Vertically the lit pixels reach the screen's edges (to within a pixel,
    // ~1 mm) at the image's side edges, where the screen is R·cos(25°) ahead in the view
    // frame: up = atan(0.38 / (1.6 cos 25°)) = 14.68°, down = −atan(0.42 / (1.6 cos 25°)) = −16.14°.
    let k = common::index(&room, "centre");
    let f = channel_frustum(&room, &ScreenPoints::trace(&room, k)).unwrap();
    let (x, y) = circle_hit(0.774, 1.0 - 1.0 / 1280.0, 1.6);
    let half = y.atan2(x).to_degrees();
    assert!(f.yaw_deg.abs() < 1e-9, "{f:?}");
    assert!(
        (f.right_deg - half).abs() < 1e-6 && (f.left_deg + half).abs() < 1e-6,
        "{f:?}"
    );
    let c = 1.6 * 25f64.to_radians().cos();
    assert!(
        (f.up_deg - (0.38 / c).atan().to_degrees()).abs() < 0.05,
        "{f:?}"
    );
    assert!(
        (f.down_deg + (0.42 / c).atan().to_degrees()).abs() < 0.05,
        "{f:?}"
    );
    // Asymmetric: the eye is 0.02 m below the screen's mid height.
    assert!(f.up_deg < -f.down_deg);

    // Left channel: lights from its right edge (45° − 25.0° = 20.0°) to the screen's edge
    // (58.5°): MPCDI yaw −(20.0 + 58.5)/2 = −39.25° (to the left), half-width 19.25°,
    // up = atan(0.38 / (1.6 cos 19.25°)) = 14.12°.
    let k = common::index(&room, "left");
    let f = channel_frustum(&room, &ScreenPoints::trace(&room, k)).unwrap();
    assert!((f.yaw_deg + 39.25).abs() < 0.05, "{f:?}");
    assert!(
        (f.right_deg - 19.25).abs() < 0.05 && (f.left_deg + 19.25).abs() < 0.05,
        "{f:?}"
    );
    let c = 1.6 * 19.25f64.to_radians().cos();
    assert!(
        (f.up_deg - (0.38 / c).atan().to_degrees()).abs() < 0.05,
        "{f:?}"
    );
    // Seen through the frustum, the direction to the field's left edge at eye height is the
    // image's left edge (u = 0 within a pixel), at v = up/(up − down) in tangents.
    let a = 58.5f64.to_radians();
    let (u, v) = f.project(&Vector3::new(a.cos(), a.sin(), 0.0)).unwrap();
    assert!(u.abs() < 1.0 / 1280.0, "{u}");
    let (tu, td) = (f.up_deg.to_radians().tan(), f.down_deg.to_radians().tan());
    assert!((v - tu / (tu - td)).abs() < 1e-12);
}

#[test]
fn warp_stays_inside_the_rendered_view() {
    // Every on-screen pixel's warp lies in [0, 1]² (the frustum bounds every lit pixel); every
    // off-screen pixel's warp is NaN, and they are exactly the pixels whose ray misses the screen.
    let room = common::room();
    for k in 0..room.projectors.len() {
        let pts = ScreenPoints::trace(&room, k);
        let f = channel_frustum(&room, &pts).unwrap();
        let w = rigsim_render::warp::WarpMap::compute(&room, &pts, &f);
        let mut lit = 0;
        for (p, uv) in pts.points.iter().zip(&w.uv) {
            match p {
                Some(_) => {
                    lit += 1;
                    assert!(
                        uv.iter().all(|c| (-1e-6..=1.0 + 1e-6).contains(c)),
                        "{uv:?}"
                    );
                }
                None => assert!(uv[0].is_nan() && uv[1].is_nan()),
            }
        }
        // Most of each image is on the screen (the side ones lose ~1/4 beyond the arc's end).
        assert!(lit > 1280 * 800 * 6 / 10, "{k}: {lit}");
    }
}
