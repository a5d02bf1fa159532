//! Kinematics solver and K&C tables of the F312, checked against the linkage constraints, left/right
//! symmetry, hand calculations from the App. C table, and the thesis's own figures.

use rigsim_vehicle::{Corner, CornerPose, Vehicle};
use std::path::Path;

fn vehicle() -> Vehicle {
    Vehicle::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../vehicles/f312")).unwrap()
}

const DEG: f64 = std::f64::consts::PI / 180.0;

#[test]
fn solved_linkage_keeps_every_link_length_to_1e_9_m() {
    let v = vehicle();
    for c in Corner::ALL {
        let g = v.corner_geometry(c);
        let mut guess = CornerPose::design();
        for i in -8..=8 {
            for j in -5..=5 {
                let (z, s) = (i as f64 * 0.005, j as f64 * 0.005);
                let p = g.solve(z, s, &guess).unwrap();
                for k in 0..5 {
                    let len =
                        (p.upright_point(&g.outer_m[k]) - g.inner_at(k, p.rack_travel_m)).norm();
                    assert!(
                        (len - g.link_lengths_m[k]).abs() < 1e-9,
                        "{c:?} link {k} at z={z} s={s}"
                    );
                }
                let push = (p.upright_point(&g.pushrod_outer_m)
                    - g.rocker_point(&g.rocker_pushrod_m, p.rocker_rad))
                .norm();
                assert!((push - g.pushrod_length_m).abs() < 1e-9, "{c:?} pushrod");
                // The upright is rigid (R is a rotation) and the wheel centre is at the asked travel.
                let wc = p.upright_point(&g.wheel_centre_m);
                assert!((wc.z - g.wheel_centre_m.z - z).abs() < 1e-12);
                assert!((p.rotation.matrix().determinant() - 1.0).abs() < 1e-12);
                guess = p;
            }
        }
    }
}

#[test]
fn left_and_right_are_mirror_images() {
    let v = vehicle();
    for (l, r) in [(Corner::FL, Corner::FR), (Corner::RL, Corner::RR)] {
        for (z, s) in [(0.0, 0.0), (0.02, 0.01), (-0.03, -0.015), (0.01, 0.02)] {
            // The left corner at rack +s is the mirror of the right corner at rack -s.
            let a = v.corner_sample(l, z, s).unwrap();
            let b = v.corner_sample(r, z, -s).unwrap();
            let close = |x: f64, y: f64, what: &str| {
                assert!(
                    (x - y).abs() < 1e-9,
                    "{l:?}/{r:?} z={z} s={s} {what}: {x} vs {y}"
                )
            };
            close(a.camber_rad, b.camber_rad, "camber");
            close(a.toe_in_rad, b.toe_in_rad, "toe");
            close(a.steer_rad, -b.steer_rad, "steer");
            close(a.caster_rad, b.caster_rad, "caster");
            close(a.kpi_rad, b.kpi_rad, "kpi");
            close(a.mechanical_trail_m, b.mechanical_trail_m, "trail");
            close(a.scrub_radius_m, b.scrub_radius_m, "scrub");
            close(a.spring_ratio, b.spring_ratio, "spring ratio");
            close(a.wheel_centre_m.x, b.wheel_centre_m.x, "wc x");
            close(a.wheel_centre_m.y, -b.wheel_centre_m.y, "wc y");
            close(a.contact_point_m.z, b.contact_point_m.z, "cp z");
        }
    }
}

/// Hand calculation from the App. C numbers (table frame, mm), independent of the loader and frames:
/// kingpin axis P7 -> P6, ground plane at the contact point's Z, right-hand corner (|Y| outboard).
struct Hand {
    caster_deg: f64,
    kpi_deg: f64,
    trail_mm: f64,
    scrub_mm: f64,
    kp_offset_wc_mm: f64,
    camber_deg: f64,
}

