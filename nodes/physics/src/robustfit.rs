//! Robust straight-line fit with bisquare weights, iteratively reweighted least squares, matching
//! MATLAB's `robustfit(x, y)` defaults (Statistics Toolbox `statrobustfit`):
//!
//! * model `y = b0 + b1·x` (constant term added), start from ordinary least squares;
//! * residuals adjusted by leverage: `r_adj = r / sqrt(1 − h)`, `h` the OLS hat-matrix diagonal,
//!   capped at 0.9999;
//! * scale `s = MAD / 0.6745`, where MATLAB's `madsigma(r, p)` takes the median of the sorted
//!   absolute adjusted residuals *after dropping the p − 1 smallest* (p = 2 columns here);
//! * `s` floored at `1e-6 · std(y)` (1 if that is 0), weights `w = (1 − u²)²` for `|u| < 1`, else 0,
//!   with `u = r_adj / (4.685 · s)`;
//! * converged when every `|b − b_prev| ≤ sqrt(eps) · max(|b|, |b_prev|)`, at most 50 iterations.

/// Result of [`robustfit`]: `y ≈ offset + gradient · x`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustFit {
    pub offset: f64,
    pub gradient: f64,
    /// Final robust scale estimate `s` (units of y).
    pub scale: f64,
    /// IRLS iterations done.
    pub iterations: usize,
    /// False when the 50-iteration limit was hit (MATLAB warns in that case).
    pub converged: bool,
}

/// Bisquare tuning constant (95 % efficiency at the normal distribution), MATLAB's default.
pub const BISQUARE_TUNE: f64 = 4.685;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("robust fit needs at least 3 samples, got {0}")]
    TooFewSamples(usize),
    #[error("robust fit: x and y have different lengths ({0} and {1})")]
    LengthMismatch(usize, usize),
    #[error("robust fit: x is constant (or all weights became zero), the slope is undetermined")]
    RankDeficient,
}

/// Weighted least squares for `y = b0 + b1 x`, solved on centred data (numerically as good as
/// MATLAB's QR for two columns).
fn wls(x: &[f64], y: &[f64], w: &[f64]) -> Result<[f64; 2], FitError> {
    let sw: f64 = w.iter().sum();
    if sw.is_nan() || sw <= 0.0 {
        return Err(FitError::RankDeficient);
    }
    let xm = x.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / sw;
    let ym = y.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / sw;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for i in 0..x.len() {
        let dx = x[i] - xm;
        sxx += w[i] * dx * dx;
        sxy += w[i] * dx * (y[i] - ym);
    }
    // Rank test in the spirit of MATLAB's QR tolerance: the centred x column must not vanish
    // against the size of the data.
    let xscale = x.iter().zip(w).map(|(a, b)| b * a * a).sum::<f64>().max(sw);
    if sxx <= xscale * (x.len() as f64) * f64::EPSILON {
        return Err(FitError::RankDeficient);
    }
    let b1 = sxy / sxx;
    Ok([ym - b1 * xm, b1])
}

