//! Integration stage of a substep: body, unsprung masses and attitude (semi-implicit Euler), and
//! prescribed motion imposed on the result.

use super::corner_stage::BodyLoads;
use super::params::Params;
use super::{State, G};
use crate::inputs::PrescribedMotion;
use nalgebra::{Rotation3, Vector3};

/// Stage 6: advance the state by `p.h` [s] under `loads` (semi-implicit Euler: the rates first,
/// the positions with the new rates). Translation is integrated in the world frame, where the
/// forces are (so a body attitude alone pushes nothing along the ground): horizontal forces over
/// the total mass, vertical over the sprung mass; the body-axis velocity is the new world velocity
/// seen from the new attitude. `rot` is the attitude and `v_w` the world CG velocity [m/s] at the
/// start of the substep. Returns the specific force at the CG in body axes [m/s²] (what an
/// accelerometer on the body reads).
#[inline]
pub(super) fn body(
    p: &Params,
    s: &mut State,
    rot: &Rotation3<f64>,
    v_w: Vector3<f64>,
    loads: &BodyLoads,
) -> Vector3<f64> {
    let h = p.h;
    let (f_horizontal, fz_sprung, m_body) = (loads.f_horizontal, loads.fz_sprung, loads.m_body);
    let a_w = Vector3::new(
        f_horizontal[0] / p.m_total,
        f_horizontal[1] / p.m_total,
        fz_sprung / p.m_sprung - G,
    );
    let acc_spec = rot.inverse_transform_vector(&Vector3::new(a_w.x, a_w.y, a_w.z + G));
    let v_w_new = v_w + a_w * h;
    let i3 = p.inertia;
    let iw = Vector3::new(i3[0] * s.omega.x, i3[1] * s.omega.y, i3[2] * s.omega.z);
    let gyro = s.omega.cross(&iw);
    for k in 0..3 {
        s.omega[k] += h * (m_body[k] - gyro[k]) / i3[k];
    }
    for i in 0..4 {
        s.zu_dot[i] += h * (loads.wheel_force[i] / p.m_unsprung[i] - G);
        s.zu[i] += h * s.zu_dot[i];
    }
    // Euler-angle rates from the body rates (z-y-x), cos θ kept off zero
    let (sf, cf) = s.euler[0].sin_cos();
    let ct = s.euler[1].cos().max(0.05);
    let tt = s.euler[1].tan();
    let (pp, q, r) = (s.omega.x, s.omega.y, s.omega.z);
    s.euler[0] += h * (pp + (q * sf + r * cf) * tt);
    s.euler[1] += h * (q * cf - r * sf);
    s.euler[2] += h * (q * sf + r * cf) / ct;
    let rot2 = Rotation3::from_euler_angles(s.euler[0], s.euler[1], s.euler[2]);
    s.vel = rot2.inverse_transform_vector(&v_w_new);
    s.pos += v_w_new * h;
    acc_spec
}

/// Prescribed motion (thesis §5.1.7): impose the forward speed [m/s] and the front wheel speeds
/// [rad/s] when given; the other wheels roll freely at their contact speed `vx_wheel` [m/s] over
/// their effective rolling radius `re` [m].
pub(super) fn impose_prescribed(
    s: &mut State,
    pm: &PrescribedMotion,
    vx_wheel: &[f64; 4],
    re: &[f64; 4],
) {
    s.vel.x = pm.speed_mps;
    for i in 0..4 {
        let free = vx_wheel[i] / re[i];
        s.spin[i] = match (i, pm.front_wheel_speeds_rad_s) {
            (0, Some(w)) => w[0],
            (1, Some(w)) => w[1],
            _ => free,
        };
    }
}
