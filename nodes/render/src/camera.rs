//! The one place for the renderer's frame conversions: the car's pose from the vehicle state,
//! the driver's eye in the world, a channel's projection to wgpu clip space, and the
//! display-latency extrapolation of the pose.
//!
//! Frames (all right-handed, metres):
//! - **world**: the track's frame (`VehicleState::position_m`), x east, y north, z up;
//! - **body**: ISO 8855 vehicle axes fixed to the car, x forward, y left, z up, origin the
//!   vehicle state's reference point (the CG, `rigsim_schemas::VehicleState`);
//! - **eye**: origin the driver's eye, axes the body's. The rig frame of the screen file has the
//!   same axes (it is fixed to the monocoque), so a channel's `Frustum` applies to it unchanged;
//! - **view**: a channel's frame (`Frustum::basis`), x along its view direction;
//! - **clip**: wgpu's, x right, y up, z ∈ [0, 1] from the far to the near plane (reversed depth,
//!   see [`view_projection`]), w > 0 in front.

use nalgebra::{Isometry3, Matrix3, Matrix4, Point3, Rotation3, Translation3, Vector3};
use rigsim_schemas::VehicleState;

use crate::frustum::Frustum;

/// The car's pose in the world, as the vehicle state gives it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// The body frame's origin (the CG) in the world (m).
    pub position_m: [f64; 3],
    /// Roll, pitch, yaw (rad), ISO 8855 intrinsic z-y-x: world ← body is
    /// Rz(yaw)·Ry(pitch)·Rx(roll); pitch positive nose down, roll positive left side up.
    pub orientation_rad: [f64; 3],
}

impl Pose {
    /// The pose of a vehicle state.
    pub fn from_state(state: &VehicleState) -> Pose {
        Pose {
            position_m: state.position_m,
            orientation_rad: state.orientation_rad,
        }
    }

    /// World ← body rotation. `Rotation3::from_euler_angles(roll, pitch, yaw)` is
    /// Rz(yaw)·Ry(pitch)·Rx(roll), the physics model's own construction
    /// (`rigsim-physics` `model::integrate`).
    pub fn rotation(&self) -> Rotation3<f64> {
        let [roll, pitch, yaw] = self.orientation_rad;
        Rotation3::from_euler_angles(roll, pitch, yaw)
    }

    /// World ← body.
    pub fn isometry(&self) -> Isometry3<f64> {
        let [x, y, z] = self.position_m;
        Isometry3::from_parts(Translation3::new(x, y, z), self.rotation().into())
    }
}

/// World ← eye: the driver's eye at `eye_in_body_m` (body frame, m), eye axes = body axes.
pub fn eye_pose(state_pose: &Pose, eye_in_body_m: &Point3<f64>) -> Isometry3<f64> {
    state_pose.isometry() * Translation3::from(eye_in_body_m.coords)
}

/// Eye ← body, for meshes in the body frame (the car): a pure translation by −eye.
pub fn eye_from_body(eye_in_body_m: &Point3<f64>) -> Isometry3<f64> {
    Isometry3::from(Translation3::from(-eye_in_body_m.coords))
}

/// Clip ← eye for one channel: a point in the eye frame (x forward, y left, z up, m) to wgpu
/// clip space. Depth is **reversed**: z_ndc = 1 at `near_m` and 0 at `far_m` along the view
/// direction (the view pass keeps the greater depth). z_ndc = n·(f − x)/((f − n)·x) falls
/// like 1/x, and a float's steps shrink towards 0 in proportion, so the relative depth
/// resolution is about the same at every distance (2⁻²⁴ of f32). The usual mapping (0 at
/// near) spends the float's fine steps near the eye: with near 0.05 m, 1 − z_ndc ≈ n/x leaves
/// steps of ~x²/n·2⁻²⁴, 1.2 m at 1 km and 30 m at 5 km, where the ground plane's edge is.
///
/// Normalised device (x, y) are exactly the warp map's (u, v) of that channel
/// (`Frustum::project`): u = (x_ndc + 1)/2, v = (1 − y_ndc)/2, so the warp pass samples the
/// rendered image at (u, v) with v from the top row.
pub fn view_projection(frustum: &Frustum, near_m: f32, far_m: f32) -> Matrix4<f32> {
    clip_from_eye(frustum, f64::from(near_m), f64::from(far_m)).cast()
}