fn median_sorted(v: &[f64]) -> f64 {
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// MATLAB `madsigma(r, p)`: median of the sorted |r| without the p − 1 smallest, / 0.6745.
/// `abs_r` holds |r| and is sorted in place.
fn mad_sigma(abs_r: &mut [f64], p: usize) -> f64 {
    abs_r.sort_by(f64::total_cmp);
    median_sorted(&abs_r[p.max(1) - 1..]) / 0.6745
}

/// MATLAB `robustfit(x, y)` with the default bisquare weight function.
pub fn robustfit(x: &[f64], y: &[f64]) -> Result<RobustFit, FitError> {
    let n = x.len();
    if y.len() != n {
        return Err(FitError::LengthMismatch(n, y.len()));
    }
    if n < 3 {
        return Err(FitError::TooFewSamples(n));
    }
    const P: usize = 2;
    let ones = vec![1.0; n];
    let mut b = wls(x, y, &ones)?;

    // Leverage of the OLS fit: h_i = 1/n + (x_i − x̄)² / Sxx.
    let xm = x.iter().sum::<f64>() / n as f64;
    let sxx: f64 = x.iter().map(|v| (v - xm) * (v - xm)).sum();
    let adj: Vec<f64> = x
        .iter()
        .map(|v| 1.0 / (1.0 - (1.0 / n as f64 + (v - xm).powi(2) / sxx).min(0.9999)).sqrt())
        .collect();

    let ym = y.iter().sum::<f64>() / n as f64;
    let std_y = (y.iter().map(|v| (v - ym) * (v - ym)).sum::<f64>() / (n as f64 - 1.0)).sqrt();
    let tiny_s = if std_y == 0.0 { 1.0 } else { 1e-6 * std_y };
    let d = f64::EPSILON.sqrt();

    let mut radj = vec![0.0; n];
    let mut abs_sorted = vec![0.0; n];
    let mut w = vec![0.0; n];
    let mut iter = 0;
    let mut s = 0.0;
    let mut converged = false;
    loop {
        iter += 1;
        if iter > 50 {
            iter = 50;
            break;
        }
        for i in 0..n {
            radj[i] = (y[i] - b[0] - b[1] * x[i]) * adj[i];
            abs_sorted[i] = radj[i].abs();
        }
        s = mad_sigma(&mut abs_sorted, P);
        let k = s.max(tiny_s) * BISQUARE_TUNE;
        for i in 0..n {
            let u = radj[i] / k;
            w[i] = if u.abs() < 1.0 {
                (1.0 - u * u).powi(2)
            } else {
                0.0
            };
        }
        let b0 = b;
        b = wls(x, y, &w)?;
        if (0..2).all(|j| (b[j] - b0[j]).abs() <= d * b[j].abs().max(b0[j].abs())) {
            converged = true;
            break;
        }
    }
    Ok(RobustFit {
        offset: b[0],
        gradient: b[1],
        scale: s,
        iterations: iter,
        converged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-checked: ten points exactly on y = 2 + 3x plus two gross outliers. OLS is pulled off
    /// the line; bisquare IRLS must give the outliers zero weight and recover 2 and 3 exactly
    /// (after the first reweighting the inlier residuals are 0, so the MAD is 0, the scale floors
    /// at 1e-6·std(y) and any point off the line gets weight 0).
    #[test]
    fn outliers_are_rejected_on_an_exact_line() {
        let mut x: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let mut y: Vec<f64> = x.iter().map(|v| 2.0 + 3.0 * v).collect();
        x.extend([2.5, 7.5]);
        y.extend([60.0, -40.0]);
        let ols = wls(&x, &y, &vec![1.0; x.len()]).unwrap();
        assert!(
            (ols[1] - 3.0).abs() > 0.5,
            "OLS slope {} should be spoiled by the outliers",
            ols[1]
        );
        let f = robustfit(&x, &y).unwrap();
        assert!(
            (f.gradient - 3.0).abs() < 1e-9 && (f.offset - 2.0).abs() < 1e-9,
            "{f:?}"
        );
        assert!(f.converged);
    }

    /// Hand-computed first scale estimate on a 5-point set (worked on paper):
    /// x = 0..4, y = [0, 1, 2, 3, 10]. OLS: x̄ = 2, ȳ = 3.2, Sxx = 10, Sxy = 22 → b1 = 2.2,
    /// b0 = −1.2. Residuals [1.2, 0, −1.2, −2.4, 2.4]; leverages 1/5 + (x−2)²/10 =
    /// [0.6, 0.3, 0.2, 0.3, 0.6]; adjusted |r| = [1.8974, 0, 1.3416, 2.8685, 3.7947]; without the
    /// smallest (p − 1 = 1) the median is (1.8974 + 2.8685)/2 = 2.38295, s = 2.38295/0.6745 = 3.5330.
    /// With only 5 points the outlier is within 4.685·s and the bisquare fit stays near OLS
    /// (weight < 1 but not 0); we check the OLS start and the first scale by hand.
    #[test]
    fn five_point_case_first_iteration_by_hand() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        let y = [0.0, 1.0, 2.0, 3.0, 10.0];
        let ols = wls(&x, &y, &[1.0; 5]).unwrap();
        assert!((ols[1] - 2.2).abs() < 1e-12 && (ols[0] + 1.2).abs() < 1e-12);
        let h = [0.6, 0.3, 0.2, 0.3, 0.6];
        let mut a: Vec<f64> = (0..5)
            .map(|i| ((y[i] - ols[0] - ols[1] * x[i]) / (1.0f64 - h[i]).sqrt()).abs())
            .collect();
        let s = mad_sigma(&mut a, 2);
        assert!((s - 3.5330).abs() < 1e-3, "{s}");
        let f = robustfit(&x, &y).unwrap();
        assert!(f.converged && f.gradient < 2.2 && f.gradient > 1.0, "{f:?}");
    }

    /// The converged result is a fixed point of the IRLS map: the weights computed from its own
    /// residuals and scale reproduce it by weighted least squares (property of the definition).
    #[test]
    fn converged_fit_is_a_fixed_point() {
        // Deterministic pseudo-noise (LCG) with a few spikes.
        let mut seed: u64 = 12345;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let x: Vec<f64> = (0..200).map(|i| -2.0 + i as f64 * 0.02).collect();
        let mut y: Vec<f64> = x.iter().map(|v| 1.5 - 7.0 * v + 0.3 * rnd()).collect();
        for i in (0..200).step_by(23) {
            y[i] += 25.0 * rnd().signum();
        }
        let f = robustfit(&x, &y).unwrap();
        assert!(f.converged);
        let n = x.len();
        let xm = x.iter().sum::<f64>() / n as f64;
        let sxx: f64 = x.iter().map(|v| (v - xm).powi(2)).sum();
        let radj: Vec<f64> = (0..n)
            .map(|i| {
                (y[i] - f.offset - f.gradient * x[i])
                    / (1.0 - (1.0 / n as f64 + (x[i] - xm).powi(2) / sxx)).sqrt()
            })
            .collect();
        let mut a: Vec<f64> = radj.iter().map(|r| r.abs()).collect();
        a.sort_by(f64::total_cmp);
        let s = median_sorted(&a[1..]) / 0.6745;
        let w: Vec<f64> = radj
            .iter()
            .map(|r| {
                let u = r / (4.685 * s);
                if u.abs() < 1.0 {
                    (1.0 - u * u).powi(2)
                } else {
                    0.0
                }
            })
            .collect();
        let b = wls(&x, &y, &w).unwrap();
        assert!((b[1] - f.gradient).abs() < 1e-6 && (b[0] - f.offset).abs() < 1e-6);
        assert!((f.gradient + 7.0).abs() < 0.05, "{f:?}");
        // Every spike got zero weight.
        for i in (0..200).step_by(23) {
            assert_eq!(w[i], 0.0);
        }
    }

    /// Reference: the MATLAB documentation example of `robustfit` ("Compare Robust and
    /// Least-Squares Regression", Statistics and Machine Learning Toolbox):
    /// `x = (1:10)'; rng default; y = 10 - 2*x + randn(10,1); y(10) = 0;` prints
    /// `bls = regress(y,[ones(10,1) x])` = [7.8518; −1.3644] and `brob = robustfit(x,y)` =
    /// [8.4504; −1.5278]. The noise is MATLAB's first ten `randn` values after `rng default`,
    /// as published to 4 decimals (0.5377 1.8339 −2.2588 0.8622 0.3188 −1.3077 −0.4336 0.3426
    /// 3.5784 2.7694); the OLS line reproduces the printed `bls`, which checks the data. The
    /// 4-decimal rounding of the noise moves the fit by ~1e-4 and the print is to ±5e-5, so the
    /// match is to 3e-4 — tight enough to tell the details apart: without the leverage
    /// adjustment the fit is [8.2822; −1.4803], with `madsigma` dropping p instead of p − 1
    /// smallest residuals [8.4492; −1.5275] (both computed with this algorithm so altered).
    #[test]
    fn matches_the_matlab_documentation_example() {
        let e = [
            0.5377, 1.8339, -2.2588, 0.8622, 0.3188, -1.3077, -0.4336, 0.3426, 3.5784, 2.7694,
        ];
        let x: Vec<f64> = (1..=10).map(|i| i as f64).collect();
        let mut y: Vec<f64> = x.iter().zip(e).map(|(x, e)| 10.0 - 2.0 * x + e).collect();
        y[9] = 0.0;
        let ols = wls(&x, &y, &[1.0; 10]).unwrap();
        assert!(
            (ols[0] - 7.8518).abs() < 1e-3 && (ols[1] + 1.3644).abs() < 1e-3,
            "{ols:?}"
        );
        let f = robustfit(&x, &y).unwrap();
        println!("robustfit of the MATLAB example: {f:?}");
        assert!(f.converged);
        assert!(
            (f.offset - 8.4504).abs() < 3e-4 && (f.gradient + 1.5278).abs() < 3e-4,
            "{f:?} vs MATLAB [8.4504; -1.5278]"
        );
    }

    #[test]
    fn constant_x_is_refused() {
        assert_eq!(
            robustfit(&[1.0; 5], &[1.0, 2.0, 3.0, 4.0, 5.0]),
            Err(FitError::RankDeficient)
        );
    }
}
