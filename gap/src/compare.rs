//! Where and how simulation and measurement disagree (issue 18 §4): per segment and response
//! channel, the error statistics; per segment class, the steering metrics of both sides; and
//! the signatures of the disagreement, ranked (the disagreement map).
//!
//! Definitions (both sides on the same regular grid, `measured − simulated` is the residual e):
//! * `scale` of a channel: the larger of the RMS of the measured channel about its session mean
//!   and the channel's floor ([`scale_floor`], in the channel's unit), so a channel that hardly
//!   moves over the session (wheel speeds at a steady speed, ~0.3 km/h about their mean) does not
//!   turn a trivial offset into the largest disagreement;
//! * `rms_error` = RMS(e); `nrmse` = rms_error / scale; `bias` = mean(e);
//! * `gain`: slope of measured against simulated (least squares with an intercept), 1 = same;
//! * `lag_s`: the delay of the measured channel behind the simulated one at the peak of their
//!   cross-correlation (means removed) within ±[`CompareOptions::max_lag_s`], refined to a
//!   fraction of a sample by a parabola through the peak and its neighbours; + = measured late;
//! * per segment of at least [`crate::spectrum::MIN_SEGMENT_S`]: coherence, phase and gain per
//!   frequency band ([`spectrum`]).
//!
//! Signatures (per channel and segment class, pooled over its segments), each with a size
//! normalised by the channel's scale and a threshold below which it is not reported:
//! `offset` (|bias|), `gain` (|gain − 1| × RMS of the simulated channel), `lag` (|lag| × RMS of the
//! channel's rate of change), `phase` (the phase per band left after the lag, see
//! [`phase_residual`]), `speed` (the residual's share that grows with V², a least-squares
//! fit e ≈ k·(V/100 km/h)²·sim), `load` (e ≈ k·|ay|·sim, grows with lateral load),
//! `saturation` (the measured channel flat-tops below the simulated peak). The largest sizes
//! first: the disagreement map.

use crate::segment::{Kind, Segment};
use crate::spectrum::{cross_spectrum, delayed, wrap_deg, Band, CrossSpectrum};
use crate::steering::{class_metrics, ClassMetrics};
use rigsim_physics::channels::Channels;
use serde::Serialize;
use std::cmp::Ordering::Greater;

/// Response channels compared when both sides have them (the replay prescribes steer_angle and
/// follows speed, so those are inputs, not responses).
pub const RESPONSE_CHANNELS: &[&str] = &[
    "steer_torque",
    "ay",
    "yaw_rate",
    "ax",
    "roll",
    "wheel_speed_fl",
    "wheel_speed_fr",
    "wheel_speed_rl",
    "wheel_speed_rr",
];

/// Settings of the comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompareOptions {
    /// Largest lag searched [s].
    pub max_lag_s: f64,
    /// A signature is reported when its size (per unit of the channel's scale) exceeds this.
    pub min_signature: f64,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            max_lag_s: 0.25,
            min_signature: 0.02,
        }
    }
}

/// Statistics of one channel over one segment (or a pool of samples).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChannelStats {
    pub samples: usize,
    pub rms_error: f64,
    pub nrmse: f64,
    pub bias: f64,
    pub gain: f64,
    pub lag_s: f64,
}

/// One segment's comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentComparison {
    pub number: usize,
    pub kind: &'static str,
    pub start_s: f64,
    pub end_s: f64,
    /// (channel, statistics) for every response channel both sides have.
    pub channels: Vec<(String, ChannelStats)>,
    /// (channel, bands) for segments long enough for a spectrum; empty otherwise.
    pub spectra: Vec<(String, Vec<Band>)>,
}

/// What kind of disagreement a signature is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SignatureKind {
    Offset,
    Gain,
    Lag,
    /// Frequency-dependent phase: the phase per band differs from a pure lag's −360°·f·τ.
    Phase,
    Speed,
    Load,
    Saturation,
}

