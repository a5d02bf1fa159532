//! Corner stages of a substep: where each wheel is relative to the body (kinematics), the
//! suspension force it pushes the body up with, and what its contact force does to the body and
//! to the wheel (the corner's share of the body loads).

use super::params::Params;
use super::tyre_stage::TyreForces;
use super::{side, State};
use crate::road::Road;
use crate::setup::Options;
use nalgebra::{Rotation3, Vector3};
use rigsim_vehicle::{Corner, KcSample, KcTables};

/// Where the four corners are at the start of a substep (index fl, fr, rl, rr).
#[derive(Debug, Clone, Copy)]
pub(super) struct CornerKinematics {
    /// Wheel travel from design [m], + = bump: unsprung height minus the body point's height.
    pub travel: [f64; 4],
    /// Its rate [m/s].
    pub travel_rate: [f64; 4],
    /// The K&C sample at (travel, rack travel) (rack 0 on the rear).
    pub kc: [KcSample; 4],
    /// `sin_cos` of each wheel's steer angle (the sample's `steer_rad`).
    pub steer_sin_cos: [(f64, f64); 4],
    /// CG → contact point, world axes [m].
    pub r_cw: [Vector3<f64>; 4],
    /// Road height under each contact point [m].
    pub road_h: [f64; 4],
    /// Unit road normal under each contact point, world axes.
    pub normal: [Vector3<f64>; 4],
}

/// Stage 2: corner kinematics. Wheel travel is the unsprung mass's height over the body point
/// above it (the design wheel centre carried by the body: position + R·r), its rate the
/// difference of their vertical velocities (world z of R (v + ω × r)); the K&C tables give the
/// wheel's geometry at that travel and `rack_m` [m] of rack travel, and the road is sampled
/// under the contact point.
#[inline]
pub(super) fn kinematics(
    p: &Params,
    kc_tables: &KcTables,
    s: &State,
    rot: &Rotation3<f64>,
    rack_m: f64,
    road: &dyn Road,
) -> CornerKinematics {
    let mut travel = [0.0; 4];
    let mut travel_rate = [0.0; 4];
    let mut samples = [None; 4];
    let mut r_cw = [Vector3::zeros(); 4]; // CG → contact point, world axes
    let mut road_h = [0.0; 4];
    let mut normal = [Vector3::zeros(); 4]; // road normal under each contact point, world
    for i in 0..4 {
        let r_wc = p.design_wc[i] - p.cg;
        let wc_world = rot * r_wc;
        let zb = s.pos.z + wc_world.z;
        // vertical velocity of the body point: world z of R (v + ω × r)
        let vb = rot * (s.vel + s.omega.cross(&r_wc));
        travel[i] = s.zu[i] - zb;
        travel_rate[i] = s.zu_dot[i] - vb.z;
        let corner = Corner::ALL[i];
        let kc = kc_tables.corner_kc(corner, travel[i], if i < 2 { rack_m } else { 0.0 });
        // the road under the contact point
        r_cw[i] = rot * (kc.contact_point_m - p.cg);
        let (x, y) = (s.pos.x + r_cw[i].x, s.pos.y + r_cw[i].y);
        let (h, n) = road.sample(x, y);
        (road_h[i], normal[i]) = (h, n.into());
        samples[i] = Some(kc);
    }
    let kc = samples.map(|k| k.unwrap());
    CornerKinematics {
        travel,
        travel_rate,
        steer_sin_cos: kc.map(|k| k.steer_rad.sin_cos()),
        kc,
        r_cw,
        road_h,
        normal,
    }
}

/// Suspension force at wheel `i` [N], + pushes the body up (and the wheel down): preload (the
/// design position carries the static weight), the spring through its motion ratio (front
/// torsion spring: rocker angle × rate × rocker per travel; rear coil-over: compression × rate ×
/// ratio), the damper through the square of its ratio, the axle's anti-roll bar on the travel
/// difference, and the progressive bump stop or the droop strap.
pub(super) fn suspension_force(p: &Params, opt: &Options, geo: &CornerKinematics, i: usize) -> f64 {
    let kc = &geo.kc[i];
    let travel = &geo.travel;
    let a = super::axle_of(i);
    let spring = p.spring_rate[i]
        * if p.rotational[i] {
            kc.rocker_rad
        } else {
            kc.strut_compression_m
        }
        * kc.spring_ratio;
    let damper = p.damper[i] * kc.damper_ratio * kc.damper_ratio * geo.travel_rate[i];
    let other = i ^ 1;
    let arb = p.arb[a] * (travel[i] - travel[other]);
    let mut stop = 0.0;
    if travel[i] > opt.bump_stop_gap {
        let d = travel[i] - opt.bump_stop_gap;
        stop = opt.bump_stop_rate * d * (1.0 + d / opt.bump_stop_progression);
    } else if travel[i] < -opt.droop_limit {
        stop = opt.bump_stop_rate * (travel[i] + opt.droop_limit);
    }
    p.preload[i] + spring + damper + arb + stop
}

