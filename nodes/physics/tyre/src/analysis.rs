//! Characteristic figures of a tyre computed from its Magic Formula (peaks, grip multiplier,
//! camber gain, trail). Used to check the F3 files against the thesis and for MF → TBC.

use crate::mf::{Mode, TyreInput};
use crate::tir::Tyre;

/// Maximum of `f` on `[lo, hi]`: dense sampling then golden-section refinement. Returns (x, f(x)).
pub fn maximise(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> (f64, f64) {
    let n = 400;
    let mut best = (lo, f(lo));
    for i in 1..=n {
        let x = lo + (hi - lo) * i as f64 / n as f64;
        let v = f(x);
        if v > best.1 {
            best = (x, v);
        }
    }
    let h = (hi - lo) / n as f64;
    let (mut a, mut b) = ((best.0 - h).max(lo), (best.0 + h).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if f(c) > f(d) {
            b = d
        } else {
            a = c
        }
    }
    let x = 0.5 * (a + b);
    let v = f(x);
    if v >= best.1 {
        (x, v)
    } else {
        best
    }
}

fn point(tyre: &Tyre, fz: f64, kappa: f64, alpha: f64, gamma: f64) -> TyreInput {
    TyreInput::new(fz, kappa, alpha, gamma, 0.0, tyre.p.LONGVL)
}

/// Peak |Fy|/Fz over slip angle in ±`alpha_max` at κ = 0; returns (alpha at peak [rad], mu).
pub fn peak_lateral(tyre: &Tyre, fz: f64, gamma: f64, mode: Mode) -> (f64, f64) {
    let f = |a: f64| {
        tyre.evaluate(&point(tyre, fz, 0.0, a, gamma), mode)
            .fy
            .abs()
            / fz
    };
    let pos = maximise(f, 0.0, 0.5);
    let neg = maximise(|a| f(-a), 0.0, 0.5);
    if neg.1 > pos.1 {
        (-neg.0, neg.1)
    } else {
        pos
    }
}

/// Peak |Fx|/Fz over slip ratio in ±0.6 at α = 0; returns (kappa at peak, mu).
pub fn peak_longitudinal(tyre: &Tyre, fz: f64, gamma: f64, mode: Mode) -> (f64, f64) {
    let f = |k: f64| {
        tyre.evaluate(&point(tyre, fz, k, 0.0, gamma), mode)
            .fx
            .abs()
            / fz
    };
    let pos = maximise(f, 0.0, 0.6);
    let neg = maximise(|k| f(-k), 0.0, 0.6);
    if neg.1 > pos.1 {
        (-neg.0, neg.1)
    } else {
        pos
    }
}

/// Lateral grip multiplier mu_y(Fz)/mu_y(`fz_ref`) (thesis §4.2.3 uses fz_ref = 100 N).
pub fn grip_multiplier_lateral(tyre: &Tyre, fz: f64, fz_ref: f64, mode: Mode) -> f64 {
    peak_lateral(tyre, fz, 0.0, mode).1 / peak_lateral(tyre, fz_ref, 0.0, mode).1
}

/// Longitudinal grip multiplier mu_x(Fz)/mu_x(`fz_ref`).
pub fn grip_multiplier_longitudinal(tyre: &Tyre, fz: f64, fz_ref: f64, mode: Mode) -> f64 {
    peak_longitudinal(tyre, fz, 0.0, mode).1 / peak_longitudinal(tyre, fz_ref, 0.0, mode).1
}

/// Camber of maximum peak lateral grip in [0, `gamma_max`] and the gain there:
/// returns (gamma* [rad], mu(gamma*)/mu(0) − 1).
pub fn camber_peak(tyre: &Tyre, fz: f64, gamma_max: f64, mode: Mode) -> (f64, f64) {
    let mu0 = peak_lateral(tyre, fz, 0.0, mode).1;
    let (g, mu) = maximise(|g| peak_lateral(tyre, fz, g, mode).1, 0.0, gamma_max);
    (g, mu / mu0 - 1.0)
}

/// Pneumatic trail at zero slip and camber [m] (MFeval's `t` output).
pub fn trail_at_zero_slip(tyre: &Tyre, fz: f64, mode: Mode) -> f64 {
    tyre.evaluate(&point(tyre, fz, 0.0, 0.0, 0.0), mode).trail_m
}