fn hand(p6: [f64; 3], p7: [f64; 3], p9: [f64; 3], p10: [f64; 3]) -> Hand {
    let (dx, din, dz) = (p6[0] - p7[0], p7[1].abs() - p6[1].abs(), p6[2] - p7[2]);
    let at = |z: f64| {
        (
            p7[0] + dx * (z - p7[2]) / dz,
            p7[1].abs() - din * (z - p7[2]) / dz,
        )
    };
    let (gx, gy) = at(p9[2]);
    let (_, wy) = at(p10[2]);
    Hand {
        caster_deg: (-dx / dz).atan() / DEG,
        kpi_deg: (din / dz).atan() / DEG,
        trail_mm: gx - p9[0],
        scrub_mm: p9[1].abs() - gy,
        kp_offset_wc_mm: p10[1].abs() - wy,
        camber_deg: -((p9[1].abs() - p10[1].abs()) / (p10[2] - p9[2])).atan() / DEG,
    }
}

#[test]
fn static_values_equal_a_direct_computation_from_the_hardpoints() {
    let v = vehicle();
    // App. C front P6, P7, P9, P10 and rear P6, P7, P9, P10.
    let front = hand(
        [-65.9, -663.7, 347.3],
        [-23.9, -697.2, 201.8],
        [0.0, -797.5, -26.5],
        [0.0, -781.1, 242.0],
    );
    let rear = hand(
        [25.0, -623.5, 364.5],
        [85.0, -680.0, 170.0],
        [0.0, -770.0, -39.5],
        [0.0, -757.1, 238.7],
    );
    // shared/data/f312-hardpoints.md: caster ~16.1 deg, KPI ~13.0 deg, axis meets the ground ~42 mm ahead.
    assert!(
        (front.caster_deg - 16.1).abs() < 0.05
            && (front.kpi_deg - 13.0).abs() < 0.05
            && (front.trail_mm - 42.0).abs() < 0.1
    );
    for (corners, h) in [
        ([Corner::FL, Corner::FR], &front),
        ([Corner::RL, Corner::RR], &rear),
    ] {
        for c in corners {
            let s = v.corner_sample(c, 0.0, 0.0).unwrap();
            let ok = |x: f64, y: f64, tol: f64, what: &str| {
                assert!((x - y).abs() < tol, "{c:?} {what}: solver {x} vs hand {y}")
            };
            ok(s.caster_rad / DEG, h.caster_deg, 1e-9, "caster deg");
            ok(s.kpi_rad / DEG, h.kpi_deg, 1e-9, "kpi deg");
            ok(s.mechanical_trail_m * 1e3, h.trail_mm, 1e-6, "trail mm");
            ok(s.scrub_radius_m * 1e3, h.scrub_mm, 1e-6, "scrub mm");
            ok(
                s.kingpin_offset_at_wheel_centre_m * 1e3,
                h.kp_offset_wc_mm,
                1e-6,
                "kingpin offset at wc mm",
            );
            ok(s.camber_rad / DEG, h.camber_deg, 1e-9, "camber deg");
            ok(s.toe_in_rad, 0.0, 1e-12, "toe (0 in setup.toml)");
        }
    }
    // Tracks from the contact points equal the F312 figures of thesis Table 2.1 (1595 / 1540 mm).
    let cp = |c| v.corner_sample(c, 0.0, 0.0).unwrap().contact_point_m;
    assert!(((cp(Corner::FL).y - cp(Corner::FR).y) - 1.595).abs() < 1e-9);
    assert!(((cp(Corner::RL).y - cp(Corner::RR).y) - 1.540).abs() < 1e-9);
}

