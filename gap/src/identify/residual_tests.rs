//! Is a residual consistent with measurement noise? The two checks system-identification tools
//! make of a model's residual (Ljung, *System Identification*, §16.6): its autocorrelation at
//! lags 1..=L and its cross-correlation with the input at lags −L..=L, each normalised, should
//! lie inside the band ±z/√N (z = 2.576 for 99 %) for white noise independent of the input.
//!
//! The residual is tested piece by piece (products never straddle two pieces) and pooled; lags
//! are taken at a fixed time step ([`LAG_STEP_S`]) whatever the sample rate (the residual is
//! decimated to it), so a session logged at 1 kHz is not judged on 1 ms lags only. With L lags at 99 %, about L/100 lags fall
//! outside by chance: a residual passes when at most [`ALLOWED_OUTSIDE`] do.

use serde::Serialize;

/// z of the two-sided 99 % band of a standard normal.
pub const Z99: f64 = 2.576;
/// Lags tested, each side [-].
pub const LAGS: usize = 20;
/// Time between tested lags [s]: 20 lags cover 1 s of memory (a car's responses to steering
/// settle within it). Calibrated on sessions with no hidden effect (the null test): at 25 ms
/// steps, 4 of 20 two-minute laps failed on the steering torque with 3 of 20 lags just outside
/// the band — the replay's own floor (0.4 % of the torque's scale, from the steering
/// pre-filter), not noise; at 50 ms the decimated residual is twice as short and that floor
/// sits inside the band, while a 6 Hz, 1 N·m torque ripple still fails by far.
pub const LAG_STEP_S: f64 = 0.05;
/// Lags allowed outside the band (of 20 auto- and 41 cross-correlation lags, 0.6 expected).
pub const ALLOWED_OUTSIDE: usize = 2;

/// A residual with more than this share of its autocorrelation lags outside the band is
/// *structured*: what is left is a response the model does not have, not noise with a little
/// of the replay's floor in it. Measured on the issue-19 matrix: a right model leaves at most
/// 6 of 20 outside (72 correct fits); a candidate that only mimics an effect outside the
/// library leaves 18–20 of 20 on some channel (turn slip fitted as a 3 % slower steering
/// ratio, two laps). Only the autocorrelation counts: the cross-correlation with the steering
/// also catches a right candidate fitted 1.5 % off its change (a steering ratio 0.9212 for
/// 0.92 left 37 of 41 input lags outside on the torque, 3 of 20 autocorrelation lags) [-].
pub const STRUCTURED_SHARE: f64 = 0.5;

/// The outcome for one channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResidualCheck {
    pub channel: String,
    /// Lags whose autocorrelation lies outside the band.
    pub autocorrelation_outside: usize,
    /// Lags whose cross-correlation with the input lies outside the band.
    pub cross_correlation_outside: usize,
    /// The band's half-width ±z/√N.
    pub band: f64,
    pub white: bool,
    pub independent: bool,
}

impl ResidualCheck {
    /// More than [`STRUCTURED_SHARE`] of the autocorrelation lags outside the band.
    pub fn structured(&self) -> bool {
        self.autocorrelation_outside as f64 > STRUCTURED_SHARE * LAGS as f64
    }
}

/// Normalised correlation of `a` against `b` shifted by `lag` samples (b later), pooled over
/// `ranges` (inclusive), both made zero-mean over the ranges.
fn correlation(a: &[f64], b: &[f64], ranges: &[(usize, usize)], lag: isize) -> f64 {
    let mean = |x: &[f64]| {
        let (s, n) = ranges.iter().fold((0.0, 0usize), |(s, n), &(p, q)| {
            (s + x[p..=q].iter().sum::<f64>(), n + q + 1 - p)
        });
        s / n.max(1) as f64
    };
    let (ma, mb) = (mean(a), mean(b));
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for &(p, q) in ranges {
        for i in p..=q {
            saa += (a[i] - ma).powi(2);
            sbb += (b[i] - mb).powi(2);
            let j = i as isize + lag;
            if j >= p as isize && j <= q as isize {
                sab += (a[i] - ma) * (b[j as usize] - mb);
            }
        }
    }
    if saa <= 0.0 || sbb <= 0.0 {
        0.0
    } else {
        sab / (saa * sbb).sqrt()
    }
}

