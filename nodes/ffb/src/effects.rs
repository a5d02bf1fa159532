//! Torques added to (or shaping) the scaled physics torque, at the motor [Nm]. Signs: positive =
//! anticlockwise (left), the same as the wheel angle and rate.

/// Extra damping −c·ω [Nm]. c [Nm s/rad], ω [rad/s].
pub fn damping(c_nm_s_per_rad: f64, rate_rad_s: f64) -> f64 {
    -c_nm_s_per_rad * rate_rad_s
}

/// Friction compensation +F·tanh(ω/ω_s) [Nm]: cancels the mechanism's Coulomb friction, smooth
/// through ω = 0 so it cannot chatter at rest.
pub fn friction_compensation(f_nm: f64, rate_rad_s: f64, rate_scale_rad_s: f64) -> f64 {
    if f_nm == 0.0 {
        return 0.0;
    }
    f_nm * (rate_rad_s / rate_scale_rad_s).tanh()
}

/// Inertia compensation +J·α [Nm], with α from the encoder rate through a first-order low-pass
/// (differentiating a quantised encoder rate is noisy).
#[derive(Debug, Clone, Default)]
pub struct InertiaCompensation {
    last_rate_rad_s: Option<f64>,
    accel_rad_s2: f64,
}

/// Time constant of the acceleration low-pass [ms].
pub const INERTIA_FILTER_MS: f64 = 5.0;

impl InertiaCompensation {
    /// `dt_ms` since the last call. Returns J·α [Nm]. Gaps longer than 20 ms restart the estimate.
    pub fn step(&mut self, j_kg_m2: f64, rate_rad_s: f64, dt_ms: f64) -> f64 {
        if !rate_rad_s.is_finite() || !dt_ms.is_finite() || dt_ms > 20.0 {
            self.last_rate_rad_s = None;
            self.accel_rad_s2 = 0.0;
            return 0.0;
        }
        if let Some(prev) = self.last_rate_rad_s {
            if dt_ms > 0.0 {
                let raw = (rate_rad_s - prev) / (dt_ms * 1e-3);
                let a = dt_ms / (INERTIA_FILTER_MS + dt_ms);
                self.accel_rad_s2 += a * (raw - self.accel_rad_s2);
            }
        }
        self.last_rate_rad_s = Some(rate_rad_s);
        j_kg_m2 * self.accel_rad_s2
    }
}

/// Software end stop: beyond ±lock a spring pushes back and a damper resists moving further out
/// [Nm]. Zero inside the lock, so the car's own feel is untouched there. The damper only acts while
/// moving outwards, so it does not hold the wheel against the spring on the way back.
pub fn end_stop(
    angle_rad: f64,
    rate_rad_s: f64,
    lock_rad: f64,
    k_nm_per_rad: f64,
    c_nm_s_per_rad: f64,
) -> f64 {
    let over = if angle_rad > lock_rad {
        angle_rad - lock_rad
    } else if angle_rad < -lock_rad {
        angle_rad + lock_rad
    } else {
        return 0.0;
    };
    let outward_rate = if rate_rad_s * over > 0.0 {
        rate_rad_s
    } else {
        0.0
    };
    -k_nm_per_rad * over - c_nm_s_per_rad * outward_rate
}

/// Scale of the physics torque at a vehicle speed [-]: `parked_factor` at or below `parked_mps`,
/// 1 at or above `full_mps`, smoothstep in between (C1, so no felt kink while rolling off).
/// Unknown speed (no `VehicleState` yet, or non-finite) gives 1: no fade rather than a guess.
pub fn speed_fade(
    speed_mps: Option<f64>,
    parked_mps: f64,
    full_mps: f64,
    parked_factor: f64,
) -> f64 {
    let Some(v) = speed_mps.filter(|v| v.is_finite()) else {
        return 1.0;
    };
    let v = v.abs();
    let s = ((v - parked_mps) / (full_mps - parked_mps)).clamp(0.0, 1.0);
    let smooth = s * s * (3.0 - 2.0 * s);
    parked_factor + (1.0 - parked_factor) * smooth
}