#[test]
fn steering_ratio_is_the_steering_arm_lever_over_the_pinion_radius() {
    let v = vehicle();
    // Rack travel per radian of steering wheel: pinion pitch radius 15.60 mm / 2 (thesis §2.3.3).
    let pinion = v.steering.pinion_radius_m();
    assert!((pinion - 0.0078).abs() < 1e-12);
    // Steering-arm lever directly from the hardpoints (table frame, right-hand corner): a rotation w
    // about the kingpin axis k (P7 -> P6) moves the tie-rod outer end P8 by w k x (P8 - P7); the rigid
    // tie rod (unit u from P5 to P8) passes its component along u to the rack (along y):
    // ds = w ((k x r) . u) / u_y. The wheel heading (from the cambered spin axis s) yaws by
    // w (k_z - k_y s_z / s_y). Lever = ds / d(steer).
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let norm = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let unit = |a: [f64; 3]| {
        let n = norm(a);
        [a[0] / n, a[1] / n, a[2] / n]
    };
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (p5, p6, p7, p8) = (
        [127.0, -170.0, 427.5],
        [-65.9, -663.7, 347.3],
        [-23.9, -697.2, 201.8],
        [31.5, -723.0, 322.3],
    );
    let (p9, p10) = ([0.0, -797.5, -26.5], [0.0, -781.1, 242.0]);
    let k = unit(sub(p6, p7));
    let u = unit(sub(p8, p5));
    let s = unit(cross([1.0, 0.0, 0.0], sub(p9, p10)));
    let lever_mm = (dot(cross(k, sub(p8, p7)), u) / u[1] / (k[2] - k[1] * s[2] / s[1])).abs();
    let ratio_geom = lever_mm * 1e-3 / pinion;
    for c in [Corner::FL, Corner::FR] {
        let smp = v.corner_sample(c, 0.0, 0.0).unwrap();
        // The solver holds the wheel-centre height while steering, the hand formula turns the upright
        // about the fixed kingpin axis; the difference is the bump-steer coupling (0.03 % for the F312), so 0.1 % is asserted.
        let ratio = smp.steering_arm_lever_m / pinion;
        println!("{c:?}: steering ratio solver {ratio:.4}, hardpoint formula {ratio_geom:.4}");
        assert!(
            (ratio / ratio_geom - 1.0).abs() < 1e-3,
            "{c:?}: solver ratio {ratio} vs geometry {ratio_geom}"
        );
        assert!(
            smp.steer_per_rack_rad_per_m > 0.0,
            "rack to the left steers left"
        );
    }
    let summary = rigsim_vehicle::summary::Summary::compute(&v).unwrap();
    assert!(
        (summary.steering_ratio
            - 0.5
                * (v.corner_sample(Corner::FL, 0.0, 0.0)
                    .unwrap()
                    .steering_arm_lever_m
                    + v.corner_sample(Corner::FR, 0.0, 0.0)
                        .unwrap()
                        .steering_arm_lever_m)
                / pinion)
            .abs()
            < 1e-12
    );
}

#[test]
fn damper_ratio_is_rocker_rate_times_the_damper_lever() {
    // Chain rule, independent of the finite differences: d(compression)/dz = dtheta/dz x lever, with
    // lever = (a x (P14 - P13)) . (unit from the chassis end to P14) at the solved rocker angle.
    let v = vehicle();
    for c in Corner::ALL {
        let g = v.corner_geometry(c);
        for z in [-0.02, 0.0, 0.015] {
            let (s, p) = g.sample(z, 0.0, &CornerPose::design()).unwrap();
            let p14 = g.rocker_point(&g.rocker_strut_m, p.rocker_rad);
            let lever = g
                .rocker_axis
                .cross(&(p14 - g.rocker_pivot_m))
                .dot(&(p14 - g.strut_chassis_m).normalize());
            let want = -s.arb_ratio_rad_per_m * lever; // compression = length decrease
            assert!(
                (s.damper_ratio - want).abs() < 1e-6 * want.abs().max(1.0),
                "{c:?} z={z}: {} vs {want}",
                s.damper_ratio
            );
        }
    }
}

