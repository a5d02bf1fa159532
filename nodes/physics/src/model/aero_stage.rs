//! Aero stage of a substep: downforce from the ride-height map and drag, and their forces and
//! moments on the body.

use super::corner_stage::BodyLoads;
use super::params::Params;
use super::vec3::{add3, cross3, dot3, mul, mul_t, scale3, unit, Mat3};
use super::State;
use crate::setup::Options;
use rigsim_vehicle::data::aero::Aero;

/// The aero loads of a substep.
#[derive(Debug, Clone, Copy)]
pub(super) struct AeroForces {
    /// Downforce front, rear [N] (scaled by the options), at each axle's centre line.
    pub df: [f64; 2],
    /// Drag [N], signed with the forward velocity.
    pub drag: f64,
    /// Drag force, world axes [N]: against the CG's velocity through the (still) air.
    f_drag: [f64; 3],
    /// Total downforce, world axes [N]: along the mean road normal under the car, downwards.
    f_df: [f64; 3],
    /// Unit direction of the downforce in body axes.
    df_dir_b: [f64; 3],
}

/// Stage 5: downforce front/rear from the ride-height map × dynamic pressure at the forward
/// body velocity [N], scaled by the options, along the mean of the four road normals `normal`;
/// drag [N] at the CG (height assumed) against its world velocity `v_w` [m/s].
pub(super) fn aero(
    p: &Params,
    opt: &Options,
    aero: &Aero,
    s: &State,
    rot: &Mat3,
    v_w: [f64; 3],
    normal: &[[f64; 3]; 4],
) -> AeroForces {
    let vfwd = s.vel[0];
    let rh = [
        ride_height(p, rot, s.pos[2], 0),
        ride_height(p, rot, s.pos[2], 1),
    ];
    let loads = aero.loads(vfwd.abs(), rh[0], rh[1]);
    let df = [
        loads.front_downforce_n * opt.front_downforce_scale,
        loads.rear_downforce_n * opt.rear_downforce_scale,
    ];
    let drag = loads.drag_n * opt.drag_scale * vfwd.signum();
    // wind axes: drag against the CG's velocity through the (still) air, downforce along
    // the mean road normal under the car
    let v_mag = dot3(v_w, v_w).sqrt();
    let f_drag = if v_mag > 0.0 {
        scale3(v_w, -drag.abs() / v_mag)
    } else {
        [0.0; 3]
    };
    let n_mean = unit(add3(add3(normal[0], normal[1]), add3(normal[2], normal[3])));
    let f_df = scale3(n_mean, -(df[0] + df[1]));
    AeroForces {
        df,
        drag,
        f_drag,
        f_df,
        df_dir_b: mul_t(rot, scale3(n_mean, -1.0)),
    }
}

impl AeroForces {
    /// Add the aero forces to the body loads: drag and downforce on the car (world), each
    /// axle's downforce as a moment about the CG (body axes).
    pub fn add_to(&self, p: &Params, loads: &mut BodyLoads) {
        let (f_drag, f_df) = (self.f_drag, self.f_df);
        loads.f_horizontal[0] += f_drag[0] + f_df[0];
        loads.f_horizontal[1] += f_drag[1] + f_df[1];
        loads.fz_sprung += f_drag[2] + f_df[2];
        for a in 0..2 {
            let r = [p.axle_x[a] - p.cg[0], 0.0, 0.0];
            let m = cross3(r, scale3(self.df_dir_b, self.df[a]));
            for k in 0..3 {
                loads.m_body[k] += m[k];
            }
        }
    }
}

/// Ride height of axle `a` [m]: the static ride height (setup.toml) plus the body's rise at that
/// axle over the reset state, where the car stands at its static ride heights.
fn ride_height(p: &Params, rot: &Mat3, z_cg: f64, a: usize) -> f64 {
    let r = [p.axle_x[a] - p.cg[0], 0.0, -p.cg[2]];
    let z = z_cg + mul(rot, r)[2];
    p.ride_height0[a] + z - p.static_offset
}
