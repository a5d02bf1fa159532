//! One-shot gain calibration from a recorded session (never continuously adapting: a learned gain
//! is ruined by the next kerb strike or crash).
//!
//! Method:
//! 1. **Spike rejection**: a running median over `median_window_s` (default 20 ms) removes short
//!    spikes (kerb strikes, impacts) from |torque| while keeping sustained cornering torque — a
//!    median of width w ignores any spike shorter than w/2.
//! 2. The gain puts the `percentile` (default **99th**) of the filtered |torque| at the knee:
//!    g = knee·L / P99. Longer events (a crash that lasts seconds) are excluded by the percentile
//!    as long as they are under 1 % of the session. By construction at most 1 % of the filtered
//!    samples lie above the knee, and only those that exceed P99/knee (25 % more with knee 0.8)
//!    reach the limit; 99 rather than irFFB's 97.5 % because the knee keeps the detail above it.
//! 3. Figures at the old and new gain: share of samples whose request exceeds the limit, the
//!    correlation of motor output with the physics torque (1 = shape fully kept), and the share of
//!    torque *detail* kept above the knee: RMS of (signal − its 50 ms moving average) of the output
//!    over RMS of the same of the request, over the samples above the knee. A hard clip scores 0
//!    there, the identity 1. Spike samples (|torque| more than half the percentile torque above
//!    the running median) are left out of these two figures — they are meant to be compressed —
//!    but counted in the clipped share.
//! 4. Per corner, when `lap_distance` is present: 10 m lap-distance bins whose mean filtered
//!    |torque| is above 40 % of the largest bin mean form corners (runs of ≥ 3 bins, gaps of ≤ 2
//!    bins merged); the same figures per corner.

use crate::knee::soft_knee;
use crate::session_csv::TorqueSession;

/// Calibration settings.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationOptions {
    /// Motor limit [Nm].
    pub limit_nm: f64,
    /// Soft-knee fraction of the limit [-].
    pub knee_fraction: f64,
    /// Percentile of the spike-filtered |torque| placed at the knee, 0..1 [-].
    pub percentile: f64,
    /// Running-median window for spike rejection [s].
    pub median_window_s: f64,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        Self {
            limit_nm: 16.0,
            knee_fraction: 0.8,
            percentile: 0.99,
            median_window_s: 0.02,
        }
    }
}

/// How well a gain serves a stretch of torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quality {
    /// Share of samples with |gain·torque| > limit [-].
    pub clipped_share: f64,
    /// Pearson correlation of the knee output with the physics torque [-].
    pub correlation: f64,
    /// RMS of output detail / RMS of requested detail over samples above the knee [-]; None when
    /// no sample is above the knee.
    pub detail_kept_above_knee: Option<f64>,
}

/// Figures for one corner.
#[derive(Debug, Clone, PartialEq)]
pub struct CornerQuality {
    /// Lap-distance range [m].
    pub from_m: f64,
    pub to_m: f64,
    pub samples: usize,
    pub before: Quality,
    pub after: Quality,
}

/// The result.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// New gain [-].
    pub gain: f64,
    /// Gain the figures "before" use [-].
    pub previous_gain: f64,
    /// The chosen percentile of spike-filtered |torque| [Nm].
    pub percentile_torque_nm: f64,
    /// Largest raw |torque| [Nm].
    pub peak_torque_nm: f64,
    pub samples: usize,
    /// Samples taken as spikes (more than half the percentile torque above the running median),
    /// left out of the correlation and detail figures.
    pub spike_samples: usize,
    pub before: Quality,
    pub after: Quality,
    pub corners: Vec<CornerQuality>,
}

/// Why calibration cannot proceed.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    #[error("session has {0} samples; at least 100 are needed")]
    TooShort(usize),
    #[error("time column `t` is not increasing at sample {0}")]
    TimeNotIncreasing(usize),
    #[error("the {p:.1}th percentile of the spike-filtered |steer_torque| is {nm} Nm: the session has no steering torque to calibrate on")]
    NoTorque { p: f64, nm: f64 },
    #[error("bad option `{0}`: {1}")]
    Option(&'static str, String),
}

/// Running median of `x` over an odd window of `w` samples (edges use the available part).
pub fn running_median(x: &[f64], w: usize) -> Vec<f64> {
    let half = w / 2;
    let mut buf = Vec::with_capacity(w);
    (0..x.len())
        .map(|i| {
            buf.clear();
            buf.extend_from_slice(&x[i.saturating_sub(half)..(i + half + 1).min(x.len())]);
            buf.sort_by(f64::total_cmp);
            buf[buf.len() / 2]
        })
        .collect()
}

/// `p`-quantile (0..1) of `x` (nearest rank).
pub fn percentile(x: &[f64], p: f64) -> f64 {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[rank - 1]
}