#[test]
fn rocker_rate_is_the_pushrod_velocity_over_the_rocker_lever() {
    // Chain rule, independent of the rocker's own Newton solve: the pushrod is rigid, so both ends
    // have the same velocity component along it: v(P11) . u = dtheta/dz x (a x (P12 - P13)) . u.
    // v(P11) is a central difference of the solved upright poses only.
    let v = vehicle();
    for c in Corner::ALL {
        let g = v.corner_geometry(c);
        for z in [-0.02, 0.0, 0.015] {
            let (s, p) = g.sample(z, 0.0, &CornerPose::design()).unwrap();
            let h = 1e-5;
            let up = g.solve(z + h, 0.0, &p).unwrap();
            let dn = g.solve(z - h, 0.0, &p).unwrap();
            let v11 = (up.upright_point(&g.pushrod_outer_m) - dn.upright_point(&g.pushrod_outer_m))
                / (2.0 * h);
            let p11 = p.upright_point(&g.pushrod_outer_m);
            let p12 = g.rocker_point(&g.rocker_pushrod_m, p.rocker_rad);
            let u = (p12 - p11).normalize();
            let lever = g.rocker_axis.cross(&(p12 - g.rocker_pivot_m)).dot(&u);
            let want = v11.dot(&u) / lever;
            assert!(
                (s.arb_ratio_rad_per_m / want - 1.0).abs() < 1e-6,
                "{c:?} z={z}: rocker rate {} vs chain rule {want} rad/m",
                s.arb_ratio_rad_per_m
            );
            // Front: the torsion spring sits on the rocker axis (ratio in rad/m); rear: the spring
            // is in the coil-over with the damper (same m/m ratio).
            let spring_want = match c.axle() {
                rigsim_vehicle::Axle::Front => s.arb_ratio_rad_per_m,
                rigsim_vehicle::Axle::Rear => s.damper_ratio,
            };
            assert_eq!(s.spring_ratio, spring_want, "{c:?}");
        }
    }
}

#[test]
fn roll_stiffness_distribution_matches_the_thesis_63_percent() {
    // Thesis §5.1.5: with the Barcelona springs (17.0 N*m/deg front, 800 lbf/in rear) the bars
    // 184.6 / 74 kg*m/deg give 63 % front roll stiffness. Our wheel rates come from the solved motion
    // ratios, so this checks the rocker and pushrod geometry end to end.
    let s = rigsim_vehicle::summary::Summary::compute(&vehicle()).unwrap();
    assert!(
        (s.front_roll_stiffness_fraction - 0.63).abs() < 0.01,
        "{}",
        s.front_roll_stiffness_fraction
    );
}

