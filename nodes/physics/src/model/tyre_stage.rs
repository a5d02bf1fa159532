//! Tyre stage of a substep: one tyre's contact frame, vertical load, slips and forces.

use super::corner_stage::CornerKinematics;
use super::params::Params;
use super::steering_stage::Rack;
use super::{axle_of, side, State};
use crate::model_tyres::ModelTyres;
use crate::setup::Options;
use nalgebra::{Rotation3, Vector3};
use rigsim_tyre::relax::SlipKinematics;
use rigsim_tyre::{Mode, TyreInput};

/// The MF mode with turn slip (MFeval 122: limit checks, alpha*, turn slip).
const MODE_TURN_SLIP: Mode = Mode {
    limit_checks: true,
    alpha_star: true,
    turn_slip: true,
};

/// One tyre after its evaluation: its road-plane axes (world), what it was fed and what it gives
/// (ISO-W, SI).
#[derive(Debug, Clone, Copy)]
pub(super) struct TyreForces {
    /// Road-plane tyre axes, world: x along the wheel's heading projected on the road, y = n × x,
    /// n the road normal.
    pub tx: Vector3<f64>,
    pub ty: Vector3<f64>,
    pub n: Vector3<f64>,
    /// Contact-point velocity along `tx` [m/s].
    pub vx: f64,
    /// Loaded radius [m]: the wheel centre's height over the road, at most the unloaded radius.
    pub rl: f64,
    /// Effective rolling radius [m].
    pub re: f64,
    /// Slip angle [rad] and slip ratio [-] fed to the tyre (relaxed when relaxation is on).
    pub alpha: f64,
    pub kappa: f64,
    /// Inclination to the road fed to the tyre [rad].
    pub gamma: f64,
    /// Forces [N] and moments [N·m] in the tyre axes; `mz` includes the bore torque.
    pub fz: f64,
    pub fx: f64,
    pub fy: f64,
    pub mx: f64,
    pub my: f64,
    pub mz: f64,
}