fn moving_average(x: &[f64], w: usize) -> Vec<f64> {
    let half = w / 2;
    let mut prefix = Vec::with_capacity(x.len() + 1);
    prefix.push(0.0);
    for v in x {
        prefix.push(prefix.last().unwrap() + v);
    }
    (0..x.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half + 1).min(x.len()));
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    if saa == 0.0 || sbb == 0.0 {
        return if saa == sbb { 1.0 } else { 0.0 };
    }
    sab / (saa * sbb).sqrt()
}

/// Figures of `gain` on `torque`; `keep[i]` = false marks a spike sample, left out of the
/// correlation and detail figures (spikes are meant to be compressed) but not of the clipped share.
/// `detail_w` = moving-average width [samples].
fn quality_of(
    torque: &[f64],
    keep: &[bool],
    clean: &[f64],
    gain: f64,
    opts: &CalibrationOptions,
    detail_w: usize,
) -> Quality {
    let clipped = torque
        .iter()
        .filter(|t| (gain * **t).abs() > opts.limit_nm)
        .count();
    // Correlation and detail on the spike-cleaned signal, so that a spike's 50 ms neighbourhood
    // does not dominate the moving average.
    let req: Vec<f64> = clean.iter().map(|t| gain * t).collect();
    let out: Vec<f64> = req
        .iter()
        .map(|r| soft_knee(*r, opts.limit_nm, opts.knee_fraction))
        .collect();
    let knee = opts.knee_fraction * opts.limit_nm;
    let (ra, oa) = (
        moving_average(&req, detail_w),
        moving_average(&out, detail_w),
    );
    let (mut sr, mut so, mut n) = (0.0, 0.0, 0usize);
    for i in 0..req.len() {
        if keep[i] && req[i].abs() > knee {
            sr += (req[i] - ra[i]).powi(2);
            so += (out[i] - oa[i]).powi(2);
            n += 1;
        }
    }
    let (kt, ko): (Vec<f64>, Vec<f64>) = (0..req.len())
        .filter(|&i| keep[i])
        .map(|i| (clean[i], out[i]))
        .unzip();
    Quality {
        clipped_share: clipped as f64 / torque.len().max(1) as f64,
        correlation: if kt.is_empty() {
            0.0
        } else {
            correlation(&kt, &ko)
        },
        detail_kept_above_knee: (n > 0 && sr > 0.0).then(|| (so / sr).sqrt()),
    }
}

/// Corners from lap distance (see module docs): (from_m, to_m, sample indices).
fn corners(dist: &[f64], filtered_abs: &[f64]) -> Vec<(f64, f64, Vec<usize>)> {
    const BIN_M: f64 = 10.0;
    let max_d = dist.iter().cloned().fold(0.0, f64::max);
    let nb = (max_d / BIN_M) as usize + 1;
    let (mut sum, mut cnt) = (vec![0.0; nb], vec![0usize; nb]);
    for (d, t) in dist.iter().zip(filtered_abs) {
        let b = ((d.max(0.0)) / BIN_M) as usize;
        sum[b.min(nb - 1)] += t;
        cnt[b.min(nb - 1)] += 1;
    }
    let mean: Vec<f64> = sum
        .iter()
        .zip(&cnt)
        .map(|(s, &c)| if c > 0 { s / c as f64 } else { 0.0 })
        .collect();
    let top = mean.iter().cloned().fold(0.0, f64::max);
    let hot: Vec<bool> = mean.iter().map(|m| top > 0.0 && *m > 0.4 * top).collect();
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for (i, &h) in hot.iter().enumerate() {
        if !h {
            continue;
        }
        match runs.last_mut() {
            Some((_, end)) if i <= *end + 3 => *end = i,
            _ => runs.push((i, i)),
        }
    }
    runs.retain(|(a, b)| b - a + 1 >= 3);
    runs.into_iter()
        .map(|(a, b)| {
            let (from, to) = (a as f64 * BIN_M, (b + 1) as f64 * BIN_M);
            let idx = dist
                .iter()
                .enumerate()
                .filter(|(_, d)| **d >= from && **d < to)
                .map(|(i, _)| i)
                .collect();
            (from, to, idx)
        })
        .collect()
}