#[test]
fn kc_table_interpolates_camber_and_toe_within_0_01_deg() {
    let v = vehicle();
    let tables = v.build_kc_tables().unwrap();
    let mut worst: f64 = 0.0;
    let mut cells = 0;
    for c in Corner::ALL {
        let t = &tables.corners[c.index()];
        let g = v.corner_geometry(c);
        let (zmin, dz, nz) = t.travel_grid();
        let (smin, ds, ns) = t.rack_grid();
        let mut guess = CornerPose::design();
        // The centre of every cell (the worst place for bilinear interpolation).
        for i in 0..nz - 1 {
            let cols: Vec<usize> = if ns > 1 {
                (0..ns - 1).collect()
            } else {
                vec![0]
            };
            for j in cols {
                let z = zmin + (i as f64 + 0.5) * dz;
                let s = if ns > 1 {
                    smin + (j as f64 + 0.5) * ds
                } else {
                    0.0
                };
                let (direct, p) = g.sample(z, s, &guess).unwrap();
                guess = p;
                let look = tables.corner_kc(c, z, s);
                let e = ((look.camber_rad - direct.camber_rad).abs())
                    .max((look.toe_in_rad - direct.toe_in_rad).abs())
                    / DEG;
                worst = worst.max(e);
                cells += 1;
                assert!(e < 0.01, "{c:?} z={z} s={s}: interpolation error {e} deg");
                // Exact at the nodes.
                let node = tables.corner_kc(c, zmin + i as f64 * dz, smin + j as f64 * ds);
                let (direct_node, _) = g
                    .sample(zmin + i as f64 * dz, smin + j as f64 * ds, &guess)
                    .unwrap();
                assert!((node.camber_rad - direct_node.camber_rad).abs() < 1e-10);
                // Every field survives the table's packing (checks the pack/unpack field order).
                let (a, b) = (node, direct_node);
                for (x, y) in [
                    (a.toe_in_rad, b.toe_in_rad),
                    (a.steer_rad, b.steer_rad),
                    (a.caster_rad, b.caster_rad),
                    (a.kpi_rad, b.kpi_rad),
                    (a.mechanical_trail_m, b.mechanical_trail_m),
                    (a.scrub_radius_m, b.scrub_radius_m),
                    (
                        a.kingpin_offset_at_wheel_centre_m,
                        b.kingpin_offset_at_wheel_centre_m,
                    ),
                    (
                        a.kingpin_lead_at_wheel_centre_m,
                        b.kingpin_lead_at_wheel_centre_m,
                    ),
                    (a.rocker_rad, b.rocker_rad),
                    (a.strut_compression_m, b.strut_compression_m),
                    (a.spring_ratio, b.spring_ratio),
                    (a.damper_ratio, b.damper_ratio),
                    (a.arb_ratio_rad_per_m, b.arb_ratio_rad_per_m),
                    (a.steer_per_rack_rad_per_m, b.steer_per_rack_rad_per_m),
                    (a.steering_arm_lever_m, b.steering_arm_lever_m),
                    (a.bump_steer_rad_per_m, b.bump_steer_rad_per_m),
                    (a.camber_gain_rad_per_m, b.camber_gain_rad_per_m),
                    (a.contact_lateral_per_travel, b.contact_lateral_per_travel),
                    (a.contact_forward_per_travel, b.contact_forward_per_travel),
                    (a.centre_forward_per_travel, b.centre_forward_per_travel),
                    (a.wheel_travel_m, b.wheel_travel_m),
                    (a.rack_travel_m, b.rack_travel_m),
                ] {
                    assert!(
                        (x - y).abs() < 1e-6 * y.abs().max(1.0),
                        "{c:?} node field {x} vs {y}"
                    );
                }
                for (x, y) in [
                    (a.wheel_centre_m, b.wheel_centre_m),
                    (a.contact_point_m, b.contact_point_m),
                    (a.spin_axis, b.spin_axis),
                    (a.kingpin_axis, b.kingpin_axis),
                    (a.kingpin_ground_point_m, b.kingpin_ground_point_m),
                ] {
                    assert!((x - y).norm() < 1e-9, "{c:?} node vector {x} vs {y}");
                }
            }
        }
    }
    println!("worst camber/toe interpolation error at the {cells} cell centres: {worst:.5} deg");
}

#[test]
fn kc_tables_are_deterministic_and_clamp_outside_the_grid() {
    let v = vehicle();
    let a = v.build_kc_tables().unwrap();
    let b = v.build_kc_tables().unwrap();
    assert_eq!(a, b);
    let edge = a.corner_kc(Corner::FL, 0.04, 0.025);
    let beyond = a.corner_kc(Corner::FL, 0.10, 0.08);
    assert_eq!(edge, beyond);
    // Rear corners ignore the rack.
    assert_eq!(
        a.corner_kc(Corner::RL, 0.01, 0.0),
        a.corner_kc(Corner::RL, 0.01, 0.02)
    );
}

#[test]
fn bump_and_rack_move_the_wheel_the_expected_way() {
    let v = vehicle();
    let s0 = v.corner_sample(Corner::FL, 0.0, 0.0).unwrap();
    let up = v.corner_sample(Corner::FL, 0.02, 0.0).unwrap();
    // Bump: wheel centre 20 mm higher (definition), rocker turns positive, strut compresses.
    assert!((up.wheel_centre_m.z - s0.wheel_centre_m.z - 0.02).abs() < 1e-12);
    assert!(up.rocker_rad > 0.0 && up.strut_compression_m > 0.0);
    // Rack to the left steers both front wheels left; the left (inner) wheel more (positive Ackermann).
    let l = v.corner_sample(Corner::FL, 0.0, 0.01).unwrap();
    let r = v.corner_sample(Corner::FR, 0.0, 0.01).unwrap();
    assert!(l.steer_rad > 0.0 && r.steer_rad > 0.0);
    assert!(
        l.steer_rad > r.steer_rad,
        "inner wheel steers more (positive Ackermann)"
    );
    // Static contact point and wheel centre are P9 and P10 (vehicle frame, front left).
    assert!((s0.contact_point_m - nalgebra::Vector3::new(0.0, 0.7975, 0.0)).norm() < 1e-12);
    assert!((s0.wheel_centre_m - nalgebra::Vector3::new(0.0, 0.7811, 0.2685)).norm() < 1e-12);
}

