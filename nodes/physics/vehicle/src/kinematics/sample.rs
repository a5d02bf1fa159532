//! Kinematic quantities of one corner at one (wheel travel, rack travel): the row type of the K&C
//! tables. Vehicle frame (ISO 8855: x forward, y left, z up), SI units, angles in rad.
//!
//! Sign conventions (both sides alike, so left and right values of a symmetric car are equal):
//! * camber: negative = top of the wheel leans toward the car's centre line;
//! * toe_in: positive = front of the wheel points toward the centre line;
//! * steer: yaw of the wheel heading about +z, positive = wheel points left (ISO);
//! * caster: positive = kingpin top rearward; KPI: positive = kingpin top inboard;
//! * mechanical trail: positive = kingpin axis meets the ground ahead of the contact point;
//! * scrub radius: positive = contact point outboard of the kingpin's ground point;
//! * kingpin offset at the wheel centre: wheel centre outboard of the kingpin axis, horizontally;
//! * wheel travel: wheel-centre rise relative to the body, + = bump; rack travel + = rack to the left.

use super::geometry::CornerGeometry;
use super::solver::{CornerPose, SolveError};
use crate::data::hardpoints::StrutKind;
use nalgebra::Vector3;

/// Step of the central differences for gradients, m (wheel travel and rack travel). The truncation
/// error is O(h^2 f''') -- about 1e-8 relative for this linkage.
pub const DIFF_STEP_M: f64 = 1e-4;

/// Kinematics and compliance-free ("K") properties of one corner at one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KcSample {
    /// Wheel-centre rise relative to the body, m.
    pub wheel_travel_m: f64,
    /// Rack travel, m (0 on the rear).
    pub rack_travel_m: f64,
    pub camber_rad: f64,
    pub toe_in_rad: f64,
    pub steer_rad: f64,
    pub caster_rad: f64,
    pub kpi_rad: f64,
    /// Wheel centre, m.
    pub wheel_centre_m: Vector3<f64>,
    /// Tyre contact point (lowest point of the rigid wheel of the design loaded radius), m.
    pub contact_point_m: Vector3<f64>,
    /// Wheel spin axis, unit, outboard.
    pub spin_axis: Vector3<f64>,
    /// Kingpin (steering) axis, unit, from the lower to the upper ball joint.
    pub kingpin_axis: Vector3<f64>,
    /// Where the kingpin axis meets the horizontal plane through the contact point, m.
    pub kingpin_ground_point_m: Vector3<f64>,
    pub mechanical_trail_m: f64,
    pub scrub_radius_m: f64,
    /// Horizontal lateral offset of the wheel centre from the kingpin axis at wheel-centre height, m.
    pub kingpin_offset_at_wheel_centre_m: f64,
    /// Longitudinal offset of the kingpin axis ahead of the wheel centre at its height, m.
    pub kingpin_lead_at_wheel_centre_m: f64,
    /// Rocker rotation from static, rad, + in bump.
    pub rocker_rad: f64,
    /// Strut (damper front / coil-over rear) compression from static, m.
    pub strut_compression_m: f64,
    /// Spring motion ratio: rocker rad per m of wheel travel (torsion spring, front) or m of coil
    /// compression per m of wheel travel (coil-over, rear). Wheel rate = rate x ratio^2.
    pub spring_ratio: f64,
    /// Damper motion ratio: m of damper compression per m of wheel travel.
    pub damper_ratio: f64,
    /// Anti-roll-bar motion ratio: rocker rad per m of wheel travel (the bars are taken as rocker
    /// driven; their stiffness is given per axle roll angle, so this is for information).
    pub arb_ratio_rad_per_m: f64,
    /// d(steer)/d(rack), rad/m (0 on the rear).
    pub steer_per_rack_rad_per_m: f64,
    /// Effective steering-arm lever d(rack)/d(steer), m/rad (0 on the rear).
    pub steering_arm_lever_m: f64,
    /// d(steer)/d(wheel travel) at fixed rack, rad/m (bump steer).
    pub bump_steer_rad_per_m: f64,
    /// d(camber)/d(wheel travel), rad/m.
    pub camber_gain_rad_per_m: f64,
    /// Outboard velocity over vertical velocity of the upright point at the contact patch (front-view
    /// swing-arm slope); roll-centre height above ground = |contact y| x this for a symmetric axle.
    pub contact_lateral_per_travel: f64,
    /// Forward velocity over vertical velocity of the upright point at the contact patch (side view;
    /// anti-dive with outboard brakes).
    pub contact_forward_per_travel: f64,
    /// Forward velocity over vertical velocity of the wheel centre (side view; anti-squat/-lift with
    /// drive or brake torque reacted inboard).
    pub centre_forward_per_travel: f64,
}

