//! Soft knee: torque variations above the knee are compressed, not cut (thesis §2.3.2: with a hard
//! clip "the driver will not notice any force variation from the moment that the maximum value is
//! reached").
//!
//! For |x| ≤ K = knee·L the output is x. Above, y = sign(x)·(K + (L−K)·tanh((|x|−K)/(L−K))):
//! value and slope match at the knee (tanh(0) = 0, tanh'(0) = 1, so C1-continuous), the slope stays
//! positive (no variation is flattened completely) and |y| < L for every finite x.

/// Applies the soft knee. `limit_nm` > 0, `knee_fraction` in (0, 1]; 1.0 is a hard clip.
/// Non-finite input gives 0 (never a full-scale output from a NaN/Inf).
pub fn soft_knee(x_nm: f64, limit_nm: f64, knee_fraction: f64) -> f64 {
    if !x_nm.is_finite() {
        return 0.0;
    }
    let k = knee_fraction * limit_nm;
    let a = x_nm.abs();
    if a <= k {
        return x_nm;
    }
    let span = limit_nm - k;
    let y = if span <= 0.0 {
        limit_nm
    } else {
        k + span * ((a - k) / span).tanh()
    };
    // tanh rounds to 1.0 for large arguments: keep the promise |y| ≤ L exactly.
    y.min(limit_nm).copysign(x_nm)
}

/// Inverse of [`soft_knee`] for |y| < L (used by calibration to report the requested torque that
/// a given output stands for). Returns +/−∞ at or beyond the limit.
pub fn soft_knee_inverse(y_nm: f64, limit_nm: f64, knee_fraction: f64) -> f64 {
    let k = knee_fraction * limit_nm;
    let a = y_nm.abs();
    if a <= k {
        return y_nm;
    }
    if a >= limit_nm {
        return f64::INFINITY.copysign(y_nm);
    }
    let span = limit_nm - k;
    (k + span * ((a - k) / span).atanh()).copysign(y_nm)
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: f64 = 16.0;
    const KF: f64 = 0.8;

    #[test]
    fn identity_below_knee() {
        for x in [-12.8, -5.0, 0.0, 3.3, 12.8] {
            assert_eq!(soft_knee(x, L, KF), x);
        }
    }

    #[test]
    fn continuous_and_c1_at_knee() {
        let k = KF * L;
        let h = 1e-6;
        let below = soft_knee(k - h, L, KF);
        let above = soft_knee(k + h, L, KF);
        // Value: both sides within h of the knee.
        assert!((above - k).abs() < 2.0 * h && (below - k).abs() < 2.0 * h);
        // Slope just above the knee: d/dx tanh(u) = 1 − tanh²(u) ≈ 1 at u ≈ 0.
        let slope = (soft_knee(k + 2e-4, L, KF) - soft_knee(k + 1e-4, L, KF)) / 1e-4;
        assert!((slope - 1.0).abs() < 1e-3, "slope {slope}");
    }

    #[test]
    fn asymptotic_to_limit_and_monotonic() {
        // Hand calculation: x = K + (L−K)·1 → y = K + (L−K)·tanh(1) = 12.8 + 3.2·0.76159 = 15.237.
        assert!((soft_knee(16.0, L, KF) - 15.2371).abs() < 1e-3);
        // 3× the limit: (48−12.8)/3.2 = 11 → tanh(11) ≈ 1 − 5.6e-10.
        assert!(soft_knee(48.0, L, KF) < L && soft_knee(48.0, L, KF) > L - 1e-6);
        assert_eq!(soft_knee(1e300, L, KF), L);
        assert_eq!(soft_knee(-1e300, L, KF), -L);
        let mut prev = 0.0;
        for i in 1..1000 {
            let y = soft_knee(i as f64 * 0.05, L, KF);
            assert!(y >= prev);
            prev = y;
        }
    }

    #[test]
    fn odd_symmetric() {
        for x in [0.5, 13.0, 20.0, 100.0] {
            assert_eq!(soft_knee(-x, L, KF), -soft_knee(x, L, KF));
        }
    }

    #[test]
    fn hard_clip_at_knee_one() {
        assert_eq!(soft_knee(20.0, L, 1.0), L);
        assert_eq!(soft_knee(15.0, L, 1.0), 15.0);
    }

    #[test]
    fn non_finite_gives_zero() {
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(soft_knee(x, L, KF), 0.0);
        }
    }

    #[test]
    fn inverse_round_trips() {
        for x in [-15.0, -13.0, 1.0, 13.0, 17.0, 25.0] {
            let y = soft_knee(x, L, KF);
            assert!((soft_knee_inverse(y, L, KF) - x).abs() < 1e-6 * x.abs().max(1.0));
        }
    }
}