/// Check residual `e` of `channel` (same indexing as `input`) over `ranges`, grid step `dt`.
pub fn check(
    channel: &str,
    e: &[f64],
    input: &[f64],
    ranges: &[(usize, usize)],
    dt: f64,
) -> ResidualCheck {
    let step = ((LAG_STEP_S / dt).round() as isize).max(1);
    // Lags `step` apart: the residual decimated to one sample per step, so N counts the
    // decimated samples.
    let n: usize = ranges
        .iter()
        .map(|&(p, q)| (q + 1 - p) / step as usize)
        .sum();
    let band = Z99 / (n.max(1) as f64).sqrt();
    let (de, di, dr) = decimate(e, input, ranges, step as usize);
    let auto = (1..=LAGS as isize)
        .filter(|&k| correlation(&de, &de, &dr, k).abs() > band)
        .count();
    let cross = (-(LAGS as isize)..=LAGS as isize)
        .filter(|&k| correlation(&di, &de, &dr, k).abs() > band)
        .count();
    ResidualCheck {
        channel: channel.into(),
        autocorrelation_outside: auto,
        cross_correlation_outside: cross,
        band,
        white: auto <= ALLOWED_OUTSIDE,
        independent: cross <= ALLOWED_OUTSIDE,
    }
}

/// Every `step`-th sample of each range (of both series), and the ranges in the new indexing.
fn decimate(
    e: &[f64],
    input: &[f64],
    ranges: &[(usize, usize)],
    step: usize,
) -> (Vec<f64>, Vec<f64>, Vec<(usize, usize)>) {
    let (mut de, mut di, mut dr) = (Vec::new(), Vec::new(), Vec::new());
    for &(p, q) in ranges {
        let start = de.len();
        let mut i = p;
        while i <= q {
            de.push(e[i]);
            di.push(input[i]);
            i += step;
        }
        if de.len() > start {
            dr.push((start, de.len() - 1));
        }
    }
    (de, di, dr)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    fn white(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let d = Normal::new(0.0, 1.0).unwrap();
        (0..n).map(|_| d.sample(&mut rng)).collect()
    }

    /// White noise independent of a sine input passes (by construction it is white; at 99 %
    /// with ≤ 2 of 20 / 41 lags allowed out, a false alarm is rare: binomial tail ≈ 0.1 %).
    #[test]
    fn white_noise_passes() {
        let n = 40_000;
        let input: Vec<f64> = (0..n).map(|i| (i as f64 * 0.01).sin()).collect();
        for seed in 0..5 {
            let e = white(n, seed);
            let c = check("x", &e, &input, &[(0, n / 2 - 1), (n / 2, n - 1)], 0.005);
            assert!(c.white && c.independent, "seed {seed}: {c:?}");
        }
    }

    /// A residual that is a smoothed copy of the input (a model error that follows it) fails
    /// both: its autocorrelation at 50 ms is ≈ 1 and it correlates with the input.
    #[test]
    fn a_residual_that_follows_the_input_fails() {
        let n = 20_000;
        let input: Vec<f64> = (0..n).map(|i| (i as f64 * 0.005 * 2.0).sin()).collect();
        let noise = white(n, 9);
        let e: Vec<f64> = input
            .iter()
            .zip(&noise)
            .map(|(x, w)| 0.5 * x + 0.1 * w)
            .collect();
        let c = check("x", &e, &input, &[(0, n - 1)], 0.005);
        assert!(!c.white && !c.independent, "{c:?}");
    }
}