/// Number of f64 in a packed `KcSample` (the K&C table stores samples packed).
pub const PACKED_LEN: usize = 38;

impl KcSample {
    /// Flattens to an array (the table's storage), in a fixed field order.
    pub fn pack(&self) -> [f64; PACKED_LEN] {
        let v = |a: &Vector3<f64>| [a.x, a.y, a.z];
        let mut out = [0.0; PACKED_LEN];
        let scalars = [
            self.wheel_travel_m,
            self.rack_travel_m,
            self.camber_rad,
            self.toe_in_rad,
            self.steer_rad,
            self.caster_rad,
            self.kpi_rad,
            self.mechanical_trail_m,
            self.scrub_radius_m,
            self.kingpin_offset_at_wheel_centre_m,
            self.kingpin_lead_at_wheel_centre_m,
            self.rocker_rad,
            self.strut_compression_m,
            self.spring_ratio,
            self.damper_ratio,
            self.arb_ratio_rad_per_m,
            self.steer_per_rack_rad_per_m,
            self.steering_arm_lever_m,
            self.bump_steer_rad_per_m,
            self.camber_gain_rad_per_m,
            self.contact_lateral_per_travel,
            self.contact_forward_per_travel,
            self.centre_forward_per_travel,
        ];
        out[..23].copy_from_slice(&scalars);
        let vecs = [
            v(&self.wheel_centre_m),
            v(&self.contact_point_m),
            v(&self.spin_axis),
            v(&self.kingpin_axis),
        ];
        for (i, a) in vecs.iter().enumerate() {
            out[23 + 3 * i..26 + 3 * i].copy_from_slice(a);
        }
        out[35..38].copy_from_slice(&v(&self.kingpin_ground_point_m));
        out
    }

    /// Inverse of `pack`; unit vectors are re-normalised (interpolation shortens them slightly).
    pub fn unpack(a: &[f64; PACKED_LEN]) -> Self {
        let v = |i: usize| Vector3::new(a[i], a[i + 1], a[i + 2]);
        Self {
            wheel_travel_m: a[0],
            rack_travel_m: a[1],
            camber_rad: a[2],
            toe_in_rad: a[3],
            steer_rad: a[4],
            caster_rad: a[5],
            kpi_rad: a[6],
            mechanical_trail_m: a[7],
            scrub_radius_m: a[8],
            kingpin_offset_at_wheel_centre_m: a[9],
            kingpin_lead_at_wheel_centre_m: a[10],
            rocker_rad: a[11],
            strut_compression_m: a[12],
            spring_ratio: a[13],
            damper_ratio: a[14],
            arb_ratio_rad_per_m: a[15],
            steer_per_rack_rad_per_m: a[16],
            steering_arm_lever_m: a[17],
            bump_steer_rad_per_m: a[18],
            camber_gain_rad_per_m: a[19],
            contact_lateral_per_travel: a[20],
            contact_forward_per_travel: a[21],
            centre_forward_per_travel: a[22],
            wheel_centre_m: v(23),
            contact_point_m: v(26),
            spin_axis: v(29).normalize(),
            kingpin_axis: v(32).normalize(),
            kingpin_ground_point_m: v(35),
        }
    }
}

