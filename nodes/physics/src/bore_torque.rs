//! Steering resistance of a front contact patch at parking speed and standstill (issue 17 §4).
//!
//! Turning a wheel on the spot twists its contact patch, which sticks to the road: the carcass
//! winds up elastically and, past the friction limit, the patch slides round. Neither the
//! contact-point slips (no speed, no slip) nor the Magic Formula's turn slip (φ = −ω/V grows
//! without bound as V → 0) describe that, so below walking speed this model gives the moment:
//!
//! * twist θ of the patch relative to the road [rad]: `dθ/dt = ω_z − |Vx|·θ/σ`, where ω_z is the
//!   wheel's rotation rate about the road normal (steering rate plus the body's yaw) and rolling
//!   renews the patch over the lateral relaxation length σ (the carcass's own length scale);
//!   integrated exactly over the step with ω_z and Vx held;
//! * elastic moment `M = −k_ψ·θ` with the brush model's torsional stiffness of a patch of
//!   half-length a: its tread stiffness per unit length c_p follows from the cornering
//!   stiffness, C_Fα = 2·c_p·a², and a twist θ deflects the tread by θ·x at x along the patch,
//!   so `k_ψ = ∫ c_p·x² dx = c_p·2a³/3 = C_Fα·a/3` [N·m/rad]; C_Fα taken proportional to the
//!   load from its value at the reference load, a to its square root;
//! * sliding: |M| ≤ `M_max = (2/3)·μ·Fz·a` (uniform pressure on a circular patch of radius a,
//!   the classic bore-torque limit); θ is held at the limit while the wheel keeps turning, so
//!   reversing the steering unwinds it first (hysteresis: the moment opposes the rate);
//! * blend: the moment is weighted by `w(V) = ½(1 + cos(π·V/V_b))` below the blend speed V_b
//!   (0 above), the Magic Formula's turn slip by `1 − w`; both are continuous, so nothing jumps.
//!
//! Sign: ISO-W, moment about the road normal (+ turns the wheel left); it opposes the twist.

/// Per-tyre constants of the bore-torque model, at the tyre's static load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoreParams {
    /// Patch half-length a at the reference load [m].
    pub half_length_m: f64,
    /// Reference load for `half_length_m` [N].
    pub reference_load_n: f64,
    /// Cornering stiffness magnitude C_Fα at the reference load [N/rad].
    pub cornering_stiffness_n_per_rad: f64,
    /// Lateral relaxation length σ for the twist's decay with rolling [m].
    pub relaxation_length_m: f64,
    /// Blend speed V_b [m/s]: full bore model at 0, none at V_b and above.
    pub blend_speed_mps: f64,
}

/// Low-speed weight w(V) ∈ [0, 1] of the bore model (module docs).
pub fn low_speed_weight(speed_mps: f64, blend_speed_mps: f64) -> f64 {
    let v = speed_mps.abs();
    if v >= blend_speed_mps {
        0.0
    } else {
        0.5 * (1.0 + (std::f64::consts::PI * v / blend_speed_mps).cos())
    }
}

/// The twist state of one contact patch.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BoreTwist {
    /// Patch twist relative to the road [rad].
    pub theta_rad: f64,
}

impl BoreTwist {
    /// Advance by `h` [s] with the wheel turning at `omega_z` [rad/s] about the road normal, rolling
    /// at `vx` [m/s], loaded by `fz` [N] with friction `mu`; returns the moment on the tyre about
    /// the road normal [N·m], weighted by [`low_speed_weight`].
    pub fn step(&mut self, p: &BoreParams, omega_z: f64, vx: f64, fz: f64, mu: f64, h: f64) -> f64 {
        if fz <= 0.0 {
            self.theta_rad = 0.0;
            return 0.0;
        }
        // patch length grows as the square root of the load (MF's Q_RA1 term)
        let load = (fz / p.reference_load_n).max(0.0);
        let a = p.half_length_m * load.sqrt();
        let k = p.cornering_stiffness_n_per_rad * load * a / 3.0;
        let m_max = (2.0 / 3.0) * mu.abs() * fz * a;
        // exact step of dθ/dt = ω − (|V|/σ)·θ with ω, V held
        let rate = vx.abs() / p.relaxation_length_m.max(1e-3);
        let decay = (-rate * h).exp();
        let gain = if rate * h > 1e-9 {
            (1.0 - decay) / rate
        } else {
            h
        };
        let theta = self.theta_rad * decay + omega_z * gain;
        let theta_max = if k > 0.0 { m_max / k } else { 0.0 };
        self.theta_rad = theta.clamp(-theta_max, theta_max);
        -k * self.theta_rad * low_speed_weight(vx, p.blend_speed_mps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> BoreParams {
        BoreParams {
            half_length_m: 0.06,
            reference_load_n: 1000.0,
            cornering_stiffness_n_per_rad: 18e3,
            relaxation_length_m: 0.3,
            blend_speed_mps: 2.0,
        }
    }

    /// At standstill a small rotation is elastic: M = −k_ψ·θ with k_ψ = C_Fα·a/3 =
    /// 18e3 × 0.06 / 3 = 360 N·m/rad (hand), so 0.01 rad of wheel rotation gives −3.6 N·m.
    #[test]
    fn small_rotation_at_standstill_is_elastic() {
        let mut b = BoreTwist::default();
        let mut m = 0.0;
        for _ in 0..10 {
            m = b.step(&params(), 1.0, 0.0, 1000.0, 1.5, 1e-3);
        }
        assert!((m + 3.6).abs() < 1e-9, "{m}");
    }

    /// Turning on: the moment saturates at the bore limit (2/3)·μ·Fz·a = (2/3)·1.5·1000·0.06 =
    /// 60 N·m (hand) and reverses with the rate (it opposes it), unwinding elastically first.
    #[test]
    fn saturates_at_the_bore_limit_and_opposes_the_rate() {
        let mut b = BoreTwist::default();
        let p = params();
        let mut m = 0.0;
        for _ in 0..1000 {
            m = b.step(&p, 1.0, 0.0, 1000.0, 1.5, 1e-3);
        }
        assert!((m + 60.0).abs() < 1e-9, "{m}");
        for _ in 0..1000 {
            m = b.step(&p, -1.0, 0.0, 1000.0, 1.5, 1e-3);
        }
        assert!((m - 60.0).abs() < 1e-9, "{m}");
    }

    /// Rolling relaxes the twist (time constant σ/V) and the weight fades the moment: zero at
    /// and above the blend speed, continuous below it.
    #[test]
    fn rolling_and_the_blend_fade_it() {
        assert_eq!(low_speed_weight(0.0, 2.0), 1.0);
        assert!((low_speed_weight(1.0, 2.0) - 0.5).abs() < 1e-12);
        assert_eq!(low_speed_weight(2.0, 2.0), 0.0);
        assert_eq!(low_speed_weight(30.0, 2.0), 0.0);
        // a held twist decays with rolling: after σ/V = 0.3 s at 1 m/s it is e⁻¹ of itself
        let p = params();
        let mut b = BoreTwist { theta_rad: 0.01 };
        for _ in 0..300 {
            b.step(&p, 0.0, 1.0, 1000.0, 1.5, 1e-3);
        }
        assert!(
            (b.theta_rad / 0.01 - (-1.0f64).exp()).abs() < 1e-9,
            "{}",
            b.theta_rad
        );
    }
}
