//! The car's nose and front wheels as the driver sees them, in the body frame (ISO 8855, x
//! forward, y left, z up, m; origin the CG). Drawn with the eye transform `camera::eye_from_body`.

use nalgebra::{Point3, Rotation3, Unit, Vector3};

use super::build::face;
use super::cockpit_file::{CarGeometry, Wheel};
use super::mesh::Mesh;

/// Bodywork, linear RGB: a dark blue livery (any colour that is not the road's or the sky's).
pub const BODY_LINEAR: [f32; 3] = [0.02, 0.06, 0.30];
/// Tyre rubber, linear RGB.
pub const TYRE_LINEAR: [f32; 3] = [0.015, 0.015, 0.015];
/// Rim, linear RGB (light grey, so the wheel's side reads as a wheel).
pub const RIM_LINEAR: [f32; 3] = [0.35, 0.35, 0.35];
/// Facets around a wheel: 32 keeps the silhouette within 0.5 % of the radius (1 − cos(π/32)).
const WHEEL_FACETS: usize = 32;

/// The nose and both front wheels, steered by their road-wheel steer angles (rad, positive
/// left: `CornerState::steer_rad` of the front left and front right corners).
pub fn car(geometry: &CarGeometry, steer_left_rad: f64, steer_right_rad: f64) -> Mesh {
    let mut m = nose(geometry);
    let [fl, fr] = &geometry.front_wheels;
    m.append(&wheel(fl, steer_left_rad));
    m.append(&wheel(fr, steer_right_rad));
    m
}

/// The loft through the nose sections: top, sides, underside and the tip's front face; open at
/// the back, where the driver looks out.
fn nose(g: &CarGeometry) -> Mesh {
    let mut m = Mesh::default();
    let corners = |s: &super::cockpit_file::NoseSection| {
        let (x, w) = (s.x_m, s.half_width_m);
        [
            Point3::new(x, w, s.top_z_m),
            Point3::new(x, -w, s.top_z_m),
            Point3::new(x, -w, s.bottom_z_m),
            Point3::new(x, w, s.bottom_z_m),
        ]
    };
    for pair in g.nose.windows(2) {
        let (a, b) = (corners(&pair[0]), corners(&pair[1]));
        // Top (0–1), right side (1–2), underside (2–3), left side (3–0).
        for (k, out) in [Vector3::z(), -Vector3::y(), -Vector3::z(), Vector3::y()]
            .iter()
            .enumerate()
        {
            let (i, j) = (k, (k + 1) % 4);
            face(&mut m, &[a[i], a[j], b[j], b[i]], out, BODY_LINEAR);
        }
    }
    if let Some(tip) = g.nose.last() {
        face(&mut m, &corners(tip), &Vector3::x(), BODY_LINEAR);
    }
    m
}

/// Where a wheel is when steered by `steer_rad` (positive left): turned about its kingpin
/// axis, lower to upper ball joint (pointing up, so a positive angle turns the wheel's front to
/// the left). Returns the rotation and the point it is about.
pub fn steer_rotation(w: &Wheel, steer_rad: f64) -> (Rotation3<f64>, Point3<f64>) {
    let axis = Unit::new_normalize(w.kingpin_upper_m - w.kingpin_lower_m);
    (
        Rotation3::from_axis_angle(&axis, steer_rad),
        w.kingpin_lower_m,
    )
}