/// Pose-only quantities (no gradients).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PoseMetrics {
    pub camber_rad: f64,
    pub toe_in_rad: f64,
    pub steer_rad: f64,
    pub caster_rad: f64,
    pub kpi_rad: f64,
    pub wheel_centre: Vector3<f64>,
    pub contact_point: Vector3<f64>,
    pub spin_axis: Vector3<f64>,
    pub kingpin_axis: Vector3<f64>,
    pub kingpin_ground: Vector3<f64>,
    pub trail: f64,
    pub scrub: f64,
    pub kp_offset_wc: f64,
    pub kp_lead_wc: f64,
    pub strut_compression: f64,
}

impl CornerGeometry {
    /// Contact point of a wheel with centre `wc` and spin axis `spin`: the lowest point of the wheel
    /// circle of the design loaded radius.
    pub fn contact_from(&self, wc: &Vector3<f64>, spin: &Vector3<f64>) -> Vector3<f64> {
        let z = Vector3::z();
        let down = -(z - spin * spin.dot(&z)).normalize();
        wc + down * self.loaded_radius_m
    }

    pub(crate) fn pose_metrics(&self, pose: &CornerPose) -> PoseMetrics {
        let side = self.corner.side().sign();
        let wc = pose.upright_point(&self.wheel_centre_m);
        let spin = pose.upright_dir(&self.spin_axis);
        let cp = self.contact_from(&wc, &spin);
        // Heading: spin axis pointing left, crossed with up, gives the rolling direction.
        let heading = (spin * side).cross(&Vector3::z()).normalize();
        let steer = heading.y.atan2(heading.x);
        let outboard = Vector3::z().cross(&heading) * side;
        let ubj = pose.upright_point(&self.upper_ball_joint_m);
        let lbj = pose.upright_point(&self.lower_ball_joint_m);
        let kp = (ubj - lbj).normalize();
        let at_height = |h: f64| lbj + kp * ((h - lbj.z) / kp.z);
        let g = at_height(cp.z);
        let k_wc = at_height(wc.z);
        let strut_now = self.rocker_point(&self.rocker_strut_m, pose.rocker_rad);
        PoseMetrics {
            camber_rad: -spin.z.clamp(-1.0, 1.0).asin(),
            toe_in_rad: -side * steer,
            steer_rad: steer,
            caster_rad: (-kp.x).atan2(kp.z),
            kpi_rad: (-side * kp.y).atan2(kp.z),
            wheel_centre: wc,
            contact_point: cp,
            spin_axis: spin,
            kingpin_axis: kp,
            kingpin_ground: g,
            trail: (g - cp).dot(&heading),
            scrub: (cp - g).dot(&outboard),
            kp_offset_wc: (wc - k_wc).dot(&outboard),
            kp_lead_wc: (k_wc - wc).dot(&heading),
            strut_compression: self.strut_length_m - (strut_now - self.strut_chassis_m).norm(),
        }
    }

