//! Integration stage of a substep: body, unsprung masses and attitude (semi-implicit Euler), and
//! prescribed motion imposed on the result.

use super::corner_stage::BodyLoads;
use super::params::Params;
use super::vec3::{add3, cross3, mul_t, rotation, scale3, Mat3};
use super::{State, G};
use crate::inputs::PrescribedMotion;

/// Stage 6: advance the state by `p.h` [s] under `loads` (semi-implicit Euler: the rates first,
/// the positions with the new rates). Translation is integrated in the world frame, where the
/// forces are (so a body attitude alone pushes nothing along the ground): horizontal forces over
/// the total mass, vertical over the sprung mass; the body-axis velocity is the new world velocity
/// seen from the new attitude. `rot` is the attitude and `v_w` the world CG velocity [m/s] at the
/// start of the substep. Returns the specific force at the CG in body axes [m/s²] (what an
/// accelerometer on the body reads).
pub(super) fn body(
    p: &Params,
    s: &mut State,
    rot: &Mat3,
    v_w: [f64; 3],
    loads: &BodyLoads,
) -> [f64; 3] {
    let h = p.h;
    let (f_horizontal, fz_sprung, m_body) = (loads.f_horizontal, loads.fz_sprung, loads.m_body);
    let a_w = [
        f_horizontal[0] / p.m_total,
        f_horizontal[1] / p.m_total,
        fz_sprung / p.m_sprung - G,
    ];
    let acc_spec = mul_t(rot, [a_w[0], a_w[1], a_w[2] + G]);
    let v_w_new = add3(v_w, scale3(a_w, h));
    let i3 = p.inertia;
    let iw = [i3[0] * s.omega[0], i3[1] * s.omega[1], i3[2] * s.omega[2]];
    let gyro = cross3(s.omega, iw);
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
    let (pp, q, r) = (s.omega[0], s.omega[1], s.omega[2]);
    s.euler[0] += h * (pp + (q * sf + r * cf) * tt);
    s.euler[1] += h * (q * cf - r * sf);
    s.euler[2] += h * (q * sf + r * cf) / ct;
    let rot2 = rotation(s.euler);
    s.vel = mul_t(&rot2, v_w_new);
    for k in 0..3 {
        s.pos[k] += h * v_w_new[k];
    }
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
    s.vel[0] = pm.speed_mps;
    for i in 0..4 {
        let free = vx_wheel[i] / re[i];
        s.spin[i] = match (i, pm.front_wheel_speeds_rad_s) {
            (0, Some(w)) => w[0],
            (1, Some(w)) => w[1],
            _ => free,
        };
    }
}