/// Computes the calibrated gain and before/after figures.
pub fn calibrate(
    s: &TorqueSession,
    opts: &CalibrationOptions,
    previous_gain: f64,
) -> Result<Calibration, CalibrationError> {
    let n = s.steer_torque_nm.len();
    if n < 100 {
        return Err(CalibrationError::TooShort(n));
    }
    if !(opts.percentile > 0.5 && opts.percentile < 1.0) {
        return Err(CalibrationError::Option(
            "percentile",
            format!("{} is not in (0.5, 1)", opts.percentile),
        ));
    }
    if !(opts.median_window_s >= 0.0 && opts.median_window_s < 10.0) {
        return Err(CalibrationError::Option(
            "median_window_s",
            format!("{} s is not in [0, 10) s", opts.median_window_s),
        ));
    }
    if let Some(i) = s.t_s.windows(2).position(|w| w[1] <= w[0]) {
        return Err(CalibrationError::TimeNotIncreasing(i + 1));
    }
    let dt = (s.t_s[n - 1] - s.t_s[0]) / (n - 1) as f64;
    let w = ((opts.median_window_s / dt).round() as usize) | 1;
    let detail_w = ((0.05 / dt).round() as usize).max(1) | 1;
    let abs: Vec<f64> = s.steer_torque_nm.iter().map(|t| t.abs()).collect();
    let filtered = running_median(&abs, w);
    let p = percentile(&filtered, opts.percentile);
    if p <= 1e-9 {
        return Err(CalibrationError::NoTorque {
            p: opts.percentile * 100.0,
            nm: p,
        });
    }
    let gain = opts.knee_fraction * opts.limit_nm / p;
    let tq = &s.steer_torque_nm;
    // Spike samples: |torque| more than half the percentile torque above the running median.
    let keep: Vec<bool> = abs
        .iter()
        .zip(&filtered)
        .map(|(a, m)| a - m <= 0.5 * p)
        .collect();
    let spikes = keep.iter().filter(|k| !**k).count();
    // The signal with each spike sample replaced by the running median (sign kept).
    let clean: Vec<f64> = (0..n)
        .map(|i| {
            if keep[i] {
                tq[i]
            } else {
                filtered[i].copysign(tq[i])
            }
        })
        .collect();
    let corners = match &s.lap_distance_m {
        Some(d) => corners(d, &filtered)
            .into_iter()
            .map(|(from_m, to_m, idx)| {
                let part: Vec<f64> = idx.iter().map(|&i| tq[i]).collect();
                let pk: Vec<bool> = idx.iter().map(|&i| keep[i]).collect();
                let pc: Vec<f64> = idx.iter().map(|&i| clean[i]).collect();
                CornerQuality {
                    from_m,
                    to_m,
                    samples: part.len(),
                    before: quality_of(&part, &pk, &pc, previous_gain, opts, detail_w),
                    after: quality_of(&part, &pk, &pc, gain, opts, detail_w),
                }
            })
            .collect(),
        None => Vec::new(),
    };
    Ok(Calibration {
        gain,
        previous_gain,
        percentile_torque_nm: p,
        peak_torque_nm: abs.iter().cloned().fold(0.0, f64::max),
        samples: n,
        spike_samples: spikes,
        before: quality_of(tq, &keep, &clean, previous_gain, opts, detail_w),
        after: quality_of(tq, &keep, &clean, gain, opts, detail_w),
        corners,
    })
}

fn fmt_q(q: &Quality) -> String {
    format!(
        "clipped {:6.2} %  correlation {:.4}  detail kept above knee {}",
        q.clipped_share * 100.0,
        q.correlation,
        q.detail_kept_above_knee
            .map_or("n/a".to_string(), |d| format!("{:.1} %", d * 100.0))
    )
}