/// Clip ← world for one channel, composed in f64 before rounding to f32 (world coordinates of
/// a few km lose millimetres in f32; the composed matrix keeps the eye-relative precision
/// as long as the renderer's vertices are in the world frame).
pub fn world_to_clip(
    eye: &Isometry3<f64>,
    frustum: &Frustum,
    near_m: f32,
    far_m: f32,
) -> Matrix4<f32> {
    (clip_from_eye(frustum, f64::from(near_m), f64::from(far_m)) * eye.inverse().to_homogeneous())
        .cast()
}

/// `view_projection` in f64.
///
/// In the view frame a direction (x, y, z) appears at tangents right th = −y/x and up tv = z/x;
/// `Frustum::project` gives u = (th − tl)/(tr − tl), v = (tu − tv)/(tu − td). With w = x:
/// x_clip = 2u·w − w = (−2y − (tl + tr)·x)/(tr − tl), y_clip = (1 − 2v)·w =
/// (2z − (tu + td)·x)/(tu − td), and z_clip = n·f/(f − n) − n/(f − n)·x (w at x = n, 0 at x = f).
fn clip_from_eye(frustum: &Frustum, near_m: f64, far_m: f64) -> Matrix4<f64> {
    let (tl, tr, td, tu) = frustum.tangents();
    let (n, f) = (near_m, far_m);
    let w = tr - tl;
    let h = tu - td;
    #[rustfmt::skip]
    let proj = Matrix4::new(
        -(tl + tr) / w, -2.0 / w, 0.0,     0.0,
        -(tu + td) / h, 0.0,      2.0 / h, 0.0,
        -n / (f - n),   0.0,      0.0,     n * f / (f - n),
        1.0,            0.0,      0.0,     0.0,
    );
    proj * frustum.basis().inverse().to_homogeneous()
}