/// A tyre (tread and two sidewalls) with the rim on both sides, steered.
fn wheel(w: &Wheel, steer_rad: f64) -> Mesh {
    let (rot, pivot) = steer_rotation(w, steer_rad);
    let place = |p: Point3<f64>| pivot + rot * (p - pivot);
    let a = rot * w.spin_axis.into_inner();
    let centre = place(w.centre_m);
    // Two unit vectors across the spin axis: one in the wheel's vertical plane, one along it.
    let e1 = a.cross(&Vector3::z()).normalize();
    let e2 = a.cross(&e1);
    let ring = |r: f64, side: f64| -> Vec<Point3<f64>> {
        (0..WHEEL_FACETS)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / WHEEL_FACETS as f64;
                centre + (e1 * t.cos() + e2 * t.sin()) * r + a * (0.5 * w.width_m * side)
            })
            .collect()
    };
    let mut m = Mesh::default();
    let (out_t, in_t) = (ring(w.radius_m, 1.0), ring(w.radius_m, -1.0));
    let (out_r, in_r) = (ring(w.rim_radius_m, 1.0), ring(w.rim_radius_m, -1.0));
    for k in 0..WHEEL_FACETS {
        let j = (k + 1) % WHEEL_FACETS;
        let radial = (out_t[k] + (out_t[j] - out_t[k]) * 0.5) - (centre + a * 0.5 * w.width_m);
        face(
            &mut m,
            &[out_t[k], out_t[j], in_t[j], in_t[k]],
            &radial,
            TYRE_LINEAR,
        );
        // Sidewalls (rim to tread) and rims (centre to rim), outboard and inboard.
        for (t, r, side) in [(&out_t, &out_r, a), (&in_t, &in_r, -a)] {
            face(&mut m, &[r[k], r[j], t[j], t[k]], &side, TYRE_LINEAR);
            let c = centre + side * 0.5 * w.width_m;
            face(&mut m, &[c, r[k], r[j]], &side, RIM_LINEAR);
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn f312() -> CarGeometry {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312");
        CarGeometry::load(&dir).unwrap_or_else(|e| panic!("{e}"))
    }

    fn positions(m: &Mesh) -> impl Iterator<Item = Vector3<f64>> + '_ {
        m.vertices
            .iter()
            .map(|v| Vector3::from(v.position).cast::<f64>())
    }

    #[test]
    fn wheel_is_the_tyre_files_size_at_the_hardpoints_centre() {
        // Hand, from the data files: FL wheel centre P10 268.5 mm above the ground
        // (242.0 + 26.5, hardpoints.toml), 0.7811 m left; CG 1.6184 m behind the front axle
        // ((1 − 0.422) × 2.8 m, masses.toml) and 0.270 m up. So in the body frame the centre is
        // at (1.6184, 0.7811, −0.0015); the tyre's radius is 0.2755 m (front.tir).
        let g = f312();
        let w = &g.front_wheels[0];
        let want = [1.6184, 0.7811, 0.2685 - 0.270];
        for (c, v) in w.centre_m.coords.iter().zip(want) {
            assert!((c - v).abs() < 1e-3, "{:?}", w.centre_m);
        }
        assert!((w.radius_m - 0.2755).abs() < 1e-12);
        // Unsteered, the wheel's vertices reach one radius above and below the centre.
        let m = wheel(w, 0.0);
        let (lo, hi) = positions(&m).fold((f64::INFINITY, -f64::INFINITY), |(l, h), p| {
            (l.min(p.z), h.max(p.z))
        });
        let tilt = w.spin_axis.z.abs() * 0.5 * w.width_m; // camber tips the rim edges
        assert!((hi - w.centre_m.z - w.radius_m).abs() < tilt + 1e-6, "{hi}");
        assert!((w.centre_m.z - lo - w.radius_m).abs() < tilt + 1e-6, "{lo}");
    }

    #[test]
    fn eye_and_rig_frame_from_the_files() {
        // Hand: eye (−1.40, 0, 0.72) in the vehicle frame, CG (−1.6184, 0, 0.270): body
        // (0.2184, 0, 0.45). The rig's eye (0, 0, 0.70) is 0.70 m above the rig floor, so the rig
        // floor is 0.02 m above the ground (the tub floor), i.e. body z = 0.02 − 0.270.
        let g = f312();
        assert!((g.eye_m - Point3::new(0.2184, 0.0, 0.45)).norm() < 1e-4);
        let body_from_rig = g.body_from_rig(&Point3::new(0.0, 0.0, 0.70));
        let floor = body_from_rig * Point3::new(0.0, 0.0, 0.0);
        assert!((floor.z - (0.02 - 0.270)).abs() < 1e-9);
        assert!((body_from_rig * Point3::new(0.0, 0.0, 0.70) - g.eye_m).norm() < 1e-12);
    }

    #[test]
    fn steering_turns_the_wheel_about_its_kingpin() {
        let g = f312();
        for (w, s) in g.front_wheels.iter().zip([1.0, -1.0]) {
            let d = 15f64.to_radians();
            let (rot, pivot) = steer_rotation(w, d);
            // Rigid-body facts: points on the kingpin axis stay; distances to it are kept.
            assert!((pivot + rot * (w.kingpin_upper_m - pivot) - w.kingpin_upper_m).norm() < 1e-12);
            // Hand: a positive (left) steer turns the spin axis (pointing outboard, ±y) by about
            // the steer angle about the vertical: the left wheel's axis swings to −x (rearwards),
            // the right wheel's to +x; the kingpin's few degrees of tilt make it within 1°.
            let a = rot * w.spin_axis.into_inner();
            let yaw0 = w.spin_axis.y.atan2(w.spin_axis.x);
            let yaw1 = a.y.atan2(a.x);
            let turned = (yaw1 - yaw0 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            assert!(
                (turned - d).abs() < 1f64.to_radians(),
                "{}",
                turned.to_degrees()
            );
            assert!(a.x * s < 0.0);
            // The mesh's front (the vertices within 0.2 radius of the foremost) moves left:
            // R·sin 15° = 0.07 m at the tyre, less the wheel centre's own swing about the
            // kingpin, which leans 16° back and 13° in (P7 → P6 of hardpoints.toml).
            let front = |m: &Mesh| {
                let x_max = positions(m).map(|p| p.x).fold(f64::NEG_INFINITY, f64::max);
                let near: Vec<_> = positions(m)
                    .filter(|p| p.x > x_max - 0.2 * w.radius_m)
                    .collect();
                near.iter().map(|p| p.y).sum::<f64>() / near.len() as f64
            };
            let (f1, f0) = (front(&wheel(w, d)), front(&wheel(w, 0.0)));
            assert!(f1 > f0 + 0.015, "front y {f1} m, unsteered {f0} m");
        }
    }

    #[test]
    fn the_car_is_nose_and_two_wheels_ahead_of_the_eye() {
        let g = f312();
        let m = car(&g, 0.1, 0.1);
        // 4 sections → 3 × 4 loft quads + the tip: 13 quads = 26 triangles; each wheel
        // 32 × (tread 2 + 2 sidewalls × 2 + 2 rims × 1) = 256.
        assert_eq!(m.triangles(), 2 * 4 * (g.nose.len() - 1) + 2 + 2 * 256);
        assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
        // Everything drawn lies ahead of the eye (the loft starts 0.3 m in front of it).
        assert!(positions(&m).all(|p| p.x > g.eye_m.x + 0.25));
    }

    #[test]
    fn a_bad_nose_section_names_file_key_and_unit() {
        let dir = tempfile::tempdir().unwrap();
        let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312");
        for e in std::fs::read_dir(&src).unwrap() {
            let e = e.unwrap();
            if e.file_type().unwrap().is_file() {
                std::fs::copy(e.path(), dir.path().join(e.file_name())).unwrap();
            }
        }
        std::fs::create_dir(dir.path().join("tyres")).unwrap();
        for t in ["front.tir", "rear.tir"] {
            std::fs::copy(src.join("tyres").join(t), dir.path().join("tyres").join(t)).unwrap();
        }
        let path = dir.path().join("cockpit.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        // The third section's half width made negative.
        let mut n = 0;
        let bad: String = text
            .lines()
            .map(|l| {
                if l.starts_with("half_width_m") {
                    n += 1;
                    if n == 3 {
                        return "half_width_m = -0.2".to_string();
                    }
                }
                l.to_string()
            })
            .collect::<Vec<_>>()
            .join("\n");
        std::fs::write(&path, bad).unwrap();
        let e = CarGeometry::load(dir.path()).unwrap_err().to_string();
        assert!(e.contains("cockpit.toml"), "{e}");
        assert!(e.contains("nose_section[2].half_width_m"), "{e}");
        assert!(e.contains("-0.2 m"), "{e}");
        let line = text
            .lines()
            .position(|l| l == "half_width_m = 0.20")
            .unwrap()
            + 1;
        assert!(e.contains(&format!(":{line}:")), "{e}");
    }
}