/// Minimum force: maps (0, L] onto (m, L] linearly, so a small torque is not lost in the motor's
/// cogging. Exactly 0 stays 0, and |y| ≤ L is kept. `min_nm` = 0 → identity.
pub fn min_force(x_nm: f64, min_nm: f64, limit_nm: f64) -> f64 {
    if min_nm <= 0.0 || x_nm == 0.0 {
        return x_nm;
    }
    let a = x_nm.abs().min(limit_nm);
    (min_nm + a * (limit_nm - min_nm) / limit_nm).copysign(x_nm)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_opposes_rate() {
        // −0.5 Nm s/rad × 2 rad/s = −1 Nm.
        assert_eq!(damping(0.5, 2.0), -1.0);
        assert_eq!(damping(0.5, -2.0), 1.0);
    }

    #[test]
    fn friction_comp_follows_rate_and_is_zero_at_rest() {
        assert_eq!(friction_compensation(0.3, 0.0, 0.2), 0.0);
        // tanh(1) = 0.76159 → 0.3 × 0.76159 = 0.22848 Nm at ω = ω_s.
        assert!((friction_compensation(0.3, 0.2, 0.2) - 0.228477).abs() < 1e-5);
        assert!(friction_compensation(0.3, -5.0, 0.2) < -0.299);
    }

    #[test]
    fn inertia_comp_converges_to_j_alpha() {
        // Constant α = 10 rad/s² (rate rising 0.01 rad/s per ms), J = 0.02 → 0.2 Nm once the
        // 5 ms low-pass has settled.
        let mut ic = InertiaCompensation::default();
        let mut out = 0.0;
        for i in 0..200 {
            out = ic.step(0.02, i as f64 * 0.01, 1.0);
        }
        assert!((out - 0.2).abs() < 1e-6, "{out}");
        // A stall restarts the estimate.
        assert_eq!(ic.step(0.02, 5.0, 300.0), 0.0);
    }

    #[test]
    fn end_stop_only_beyond_lock() {
        assert_eq!(end_stop(3.0, 1.0, 3.2, 100.0, 1.0), 0.0);
        assert_eq!(end_stop(-3.0, -1.0, 3.2, 100.0, 1.0), 0.0);
        // 0.1 rad past +lock, moving out at 1 rad/s: −100·0.1 − 1·1 = −11 Nm.
        assert!((end_stop(3.3, 1.0, 3.2, 100.0, 1.0) + 11.0).abs() < 1e-9);
        // Moving back in: spring only.
        assert!((end_stop(3.3, -1.0, 3.2, 100.0, 1.0) + 10.0).abs() < 1e-9);
        // Mirror on the left... right side: pushes positive.
        assert!((end_stop(-3.3, -1.0, 3.2, 100.0, 1.0) - 11.0).abs() < 1e-9);
    }

    #[test]
    fn speed_fade_ends_and_middle() {
        assert_eq!(speed_fade(Some(0.0), 0.5, 3.0, 0.3), 0.3);
        assert_eq!(speed_fade(Some(10.0), 0.5, 3.0, 0.3), 1.0);
        // Mid-way, smoothstep(0.5) = 0.5 → 0.3 + 0.7·0.5 = 0.65.
        assert!((speed_fade(Some(1.75), 0.5, 3.0, 0.3) - 0.65).abs() < 1e-12);
        assert_eq!(speed_fade(None, 0.5, 3.0, 0.3), 1.0);
        assert_eq!(speed_fade(Some(f64::NAN), 0.5, 3.0, 0.3), 1.0);
        assert_eq!(speed_fade(Some(-20.0), 0.5, 3.0, 0.3), 1.0);
    }

    #[test]
    fn min_force_off_by_default_and_bounded() {
        assert_eq!(min_force(0.7, 0.0, 16.0), 0.7);
        assert_eq!(min_force(0.0, 1.0, 16.0), 0.0);
        // m = 1, L = 16: 8 Nm → 1 + 8·15/16 = 8.5 Nm; the limit stays the limit.
        assert_eq!(min_force(8.0, 1.0, 16.0), 8.5);
        assert_eq!(min_force(-16.0, 1.0, 16.0), -16.0);
        assert!(min_force(1e-9, 1.0, 16.0) > 1.0);
    }
}