impl std::fmt::Display for Calibration {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{} samples, peak |torque| {:.2} Nm, spike-filtered percentile {:.2} Nm",
            self.samples, self.peak_torque_nm, self.percentile_torque_nm
        )?;
        writeln!(
            f,
            "{} spike samples (kerbs, impacts) left out of correlation and detail figures",
            self.spike_samples
        )?;
        writeln!(f, "gain {:.5} -> {:.5}", self.previous_gain, self.gain)?;
        writeln!(f, "  before: {}", fmt_q(&self.before))?;
        writeln!(f, "  after:  {}", fmt_q(&self.after))?;
        if !self.corners.is_empty() {
            writeln!(f, "per corner (lap distance):")?;
            for c in &self.corners {
                writeln!(
                    f,
                    "  {:7.0}-{:<7.0} m  {:6} samples",
                    c.from_m, c.to_m, c.samples
                )?;
                writeln!(f, "    before: {}", fmt_q(&c.before))?;
                writeln!(f, "    after:  {}", fmt_q(&c.after))?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_removes_short_spikes() {
        let mut x = vec![5.0; 100];
        x[50] = 100.0;
        x[51] = 100.0;
        let m = running_median(&x, 5);
        assert!(m.iter().all(|&v| v == 5.0));
        // A step longer than the window survives.
        let mut y = vec![0.0; 50];
        y.extend(vec![10.0; 50]);
        assert_eq!(running_median(&y, 5)[60], 10.0);
    }

    #[test]
    fn percentile_nearest_rank() {
        let x: Vec<f64> = (1..=100).map(|i| i as f64).collect();
        assert_eq!(percentile(&x, 0.99), 99.0);
        assert_eq!(percentile(&x, 0.5), 50.0);
    }

    fn session(torque: Vec<f64>) -> TorqueSession {
        let t = (0..torque.len()).map(|i| i as f64 * 1e-3).collect();
        TorqueSession {
            t_s: t,
            steer_torque_nm: torque,
            lap_distance_m: None,
        }
    }

    #[test]
    fn gain_puts_percentile_at_knee_ignoring_spikes() {
        // A ramp 0..40 Nm over 10,000 samples (P99 of the ramp = 39.6 Nm) with 5-sample 300 Nm kerb
        // spikes every 500 samples: the spikes must not change the gain.
        let mut tq: Vec<f64> = (0..10_000).map(|i| 40.0 * i as f64 / 10_000.0).collect();
        let clean = calibrate(&session(tq.clone()), &CalibrationOptions::default(), 1.0).unwrap();
        for k in (0..10_000).step_by(500) {
            for j in 0..5 {
                tq[(k + j).min(9_999)] = 300.0;
            }
        }
        let spiky = calibrate(&session(tq), &CalibrationOptions::default(), 1.0).unwrap();
        // Hand value: knee 0.8·16 = 12.8 Nm; P99 ≈ 39.6 Nm → gain ≈ 0.3232.
        assert!((clean.gain - 12.8 / 39.6).abs() < 2e-3, "{}", clean.gain);
        assert!(
            (spiky.gain - clean.gain).abs() / clean.gain < 0.01,
            "{} vs {}",
            spiky.gain,
            clean.gain
        );
        // 20 spikes × 5 samples recognised as spikes; none on the clean ramp.
        assert_eq!(spiky.spike_samples, 100);
        assert_eq!(clean.spike_samples, 0);
        // Gain 1 on a 40 Nm ramp: 60 % of samples above 16 Nm; after: none of the ramp.
        assert!((clean.before.clipped_share - 0.6).abs() < 1e-3);
        assert_eq!(clean.after.clipped_share, 0.0);
        assert!(clean.after.correlation > clean.before.correlation);
    }

    #[test]
    fn three_times_limit_session_clips_under_one_percent_after() {
        // Sinusoidal cornering up to 48 Nm (3× the 16 Nm limit) plus 1 kHz-sampled noise.
        let tq: Vec<f64> = (0..20_000)
            .map(|i| {
                let t = i as f64 * 1e-3;
                48.0 * (0.5 * t).sin() + 0.5 * (37.0 * t).sin()
            })
            .collect();
        let c = calibrate(&session(tq), &CalibrationOptions::default(), 1.0).unwrap();
        assert!(c.before.clipped_share > 0.5);
        assert!(c.after.clipped_share < 0.01, "{}", c.after.clipped_share);
        // Detail is kept above the knee (a hard clip would keep none): tanh' ≥ 0.24 at the peaks.
        assert!(c.after.detail_kept_above_knee.unwrap() > 0.2);
    }

    #[test]
    fn corners_found_from_lap_distance() {
        // 2 laps of 1000 m, 1 m per sample; torque 20 Nm in 300..400 m and 700..760 m, else 1 Nm.
        let mut s = session(Vec::new());
        let mut d = Vec::new();
        for lap in 0..2 {
            for m in 0..1000 {
                s.t_s.push((lap * 1000 + m) as f64 * 0.01);
                let tq = if (300..400).contains(&m) || (700..760).contains(&m) {
                    20.0
                } else {
                    1.0
                };
                s.steer_torque_nm.push(tq);
                d.push(m as f64);
            }
        }
        s.lap_distance_m = Some(d);
        let c = calibrate(&s, &CalibrationOptions::default(), 1.0).unwrap();
        let spans: Vec<(f64, f64)> = c.corners.iter().map(|c| (c.from_m, c.to_m)).collect();
        assert_eq!(spans, vec![(300.0, 400.0), (700.0, 760.0)]);
        assert_eq!(c.corners[0].samples, 200);
        assert_eq!(c.corners[0].before.clipped_share, 1.0);
        assert_eq!(c.corners[0].after.clipped_share, 0.0);
    }

    #[test]
    fn refuses_bad_sessions() {
        assert!(matches!(
            calibrate(&session(vec![1.0; 10]), &CalibrationOptions::default(), 1.0),
            Err(CalibrationError::TooShort(10))
        ));
        assert!(matches!(
            calibrate(
                &session(vec![0.0; 1000]),
                &CalibrationOptions::default(),
                1.0
            ),
            Err(CalibrationError::NoTorque { .. })
        ));
        let mut s = session(vec![1.0; 200]);
        s.t_s[100] = 0.0;
        assert!(matches!(
            calibrate(&s, &CalibrationOptions::default(), 1.0),
            Err(CalibrationError::TimeNotIncreasing(100))
        ));
    }
}