/// The non-gravitational loads of a substep, summed over the corners (then aero).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct BodyLoads {
    /// Horizontal forces on the whole car, world x/y [N] (they move the total mass).
    pub f_horizontal: [f64; 2],
    /// Vertical force on the sprung mass, world z [N].
    pub fz_sprung: f64,
    /// Moment on the body about the CG, body axes [N·m].
    pub m_body: Vector3<f64>,
    /// Net vertical force on each unsprung mass, world z [N].
    pub wheel_force: [f64; 4],
}

impl BodyLoads {
    /// Add corner `i`: the tyre's contact force as a world vector (road-plane Fx, Fy; load along
    /// the normal), the suspension force `f_susp` [N] and the linkage reaction
    /// `Q = F · d(contact)/d(travel)` of the horizontal tyre force on the travel coordinate
    /// (front view: roll centre; side view: anti-dive, or anti-squat where the drive pushes),
    /// applied as an internal pair wheel (+Q) / body (−Q). The vertical contact force loads the
    /// wheel; the horizontal one moves the car and acts on the body at the contact point; the
    /// aligning moment acts about the road normal.
    #[inline]
    // A stage of one substep: it reads the model's constants, options and state and the earlier
    // stages' results, each by name; a struct bundling them only for this lint would hide which.
    #[allow(clippy::too_many_arguments)]
    pub fn add_corner(
        &mut self,
        p: &Params,
        s: &State,
        rot: &Rotation3<f64>,
        geo: &CornerKinematics,
        t: &TyreForces,
        f_susp: f64,
        i: usize,
        closed_loop: bool,
    ) {
        let kc = &geo.kc[i];
        let (tx, ty, n) = (t.tx, t.ty, t.n);
        let (fx, fy, fz) = (t.fx, t.fy, t.fz);
        // the contact force in the world: tyre forces in the road plane, load along n. Its
        // vertical part loads the wheel (and through the suspension the body); its
        // horizontal part moves the car and acts on the body at the contact point.
        let f_contact = tx * fx + ty * fy + n * fz;
        let f_h = Vector3::new(f_contact.x, f_contact.y, 0.0);
        let f_hb = rot.inverse_transform_vector(&f_h);
        let (fxb, fyb) = (f_hb.x, f_hb.y);
        // linkage reaction of the horizontal tyre force on the wheel-travel coordinate
        let drive_here = i >= 2 && fx > 0.0 && closed_loop;
        let fwd = if drive_here {
            kc.centre_forward_per_travel
        } else {
            kc.contact_forward_per_travel
        };
        let q = side(i) * kc.contact_lateral_per_travel * fyb + fwd * fxb;
        self.wheel_force[i] = f_contact.z - f_susp + q;
        self.fz_sprung += f_susp - q;
        self.f_horizontal[0] += f_h.x;
        self.f_horizontal[1] += f_h.y;
        // moments on the body: horizontal contact force at the contact point (on the road),
        // suspension force at the wheel, aligning moment about the road normal
        let r_cw = geo.r_cw[i];
        let r_ground = Vector3::new(r_cw.x, r_cw.y, geo.road_h[i].min(s.pos.z) - s.pos.z);
        let mh = rot.inverse_transform_vector(&r_ground.cross(&f_h));
        let mv = r_wc_xy(&p.design_wc[i], &p.cg).cross(&Vector3::new(0.0, 0.0, f_susp - q));
        let mzb = rot.inverse_transform_vector(&(n * t.mz));
        self.m_body += mh + mv + mzb;
    }
}

/// CG → wheel centre in the body's x-y plane [m] (the suspension force acts vertically there).
fn r_wc_xy(wc: &Vector3<f64>, cg: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(wc.x - cg.x, wc.y - cg.y, 0.0)
}
