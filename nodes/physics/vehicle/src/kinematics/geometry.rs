//! One corner's linkage in the vehicle frame (ISO 8855, m) at the design position, built from the
//! hardpoint table through `crate::frames`.

use crate::data::hardpoints::{AxleHardpoints, PointRole, StrutKind};
use crate::frames::{Corner, FrameRefs};
use nalgebra::{Rotation3, Unit, Vector3};

/// Which body-to-upright link a length belongs to (index into `CornerGeometry::link_lengths_m`).
pub const LINK_NAMES: [&str; 5] = [
    "upper_front",
    "upper_rear",
    "lower_front",
    "lower_rear",
    "tie_rod",
];

/// The linkage of one corner at the design position (zero wheel travel, zero rack travel).
#[derive(Debug, Clone, PartialEq)]
pub struct CornerGeometry {
    pub corner: Corner,
    /// Front corners steer: the tie-rod inner end moves with the rack along +y.
    pub steerable: bool,
    /// Body-side ends of the five links: upper front, upper rear, lower front, lower rear, tie/toe rod.
    pub inner_m: [Vector3<f64>; 5],
    /// Upright-side ends: upper ball joint, upper ball joint, lower ball joint, lower ball joint,
    /// tie/toe rod outer (the wishbone outers repeat so index k pairs with `inner_m[k]`).
    pub outer_m: [Vector3<f64>; 5],
    /// Rigid link lengths, m, in the order of `LINK_NAMES`.
    pub link_lengths_m: [f64; 5],
    /// Upper and lower ball joints (the kingpin axis runs lower -> upper).
    pub upper_ball_joint_m: Vector3<f64>,
    pub lower_ball_joint_m: Vector3<f64>,
    pub wheel_centre_m: Vector3<f64>,
    /// Design contact point (P9).
    pub contact_point_m: Vector3<f64>,
    /// Wheel spin axis, unit, pointing outboard, at static (includes static toe).
    pub spin_axis: Vector3<f64>,
    /// Wheel-centre to contact-point distance at static, m (kept constant: no tyre deflection here).
    pub loaded_radius_m: f64,
    /// Pushrod: upright end, rocker end, length.
    pub pushrod_outer_m: Vector3<f64>,
    pub rocker_pushrod_m: Vector3<f64>,
    pub pushrod_length_m: f64,
    /// Rocker pivot and unit rotation axis, oriented so that bump turns the rocker positively.
    pub rocker_pivot_m: Vector3<f64>,
    pub rocker_axis: Unit<Vector3<f64>>,
    /// Strut (damper front / coil-over rear): rocker end and chassis end, static length.
    pub rocker_strut_m: Vector3<f64>,
    pub strut_chassis_m: Vector3<f64>,
    pub strut_length_m: f64,
    pub strut: StrutKind,
}

impl CornerGeometry {
    /// Builds a corner from its axle's table. `toe_in_rad` is the static toe, positive toe-in,
    /// applied as a rotation of the wheel about the vertical (a tie-rod length change would give the
    /// same wheel; the link lengths of the table are kept).
    pub fn new(corner: Corner, table: &AxleHardpoints, refs: &FrameRefs, toe_in_rad: f64) -> Self {
        let axle = corner.axle();
        let side = corner.side();
        let p = |role: PointRole| {
            let t = table.get(role);
            refs.table_to_vehicle(axle, side, [t.x_mm, t.y_mm, t.z_mm])
        };
        let ubj = p(PointRole::UpperWishboneOuter);
        let lbj = p(PointRole::LowerWishboneOuter);
        let tro = p(PointRole::TieRodOuter);
        let inner_m = [
            p(PointRole::UpperWishboneFrontInner),
            p(PointRole::UpperWishboneRearInner),
            p(PointRole::LowerWishboneFrontInner),
            p(PointRole::LowerWishboneRearInner),
            p(PointRole::TieRodInner),
        ];
        let outer_m = [ubj, ubj, lbj, lbj, tro];
        let link_lengths_m = std::array::from_fn(|k| (outer_m[k] - inner_m[k]).norm());
        let wc = p(PointRole::WheelCentre);
        let cp = p(PointRole::ContactPoint);
        // Wheel plane at zero toe: contains the x axis and the wheel-centre -> contact-point line
        // (P9 and P10 share X = 0 in the table). Its normal, outboard, is the spin axis.
        let mut spin = Vector3::x().cross(&(cp - wc)).normalize();
        if spin.y * side.sign() < 0.0 {
            spin = -spin;
        }
        // Toe-in turns the wheel's front toward the centre line: a yaw of -toe on the left, +toe on
        // the right; the spin axis yaws with it.
        let yaw = -side.sign() * toe_in_rad;
        let spin_axis = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw) * spin;
        let pushrod_outer_m = p(PointRole::PushrodOuter);
        let rocker_pushrod_m = p(PointRole::RockerPushrod);
        let rocker_pivot_m = p(PointRole::RockerPivot);
        let rocker_strut_m = p(PointRole::RockerDamper);
        let strut_chassis_m = p(PointRole::DamperChassis);
        let mut axis = (p(PointRole::RockerAxisPoint) - rocker_pivot_m).normalize();
        // Orient the axis so that bump (pushrod outer end moving up and pushing along the pushrod)
        // turns the rocker positively: the rocker end of the pushrod then moves along the pushrod,
        // away from the upright.
        let along = (rocker_pushrod_m - pushrod_outer_m).normalize();
        if axis.cross(&(rocker_pushrod_m - rocker_pivot_m)).dot(&along) < 0.0 {
            axis = -axis;
        }
        Self {
            corner,
            steerable: axle == crate::frames::Axle::Front,
            inner_m,
            outer_m,
            link_lengths_m,
            upper_ball_joint_m: ubj,
            lower_ball_joint_m: lbj,
            wheel_centre_m: wc,
            contact_point_m: cp,
            spin_axis,
            loaded_radius_m: (cp - wc).norm(),
            pushrod_length_m: (rocker_pushrod_m - pushrod_outer_m).norm(),
            pushrod_outer_m,
            rocker_pushrod_m,
            rocker_pivot_m,
            rocker_axis: Unit::new_normalize(axis),
            strut_length_m: (rocker_strut_m - strut_chassis_m).norm(),
            rocker_strut_m,
            strut_chassis_m,
            strut: table.strut,
        }
    }

    /// Position of a rocker point after the rocker turned by `angle_rad` about its axis.
    pub fn rocker_point(&self, point_m: &Vector3<f64>, angle_rad: f64) -> Vector3<f64> {
        let r = Rotation3::from_axis_angle(&self.rocker_axis, angle_rad);
        self.rocker_pivot_m + r * (point_m - self.rocker_pivot_m)
    }
}
