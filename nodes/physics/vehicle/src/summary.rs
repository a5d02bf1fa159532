//! Vehicle-level static figures for `rigsim vehicle info`: loads, CG, roll stiffness distribution,
//! static kinematics per corner, steering ratio, Ackermann, roll centres, anti-geometry, aero loads.

use crate::frames::{Axle, Corner};
use crate::kinematics::axle;
use crate::kinematics::sample::KcSample;
use crate::kinematics::solver::SolveError;
use crate::Vehicle;
use serde::Serialize;

/// One corner's static figures, in the units of the key names.
#[derive(Debug, Clone, Serialize)]
pub struct CornerSummary {
    pub static_load_n: f64,
    pub camber_deg: f64,
    pub toe_deg: f64,
    pub caster_deg: f64,
    pub kpi_deg: f64,
    pub mechanical_trail_mm: f64,
    pub scrub_radius_mm: f64,
    pub kingpin_offset_at_wheel_centre_mm: f64,
    pub camber_gain_deg_per_10mm: f64,
    /// Toe-in change per 10 mm of bump at fixed rack (positive = more toe-in), deg.
    pub bump_toe_in_deg_per_10mm: f64,
    /// rad of rocker per m of wheel travel (front torsion spring) or m/m (rear coil-over).
    pub spring_motion_ratio: f64,
    pub damper_motion_ratio: f64,
    pub arb_motion_ratio_rad_per_m: f64,
    pub wheel_rate_n_per_mm: f64,
    pub wheel_centre_m: [f64; 3],
    pub contact_point_m: [f64; 3],
    pub unsprung_mass_kg: f64,
}

/// Aero loads at one speed (static ride heights).
#[derive(Debug, Clone, Serialize)]
pub struct AeroSummary {
    pub speed_kmh: f64,
    pub front_downforce_n: f64,
    pub rear_downforce_n: f64,
    pub drag_n: f64,
}

/// Everything `vehicle info` prints.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub name: String,
    pub total_mass_kg: f64,
    pub sprung_mass_kg: f64,
    pub front_weight_fraction: f64,
    pub cg_height_m: f64,
    /// CG in vehicle axes (x forward from the front axle, y left, z up from the ground), m.
    pub cg_m: [f64; 3],
    pub wheelbase_m: f64,
    pub front_track_m: f64,
    pub rear_track_m: f64,
    pub steering_ratio: f64,
    pub steering_arm_lever_mm: f64,
    pub ackermann_percent_at_10mm_rack: Option<f64>,
    pub front_roll_centre_height_mm: f64,
    pub rear_roll_centre_height_mm: f64,
    pub anti_dive_percent: f64,
    pub anti_squat_percent: f64,
    pub roll_stiffness_front_n_m_per_deg: f64,
    pub roll_stiffness_rear_n_m_per_deg: f64,
    pub front_roll_stiffness_fraction: f64,
    pub front_roll_stiffness_fraction_target: f64,
    pub fl: CornerSummary,
    pub fr: CornerSummary,
    pub rl: CornerSummary,
    pub rr: CornerSummary,
    pub aero: Vec<AeroSummary>,
}

/// Wheel rate of a corner at a sample, N/m: spring rate x spring motion ratio^2.
pub fn wheel_rate_n_per_m(v: &Vehicle, corner: Corner, s: &KcSample) -> f64 {
    v.spring_rate_si(corner) * s.spring_ratio * s.spring_ratio
}

/// Roll stiffness of an axle from its springs, N*m/rad: wheel rate x track^2 / 2 (a body roll phi
/// moves each wheel by track/2 x phi).
pub fn spring_roll_stiffness_n_m_per_rad(wheel_rate_n_per_m: f64, track_m: f64) -> f64 {
    wheel_rate_n_per_m * track_m * track_m / 2.0
}

