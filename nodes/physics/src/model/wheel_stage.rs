//! Drivetrain, brakes and wheel spin: the drive torques of the substep and each wheel's spin
//! update under drive, tyre and brake torques.

use super::params::Params;
use super::tyre_stage::TyreForces;
use super::{axle_of, State};
use crate::powertrain::{driveline, Drive, PowertrainParams};
use crate::setup::Options;

/// Stage 3: the rear drive torques [N·m], engine speed and reflected inertia from the throttle
/// (0..1), the gearbox and the rear wheels' spins at the start of the substep. Prescribed motion
/// imposes the wheel speeds instead: no drive.
pub(super) fn drive_torques(
    powertrain: &PowertrainParams,
    s: &State,
    throttle: f64,
    closed_loop: bool,
) -> Drive {
    if closed_loop {
        driveline(powertrain, &s.gearbox, throttle, s.spin[2], s.spin[3])
    } else {
        Drive::default()
    }
}

/// Stage 4e: spin of wheel `i` over one substep [rad/s]. Net torque: drive minus the tyre's Fx
/// at the loaded radius plus its rolling-resistance moment My; without slip relaxation the tyre
/// term is made implicit through the slip stiffness (stable at low speed). The brake then takes
/// up to `brake_cap` [N·m] of it, as a friction torque: it stops the wheel, never reverses it.
pub(super) fn spin_update(
    p: &Params,
    opt: &Options,
    s: &mut State,
    i: usize,
    drive: &Drive,
    brake_cap: f64,
    t: &TyreForces,
) {
    let h = p.h;
    let a = axle_of(i);
    let j = p.j_wheel[i]
        + if i >= 2 {
            drive.reflected_inertia_each
        } else {
            0.0
        };
    let t_drive = match i {
        2 => drive.torque_rl,
        3 => drive.torque_rr,
        _ => 0.0,
    };
    let mut torque = t_drive - t.fx * t.rl + t.my;
    if !opt.tyre.relaxation[a] {
        // implicit in the slip stiffness: stable at low speed
        let v = t.vx.abs().max(s.relax[i].params.vx_low_mps);
        torque /= 1.0 + h * s.kxk[i].abs() * t.re * t.rl / (j * v);
    }
    let w_free = s.spin[i] + h * torque / j;
    let brake_dw = h * brake_cap / j;
    s.spin[i] = if w_free.abs() <= brake_dw {
        0.0
    } else {
        w_free - brake_dw * w_free.signum()
    };
}
