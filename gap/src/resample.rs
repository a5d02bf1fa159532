//! Samples with uneven time stamps onto a regular time grid.
//!
//! The grid starts at the first sample and steps by 1 / rate up to the last sample, so a file that
//! is already regular at that rate keeps its own samples. Each grid value is the linear
//! interpolation between the two samples around it; step channels (gear) take the last sample at
//! or before the grid time instead, so a shift never reads as gear 3.5.

/// How a channel is carried between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    Linear,
    /// Zero-order hold: the sample at or before the grid time.
    Previous,
}

/// The median sample rate of `t` [Hz] (1 / median step); `None` for fewer than two samples.
pub fn median_rate(t: &[f64]) -> Option<f64> {
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    if steps.is_empty() {
        return None;
    }
    let mid = steps.len() / 2;
    let (_, m, _) = steps.select_nth_unstable_by(mid, f64::total_cmp);
    Some(1.0 / *m)
}

/// Grid times from `t0` to `t1` at `rate_hz` [s]. The k-th point is `t0 + k / rate` (not a running
/// sum), so grids of equal start and rate are bit-identical.
pub fn grid(t0: f64, t1: f64, rate_hz: f64) -> Vec<f64> {
    let n = ((t1 - t0) * rate_hz + 1e-6).floor() as usize + 1;
    (0..n).map(|k| t0 + k as f64 / rate_hz).collect()
}

/// Values of the samples `(t, y)` at the times `at` (both increasing). `t` must be strictly
/// increasing and cover `at`.
pub fn resample(t: &[f64], y: &[f64], at: &[f64], hold: Hold) -> Vec<f64> {
    debug_assert_eq!(t.len(), y.len());
    let mut out = Vec::with_capacity(at.len());
    let mut i = 0;
    for &x in at {
        while i + 2 < t.len() && t[i + 1] <= x {
            i += 1;
        }
        if t.len() == 1 {
            out.push(y[0]);
            continue;
        }
        let (t0, t1) = (t[i], t[i + 1]);
        let v = match hold {
            Hold::Previous => {
                if x >= t1 {
                    y[i + 1]
                } else {
                    y[i]
                }
            }
            Hold::Linear => {
                let w = ((x - t0) / (t1 - t0)).clamp(0.0, 1.0);
                if w == 0.0 {
                    y[i]
                } else if w == 1.0 {
                    y[i + 1]
                } else {
                    y[i] + (y[i + 1] - y[i]) * w
                }
            }
        };
        out.push(v);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_interpolation_is_exact_on_a_line() {
        // Uneven stamps of y = 3 t + 1: linear interpolation reproduces a line exactly.
        let t = [0.0, 0.013, 0.019, 0.041, 0.05, 0.077, 0.1];
        let y: Vec<f64> = t.iter().map(|t| 3.0 * t + 1.0).collect();
        let g = grid(0.0, 0.1, 100.0);
        assert_eq!(g.len(), 11);
        for (x, v) in g.iter().zip(resample(&t, &y, &g, Hold::Linear)) {
            assert!((v - (3.0 * x + 1.0)).abs() < 1e-12, "{x}: {v}");
        }
    }

    #[test]
    fn previous_hold_keeps_steps() {
        let t = [0.0, 1.0, 2.0];
        let y = [3.0, 4.0, 5.0];
        let at = [0.0, 0.5, 0.999, 1.0, 1.5, 2.0];
        assert_eq!(
            resample(&t, &y, &at, Hold::Previous),
            vec![3.0, 3.0, 3.0, 4.0, 4.0, 5.0]
        );
    }

    #[test]
    fn median_rate_ignores_one_odd_step() {
        let t = [0.0, 0.01, 0.02, 0.035, 0.045, 0.055];
        assert!((median_rate(&t).unwrap() - 100.0).abs() < 1e-6);
    }

    #[test]
    fn a_regular_file_keeps_its_own_samples() {
        let t: Vec<f64> = (0..51).map(|k| 0.001 + k as f64 / 50.0).collect();
        let y: Vec<f64> = (0..51).map(|k| (k * k) as f64).collect();
        let g = grid(t[0], t[50], 50.0);
        assert_eq!(g.len(), 51);
        let r = resample(&t, &y, &g, Hold::Linear);
        for (a, b) in r.iter().zip(&y) {
            assert!((a - b).abs() < 1e-9 * b.max(1.0));
        }
    }
}
