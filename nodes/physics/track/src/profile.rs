//! A scalar quantity along the lap distance s (elevation, banking, width), given at key points
//! and interpolated by a C¹ monotone cubic (Fritsch–Butland tangents: the weighted harmonic
//! mean of the neighbouring slopes, zero at a local extremum), so the road normal has no steps
//! and the curve never overshoots the keys (a 12 m track does not narrow to 11 m between two
//! 12 m keys). Linear data is reproduced exactly. Periodic on closed circuits.

/// Key points (s in m, value in the quantity's unit), sorted by s.
#[derive(Debug, Clone)]
pub struct Profile {
    s: Vec<f64>,
    v: Vec<f64>,
    /// Slope d(value)/ds at each key.
    m: Vec<f64>,
    /// Lap length for periodic profiles.
    period: Option<f64>,
}

impl Profile {
    /// A constant profile.
    pub fn constant(value: f64) -> Self {
        Profile {
            s: vec![0.0],
            v: vec![value],
            m: vec![0.0],
            period: None,
        }
    }

    /// `keys` sorted by s with distinct s, all within [0, period) when periodic.
    pub fn new(keys: &[(f64, f64)], period: Option<f64>) -> Self {
        assert!(!keys.is_empty());
        let s: Vec<f64> = keys.iter().map(|k| k.0).collect();
        let v: Vec<f64> = keys.iter().map(|k| k.1).collect();
        let n = s.len();
        let mut m = vec![0.0; n];
        if n > 1 {
            for i in 0..n {
                // Neighbours (wrapping for periodic profiles).
                let (sp, vp, sn, vn) = match period {
                    Some(p) => {
                        let (sp, vp) = if i == 0 {
                            (s[n - 1] - p, v[n - 1])
                        } else {
                            (s[i - 1], v[i - 1])
                        };
                        let (sn, vn) = if i == n - 1 {
                            (s[0] + p, v[0])
                        } else {
                            (s[i + 1], v[i + 1])
                        };
                        (sp, vp, sn, vn)
                    }
                    None => {
                        // Open ends: the one-sided slope (a straight run-out beyond the keys
                        // is flat anyway; `eval` clamps outside).
                        if i == 0 || i == n - 1 {
                            let (a, b) = if i == 0 { (0, 1) } else { (n - 2, n - 1) };
                            m[i] = (v[b] - v[a]) / (s[b] - s[a]);
                            continue;
                        }
                        (s[i - 1], v[i - 1], s[i + 1], v[i + 1])
                    }
                };
                let (h0, h1) = (s[i] - sp, sn - s[i]);
                let (d0, d1) = ((v[i] - vp) / h0, (vn - v[i]) / h1);
                m[i] = if d0 * d1 <= 0.0 {
                    0.0
                } else {
                    3.0 * (h0 + h1) / ((2.0 * h1 + h0) / d0 + (h1 + 2.0 * h0) / d1)
                };
            }
        }
        Profile { s, v, m, period }
    }

    /// Value and slope (per m) at lap distance `s_m`.
    pub fn eval(&self, s_m: f64) -> (f64, f64) {
        let n = self.s.len();
        if n == 1 {
            return (self.v[0], 0.0);
        }
        let (i0, i1, s0, s1, s) = match self.period {
            Some(p) => {
                let s = s_m.rem_euclid(p);
                // Index of the last key at or before s (wrapping to the last key before the first).
                let idx = self.s.partition_point(|&k| k <= s);
                if idx == 0 || idx == n {
                    // Between the last key and the first key of the next lap.
                    let s0 = self.s[n - 1];
                    let s1 = self.s[0] + p;
                    let s = if s < self.s[0] { s + p } else { s };
                    (n - 1, 0, s0, s1, s)
                } else {
                    (idx - 1, idx, self.s[idx - 1], self.s[idx], s)
                }
            }
            None => {
                if s_m <= self.s[0] {
                    return (self.v[0], 0.0);
                }
                if s_m >= self.s[n - 1] {
                    return (self.v[n - 1], 0.0);
                }
                let idx = self.s.partition_point(|&k| k <= s_m);
                (idx - 1, idx, self.s[idx - 1], self.s[idx], s_m)
            }
        };
        let h = s1 - s0;
        let t = (s - s0) / h;
        let (t2, t3) = (t * t, t * t * t);
        let (v0, v1, m0, m1) = (self.v[i0], self.v[i1], self.m[i0] * h, self.m[i1] * h);
        let value = (2.0 * t3 - 3.0 * t2 + 1.0) * v0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * v1
            + (t3 - t2) * m1;
        let dvdt = (6.0 * t2 - 6.0 * t) * v0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * v1
            + (3.0 * t2 - 2.0 * t) * m1;
        (value, dvdt / h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_keys_are_reproduced_exactly_with_their_slope() {
        // Hand: z = 2 + 0.05·s is linear, so a cubic Hermite with finite-difference tangents
        // reproduces it: z(30) = 3.5, slope 0.05.
        let p = Profile::new(&[(0.0, 2.0), (20.0, 3.0), (100.0, 7.0)], None);
        let (z, dz) = p.eval(30.0);
        assert!((z - 3.5).abs() < 1e-12 && (dz - 0.05).abs() < 1e-12);
        // Clamped outside the keys.
        assert_eq!(p.eval(-5.0), (2.0, 0.0));
        assert_eq!(p.eval(500.0), (7.0, 0.0));
    }

    #[test]
    fn periodic_profile_wraps_and_passes_through_keys() {
        let p = Profile::new(&[(100.0, 1.0), (400.0, 4.0), (700.0, 2.0)], Some(1000.0));
        for (s, v) in [(100.0, 1.0), (400.0, 4.0), (700.0, 2.0), (1100.0, 1.0)] {
            assert!((p.eval(s).0 - v).abs() < 1e-12);
        }
        // Continuity across the wrap between the last key and the first key of the next lap.
        let (a, _) = p.eval(999.999_999);
        let (b, _) = p.eval(0.0);
        assert!((a - b).abs() < 1e-6);
        // Hand value at s = 900 (between keys 700 → 2 and 1100 → 1, the wrap of 100 → 1):
        // at 700 the slopes are δ0 = (2 − 4)/300, δ1 = (1 − 2)/400, same sign, so
        // m0 = 3·700 / ((2·400 + 300)/δ0 + (400 + 2·300)/δ1) = 2100 / (−165 000 − 400 000)
        //    = −0.003 716 814 per m; at 1100 the slopes −1/400 and (4 − 1)/300 change sign → m1 = 0.
        // h = 400 m, t = ½: v = ½·2 + ⅛·m0·h + ½·1 − ⅛·m1·h = 1.5 − 0.185 840 7 = 1.314 159 3.
        let (mid, _) = p.eval(900.0);
        assert!(
            (mid - (1.5 + 0.125 * 400.0 * (-2100.0 / 565_000.0))).abs() < 1e-12,
            "mid {mid}"
        );
        assert!((mid - 1.314_159_3).abs() < 1e-7);
        // No overshoot: between 100 → 1 and 400 → 4 (monotone) values stay within the keys, and
        // at the extremum key 400 the slope is zero.
        for k in 0..=300 {
            let v = p.eval(100.0 + k as f64).0;
            assert!((1.0..=4.0).contains(&v), "{v} at {}", 100 + k);
        }
        assert_eq!(p.eval(400.0).1, 0.0);
    }
}