/// One entry of the disagreement map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Signature {
    pub channel: String,
    pub class: &'static str,
    pub kind: SignatureKind,
    /// Size per unit of the channel's scale (comparable across channels).
    pub size: f64,
    /// The estimate in the channel's unit: bias, gain − 1, lag [s], the largest phase residual
    /// [deg], k of the speed / load fit, or the measured peak.
    pub value: f64,
}

/// The whole comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub segments: Vec<SegmentComparison>,
    /// Per segment class and channel, pooled statistics.
    pub classes: Vec<(String, String, ChannelStats)>,
    /// Ranked: largest first.
    pub signatures: Vec<Signature>,
    /// Per channel scale (channel unit).
    pub scales: Vec<(String, f64)>,
    /// Per cornering class: steering sensitivity and torque gradient, measured and simulated.
    pub steering: Vec<ClassMetrics>,
}

fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        x.iter().sum::<f64>() / x.len() as f64
    }
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

/// Least-squares slope of y against x (with an intercept); 1 when x does not vary.
pub(crate) fn slope(x: &[f64], y: &[f64]) -> f64 {
    let (mx, my) = (mean(x), mean(y));
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    if sxx <= 1e-12 * (x.len() as f64) {
        return 1.0;
    }
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    sxy / sxx
}

/// Delay [samples] of `late` behind `early` at the cross-correlation peak within ±max, with a
/// parabolic sub-sample refinement.
fn lag_samples(early: &[f64], late: &[f64], max: usize) -> f64 {
    let (me, ml) = (mean(early), mean(late));
    let n = early.len();
    if n < 3 {
        return 0.0;
    }
    let max = max.min(n / 2);
    let corr = |k: isize| -> f64 {
        let mut s = 0.0;
        let mut c = 0usize;
        for (i, e) in early.iter().enumerate().take(n) {
            let j = i as isize + k;
            if j >= 0 && (j as usize) < n {
                s += (e - me) * (late[j as usize] - ml);
                c += 1;
            }
        }
        if c == 0 {
            0.0
        } else {
            s / c as f64
        }
    };
    let lags: Vec<isize> = (-(max as isize)..=(max as isize)).collect();
    let values: Vec<f64> = lags.iter().map(|&k| corr(k)).collect();
    let (best, _) = values
        .iter()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |(bi, bv), (i, &v)| {
            if v > bv {
                (i, v)
            } else {
                (bi, bv)
            }
        });
    let mut lag = lags[best] as f64;
    if best > 0 && best + 1 < values.len() {
        let (a, b, c) = (values[best - 1], values[best], values[best + 1]);
        let den = a - 2.0 * b + c;
        if den.abs() > 1e-300 {
            lag += (0.5 * (a - c) / den).clamp(-0.5, 0.5);
        }
    }
    lag
}

/// Least squares of y ≈ Σ k_j·basis_j by the normal equations (Gaussian elimination with
/// partial pivoting); `None` when the basis is degenerate.
fn least_squares(basis: &[Vec<f64>], y: &[f64]) -> Option<Vec<f64>> {
    let n = basis.first()?.len();
    let mut a = vec![vec![0.0; n + 1]; n];
    for (row, &v) in basis.iter().zip(y) {
        for i in 0..n {
            a[i][n] += row[i] * v;
            for j in 0..n {
                a[i][j] += row[i] * row[j];
            }
        }
    }
    let diag: Vec<f64> = (0..n).map(|i| a[i][i]).collect();
    for c in 0..n {
        let p = (c..n).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))?;
        a.swap(c, p);
        // Not greater, or NaN: a singular (or broken) system.
        if a[c][c]
            .abs()
            .partial_cmp(&(1e-9 * diag[c].abs().max(1e-300)))
            != Some(Greater)
        {
            return None;
        }
        for r in 0..n {
            if r != c {
                let f = a[r][c] / a[c][c];
                // Two rows of `a` at once: an index is the plain way to write it.
                #[allow(clippy::needless_range_loop)]
                for k in c..=n {
                    a[r][k] -= f * a[c][k];
                }
            }
        }
    }
    Some((0..n).map(|i| a[i][n] / a[i][i]).collect())
}

