//! Dead zones at both ends of travel, then the response curve. All on normalised travel 0..1 [-].

use super::curve::Curve;

/// Dead zones and curve of one pedal.
#[derive(Debug, Clone, PartialEq)]
pub struct Shaping {
    /// Travel below this fraction reads 0 (kills sensor noise and a resting foot) [-].
    pub dead_zone_low_frac: f64,
    /// Travel within this fraction of the end reads 1 (so "fully pressed" is reachable) [-].
    pub dead_zone_high_frac: f64,
    pub curve: Curve,
}

impl Shaping {
    /// Maps travel `u` (clamped to 0..1) through the dead zones, rescaling the travel between them
    /// to 0..1 so the output has no step, then through the curve.
    pub fn apply(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let lo = self.dead_zone_low_frac;
        let hi = 1.0 - self.dead_zone_high_frac;
        let v = if u <= lo {
            0.0
        } else if u >= hi {
            1.0
        } else {
            (u - lo) / (hi - lo)
        };
        self.curve.apply(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(lo: f64, hi: f64) -> Shaping {
        Shaping {
            dead_zone_low_frac: lo,
            dead_zone_high_frac: hi,
            curve: Curve::Linear,
        }
    }

    #[test]
    fn dead_zones_at_both_ends_by_hand() {
        let sh = s(0.05, 0.10);
        assert_eq!(sh.apply(0.0), 0.0);
        assert_eq!(sh.apply(0.05), 0.0, "inside low dead zone");
        assert_eq!(sh.apply(0.90), 1.0, "inside high dead zone");
        assert_eq!(sh.apply(1.2), 1.0);
        // (0.475 - 0.05) / (0.90 - 0.05) = 0.5.
        assert!((sh.apply(0.475) - 0.5).abs() < 1e-12);
        // Continuous at the edges: just above the low edge is just above 0.
        assert!(sh.apply(0.0501) < 1e-3);
    }

    #[test]
    fn no_dead_zone_is_identity() {
        let sh = s(0.0, 0.0);
        for k in 0..=10 {
            let u = k as f64 / 10.0;
            assert!((sh.apply(u) - u).abs() < 1e-12);
        }
    }
}
