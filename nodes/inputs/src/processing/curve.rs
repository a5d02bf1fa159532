//! Response curves on normalised pedal travel: input and output both 0..1 [-].

use serde::{Deserialize, Serialize};

/// How normalised travel maps to output. In the calibration file:
/// `curve = "linear"`, `curve = { gamma = 1.5 }` or `curve = { points = [[0, 0], [0.5, 0.3], [1, 1]] }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Curve {
    /// Output = input.
    #[default]
    Linear,
    /// Output = input^gamma; gamma > 1 is softer at the start of travel.
    Gamma(f64),
    /// Piecewise-linear through (input, output) points; inputs strictly increasing from 0 to 1,
    /// outputs non-decreasing within 0..1.
    Points(Vec<[f64; 2]>),
}

impl Curve {
    /// Checks the curve; the error says what is expected.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            Curve::Linear => Ok(()),
            Curve::Gamma(g) => {
                if g.is_finite() && (0.1..=10.0).contains(g) {
                    Ok(())
                } else {
                    Err(format!("gamma {g}: expected a number in 0.1..=10"))
                }
            }
            Curve::Points(p) => {
                if p.len() < 2 {
                    return Err(format!(
                        "{} point(s): expected at least 2, from [0, y0] to [1, y1]",
                        p.len()
                    ));
                }
                if p[0][0] != 0.0 || p[p.len() - 1][0] != 1.0 {
                    return Err("points must start at input 0 and end at input 1".into());
                }
                for w in p.windows(2) {
                    if w[1][0] <= w[0][0] {
                        return Err(format!(
                            "inputs must increase strictly ({} then {})",
                            w[0][0], w[1][0]
                        ));
                    }
                    if w[1][1] < w[0][1] {
                        return Err(format!(
                            "outputs must not decrease ({} then {})",
                            w[0][1], w[1][1]
                        ));
                    }
                }
                if p.iter()
                    .any(|q| !(0.0..=1.0).contains(&q[1]) || !q[0].is_finite())
                {
                    return Err("outputs must lie in 0..=1".into());
                }
                Ok(())
            }
        }
    }

    /// Applies the curve to `u` (clamped to 0..1 first).
    pub fn apply(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match self {
            Curve::Linear => u,
            Curve::Gamma(g) => u.powf(*g),
            Curve::Points(p) => {
                let k = p.partition_point(|q| q[0] <= u).clamp(1, p.len() - 1);
                let (a, b) = (p[k - 1], p[k]);
                a[1] + (b[1] - a[1]) * (u - a[0]) / (b[0] - a[0])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_and_points_by_hand() {
        // 0.5^2 = 0.25.
        assert_eq!(Curve::Gamma(2.0).apply(0.5), 0.25);
        let c = Curve::Points(vec![[0.0, 0.0], [0.5, 0.2], [1.0, 1.0]]);
        c.validate().unwrap();
        // Halfway along the first segment: 0.1; at 0.75: 0.2 + 0.8 * 0.5 = 0.6.
        assert!((c.apply(0.25) - 0.1).abs() < 1e-12);
        assert!((c.apply(0.75) - 0.6).abs() < 1e-12);
        assert_eq!(c.apply(1.0), 1.0);
        assert_eq!(c.apply(0.0), 0.0);
        assert_eq!(c.apply(2.0), 1.0, "clamped");
    }

    #[test]
    fn bad_curves_are_refused() {
        assert!(Curve::Gamma(0.0).validate().is_err());
        assert!(Curve::Points(vec![[0.0, 0.0]]).validate().is_err());
        assert!(
            Curve::Points(vec![[0.0, 0.0], [0.5, 0.6], [0.4, 0.7], [1.0, 1.0]])
                .validate()
                .is_err()
        );
        assert!(Curve::Points(vec![[0.0, 0.5], [1.0, 0.4]])
            .validate()
            .is_err());
        assert!(Curve::Points(vec![[0.1, 0.0], [1.0, 1.0]])
            .validate()
            .is_err());
    }
}
