//! Axle figures (roll centre, anti-dive, anti-squat) against the textbook construction from the
//! wishbone planes, computed here from the App. C numbers alone.

use rigsim_vehicle::summary::Summary;
use rigsim_vehicle::Vehicle;
use std::path::Path;

type V = [f64; 3];
fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn det(m: [V; 3]) -> f64 {
    dot(m[0], cross(m[1], m[2]))
}

/// Point on the intersection line of the wishbone planes (a, b, c each) that lies in the plane
/// n3 . p = d3 (Cramer's rule).
fn instant_centre(upper: [V; 3], lower: [V; 3], n3: V, d3: f64) -> V {
    let n1 = cross(sub(upper[1], upper[0]), sub(upper[2], upper[0]));
    let n2 = cross(sub(lower[1], lower[0]), sub(lower[2], lower[0]));
    let (d1, d2) = (dot(n1, upper[0]), dot(n2, lower[0]));
    let m = [n1, n2, n3];
    let d = det(m);
    let col = |k: usize| {
        let mut mk = m;
        for (row, dv) in mk.iter_mut().zip([d1, d2, d3]) {
            row[k] = dv;
        }
        det(mk) / d
    };
    [col(0), col(1), col(2)]
}

#[test]
fn roll_centres_and_anti_geometry_agree_with_the_wishbone_plane_construction() {
    let v = Vehicle::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../vehicles/f312"))
        .unwrap();
    let s = Summary::compute(&v).unwrap();
    // App. C, table frame (mm), right-hand corner. Upper plane: two inner points + outer; lower alike.
    let fu = [
        [17.0, -162.4, 452.0],
        [-380.0, -168.8, 418.5],
        [-65.9, -663.7, 347.3],
    ];
    let fl = [
        [190.5, -50.0, 282.0],
        [-380.0, -153.0, 263.0],
        [-23.9, -697.2, 201.8],
    ];
    let ru = [
        [309.0, -135.0, 308.1],
        [-156.0, -90.0, 279.0],
        [25.0, -623.5, 364.5],
    ];
    let rl = [
        [415.0, -150.0, 167.0],
        [121.9, -134.0, 155.5],
        [85.0, -680.0, 170.0],
    ];
    let (fcp, rcp, rwc) = (
        [0.0, -797.5, -26.5],
        [0.0, -770.0, -39.5],
        [0.0, -757.1, 238.7],
    );
    // Front view: instant centre in the plane x = 0 (through the contact point); the line from the
    // contact point through it crosses the centre line at the roll centre.
    let rc = |u, l, cp: V| {
        let ic = instant_centre(u, l, [1.0, 0.0, 0.0], 0.0);
        let t = -cp[1] / (ic[1] - cp[1]);
        t * (ic[2] - cp[2])
    };
    let (rc_f, rc_r) = (rc(fu, fl, fcp), rc(ru, rl, rcp));
    // Side view: instant centre in the plane y = contact y.
    let svf = instant_centre(fu, fl, [0.0, 1.0, 0.0], fcp[1]);
    let svr = instant_centre(ru, rl, [0.0, 1.0, 0.0], rcp[1]);
    let (wb, h) = (2800.0, 270.0);
    let anti_dive = (svf[2] - fcp[2]) / (fcp[0] - svf[0]) * wb / h
        * v.setup.static_setup.brake_front_fraction
        * 100.0;
    let anti_squat = (svr[2] - rwc[2]) / (svr[0] - rwc[0]) * wb / h * 100.0;
    println!("roll centre front {:.2} / rear {:.2} mm (planes {rc_f:.2} / {rc_r:.2}); anti-dive {:.1} % ({anti_dive:.1}); anti-squat {:.1} % ({anti_squat:.1})",
        s.front_roll_centre_height_mm, s.rear_roll_centre_height_mm, s.anti_dive_percent, s.anti_squat_percent);
    // The textbook construction treats the upright's motion as a pure rotation about the planes'
    // intersection line; the solved motion is a general screw (the axis also slides, and the tie/toe
    // rod adds bump steer), which the solver's velocities include. For the F312 the two differ by
    // about 2 mm / 2 percentage points, hence the 3 mm / 3 point tolerance.
    assert!((s.front_roll_centre_height_mm - rc_f).abs() < 3.0);
    assert!((s.rear_roll_centre_height_mm - rc_r).abs() < 3.0);
    assert!((s.anti_dive_percent - anti_dive).abs() < 3.0);
    assert!((s.anti_squat_percent - anti_squat).abs() < 3.0);
}

#[test]
fn ackermann_percent_is_100_for_ideal_and_0_for_parallel_steer() {
    // Definition (hand): ideal Ackermann steers the inner wheel so that cot(outer) - cot(inner) =
    // track / wheelbase (both wheels' axes meet on the rear axle line); parallel steer is 0 %.
    use rigsim_vehicle::kinematics::axle::ackermann_percent;
    use rigsim_vehicle::Corner;
    let v = Vehicle::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../vehicles/f312"))
        .unwrap();
    let wb = 2.8;
    let mut l = v.corner_sample(Corner::FL, 0.0, 0.010).unwrap();
    let mut r = v.corner_sample(Corner::FR, 0.0, 0.010).unwrap();
    let track = l.contact_point_m.y - r.contact_point_m.y;
    let outer = 5f64.to_radians();
    let inner = (1.0 / (1.0 / outer.tan() - track / wb)).atan();
    // Left turn: the left wheel is the inner one.
    (l.steer_rad, r.steer_rad) = (inner, outer);
    assert!((ackermann_percent(&l, &r, wb).unwrap() - 100.0).abs() < 1e-9);
    (l.steer_rad, r.steer_rad) = (outer, outer);
    assert!(ackermann_percent(&l, &r, wb).unwrap().abs() < 1e-9);
    // Right turn: the right wheel is the inner one; same percentages.
    (l.steer_rad, r.steer_rad) = (-outer, -inner);
    assert!((ackermann_percent(&l, &r, wb).unwrap() - 100.0).abs() < 1e-9);
    // Halfway between parallel and ideal is 50 %; straight ahead has none.
    (l.steer_rad, r.steer_rad) = (0.5 * (inner + outer), outer);
    assert!((ackermann_percent(&l, &r, wb).unwrap() - 50.0).abs() < 1e-9);
    (l.steer_rad, r.steer_rad) = (0.0, 0.0);
    assert!(ackermann_percent(&l, &r, wb).is_none());
}