impl Summary {
    /// Computes the summary by solving each corner at static.
    pub fn compute(v: &Vehicle) -> Result<Summary, SolveError> {
        let s: Vec<KcSample> = Corner::ALL
            .iter()
            .map(|&c| v.corner_sample(c, 0.0, 0.0))
            .collect::<Result<_, _>>()?;
        let (fl, fr, rl, rr) = (&s[0], &s[1], &s[2], &s[3]);
        let track = |a: &KcSample, b: &KcSample| (a.contact_point_m.y - b.contact_point_m.y).abs();
        let (tf, tr) = (track(fl, fr), track(rl, rr));
        let m = &v.masses;
        let wb = m.wheelbase_m;
        let h = m.cg_height_m;
        let roll = |axle: Axle, c: Corner, sm: &KcSample, t: f64| {
            spring_roll_stiffness_n_m_per_rad(wheel_rate_n_per_m(v, c, sm), t)
                + v.arb_roll_stiffness_n_m_per_rad(axle)
        };
        let kf = roll(Axle::Front, Corner::FL, fl, tf);
        let kr = roll(Axle::Rear, Corner::RL, rl, tr);
        let pinion = v.steering.pinion_radius_m();
        let lever = 0.5 * (fl.steering_arm_lever_m + fr.steering_arm_lever_m);
        let ack = {
            let a = v.corner_sample(Corner::FL, 0.0, 0.010)?;
            let b = v.corner_sample(Corner::FR, 0.0, 0.010)?;
            axle::ackermann_percent(&a, &b, wb)
        };
        let corner = |c: Corner, x: &KcSample| CornerSummary {
            static_load_n: v.static_wheel_load_n(c),
            camber_deg: x.camber_rad.to_degrees(),
            // (+ 0.0 turns a -0.0 into 0.0 for printing)
            toe_deg: x.toe_in_rad.to_degrees() + 0.0,
            caster_deg: x.caster_rad.to_degrees(),
            kpi_deg: x.kpi_rad.to_degrees(),
            mechanical_trail_mm: x.mechanical_trail_m * 1e3,
            scrub_radius_mm: x.scrub_radius_m * 1e3,
            kingpin_offset_at_wheel_centre_mm: x.kingpin_offset_at_wheel_centre_m * 1e3,
            camber_gain_deg_per_10mm: x.camber_gain_rad_per_m.to_degrees() * 0.01,
            bump_toe_in_deg_per_10mm: -c.side().sign() * x.bump_steer_rad_per_m.to_degrees() * 0.01,
            spring_motion_ratio: x.spring_ratio,
            damper_motion_ratio: x.damper_ratio,
            arb_motion_ratio_rad_per_m: x.arb_ratio_rad_per_m,
            wheel_rate_n_per_mm: wheel_rate_n_per_m(v, c, x) * 1e-3,
            wheel_centre_m: x.wheel_centre_m.into(),
            contact_point_m: x.contact_point_m.into(),
            unsprung_mass_kg: m.unsprung_kg(c.axle() == Axle::Front),
        };
        let rh = v.setup.static_setup.ride_height_m;
        let aero = [150.0, 230.0]
            .iter()
            .map(|&kmh| {
                let l = v.aero.loads(kmh / 3.6, rh[0], rh[1]);
                AeroSummary {
                    speed_kmh: kmh,
                    front_downforce_n: l.front_downforce_n,
                    rear_downforce_n: l.rear_downforce_n,
                    drag_n: l.drag_n,
                }
            })
            .collect();
        let deg = std::f64::consts::PI / 180.0;
        Ok(Summary {
            name: v.setup.name.clone(),
            total_mass_kg: m.total_kg,
            sprung_mass_kg: m.sprung_kg(),
            front_weight_fraction: m.front_weight_fraction,
            cg_height_m: h,
            cg_m: v.frame_refs().cg_vehicle(h).into(),
            wheelbase_m: wb,
            front_track_m: tf,
            rear_track_m: tr,
            steering_ratio: lever / pinion,
            steering_arm_lever_mm: lever * 1e3,
            ackermann_percent_at_10mm_rack: ack,
            front_roll_centre_height_mm: axle::roll_centre_height_m(fl, fr) * 1e3,
            rear_roll_centre_height_mm: axle::roll_centre_height_m(rl, rr) * 1e3,
            anti_dive_percent: axle::anti_dive_percent(
                fl,
                wb,
                h,
                v.setup.static_setup.brake_front_fraction,
            ),
            anti_squat_percent: axle::anti_squat_percent(rl, wb, h),
            roll_stiffness_front_n_m_per_deg: kf * deg,
            roll_stiffness_rear_n_m_per_deg: kr * deg,
            front_roll_stiffness_fraction: kf / (kf + kr),
            front_roll_stiffness_fraction_target: v.anti_roll_bars.target_front_fraction,
            fl: corner(Corner::FL, fl),
            fr: corner(Corner::FR, fr),
            rl: corner(Corner::RL, rl),
            rr: corner(Corner::RR, rr),
            aero,
        })
    }
}
