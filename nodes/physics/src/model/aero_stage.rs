//! Aero stage of a substep: downforce from the ride-height map and drag, and their forces and
//! moments on the body.

use super::corner_stage::BodyLoads;
use super::params::Params;
use super::State;
use crate::setup::Options;
use nalgebra::{Rotation3, Vector3};
use rigsim_vehicle::data::aero::Aero;

/// The aero loads of a substep.
#[derive(Debug, Clone, Copy)]
pub(super) struct AeroForces {
    /// Downforce front, rear [N] (scaled by the options), at each axle's centre line.
    pub df: [f64; 2],
    /// Drag [N], signed with the forward velocity.
    pub drag: f64,
    /// Drag force, world axes [N]: against the CG's velocity through the (still) air.
    f_drag: Vector3<f64>,
    /// Total downforce, world axes [N]: along the mean road normal under the car, downwards.
    f_df: Vector3<f64>,
    /// Unit direction of the downforce in body axes.
    df_dir_b: Vector3<f64>,
}

/// Stage 5: downforce front/rear from the ride-height map × dynamic pressure at the forward
/// body velocity [N], scaled by the options, along the mean of the four road normals `normal`;
/// drag [N] at the CG (height assumed) against its world velocity `v_w` [m/s].
#[inline]
pub(super) fn aero(
    p: &Params,
    opt: &Options,
    aero: &Aero,
    s: &State,
    rot: &Rotation3<f64>,
    v_w: Vector3<f64>,
    normal: &[Vector3<f64>; 4],
) -> AeroForces {
    let vfwd = s.vel[0];
    let rh = [
        ride_height(p, rot, s.pos.z, 0),
        ride_height(p, rot, s.pos.z, 1),
    ];
    let loads = aero.loads(vfwd.abs(), rh[0], rh[1]);
    let df = [
        loads.front_downforce_n * opt.front_downforce_scale,
        loads.rear_downforce_n * opt.rear_downforce_scale,
    ];
    let drag = loads.drag_n * opt.drag_scale * vfwd.signum();
    // wind axes: drag against the CG's velocity through the (still) air, downforce along
    // the mean road normal under the car
    let v_mag = v_w.norm();
    let f_drag = if v_mag > 0.0 {
        v_w * (-drag.abs() / v_mag)
    } else {
        Vector3::zeros()
    };
    // (+z if the normals cancel, which a road under a car does not do)
    let n_mean = ((normal[0] + normal[1]) + (normal[2] + normal[3]))
        .try_normalize(1e-12)
        .unwrap_or_else(Vector3::z);
    let f_df = n_mean * -(df[0] + df[1]);
    AeroForces {
        df,
        drag,
        f_drag,
        f_df,
        df_dir_b: rot.inverse_transform_vector(&-n_mean),
    }
}

impl AeroForces {
    /// Add the aero forces to the body loads: drag and downforce on the car (world), each
    /// axle's downforce as a moment about the CG (body axes).
    pub fn add_to(&self, p: &Params, loads: &mut BodyLoads) {
        let (f_drag, f_df) = (self.f_drag, self.f_df);
        loads.f_horizontal[0] += f_drag.x + f_df.x;
        loads.f_horizontal[1] += f_drag.y + f_df.y;
        loads.fz_sprung += f_drag.z + f_df.z;
        for a in 0..2 {
            let r = Vector3::new(p.axle_x[a] - p.cg.x, 0.0, 0.0);
            loads.m_body += r.cross(&(self.df_dir_b * self.df[a]));
        }
    }
}

/// Ride height of axle `a` [m]: the static ride height (setup.toml) plus the body's rise at that
/// axle over the reset state, where the car stands at its static ride heights.
fn ride_height(p: &Params, rot: &Rotation3<f64>, z_cg: f64, a: usize) -> f64 {
    let r = Vector3::new(p.axle_x[a] - p.cg.x, 0.0, -p.cg.z);
    let z = z_cg + (rot * r).z;
    p.ride_height0[a] + z - p.static_offset
}
