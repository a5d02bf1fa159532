//! Steering stages of a substep: the pinion and rack from the steering wheel (first), the kingpin
//! moment of each front tyre carried to the rack (per corner), and the column torque at the hands
//! (last, after the tyre forces are known). The kingpin geometry itself is `crate::steering`.

use super::corner_stage::CornerKinematics;
use super::params::Params;
use super::tyre_stage::TyreForces;
use super::{State, SteeringOut};
use crate::setup::SteeringOptions;
use crate::steering::{kingpin_moment, KingpinParts, TyreAxes, WheelLoads};
use nalgebra::Rotation3;

/// The steering wheel in a substep (the driver's or the FFB motor's position input).
#[derive(Debug, Clone, Copy)]
pub(super) struct SteeringWheel {
    /// Angle [rad], + = left, interpolated to the end of the substep.
    pub angle: f64,
    /// Filtered rate [rad/s] and acceleration [rad/s²] (`crate::steering::ColumnKinematics`).
    pub rate: f64,
    pub acc: f64,
}

/// Where the rack is this substep.
#[derive(Debug, Clone, Copy)]
pub(super) struct Rack {
    /// Rack travel per pinion radian [m/rad]: the pinion radius over `steering_ratio_scale`.
    pub per_rad: f64,
    /// Pinion angle at which the rack reaches its end stop [rad].
    pub pinion_limit: f64,
    /// Rack travel [m], + = left, within ± the rack's maximum travel.
    pub travel_m: f64,
}

/// Stage 1: the pinion and the rack. With a rigid column the pinion is the steering wheel
/// (clamped at the rack's end stops) and turns at its rate; with a compliant column it is the
/// state integrated by [`column`] and only read here.
pub(super) fn pinion_and_rack(
    p: &Params,
    st: &SteeringOptions,
    s: &mut State,
    wheel: &SteeringWheel,
) -> Rack {
    // steering_ratio_scale multiplies the steering ratio (steering-wheel angle per road-wheel
    // angle): > 1 is slower steering, less rack travel per steering-wheel radian.
    let rack_per_rad = p.pinion_r / st.steering_ratio_scale;
    let pinion_limit = p.rack_max / rack_per_rad;
    if !st.column_compliance {
        s.pinion = wheel.angle.clamp(-pinion_limit, pinion_limit);
        s.pinion_rate = wheel.rate;
    }
    let rack = (s.pinion * rack_per_rad).clamp(-p.rack_max, p.rack_max);
    Rack {
        per_rad: rack_per_rad,
        pinion_limit,
        travel_m: rack,
    }
}

/// The front tyres' pull on the rack, summed over the substep's corners.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct RackLoads {
    /// Kingpin-moment parts carried to the rack [N] (each × its kingpin rotation per rack metre).
    pub parts: KingpinParts,
    /// Rack force [N], + = pushing the rack left: the sum of `parts`, accumulated as it goes.
    pub force_n: f64,
}

/// One front tyre's kingpin moment on the rack.
pub(super) struct KingpinOnRack {
    /// The moment's parts about the kingpin axis [N·m].
    parts: KingpinParts,
    /// Kingpin rotation per metre of rack [rad/m].
    per_rack: f64,
}

impl RackLoads {
    /// Add a front tyre: the moment about its kingpin times the kingpin rotation per rack metre
    /// (virtual work: a rack force [N]).
    pub fn add(&mut self, k: &KingpinOnRack) {
        self.parts = self.parts.add(&k.parts.scaled(k.per_rack));
        self.force_n += k.parts.total() * k.per_rack;
    }
}

/// Kingpin moment of a front tyre (`crate::steering::kingpin_moment`): the tyre's forces and
/// moments at its contact point about the kingpin axis of the K&C sample `kc`, with the kingpin
/// ground point moved forward by `caster_trail_offset` [m] along the wheel's heading. The tyre
/// axes are the road-frame ones seen from the (rolled, pitched) body, where the geometry is.
#[inline]
pub(super) fn kingpin_on_rack(
    st: &SteeringOptions,
    rot: &Rotation3<f64>,
    geo: &CornerKinematics,
    i: usize,
    t: &TyreForces,
) -> KingpinOnRack {
    let kc = &geo.kc[i];
    let (sd, cd) = geo.steer_sin_cos[i];
    let mut ap = kc.kingpin_ground_point_m;
    ap.x += cd * st.caster_trail_offset;
    ap.y += sd * st.caster_trail_offset;
    let parts = kingpin_moment(
        &WheelLoads {
            fx: t.fx,
            fy: t.fy,
            fz: t.fz,
            mx: t.mx,
            my: t.my,
            mz: t.mz,
        },
        // the road-frame tyre axes seen from the (rolled, pitched) body, where the
        // kingpin geometry is
        &TyreAxes {
            x: rot.inverse_transform_vector(&t.tx),
            y: rot.inverse_transform_vector(&t.ty),
            z: rot.inverse_transform_vector(&t.n),
        },
        kc.contact_point_m,
        ap,
        kc.kingpin_axis,
    );
    KingpinOnRack {
        parts,
        // kingpin rotation per metre of rack (exact: camber couples heading to it)
        per_rack: kc.kingpin_rotation_per_rack_rad_per_m(),
    }
}

/// Last stage: the steering column. The rack force [N] through the pinion gives the rack torque
/// [N·m]. A rigid column hands it to the steering wheel less the column's inertia, damping and
/// friction (at the wheel's rate and acceleration); a compliant column is a torsion spring with
/// damping between the wheel and the pinion, whose inertia is integrated here (semi-implicit
/// Euler over `p.h`). Returns the torque at the hands (+ = towards the left) and its breakdown.
#[inline]
pub(super) fn column(
    p: &Params,
    st: &SteeringOptions,
    s: &mut State,
    rack: &Rack,
    on_rack: &RackLoads,
    wheel: &SteeringWheel,
) -> SteeringOut {
    let h = p.h;
    let (sw, sw_rate, sw_acc) = (wheel.angle, wheel.rate, wheel.acc);
    let rack_per_rad = rack.per_rad;
    let rack_force = on_rack.force_n;
    let t_rack = rack_force * rack_per_rad;
    let parts_nm = on_rack.parts.scaled(rack_per_rad);
    let fric = |w: f64| st.column_friction * (w / st.friction_velocity).tanh();
    let column_torque = if st.column_compliance {
        // the twisting element: a spring with damping on its rate of twist (without it
        // the pinion's mode, ~40 Hz, would ring on undamped)
        let twist = sw - s.pinion;
        let t_column =
            st.column_stiffness * twist + st.column_twist_damping * (sw_rate - s.pinion_rate);
        let jp = st.column_inertia.max(1e-4);
        let acc =
            (t_rack + t_column - st.column_damping * s.pinion_rate - fric(s.pinion_rate)) / jp;
        s.pinion_rate += h * acc;
        s.pinion = (s.pinion + h * s.pinion_rate).clamp(-rack.pinion_limit, rack.pinion_limit);
        -t_column
    } else {
        t_rack - st.column_inertia * sw_acc - st.column_damping * sw_rate - fric(sw_rate)
    };
    let rack_now = (s.pinion * rack_per_rad).clamp(-p.rack_max, p.rack_max);
    SteeringOut {
        column_torque_nm: column_torque,
        rack_force_n: rack_force,
        parts_nm,
        column_part_nm: column_torque - parts_nm.total(),
        rack_travel_m: rack_now,
        pinion_rad: s.pinion,
    }
}
