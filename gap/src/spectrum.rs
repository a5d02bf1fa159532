//! Coherence and phase of the measured channel against the simulated one, per frequency band
//! (issue 18 §4): Welch-averaged cross spectrum, then summed over a few bands.
//!
//! With `x` the simulated and `y` the measured channel, both cut into windows of
//! [`WINDOW_S`] with 50 % overlap, each window's mean removed and a Hann window applied, and
//! `X`, `Y` their discrete Fourier transforms:
//! * `Pxy = Σ conj(X)·Y`, `Pxx = Σ |X|²`, `Pyy = Σ |Y|²`, summed over the windows and over the
//!   frequency bins of a band;
//! * coherence `|Pxy|² / (Pxx·Pyy)`: 1 when the measured channel is a linear, time-invariant
//!   response to the simulated one in that band (a gain, a delay, a filter), less when part of it
//!   is unrelated (noise, another input, a nonlinearity);
//! * phase `arg Pxy` [deg]: for a measured channel that lags the simulated one by τ,
//!   `Y = X·e^{−j2πfτ}`, so the phase is `−360°·f·τ` (negative = measured late);
//! * gain `|Pxy| / Pxx`: measured amplitude per simulated amplitude in the band.
//!
//! The sums (not the ratios) are kept per segment so a segment class pools them: [`BandSums`].

use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use serde::Serialize;

/// Length of one Welch window [s]: 0.5 Hz frequency resolution, and three windows (50 %
/// overlap) in the shortest segment analysed, [`MIN_SEGMENT_S`].
pub const WINDOW_S: f64 = 2.0;

/// Shortest segment whose spectrum is estimated [s]: with fewer than three windows the
/// coherence says little (one window's coherence per bin is 1 whatever the signals are).
pub const MIN_SEGMENT_S: f64 = 4.0;

/// Band edges [Hz]. With 2 s windows the bins lie every 0.5 Hz, so the bands hold the bins at
/// 0.5 Hz; 1–1.5 Hz; 2–3.5 Hz; 4–7.5 Hz: the driver's steering (below ~2 Hz) and the chassis'
/// own yaw and roll modes (~1–4 Hz) in separate bands.
pub const BAND_EDGES_HZ: &[f64] = &[0.25, 0.75, 1.75, 3.75, 7.75];

/// A band is reported only when it holds at least this share of the simulated channel's
/// variance (below it the estimate is mostly leakage and rounding).
pub const MIN_POWER_SHARE: f64 = 0.01;

/// One band's result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Band {
    /// Band edges [Hz].
    pub f_lo_hz: f64,
    pub f_hi_hz: f64,
    /// Mean frequency of the simulated channel's power in the band [Hz].
    pub f_hz: f64,
    /// Magnitude-squared coherence, 0..1.
    pub coherence: f64,
    /// Phase of the measured channel relative to the simulated one [deg]; negative = late.
    pub phase_deg: f64,
    /// Measured amplitude per simulated amplitude in the band.
    pub gain: f64,
    /// Share of the simulated channel's (windowed) variance in this band, 0..1.
    pub power_share: f64,
}

/// The sums behind one band (additive over windows and segments).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BandSums {
    pub pxy: Complex64,
    pub pxx: f64,
    pub pyy: f64,
    /// Σ f·|X|², for the band's mean frequency [Hz·power].
    pub f_pxx: f64,
}

/// The band sums of one pair of signals, with the simulated channel's total power over all
/// bins (for the power shares).
#[derive(Debug, Clone, PartialEq)]
pub struct CrossSpectrum {
    pub bands: Vec<BandSums>,
    pub total_pxx: f64,
}

impl CrossSpectrum {
    /// Empty sums (for pooling).
    pub fn zero() -> Self {
        CrossSpectrum {
            bands: vec![BandSums::default(); BAND_EDGES_HZ.len() - 1],
            total_pxx: 0.0,
        }
    }