    /// Full sample at (wheel travel, rack travel), with gradients by central differences of the
    /// solver. `guess` is a nearby solved pose (e.g. the previous grid node) or the design pose.
    pub fn sample(
        &self,
        wheel_travel_m: f64,
        rack_travel_m: f64,
        guess: &CornerPose,
    ) -> Result<(KcSample, CornerPose), SolveError> {
        let h = DIFF_STEP_M;
        let rack = if self.steerable { rack_travel_m } else { 0.0 };
        let pose = self.solve(wheel_travel_m, rack, guess)?;
        let up = self.solve(wheel_travel_m + h, rack, &pose)?;
        let dn = self.solve(wheel_travel_m - h, rack, &pose)?;
        let m = self.pose_metrics(&pose);
        let (mu, md) = (self.pose_metrics(&up), self.pose_metrics(&dn));
        let d_dz = |a: f64, b: f64| (a - b) / (2.0 * h);
        // Velocity of the upright point now at the contact patch, and of the wheel centre.
        let l_cp = pose.rotation.inverse() * (m.contact_point - pose.translation);
        let v_cp = (up.upright_point(&l_cp) - dn.upright_point(&l_cp)) / (2.0 * h);
        let v_wc = (mu.wheel_centre - md.wheel_centre) / (2.0 * h);
        let side = self.corner.side().sign();
        let (steer_per_rack, lever) = if self.steerable {
            let l = self.solve(wheel_travel_m, rack + h, &pose)?;
            let r = self.solve(wheel_travel_m, rack - h, &pose)?;
            let g = (self.pose_metrics(&l).steer_rad - self.pose_metrics(&r).steer_rad) / (2.0 * h);
            (g, 1.0 / g)
        } else {
            (0.0, 0.0)
        };
        let rocker_rate = d_dz(up.rocker_rad, dn.rocker_rad);
        let strut_rate = d_dz(mu.strut_compression, md.strut_compression);
        let spring_ratio = match self.strut {
            StrutKind::Damper => rocker_rate,
            StrutKind::Coilover => strut_rate,
        };
        let s = KcSample {
            wheel_travel_m,
            rack_travel_m: rack,
            camber_rad: m.camber_rad,
            toe_in_rad: m.toe_in_rad,
            steer_rad: m.steer_rad,
            caster_rad: m.caster_rad,
            kpi_rad: m.kpi_rad,
            wheel_centre_m: m.wheel_centre,
            contact_point_m: m.contact_point,
            spin_axis: m.spin_axis,
            kingpin_axis: m.kingpin_axis,
            kingpin_ground_point_m: m.kingpin_ground,
            mechanical_trail_m: m.trail,
            scrub_radius_m: m.scrub,
            kingpin_offset_at_wheel_centre_m: m.kp_offset_wc,
            kingpin_lead_at_wheel_centre_m: m.kp_lead_wc,
            rocker_rad: pose.rocker_rad,
            strut_compression_m: m.strut_compression,
            spring_ratio,
            damper_ratio: strut_rate,
            arb_ratio_rad_per_m: rocker_rate,
            steer_per_rack_rad_per_m: steer_per_rack,
            steering_arm_lever_m: lever,
            bump_steer_rad_per_m: d_dz(mu.steer_rad, md.steer_rad),
            camber_gain_rad_per_m: d_dz(mu.camber_rad, md.camber_rad),
            contact_lateral_per_travel: side * v_cp.y / v_cp.z,
            contact_forward_per_travel: v_cp.x / v_cp.z,
            centre_forward_per_travel: v_wc.x / v_wc.z,
        };
        Ok((s, pose))
    }
}

/// How fast the wheel's heading (its yaw, the steer angle) turns per unit rotation of the upright
/// about the kingpin axis `kingpin_axis` (unit, pointing up), for a wheel whose spin axis is
/// `spin_axis` (either direction): with ds = e × s the spin axis's motion,
/// dψ/dθ = (s_x·(e×s)_y − s_y·(e×s)_x) / (s_x² + s_y²); at zero steer (s_x = 0) this is
/// e_z − e_y·s_z/s_y. Camber (s_z ≠ 0) couples the kingpin's lateral inclination into heading, so
/// the factor differs from e_z alone (by about 1.4 % on the F312 front). Any frame, as long as
/// both vectors are in it with z up.
pub fn heading_per_kingpin_rotation(kingpin_axis: &Vector3<f64>, spin_axis: &Vector3<f64>) -> f64 {
    let (e, s) = (kingpin_axis, spin_axis);
    let ds = e.cross(s);
    (s.x * ds.y - s.y * ds.x) / (s.x * s.x + s.y * s.y)
}

impl KcSample {
    /// Rotation of the upright about its kingpin axis per metre of rack travel [rad/m]: the
    /// steer-angle gradient over [`heading_per_kingpin_rotation`]. By virtual work, a moment M
    /// about the kingpin needs a rack force M × this.
    pub fn kingpin_rotation_per_rack_rad_per_m(&self) -> f64 {
        let h = heading_per_kingpin_rotation(&self.kingpin_axis, &self.spin_axis);
        self.steer_per_rack_rad_per_m / h
    }
}