/// The statistics of measured `m` against simulated `s` (same samples), grid step `dt`.
pub fn channel_stats(
    m: &[f64],
    s: &[f64],
    scale: f64,
    dt: f64,
    o: &CompareOptions,
) -> ChannelStats {
    let e: Vec<f64> = m.iter().zip(s).map(|(a, b)| a - b).collect();
    let rms_error = rms(&e);
    ChannelStats {
        samples: e.len(),
        rms_error,
        nrmse: rms_error / scale,
        bias: mean(&e),
        gain: slope(s, m),
        lag_s: lag_samples(s, m, (o.max_lag_s / dt).round() as usize) * dt,
    }
}

/// The smallest scale of a response channel, in its standard unit: about the size of a
/// disagreement that matters (and of the sensor noise and calibration spread of a real logger).
/// Steer torque 1 Nm; ay, ax 0.05 g; yaw rate 2 deg/s; roll 0.2 deg; wheel speeds 5 km/h;
/// any other channel 0 (no floor).
pub fn scale_floor(channel: &str) -> f64 {
    match channel {
        "steer_torque" => 1.0,
        "ay" | "ax" => 0.05,
        "yaw_rate" => 2.0,
        "roll" => 0.2,
        c if c.starts_with("wheel_speed") || c == "speed" => 5.0,
        _ => 0.0,
    }
}

/// The scale a channel's errors are divided by: the larger of its RMS about the session mean
/// and [`scale_floor`]; for a channel without a floor, [`scale_of`].
pub fn channel_scale(channel: &str, m: &[f64]) -> f64 {
    let floor = scale_floor(channel);
    if floor > 0.0 {
        let mu = mean(m);
        rms(&m.iter().map(|v| v - mu).collect::<Vec<_>>()).max(floor)
    } else {
        scale_of(m)
    }
}

/// The spread of a measured channel: its RMS about the mean, or its RMS when that is tiny
/// (without a floor; [`channel_scale`] adds it).
pub fn scale_of(m: &[f64]) -> f64 {
    let mu = mean(m);
    let about: Vec<f64> = m.iter().map(|v| v - mu).collect();
    let s = rms(&about);
    let whole = rms(m);
    if s > 1e-6 * whole.max(1e-12) {
        s
    } else {
        whole.max(1e-12)
    }
}

/// The class name of a segment for pooling: corners by speed, chicanes, weaves, braking,
/// straights.
fn class_of(k: Kind) -> &'static str {
    k.name()
}