/// The pose `dt_s` later, assuming the body-frame velocity (m/s, `VehicleState::velocity_mps`:
/// body axes) and the body rates (rad/s, roll p, pitch q, yaw r rate about the body x, y, z
/// axes: `VehicleState::angular_velocity_rad_s`) stay constant over `dt_s`: the display-latency
/// extrapolation.
///
/// Constant body velocity and rates is a screw motion, integrated exactly:
/// R(dt) = R₀·exp(dt·[ω]×) and x(dt) = x₀ + R₀·V(dt)·v with
/// V(dt) = ∫₀^dt exp(τ[ω]×) dτ = dt·I + (1 − cos θ)/|ω|²·[ω]× + (θ − sin θ)/|ω|³·[ω]×², θ = |ω|·dt.
/// A car at constant speed and yaw rate on level ground thus moves on its circle exactly; the
/// error against the real motion is that of the twist changing over dt: ½·|a − ω × v|·dt² in
/// position (e.g. 1 g of braking over a 30 ms latency: 4.4 mm) and ½·|ω̇|·dt² in angle.
pub fn extrapolate(
    pose: &Pose,
    velocity_body_mps: [f64; 3],
    angular_velocity_body_rad_s: [f64; 3],
    dt_s: f64,
) -> Pose {
    let w = Vector3::from(angular_velocity_body_rad_s);
    let v = Vector3::from(velocity_body_mps);
    let r0 = pose.rotation();
    let wx = w.cross_matrix();
    let rate = w.norm();
    let th = rate * dt_s;
    // Below θ ≈ 1e-4 the closed form loses digits; its series to θ³ is exact to < 1e-16·dt.
    let (c1, c2) = if th < 1e-4 {
        (dt_s * dt_s / 2.0, dt_s.powi(3) / 6.0)
    } else {
        (
            (1.0 - th.cos()) / (rate * rate),
            (th - th.sin()) / rate.powi(3),
        )
    };
    let big_v = Matrix3::identity() * dt_s + wx * c1 + wx * wx * c2;
    let p = Vector3::from(pose.position_m) + r0 * (big_v * v);
    let r = r0 * Rotation3::new(w * dt_s);
    let (roll, pitch, yaw) = r.euler_angles();
    Pose {
        position_m: [p.x, p.y, p.z],
        orientation_rad: [roll, pitch, yaw],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn from_state_takes_position_and_orientation() {
        let s = VehicleState {
            position_m: [1.0, 2.0, 3.0],
            orientation_rad: [0.1, 0.2, 0.3],
            ..VehicleState::default()
        };
        let p = Pose::from_state(&s);
        assert_eq!(p.position_m, [1.0, 2.0, 3.0]);
        assert_eq!(p.orientation_rad, [0.1, 0.2, 0.3]);
    }

    #[test]
    fn eye_pose_by_hand() {
        // Hand: yaw 90° turns body +x to world +y, so an eye 1 m forward of the CG at (10, 20, 0)
        // is at (10, 21, 0); a body direction forward is world +y.
        let pose = Pose {
            position_m: [10.0, 20.0, 0.0],
            orientation_rad: [0.0, 0.0, FRAC_PI_2],
        };
        let e = eye_pose(&pose, &Point3::new(1.0, 0.0, 0.0));
        let p = e * Point3::origin();
        assert!(close(p.coords.as_slice(), &[10.0, 21.0, 0.0], 1e-12));
        let fwd = e * Vector3::x();
        assert!(close(fwd.as_slice(), &[0.0, 1.0, 0.0], 1e-12));
        // Hand: pitch +30° is nose down (ISO); an eye 1 m up tilts forward to (sin 30°, 0, cos 30°)
        // and looking forward means looking down at 30°.
        let a = 30f64.to_radians();
        let pose = Pose {
            position_m: [0.0; 3],
            orientation_rad: [0.0, a, 0.0],
        };
        let e = eye_pose(&pose, &Point3::new(0.0, 0.0, 1.0));
        let p = e * Point3::origin();
        assert!(close(p.coords.as_slice(), &[a.sin(), 0.0, a.cos()], 1e-12));
        let fwd = e * Vector3::x();
        assert!(close(fwd.as_slice(), &[a.cos(), 0.0, -a.sin()], 1e-12));
        // Hand: roll +90° (left side up) takes body +y (left) to world +z.
        let pose = Pose {
            position_m: [0.0; 3],
            orientation_rad: [FRAC_PI_2, 0.0, 0.0],
        };
        let p = eye_pose(&pose, &Point3::new(0.0, 1.0, 0.0)) * Point3::origin();
        assert!(close(p.coords.as_slice(), &[0.0, 0.0, 1.0], 1e-12));
        // Order z-y-x: yaw 90° then pitch 90° (nose down): body +x points to world −z, body +y
        // (left) to world −x (yaw took it to −x, the pitch about body y keeps it).
        let pose = Pose {
            position_m: [0.0; 3],
            orientation_rad: [0.0, FRAC_PI_2, FRAC_PI_2],
        };
        let r = pose.rotation();
        assert!(close(
            (r * Vector3::x()).as_slice(),
            &[0.0, 0.0, -1.0],
            1e-12
        ));
        assert!(close(
            (r * Vector3::y()).as_slice(),
            &[-1.0, 0.0, 0.0],
            1e-12
        ));
    }

    fn symmetric(half_h_deg: f64, half_v_deg: f64, yaw_deg: f64) -> Frustum {
        Frustum {
            yaw_deg,
            pitch_deg: 0.0,
            roll_deg: 0.0,
            left_deg: -half_h_deg,
            right_deg: half_h_deg,
            up_deg: half_v_deg,
            down_deg: -half_v_deg,
        }
    }

    fn ndc(m: &Matrix4<f32>, p: [f32; 3]) -> [f32; 4] {
        let c = m * nalgebra::Vector4::new(p[0], p[1], p[2], 1.0);
        [c.x / c.w, c.y / c.w, c.z / c.w, c.w]
    }

    #[test]
    fn reversed_depth_orders_points_a_metre_apart_at_the_ground_planes_edge() {
        // The rig's planes (near 0.05 m, far 8 km), in f32 as the GPU computes it. At 5 km the
        // usual mapping's depth steps are ~x²/n·2⁻²⁴ = 30 m (module doc), so points 1 m apart
        // would share a depth; reversed, z_ndc ≈ n/x = 1e-5 and f32 resolves 1e-5 · 2⁻²⁴.
        let m = view_projection(
            &symmetric(45.0, 45.0, 0.0),
            crate::frame_plan::NEAR_M,
            crate::frame_plan::FAR_M,
        );
        for x in [100.0f32, 1000.0, 4000.0, 5000.0] {
            let (near, far) = (ndc(&m, [x, 0.0, 0.0])[2], ndc(&m, [x + 1.0, 0.0, 0.0])[2]);
            assert!(near > far, "{x} m: {near} vs {far} 1 m beyond");
            assert!(far > 0.0 && near < 1.0, "{x} m: inside the depth range");
        }
    }

    #[test]
    fn view_projection_by_hand() {
        // Hand: a 90°×90° frustum straight ahead; near 0.1 m, far 100 m.
        let m = view_projection(&symmetric(45.0, 45.0, 0.0), 0.1, 100.0);
        // Straight ahead at the near plane: centre, depth 1 (reversed), w = 0.1.
        let c = ndc(&m, [0.1, 0.0, 0.0]);
        assert!(close(&c.map(f64::from), &[0.0, 0.0, 1.0, 0.1], 1e-6));
        // 45° to the left at the far plane: left edge (x_ndc −1), depth 0.
        let c = ndc(&m, [100.0, 100.0, 0.0]);
        assert!(close(&c.map(f64::from)[..3], &[-1.0, 0.0, 0.0], 1e-6));
        // Half-way in 1/x: x = 2n·f/(n + f) = 0.1998 m has z_ndc = n(f − x)/((f − n)x) = 0.5.
        let c = ndc(&m, [2.0 * 0.1 * 100.0 / 100.1, 0.0, 0.0]);
        assert!((f64::from(c[2]) - 0.5).abs() < 1e-6, "{c:?}");
        // 45° up: top edge, y_ndc +1 (wgpu y up), i.e. v = 0.
        let c = ndc(&m, [2.0, 0.0, 2.0]);
        assert!(close(&c.map(f64::from)[..2], &[0.0, 1.0], 1e-6));
        // Behind the eye: w < 0 (clipped).
        assert!(ndc(&m, [-1.0, 0.0, 0.0])[3] < 0.0);
        // Hand, asymmetric: left −10°, right +30°, up 5°, down −15°, yaw 20° right (MPCDI).
        // A direction 20° right of +x, level, is the view axis: tangent 0 across a span
        // tan 30° + tan 10° from tan(−10°), so u = tan 10°/(tan 10° + tan 30°) = 0.2339...,
        // and v = tan 5°/(tan 5° + tan 15°) = 0.2460....
        let f = Frustum {
            yaw_deg: 20.0,
            pitch_deg: 0.0,
            roll_deg: 0.0,
            left_deg: -10.0,
            right_deg: 30.0,
            up_deg: 5.0,
            down_deg: -15.0,
        };
        let t = |d: f64| d.to_radians().tan();
        let (u, v) = (t(10.0) / (t(10.0) + t(30.0)), t(5.0) / (t(5.0) + t(15.0)));
        let a = 20f64.to_radians();
        let c = ndc(
            &view_projection(&f, 0.1, 100.0),
            [3.0 * a.cos() as f32, -3.0 * a.sin() as f32, 0.0],
        );
        let (cu, cv) = ((f64::from(c[0]) + 1.0) / 2.0, (1.0 - f64::from(c[1])) / 2.0);
        assert!((cu - u).abs() < 1e-6 && (cv - v).abs() < 1e-6, "{cu} {cv}");
    }

    #[test]
    fn world_to_clip_is_projection_after_the_eye() {
        // Hand: eye at (10, 20, 1) yawed 90° (looking north); a point 5 m north of the eye is
        // straight ahead, one 5 m north and 5 m west is at the left edge of a 90° frustum.
        let eye = eye_pose(
            &Pose {
                position_m: [10.0, 20.0, 0.0],
                orientation_rad: [0.0, 0.0, FRAC_PI_2],
            },
            &Point3::new(0.0, 0.0, 1.0),
        );
        let m = world_to_clip(&eye, &symmetric(45.0, 45.0, 0.0), 0.1, 100.0);
        let c = ndc(&m, [10.0, 25.0, 1.0]);
        assert!(close(&c.map(f64::from)[..2], &[0.0, 0.0], 1e-5));
        let c = ndc(&m, [5.0, 25.0, 1.0]);
        assert!(close(&c.map(f64::from)[..2], &[-1.0, 0.0], 1e-5));
    }

    #[test]
    fn eye_from_body_moves_the_eye_to_the_origin() {
        let e = Point3::new(-1.0, 0.0, 0.6);
        let p = eye_from_body(&e) * Point3::new(0.0, 0.5, 0.6);
        assert!(close(p.coords.as_slice(), &[1.0, 0.5, 0.0], 1e-15));
    }

    #[test]
    fn extrapolate_straight_line() {
        // Hand: yaw 90°, 50 m/s forward, 40 ms: 2 m further north, orientation unchanged.
        let pose = Pose {
            position_m: [100.0, 0.0, 1.0],
            orientation_rad: [0.0, 0.0, FRAC_PI_2],
        };
        let p = extrapolate(&pose, [50.0, 0.0, 0.0], [0.0; 3], 0.04);
        assert!(close(&p.position_m, &[100.0, 2.0, 1.0], 1e-12));
        assert!(close(&p.orientation_rad, &pose.orientation_rad, 1e-12));
        // Body-frame velocity: sideways (vy, left) at yaw 90° is world −x.
        let p = extrapolate(&pose, [0.0, 1.0, 0.0], [0.0; 3], 1.0);
        assert!(close(&p.position_m, &[99.0, 0.0, 1.0], 1e-12));
    }

    #[test]
    fn extrapolate_constant_yaw_rate_is_the_circle() {
        // Physical law: at speed V and yaw rate r the car runs on a circle of radius R = V/r.
        // From the origin heading +x, after dt: x = R sin(r dt), y = R (1 − cos(r dt)),
        // yaw = r dt — exactly, since constant body velocity and rates is this very motion.
        let (v, r) = (40.0, 0.8); // R = 50 m
        let rad = v / r;
        for dt in [0.01, 0.05, 0.5] {
            let p = extrapolate(&Pose::default(), [v, 0.0, 0.0], [0.0, 0.0, r], dt);
            let th = r * dt;
            assert!(
                close(
                    &p.position_m,
                    &[rad * th.sin(), rad * (1.0 - th.cos()), 0.0],
                    1e-9
                ),
                "{dt}: {:?}",
                p.position_m
            );
            assert!(close(&p.orientation_rad, &[0.0, 0.0, th], 1e-12));
            // The first-order extrapolation x₀ + R₀·v·dt misses by R(1 − cos θ) ≈ V·r·dt²/2
            // sideways (0.08 m at 40 m/s, 0.8 rad/s, 50 ms); this one has no such error.
            let first_order_miss = rad * (1.0 - th.cos());
            assert!((first_order_miss - v * r * dt * dt / 2.0).abs() < v * r.powi(3) * dt.powi(4));
        }
    }

    #[test]
    fn extrapolate_turns_about_body_axes() {
        // Hand: rolled 90° (left side up) the body y axis is world z, so a body pitch rate q
        // turns the car about world z: after dt the yaw is q·dt and the roll still 90°
        // (a body "pitch" rate is a world yaw rate here).
        let pose = Pose {
            position_m: [0.0; 3],
            orientation_rad: [FRAC_PI_2, 0.0, 0.0],
        };
        let p = extrapolate(&pose, [0.0; 3], [0.0, 0.5, 0.0], 0.2);
        assert!(close(&p.orientation_rad, &[FRAC_PI_2, 0.0, 0.1], 1e-12));
        // Tiny rates take the series branch: yaw rate 1e-6 rad/s over 10 ms, 10 m/s forward:
        // 0.1 m forward and 1e-8 rad of yaw.
        let p = extrapolate(&Pose::default(), [10.0, 0.0, 0.0], [0.0, 0.0, 1e-6], 0.01);
        assert!(close(&p.position_m, &[0.1, 5e-10, 0.0], 1e-15));
        assert!((p.orientation_rad[2] - 1e-8).abs() < 1e-20);
    }
}