/// Stage 4a: the tyre of corner `i`. Contact frame (ISO-W road-plane axes from the wheel's
/// heading and the road normal), load from the tyre's vertical stiffness and damping at the wheel
/// centre's height over the road [N], slips from the contact-point velocity in those axes
/// (first-order relaxation), inclination to the road normal, then the Magic Formula (or TBC)
/// forces, with MF turn slip and the low-speed bore torque when they are on. Updates the corner's
/// relaxation and bore-twist states, and keeps the relaxation lengths and slip stiffness the
/// evaluation gives for the next substep.
#[inline]
// A stage of one substep: it reads the model's constants, options and state and the earlier
// stages' results, each by name; a struct bundling them only for this lint would hide which.
#[allow(clippy::too_many_arguments)]
pub(super) fn tyre_forces(
    p: &Params,
    opt: &Options,
    tyres: &ModelTyres,
    s: &mut State,
    rot: &Rotation3<f64>,
    geo: &CornerKinematics,
    rack: &Rack,
    i: usize,
) -> TyreForces {
    let h = p.h;
    let a = axle_of(i);
    let kc = &geo.kc[i];
    let r_c = kc.contact_point_m - p.cg;
    // contact-point velocity, world axes
    let v_cw = rot * (s.vel + s.omega.cross(&r_c));
    let (sd, cd) = geo.steer_sin_cos[i];
    // road-plane tyre axes (ISO-W): x along the wheel's heading projected on the road,
    // y = n × x, z = the road normal n
    let n = geo.normal[i];
    let heading = rot * Vector3::new(cd, sd, 0.0);
    // +z if the heading is (numerically) along the normal
    let tx = (heading - n * heading.dot(&n))
        .try_normalize(1e-12)
        .unwrap_or_else(Vector3::z);
    let ty = n.cross(&tx);
    let vx = v_cw.dot(&tx);
    let vy = v_cw.dot(&ty);
    // tyre vertical: wheel centre height over the road under the contact point
    let road_h = geo.road_h[i];
    let road_rate = (road_h - s.road_prev[i]) / h;
    s.road_prev[i] = road_h;
    let centre_h = s.zu[i] - road_h;
    let defl = p.r0[a] - centre_h;
    let fz = if defl > 0.0 {
        (p.kz[a] * defl - p.cz[a] * (s.zu_dot[i] - road_rate)).max(0.0)
    } else {
        0.0
    };
    let rl = centre_h.min(p.r0[a]);
    let tyre = &tyres.mf[a];
    let re = rigsim_tyre::mf::effective_rolling_radius(
        &tyre.p,
        vx,
        fz.max(1.0),
        0.0,
        0.0,
        Some(s.spin[i]),
    )
    .0;
    // the tyre crate's relaxation lengths of the last evaluation (MF 6.x: K/C with the
    // load-dependent carcass stiffness; MF 5.2: PTX/PTY), scaled by the option
    let sig_x = s.sigma[i][0] * opt.tyre.relaxation_length_scale;
    let sig_y = s.sigma[i][1] * opt.tyre.relaxation_length_scale;
    let slip = s.relax[i].step(
        &SlipKinematics {
            vx_mps: vx,
            vsx_mps: vx - re * s.spin[i],
            vsy_mps: vy,
            sigma_x_m: sig_x,
            sigma_y_m: sig_y,
        },
        h,
    );
    // inclination to the road: the body's roll relative to the road normal
    // (the body's y axis in the world is R's second column)
    let roll_to_road = rot.matrix().column(1).dot(&n).clamp(-1.0, 1.0).asin();
    let gamma = (roll_to_road - side(i) * kc.camber_rad) * opt.tyre.camber_sensitivity;
    // The relaxed slip is κ = −Vsx/|Vx|: Fx = F(κ) opposes the sliding in either
    // direction (what the TBC tyre takes). The MF takes κ = −Vsx/Vx and flips Fx for
    // Vx < 0 (MFeval; its ω estimate is (1+κ)·Vx/Re). Without the sign, a wheel turning
    // forward while the car crept backward was pushed further back by the tyre: a car
    // parked in neutral on a flat road ran away in reverse (80 m/s after 5 s).
    let kappa_mf = if vx < 0.0 { -slip.kappa } else { slip.kappa };
    // A lateral-only tyre (tyre.lateral_only, the thesis's SimMechanics model) sees no
    // longitudinal slip; its Fx, Mx and My are dropped below.
    let (kappa_mf, kappa_tbc) = if opt.tyre.lateral_only {
        (0.0, 0.0)
    } else {
        (kappa_mf, slip.kappa)
    };
    // The wheel's rotation rate about the road normal: the body's yaw about it plus the
    // steering rate of this wheel (rack rate × steer per rack).
    let steer_rate = if i < 2 {
        kc.steer_per_rack_rad_per_m * s.pinion_rate * rack.per_rad
    } else {
        0.0
    };
    let omega_z = (rot * s.omega).dot(&n) + steer_rate;
    // MF 6.1 turn slip φ = −ω_z/V (tyre.turn_slip), weighted by 1 − w(V): it fades to
    // zero at standstill, where φ has no limit and the bore model takes over
    // (bore_torque.rs). Turn-slip mode changes how the MF treats camber (ζ0 = 0), so it
    // is used at every speed once on (no switch, no jump), except the last 1 mm/s,
    // where MF's turn-slip equations have no value.
    let w_low = crate::bore_torque::low_speed_weight(vx, p.bore[a].blend_speed_mps);
    let turn_slip = opt.tyre.turn_slip && vx.abs() > 1e-3;
    let phit = if turn_slip {
        -omega_z / vx.abs() * (1.0 - w_low)
    } else {
        0.0
    };
    let mode = if turn_slip {
        MODE_TURN_SLIP
    } else {
        Mode::M121
    };
    let f = tyre.evaluate_forces(
        &TyreInput {
            fz_n: fz,
            kappa: kappa_mf,
            alpha_rad: slip.alpha_rad,
            gamma_rad: gamma,
            phit_per_m: phit,
            vx_mps: vx,
            pressure_pa: None,
            omega_radps: Some(s.spin[i]),
        },
        mode,
    );
    // The MF evaluation also gives the relaxation lengths (TBC too).
    let (fx, fy, mx, my, mz) = match (&tyres.tbc, fz > 0.0) {
        (_, false) => (0.0, 0.0, 0.0, 0.0, 0.0),
        (None, true) => (f.fx, f.fy, f.mx, f.my, f.mz),
        (Some(tbc), true) => {
            let t = tbc[a].evaluate(fz, kappa_tbc, slip.alpha_rad, gamma);
            (t.fx, t.fy, 0.0, 0.0, t.mz)
        }
    };
    let (fx, mx, my) = if opt.tyre.lateral_only {
        (0.0, 0.0, 0.0)
    } else {
        (fx, mx, my)
    };
    // contact-patch bore torque at parking speed and standstill (bore_torque.rs)
    let mz = if opt.tyre.bore_torque {
        mz + s.bore[i].step(&p.bore[a], omega_z, vx, fz, f.muy, h)
    } else {
        mz
    };
    if f.sigmax_m.is_finite() && f.sigmax_m > 0.0 {
        s.sigma[i][0] = f.sigmax_m;
    }
    if f.sigmay_m.is_finite() && f.sigmay_m > 0.0 {
        s.sigma[i][1] = f.sigmay_m;
    }
    if f.kxk_n.is_finite() && f.kxk_n != 0.0 {
        s.kxk[i] = f.kxk_n;
    }
    TyreForces {
        tx,
        ty,
        n,
        vx,
        rl,
        re,
        alpha: slip.alpha_rad,
        kappa: kappa_tbc,
        gamma,
        fz,
        fx,
        fy,
        mx,
        my,
        mz,
    }
}
