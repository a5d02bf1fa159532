//! What one frame draws, from the newest vehicle state: the pose it shows (extrapolated over
//! the state's age and the display latency), each channel's clip matrix, and the car's nose and
//! front wheels placed in the world at that pose. Pure: the render node feeds it the state and
//! the clock, the GPU draws what it returns.

use nalgebra::{Matrix4, Point3};
use rigsim_schemas::VehicleState;

use crate::calibration::Calibration;
use crate::camera::{extrapolate, eye_pose, world_to_clip, Pose};
use crate::frustum::Frustum;
use crate::scene::{car, CarGeometry, Mesh};

/// Near clipping plane (m): in front of the eye, behind the nose's nearest visible part.
pub const NEAR_M: f32 = 0.05;
/// Far clipping plane (m): beyond the ground plane's edge (`scene::world` reaches 5 km out,
/// so 8 km keeps its corners).
pub const FAR_M: f32 = 8000.0;

/// The per-room, per-car constants of every frame.
#[derive(Debug, Clone)]
pub struct FramePlan {
    /// One per channel (projector), in the calibration's order.
    pub frusta: Vec<Frustum>,
    /// The car's nose and wheels, and the driver's eye in the body frame.
    pub car: CarGeometry,
    /// The display's own delay (s): from the frame leaving the GPU to light on the screen
    /// (the projectors' input lag), added to the state's age when extrapolating.
    pub display_latency_s: f64,
}

/// One frame's inputs for the GPU.
#[derive(Debug, Clone)]
pub struct PlannedFrame {
    /// The pose shown (world ← body).
    pub pose: Pose,
    /// How far the pose was extrapolated past the state (s).
    pub extrapolated_s: f64,
    /// Clip ← world for each channel.
    pub view_projections: Vec<Matrix4<f32>>,
    /// The nose and steered front wheels in the world frame, at `pose`.
    pub car_world: Mesh,
}

/// Longest extrapolation (s): a state older than this is shown where it was plus this much
/// motion, not flung along its velocity (a stalled physics, a lost link): 0.1 s at 80 m/s is
/// 8 m, enough to hide a VM pause and short enough not to invent a lap.
pub const MAX_EXTRAPOLATION_S: f64 = 0.1;

impl FramePlan {
    /// The channels of `calibration`, the car of `car`.
    pub fn new(calibration: &Calibration, car: CarGeometry, display_latency_s: f64) -> FramePlan {
        FramePlan {
            frusta: calibration.regions.iter().map(|r| r.frustum).collect(),
            car,
            display_latency_s,
        }
    }

    /// The frame for `state`, received `age_s` seconds ago (its age when this frame is drawn).
    pub fn plan(&self, state: &VehicleState, age_s: f64) -> PlannedFrame {
        let dt = (age_s.max(0.0) + self.display_latency_s).min(MAX_EXTRAPOLATION_S);
        let pose = extrapolate(
            &Pose::from_state(state),
            state.velocity_mps,
            state.angular_velocity_rad_s,
            dt,
        );
        let eye = eye_pose(&pose, &self.car.eye_m);
        let view_projections = self
            .frusta
            .iter()
            .map(|f| world_to_clip(&eye, f, NEAR_M, FAR_M))
            .collect();
        // Front left and front right road-wheel steer angles (ISO 8855, positive left).
        let (fl, fr) = (state.corners[0].steer_rad, state.corners[1].steer_rad);
        let mut car_world = car(&self.car, fl, fr);
        let to_world = pose.isometry();
        for v in &mut car_world.vertices {
            let p = Point3::new(
                f64::from(v.position[0]),
                f64::from(v.position[1]),
                f64::from(v.position[2]),
            );
            let w = to_world * p;
            v.position = [w.x as f32, w.y as f32, w.z as f32];
        }
        PlannedFrame {
            pose,
            extrapolated_s: dt,
            view_projections,
            car_world,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::room::Room;
    use crate::screen_file;
    use std::path::Path;

    fn plan(latency_s: f64) -> FramePlan {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let room: Room = screen_file::load(&root.join("rig/screen-f312-room.toml")).unwrap();
        let cal = Calibration::compute(&room).unwrap();
        let car = CarGeometry::load(&root.join("vehicles/f312")).unwrap();
        FramePlan::new(&cal, car, latency_s)
    }

    fn moving(speed_mps: f64) -> VehicleState {
        VehicleState {
            position_m: [100.0, 50.0, 0.3],
            orientation_rad: [0.0, 0.0, std::f64::consts::FRAC_PI_2],
            velocity_mps: [speed_mps, 0.0, 0.0],
            ..Default::default()
        }
    }

    #[test]
    fn the_pose_shown_is_ahead_by_the_age_plus_the_display_latency() {
        // 50 m/s heading north (yaw 90°), 10 ms old, 20 ms display latency: 30 ms × 50 m/s =
        // 1.5 m further north (hand calculation)
        let f = plan(0.020).plan(&moving(50.0), 0.010);
        assert!((f.extrapolated_s - 0.030).abs() < 1e-12);
        assert!((f.pose.position_m[0] - 100.0).abs() < 1e-9, "{:?}", f.pose);
        assert!((f.pose.position_m[1] - 51.5).abs() < 1e-9, "{:?}", f.pose);
        assert_eq!(f.view_projections.len(), 3);
    }

    #[test]
    fn a_stale_state_is_not_flung_along_its_velocity() {
        // 2 s old: capped at MAX_EXTRAPOLATION_S, 0.1 s × 50 m/s = 5 m (hand calculation)
        let f = plan(0.020).plan(&moving(50.0), 2.0);
        assert_eq!(f.extrapolated_s, MAX_EXTRAPOLATION_S);
        assert!((f.pose.position_m[1] - 55.0).abs() < 1e-9, "{:?}", f.pose);
    }

    #[test]
    fn the_car_moves_with_the_eye_so_the_nose_stays_put_on_screen() {
        // The same car at two places: every car vertex lands on the same clip coordinates,
        // since the eye and the nose move together (a rigid body seen from inside itself).
        let p = plan(0.0);
        let a = p.plan(&moving(0.0), 0.0);
        let mut other = moving(0.0);
        other.position_m = [-300.0, 1200.0, 4.0];
        other.orientation_rad = [0.02, -0.01, 2.5];
        let b = p.plan(&other, 0.0);
        let clip = |m: &Matrix4<f32>, v: &[f32; 3]| {
            let c = m * nalgebra::Vector4::new(v[0], v[1], v[2], 1.0);
            (c.x / c.w, c.y / c.w, c.w)
        };
        let centre = 1; // the middle channel sees the nose
        let mut compared = 0;
        for (va, vb) in a.car_world.vertices.iter().zip(&b.car_world.vertices) {
            let (xa, ya, wa) = clip(&a.view_projections[centre], &va.position);
            let (xb, yb, _) = clip(&b.view_projections[centre], &vb.position);
            // the vertices this channel shows (in front, inside the frustum)
            if wa > NEAR_M && xa.abs() <= 1.0 && ya.abs() <= 1.0 {
                compared += 1;
                // f32 world coordinates near 1.2 km: ~0.1 mm of a vertex ~1 m away, 1e-3 of
                // NDC is 0.6 px of a 1280 px channel
                assert!(
                    (xa - xb).abs() < 1e-3 && (ya - yb).abs() < 1e-3,
                    "{:?} {:?}: ({xa}, {ya}) vs ({xb}, {yb}), w {wa}",
                    va.position,
                    vb.position
                );
            }
        }
        assert!(
            compared > 50,
            "{compared} car vertices in the middle channel's view"
        );
    }
}
