//! Axle-level kinematics from the two corners' samples: roll centre, anti-dive/anti-squat, Ackermann.

use super::sample::KcSample;

/// Kinematic roll-centre height above the ground, m: intersection (front view) of the two lines
/// from each contact point perpendicular to its upright-fixed contact point's velocity (equivalently
/// through each side's front-view instant centre). `left`, `right` at the same wheel travel.
pub fn roll_centre_height_m(left: &KcSample, right: &KcSample) -> f64 {
    let (cl, cr) = (&left.contact_point_m, &right.contact_point_m);
    // Left line: z = cl.z - (y - cl.y) kL ; right line: z = cr.z + (y - cr.y) kR,
    // k = outboard / vertical velocity of the upright point at the contact patch.
    let (kl, kr) = (
        left.contact_lateral_per_travel,
        right.contact_lateral_per_travel,
    );
    let denom = kl + kr;
    let ground = 0.5 * (cl.z + cr.z);
    if denom.abs() < 1e-12 {
        // Parallel lines: contact points move straight up; the roll centre is at the ground.
        return cl.z - ground;
    }
    let y = (cl.z - cr.z + cl.y * kl + cr.y * kr) / denom;
    cl.z - (y - cl.y) * kl - ground
}

/// Anti-dive of a front axle with outboard brakes, percent: tan(side-view swing-arm angle at the
/// contact patch) x wheelbase / CG height x front brake share x 100.
pub fn anti_dive_percent(
    front: &KcSample,
    wheelbase_m: f64,
    cg_height_m: f64,
    brake_front_fraction: f64,
) -> f64 {
    front.contact_forward_per_travel * wheelbase_m / cg_height_m * brake_front_fraction * 100.0
}

/// Anti-squat of a rear axle driven through drive shafts (torque reacted inboard), percent:
/// tan(side-view swing-arm angle at the wheel centre) x wheelbase / CG height x 100. The wheel centre
/// moving rearward in bump (swing-arm centre ahead and above) gives positive anti-squat.
pub fn anti_squat_percent(rear: &KcSample, wheelbase_m: f64, cg_height_m: f64) -> f64 {
    -rear.centre_forward_per_travel * wheelbase_m / cg_height_m * 100.0
}

/// Ackermann percentage of a steered front axle (100 = ideal Ackermann for the axle's track and the
/// wheelbase, 0 = parallel steer, negative = anti-Ackermann), from two samples at the same rack
/// travel. `None` when the wheels are not steered (|mean steer| < 0.1 deg).
pub fn ackermann_percent(left: &KcSample, right: &KcSample, wheelbase_m: f64) -> Option<f64> {
    let mean = 0.5 * (left.steer_rad + right.steer_rad);
    if mean.abs() < 0.1f64.to_radians() {
        return None;
    }
    // Angles are the wheels' headings (static toe included; it is zero for the F312). For a right
    // turn the roles swap and the signs flip so that both angles are positive.
    let sign = mean.signum();
    let (inner, outer) = if sign > 0.0 {
        (left.steer_rad, right.steer_rad)
    } else {
        (-right.steer_rad, -left.steer_rad)
    };
    let track = (left.contact_point_m.y - right.contact_point_m.y).abs();
    let inner_ideal = (1.0 / (1.0 / outer.tan() - track / wheelbase_m)).atan();
    Some((inner - outer) / (inner_ideal - outer) * 100.0)
}