/// Compare `measured` and `simulated` (same regular grid; the replay's output) over `segments`.
pub fn compare(
    measured: &Channels,
    simulated: &Channels,
    segments: &[Segment],
    o: &CompareOptions,
) -> Comparison {
    let t = measured.column("t").unwrap_or(&[]);
    let dt = if t.len() > 1 {
        (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64
    } else {
        1.0
    };
    let channels: Vec<&str> = RESPONSE_CHANNELS
        .iter()
        .copied()
        .filter(|c| measured.column(c).is_some() && simulated.column(c).is_some())
        .collect();
    let scales: Vec<(String, f64)> = channels
        .iter()
        .map(|c| (c.to_string(), channel_scale(c, measured.column(c).unwrap())))
        .collect();
    let scale = |c: &str| {
        scales
            .iter()
            .find(|(n, _)| n == c)
            .map(|(_, s)| *s)
            .unwrap()
    };
    let mut out = Vec::new();
    for seg in segments {
        let r = seg.first..=seg.last.min(t.len().saturating_sub(1));
        let mut stats = Vec::new();
        let mut spectra = Vec::new();
        for c in &channels {
            let m = &measured.column(c).unwrap()[r.clone()];
            let s = &simulated.column(c).unwrap()[r.clone()];
            stats.push((c.to_string(), channel_stats(m, s, scale(c), dt, o)));
            if let Some(x) = cross_spectrum(s, m, dt) {
                spectra.push((c.to_string(), x.bands()));
            }
        }
        out.push(SegmentComparison {
            number: seg.number,
            kind: seg.kind.name(),
            start_s: seg.start_s,
            end_s: seg.end_s,
            channels: stats,
            spectra,
        });
    }
    // pooled per class
    let mut classes = Vec::new();
    let mut signatures = Vec::new();
    let speed = measured.column("speed");
    let ay = measured.column("ay");
    let mut class_names: Vec<&'static str> = segments.iter().map(|s| class_of(s.kind)).collect();
    class_names.sort();
    class_names.dedup();
    for class in class_names {
        let segs: Vec<&Segment> = segments
            .iter()
            .filter(|s| class_of(s.kind) == class)
            .collect();
        for c in &channels {
            let (mut m, mut s, mut v, mut a) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            let mut lag_num = 0.0;
            let mut lag_den = 0.0;
            for seg in &segs {
                let r = seg.first..=seg.last.min(t.len().saturating_sub(1));
                let mm = &measured.column(c).unwrap()[r.clone()];
                let ss = &simulated.column(c).unwrap()[r.clone()];
                // lags per segment (pooling across segment joins would correlate unrelated
                // samples), weighted by samples
                let st = channel_stats(mm, ss, scale(c), dt, o);
                lag_num += st.lag_s * st.samples as f64;
                lag_den += st.samples as f64;
                m.extend_from_slice(mm);
                s.extend_from_slice(ss);
                if let Some(sp) = speed {
                    v.extend_from_slice(&sp[r.clone()]);
                }
                if let Some(ay) = ay {
                    a.extend_from_slice(&ay[r.clone()]);
                }
            }
            if m.is_empty() {
                continue;
            }
            let mut pooled = channel_stats(&m, &s, scale(c), dt, o);
            pooled.lag_s = if lag_den > 0.0 {
                lag_num / lag_den
            } else {
                0.0
            };
            classes.push((class.to_string(), c.to_string(), pooled));
            let sc = scale(c);
            let e: Vec<f64> = m.iter().zip(&s).map(|(a, b)| a - b).collect();
            let sim_rms = rms(&s.iter().map(|x| x - mean(&s)).collect::<Vec<_>>());
            let rate: Vec<f64> = s.windows(2).map(|w| (w[1] - w[0]) / dt).collect();
            let mut push = |kind, size: f64, value| {
                if size > o.min_signature {
                    signatures.push(Signature {
                        channel: c.to_string(),
                        class,
                        kind,
                        size,
                        value,
                    });
                }
            };
            push(SignatureKind::Offset, pooled.bias.abs() / sc, pooled.bias);
            // On straights and in braking zones the responses are near zero: only an offset can
            // be told there; the other signatures need the channel to move.
            if !segs[0].kind.is_cornering() {
                continue;
            }
            push(
                SignatureKind::Gain,
                (pooled.gain - 1.0).abs() * sim_rms / sc,
                pooled.gain - 1.0,
            );
            push(
                SignatureKind::Lag,
                pooled.lag_s.abs() * rms(&rate) / sc,
                pooled.lag_s,
            );
            // the phase the lag leaves: spectra of the simulated channel delayed by the lag
            // against the measured one (not the raw phase minus 360°·f·lag per band: a band's
            // power may be another band's tone leaking through the window, at that tone's phase)
            let mut spec = CrossSpectrum::zero();
            for seg in &segs {
                let r = seg.first..=seg.last.min(t.len().saturating_sub(1));
                let mm = &measured.column(c).unwrap()[r.clone()];
                let ss = delayed(&simulated.column(c).unwrap()[r], pooled.lag_s / dt);
                if let Some(x) = cross_spectrum(&ss, mm, dt) {
                    spec.add(&x);
                }
            }
            if let Some((rel, worst)) = phase_residual(&spec.bands()) {
                push(SignatureKind::Phase, rel * sim_rms / sc, worst);
            }
            // e ≈ c + k1·sim + k2·d(sim)/dt + k3·x·sim for x = (V/100 km/h)² or |ay|: k3's part is
            // the share of the residual that grows with speed or load beyond an offset, a plain
            // gain and a lag; only where x itself varies (by > 5 % of its mean) can it be told.
            let growth = |x: &[f64]| -> Option<(f64, f64)> {
                if x.len() != e.len() || e.len() < 3 {
                    return None;
                }
                let mx = mean(x);
                let sx = rms(&x.iter().map(|v| v - mx).collect::<Vec<_>>());
                // Not greater, or NaN: too little variation to fit.
                if sx.partial_cmp(&(0.05 * mx.abs())) != Some(Greater) {
                    return None;
                }
                let basis: Vec<Vec<f64>> = (0..e.len())
                    .map(|k| {
                        let d = if k + 1 < s.len() {
                            (s[k + 1] - s[k]) / dt
                        } else {
                            (s[k] - s[k - 1]) / dt
                        };
                        vec![1.0, s[k], d, x[k] * s[k]]
                    })
                    .collect();
                let k = least_squares(&basis, &e)?;
                let part: Vec<f64> = basis.iter().map(|b| k[3] * b[3]).collect();
                let mp = mean(&part);
                let centred: Vec<f64> = part.iter().map(|p| p - mp).collect();
                Some((rms(&centred) / sc, k[3]))
            };
            let v2: Vec<f64> = v.iter().map(|v| (v / 100.0).powi(2)).collect();
            if let Some((size, k)) = growth(&v2) {
                push(SignatureKind::Speed, size, k);
            }
            let load: Vec<f64> = a.iter().map(|a| a.abs()).collect();
            if let Some((size, k)) = growth(&load) {
                push(SignatureKind::Load, size, k);
            }
            // saturation: the measured peak well below the simulated one, and the measured
            // channel sitting at its peak (within 2 %) for a run of samples
            let peak_m = m.iter().fold(0.0f64, |p, v| p.max(v.abs()));
            let peak_s = s.iter().fold(0.0f64, |p, v| p.max(v.abs()));
            let at_peak = m.iter().filter(|v| v.abs() >= 0.98 * peak_m).count();
            if peak_s > peak_m && at_peak as f64 >= 0.05 * m.len() as f64 {
                push(SignatureKind::Saturation, (peak_s - peak_m) / sc, peak_m);
            }
        }
    }
    signatures.sort_by(|a, b| b.size.total_cmp(&a.size));
    Comparison {
        segments: out,
        classes,
        signatures,
        scales,
        steering: class_metrics(measured, simulated, segments),
    }
}

/// Coherence below which a band's phase is not used (the measured channel is then mostly not a
/// linear response to the simulated one there).
pub const MIN_PHASE_COHERENCE: f64 = 0.5;

/// The phase left over in the bands of a lag-corrected cross spectrum (the simulated channel
/// delayed by the lag against the measured one): its phase r per band of coherence ≥
/// [`MIN_PHASE_COHERENCE`]. A phase error
/// r on a sine of amplitude A leaves an error of amplitude 2A·sin(|r|/2), so the size relative to
/// the simulated channel's RMS is √(Σ share·(2 sin(|r|/2))²) over the bands (share: the band's
/// part of the simulated variance). Returns that relative size and the largest residual [deg]
/// (its sign: − = the measured channel later than the lag says); `None` without two usable bands
/// (one band's phase is always a pure lag: the lag was fitted to it).
pub fn phase_residual(bands: &[Band]) -> Option<(f64, f64)> {
    let used: Vec<&Band> = bands
        .iter()
        .filter(|b| b.coherence >= MIN_PHASE_COHERENCE)
        .collect();
    if used.len() < 2 {
        return None;
    }
    let mut sum = 0.0;
    let mut worst = 0.0f64;
    for b in used {
        let r = wrap_deg(b.phase_deg);
        sum += b.power_share * (2.0 * (r.abs().to_radians() / 2.0).sin()).powi(2);
        if r.abs() > worst.abs() {
            worst = r;
        }
    }
    Some((sum.sqrt(), worst))
}