    /// Add another spectrum's sums (pooling segments of one class).
    pub fn add(&mut self, o: &CrossSpectrum) {
        for (a, b) in self.bands.iter_mut().zip(&o.bands) {
            a.pxy += b.pxy;
            a.pxx += b.pxx;
            a.pyy += b.pyy;
            a.f_pxx += b.f_pxx;
        }
        self.total_pxx += o.total_pxx;
    }

    /// The bands that hold at least [`MIN_POWER_SHARE`] of the simulated power.
    pub fn bands(&self) -> Vec<Band> {
        self.bands
            .iter()
            .zip(BAND_EDGES_HZ.windows(2))
            .filter_map(|(s, e)| {
                let share = s.pxx / self.total_pxx;
                if !(self.total_pxx > 0.0 && share >= MIN_POWER_SHARE && s.pyy > 0.0) {
                    return None;
                }
                Some(Band {
                    f_lo_hz: e[0],
                    f_hi_hz: e[1],
                    f_hz: s.f_pxx / s.pxx,
                    coherence: (s.pxy.norm_sqr() / (s.pxx * s.pyy)).min(1.0),
                    phase_deg: s.pxy.arg().to_degrees(),
                    gain: s.pxy.norm() / s.pxx,
                    power_share: share,
                })
            })
            .collect()
    }
}

/// The Welch cross spectrum of simulated `x` and measured `y` (same samples, step `dt` [s]);
/// `None` when the signals are shorter than [`MIN_SEGMENT_S`].
pub fn cross_spectrum(x: &[f64], y: &[f64], dt: f64) -> Option<CrossSpectrum> {
    let n = x.len().min(y.len());
    let w = (WINDOW_S / dt).round() as usize;
    if w < 4 || (n as f64) * dt < MIN_SEGMENT_S - 0.5 * dt {
        return None;
    }
    let hann: Vec<f64> = (0..w)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / w as f64).cos())
        .collect();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(w);
    let df = 1.0 / (w as f64 * dt);
    let mut out = CrossSpectrum::zero();
    let windowed = |s: &[f64]| -> Vec<Complex64> {
        let m = s.iter().sum::<f64>() / s.len() as f64;
        s.iter()
            .zip(&hann)
            .map(|(v, h)| Complex64::new((v - m) * h, 0.0))
            .collect()
    };
    let mut start = 0;
    while start + w <= n {
        let mut fx = windowed(&x[start..start + w]);
        let mut fy = windowed(&y[start..start + w]);
        fft.process(&mut fx);
        fft.process(&mut fy);
        // positive frequencies without DC (the mean is removed) and Nyquist
        for k in 1..w.div_ceil(2) {
            let f = k as f64 * df;
            let (pxy, pxx) = (fx[k].conj() * fy[k], fx[k].norm_sqr());
            out.total_pxx += pxx;
            if let Some(b) = BAND_EDGES_HZ.windows(2).position(|e| f >= e[0] && f < e[1]) {
                let s = &mut out.bands[b];
                s.pxy += pxy;
                s.pxx += pxx;
                s.pyy += fy[k].norm_sqr();
                s.f_pxx += f * pxx;
            }
        }
        start += w / 2;
    }
    Some(out)
}

/// `x` delayed by `d` samples (may be fractional or negative): `y[k] = x(k − d)`, linear between
/// samples, held at the ends. Linear interpolation's phase error is below 0.04° up to 5.5 % of the
/// sample rate and 0.25° up to 10 % (for d = ½ sample it is exact).
pub fn delayed(x: &[f64], d: f64) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|k| {
            let p = (k as f64 - d).clamp(0.0, (n.max(1) - 1) as f64);
            let i = (p.floor() as usize).min(n.saturating_sub(2));
            let w = p - i as f64;
            if n < 2 {
                x[0]
            } else {
                x[i] * (1.0 - w) + x[i + 1] * w
            }
        })
        .collect()
}

/// Wrap an angle [deg] into (−180, 180].
pub fn wrap_deg(a: f64) -> f64 {
    let r = a.rem_euclid(360.0);
    if r > 180.0 {
        r - 360.0
    } else {
        r
    }
}