#[test]
fn rocker_arms_match_the_thesis_damper_and_spring_arms() {
    // Thesis §5.1.5: front rocker pivot to damper connection 67 mm, rear rocker pivot to spring
    // connection 76 mm. This confirms the P13/P14 roles taken from fig. 5.2.
    let v = vehicle();
    for (c, want_mm) in [(Corner::FL, 67.0), (Corner::RL, 76.0)] {
        let g = v.corner_geometry(c);
        let arm_mm = (g.rocker_strut_m - g.rocker_pivot_m).norm() * 1e3;
        assert!((arm_mm - want_mm).abs() < 0.5, "{c:?}: {arm_mm} mm");
        // The rocker axis (P13 -> P16) is perpendicular to both rocker arms (within 0.5 deg).
        for p in [g.rocker_strut_m, g.rocker_pushrod_m] {
            let cos = g.rocker_axis.dot(&(p - g.rocker_pivot_m).normalize());
            assert!(cos.abs() < 0.5f64.to_radians().sin(), "{c:?}: cos {cos}");
        }
    }
    // Thesis §5.1.4 builds the REAR rocker axis as the normal of the plane of the pushrod and the
    // coil-over (cross product of the two directions). Our axis is P13 -> P16 (a role assumed in
    // hardpoints.toml); the two agree within 0.5 deg (0.43 deg measured), which supports that role.
    let g = v.corner_geometry(Corner::RL);
    let normal = (g.rocker_pushrod_m - g.pushrod_outer_m)
        .cross(&(g.rocker_strut_m - g.strut_chassis_m))
        .normalize();
    let angle_deg = g.rocker_axis.dot(&normal).abs().min(1.0).acos() / DEG;
    assert!(
        angle_deg < 0.5,
        "rear rocker axis {angle_deg} deg off the thesis construction"
    );
}

/// The exact heading-per-kingpin-rotation factor (issue 17 §3), checked by rotating the F312's
/// design spin axis about its kingpin axis by a small angle (Rodrigues' formula) and measuring
/// the heading change directly; and its size against the small-angle factor e_z, which ignores
/// how camber couples heading to kingpin rotation (about 1.4 % on the F312 front).
#[test]
fn heading_per_kingpin_rotation_is_exact() {
    use rigsim_vehicle::kinematics::sample::heading_per_kingpin_rotation;
    let v = vehicle();
    for c in [Corner::FL, Corner::FR] {
        for rack in [0.0, 0.010] {
            let smp = v.corner_sample(c, 0.0, rack).unwrap();
            let (e, s) = (smp.kingpin_axis, smp.spin_axis);
            let heading = |s: &nalgebra::Vector3<f64>| (-s.x).atan2(s.y);
            let w = 1e-6;
            let rot = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(e), w);
            let d = heading(&(rot * s)) - heading(&(rot.inverse() * s));
            let d =
                (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
            let measured = d / (2.0 * w);
            let exact = heading_per_kingpin_rotation(&e, &s);
            assert!(
                (exact - measured).abs() < 1e-6,
                "{c:?} rack {rack}: formula {exact} vs rotated {measured}"
            );
            if rack == 0.0 {
                let diff = e.z / exact - 1.0;
                println!(
                    "{c:?}: e_z {:.5}, exact {exact:.5}, small-angle error {:.2} %",
                    e.z,
                    100.0 * diff
                );
                assert!((0.005..0.03).contains(&diff.abs()), "{c:?}: {diff}");
            }
        }
    }
}
