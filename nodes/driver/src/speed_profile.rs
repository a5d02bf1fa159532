//! Target speed along the lap from the track's curvature and a friction estimate.
//!
//! 1. Cornering limit at each sample: v²·|κ| = a_lat(v) with a_lat(v) = a0 + k·v² (grip plus a
//!    downforce term), so v² = a0 / (|κ| − k), capped at the top speed.
//! 2. Backward pass (braking) and forward pass (acceleration): v² changes by at most
//!    2·a·ds per step, with the longitudinal budget shrunk by the friction ellipse
//!    a_x = a_max·sqrt(1 − (a_y/a_lat)²) (floored at 30 % so a pass never stalls).
//!    Acceleration is also power limited: a ≤ P/(m·v).
//!    On a circuit both passes run over two laps so the result is periodic; on an open strip
//!    the car plans to stop at the end.

use crate::params::DriverParams;
use rigsim_track::Track;

/// Pre-computed target speed, m/s, at uniform lap-distance spacing.
#[derive(Debug, Clone)]
pub struct SpeedProfile {
    spacing_m: f64,
    length_m: f64,
    closed: bool,
    v_mps: Vec<f64>,
}

fn a_lat_limit(p: &DriverParams, v: f64) -> f64 {
    p.a_lat_max_mps2 + p.a_lat_per_v2_1pm * v * v
}

fn ellipse(p: &DriverParams, v: f64, kappa: f64) -> f64 {
    let used = (v * v * kappa.abs() / a_lat_limit(p, v)).min(1.0);
    (1.0 - used * used).sqrt().max(0.3)
}

impl SpeedProfile {
    pub fn new(track: &Track, p: &DriverParams) -> SpeedProfile {
        let length = track.length_m();
        let n = ((length / p.profile_spacing_m).round() as usize).max(2);
        let ds = length / n as f64;
        let closed = track.is_closed();
        // Curvature: the largest |κ| within ±ds/2 (three probes), so a short tight bit is seen.
        let kappa: Vec<f64> = (0..=n)
            .map(|i| {
                let s = i as f64 * ds;
                let ks = [s - 0.5 * ds, s, s + 0.5 * ds].map(|q| {
                    let q = if closed { q } else { q.clamp(0.0, length) };
                    track.curvature_at(q).abs()
                });
                ks.into_iter().fold(0.0, f64::max)
            })
            .collect();
        let mut v: Vec<f64> = kappa
            .iter()
            .map(|&k| {
                let denom = k - p.a_lat_per_v2_1pm;
                if denom <= 0.0 {
                    p.max_speed_mps
                } else {
                    (p.a_lat_max_mps2 / denom).sqrt().min(p.max_speed_mps)
                }
            })
            .collect();
        if !closed {
            v[n] = 0.0;
        }
        let m = if closed { n } else { n + 1 };
        let idx = |k: isize| -> usize { k.rem_euclid(m as isize) as usize };
        let rounds = if closed { 2 * n } else { n };
        // Backward: braking into each sample from the next one.
        for step in 0..rounds {
            let i = if closed {
                idx(-(step as isize) - 1)
            } else {
                n - 1 - step
            };
            let j = if closed { idx(i as isize + 1) } else { i + 1 };
            let vj = v[j];
            let a = p.a_brake_max_mps2 * ellipse(p, vj, kappa[j]);
            v[i] = v[i].min((vj * vj + 2.0 * a * ds).sqrt());
        }
        // Forward: accelerating out of each sample into the next one.
        for step in 0..rounds {
            let i = if closed { idx(step as isize) } else { step };
            let j = if closed { idx(i as isize + 1) } else { i + 1 };
            let vi = v[i];
            let a_power = p.power_to_mass_wpkg / vi.max(1.0);
            let a = p.a_accel_max_mps2.min(a_power) * ellipse(p, vi, kappa[i]);
            v[j] = v[j].min((vi * vi + 2.0 * a * ds).sqrt());
        }
        if closed {
            v[n] = v[0];
        }
        SpeedProfile {
            spacing_m: ds,
            length_m: length,
            closed,
            v_mps: v,
        }
    }

    /// Target speed, m/s, at lap distance `s_m`. v² is interpolated linearly between samples,
    /// i.e. constant acceleration within a step, as the passes assumed.
    pub fn speed_at(&self, s_m: f64) -> f64 {
        let s = if self.closed {
            s_m.rem_euclid(self.length_m)
        } else {
            s_m.clamp(0.0, self.length_m)
        };
        let x = s / self.spacing_m;
        let i = (x.floor() as usize).min(self.v_mps.len() - 2);
        let t = x - i as f64;
        let (a, b) = (
            self.v_mps[i] * self.v_mps[i],
            self.v_mps[i + 1] * self.v_mps[i + 1],
        );
        (a + t * (b - a)).max(0.0).sqrt()
    }

    /// d(v²/2)/ds at `s_m`, m/s²: the acceleration the profile implies there.
    pub fn accel_at(&self, s_m: f64) -> f64 {
        let h = self.spacing_m;
        let (a, b) = (self.speed_at(s_m - 0.5 * h), self.speed_at(s_m + 0.5 * h));
        (b * b - a * a) / (2.0 * h)
    }

    /// Lowest and highest planned speeds, m/s.
    pub fn range_mps(&self) -> (f64, f64) {
        let lo = self.v_mps.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = self.v_mps.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    }

    /// Lap time, s, if the profile were driven exactly (Σ ds / v̄ per step).
    pub fn ideal_lap_time_s(&self) -> f64 {
        self.v_mps
            .windows(2)
            .map(|w| self.spacing_m / (0.5 * (w[0] + w[1])).max(0.1))
            .sum()
    }
}
