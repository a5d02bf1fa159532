//! First-order transient slip: contact-point deflection form (Pacejka, *Tire and Vehicle
//! Dynamics* 2012, ch. 7, eqs. 7.9–7.10 and the low-speed damping of §7.2 / MF-Tyre):
//!
//! ```text
//!   du/dt + |Vx|·u/σκ = −Vsx        κ' = u/σκ − (DAMP_VLOW/σκ)·w(Vx)·Vsx
//!   dv/dt + |Vx|·v/σα =  Vsy        tan α' = v/σα − (DAMP_VLOW/σα)·w(Vx)·Vsy
//! ```
//!
//! `u`, `v` are the longitudinal and lateral deflections of the contact point [m], σ the
//! relaxation lengths from the .tir file ([`crate::Tyre::relaxation_lengths`]). Vsx = Vx − Re·Ω
//! and Vsy = lateral slip velocity of the contact point, both in ISO-W axes: the book writes
//! −Vsy because its adapted-SAE y axis points the other way; in ISO-W the steady state is
//! tan α' = Vsy/|Vx| = tan α (MFeval: `Vsy = tan(alpha)·|Vx|`).
//!
//! Low speed: the equations are integrated exactly for inputs held over the step (exponential
//! integrator, stable for any dt and any speed, including Vx = 0 where they reduce to a spring
//! deflection du/dt = −Vsx). Below VXLOW an artificial damping term with weight
//! w = ½(1 + cos(π|Vx|/VXLOW)) suppresses the undamped carcass oscillation, and the deflection
//! is limited to the file's slip range (|u| ≤ σκ·KPUMAX, |v| ≤ σα·tan ALPMAX): beyond it the
//! contact slides, so the state neither blows up nor winds up at standstill.

use crate::tir::Tyre;

/// Constants of the relaxation model, taken from the .tir file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxationParams {
    /// Speed below which the low-speed damping fades in [m/s] (VXLOW).
    pub vx_low_mps: f64,
    /// Low-speed damping time constant [s] (DAMP_VLOW: damping = DAMP_VLOW × stiffness).
    pub damp_vlow_s: f64,
    /// Largest |κ'| the deflection may represent (KPUMAX).
    pub kappa_max: f64,
    /// Largest |α'| the deflection may represent [rad] (ALPMAX).
    pub alpha_max_rad: f64,
}

impl RelaxationParams {
    /// Parameters from a tyre file.
    pub fn from_tyre(tyre: &Tyre) -> Self {
        let p = &tyre.p;
        RelaxationParams {
            vx_low_mps: p.VXLOW.max(1e-3),
            damp_vlow_s: p.DAMP_VLOW,
            kappa_max: p.KPUMAX.abs().max(p.KPUMIN.abs()),
            alpha_max_rad: p.ALPMAX.abs().max(p.ALPMIN.abs()).min(1.5),
        }
    }
}

/// Kinematic inputs of one step (ISO-W, SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipKinematics {
    /// Forward speed of the contact centre [m/s].
    pub vx_mps: f64,
    /// Longitudinal slip velocity Vx − Re·Ω [m/s].
    pub vsx_mps: f64,
    /// Lateral slip velocity of the contact point [m/s].
    pub vsy_mps: f64,
    /// Longitudinal relaxation length [m].
    pub sigma_x_m: f64,
    /// Lateral relaxation length [m].
    pub sigma_y_m: f64,
}

/// Slips to feed the Magic Formula.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransientSlip {
    pub kappa: f64,
    pub alpha_rad: f64,
}

/// Per-tyre relaxation state. `enabled = false` gives the steady-state slips (with the speed
/// in the denominator limited to VXLOW), so the effect can be switched per tyre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipRelaxation {
    pub enabled: bool,
    pub params: RelaxationParams,
    /// Longitudinal contact-point deflection [m].
    pub u_m: f64,
    /// Lateral contact-point deflection [m].
    pub v_m: f64,
}

/// Exact solution over `dt` of dx/dt = s − a·x with s, a held: x·e^(−a dt) + s·(1 − e^(−a dt))/a.
#[inline]
fn exp_step(x: f64, a: f64, s: f64, dt: f64) -> f64 {
    let ad = a * dt;
    let decay = (-ad).exp();
    let gain = if ad > 1e-9 {
        -(-ad).exp_m1() / a
    } else {
        dt * (1.0 - 0.5 * ad)
    };
    x * decay + s * gain
}

impl SlipRelaxation {
    /// A relaxed (zero-deflection) state.
    pub fn new(params: RelaxationParams, enabled: bool) -> Self {
        SlipRelaxation {
            enabled,
            params,
            u_m: 0.0,
            v_m: 0.0,
        }
    }

    /// Low-speed damping weight w(Vx) in [0, 1].
    fn low_speed_weight(&self, vx: f64) -> f64 {
        let vl = self.params.vx_low_mps;
        if vx.abs() >= vl {
            0.0
        } else {
            0.5 * (1.0 + (std::f64::consts::PI * vx.abs() / vl).cos())
        }
    }

    /// Advance the deflections by `dt_s` with the kinematics held, and return the slips at the
    /// end of the step.
    pub fn step(&mut self, k: &SlipKinematics, dt_s: f64) -> TransientSlip {
        let vxa = k.vx_mps.abs();
        if !self.enabled {
            let v = vxa.max(self.params.vx_low_mps);
            return TransientSlip {
                kappa: -k.vsx_mps / v,
                alpha_rad: (k.vsy_mps / v).atan(),
            };
        }
        let (sx, sy) = (k.sigma_x_m.max(1e-4), k.sigma_y_m.max(1e-4));
        self.u_m = exp_step(self.u_m, vxa / sx, -k.vsx_mps, dt_s);
        self.v_m = exp_step(self.v_m, vxa / sy, k.vsy_mps, dt_s);
        let umax = sx * self.params.kappa_max;
        let vmax = sy * self.params.alpha_max_rad.tan();
        self.u_m = self.u_m.clamp(-umax, umax);
        self.v_m = self.v_m.clamp(-vmax, vmax);
        self.slips(k)
    }

    /// Slips from the current deflections (no state change).
    pub fn slips(&self, k: &SlipKinematics) -> TransientSlip {
        let (sx, sy) = (k.sigma_x_m.max(1e-4), k.sigma_y_m.max(1e-4));
        let w = self.low_speed_weight(k.vx_mps);
        let d = self.params.damp_vlow_s * w;
        let kappa = self.u_m / sx - d / sx * k.vsx_mps;
        let tan_a = self.v_m / sy - d / sy * k.vsy_mps;
        TransientSlip {
            kappa,
            alpha_rad: tan_a.atan(),
        }
    }

    /// Reset to zero deflection.
    pub fn reset(&mut self) {
        self.u_m = 0.0;
        self.v_m = 0.0;
    }
}
