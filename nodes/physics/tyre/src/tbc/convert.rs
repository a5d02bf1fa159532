//! Magic Formula → rFactor TBC conversion, following thesis App. B:
//! * B.2 normalised slip curves from the MF at nominal load (FNOMIN), γ = 0, pure slip,
//!   sampled every `step` of slip (lateral slip = sin α), averaged over ±slip, divided by their
//!   peak;
//! * B.3 load sensitivity: grip multiplier GM(Fz) = peak μ(Fz)/peak μ(ref load, thesis 100 N);
//!   LoadSens = ((FM − 1)/FL, FM = GM(FL), FL) with FL = 8000 N (linear initial slope);
//! * B.1 DryLatLong: peak μ at nominal load divided by the TBC grip multiplier there, i.e. the
//!   zero-load friction the TBC model scales down (the thesis evaluates eq. B.1 at Fz = 0);
//! * B.4 LatPeak: the lowest peak slip over the load range is taken as the zero-load value
//!   (thesis assumption), the load of the highest peak slip as FL; LongPeak: peak slip ratio at
//!   the reference (≈ zero) load and at a high load (thesis: 6000 N);
//! * B.5 CamberLatLong: camber of maximum peak lateral μ at the static load and the gain there;
//!   longitudinal loss at 90° from the loss at that camber, linearised through zero camber;
//! * B.6 PneumaticTrail: trail at zero slip at the test load divided by that load [m/N].

use super::{load_sens_multiplier, SlipCurve, TbcCompound};
use crate::analysis::{camber_peak, peak_lateral, peak_longitudinal, trail_at_zero_slip};
use crate::mf::{Mode, TyreInput};
use crate::tir::Tyre;

/// Loads and grids of the conversion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConversionSettings {
    /// Reference ("zero") load of the grip multiplier [N] (thesis §4.2.3: 100 N).
    pub reference_load_n: f64,
    /// Final load of LoadSens [N] (thesis B.3: 8000 N).
    pub load_sens_final_n: f64,
    /// Static wheel load for the camber analysis [N] (thesis B.5).
    pub static_load_n: f64,
    /// Load of the pneumatic-trail measurement [N] (thesis B.6).
    pub trail_load_n: f64,
    /// High load for LongPeak [N] (thesis B.7: 6000 N).
    pub long_peak_load_n: f64,
    /// Highest load searched for LatPeak [N].
    pub lat_peak_max_load_n: f64,
    /// Slip-curve step [-] (thesis App. A: 0.009).
    pub step: f64,
    /// Magic Formula mode used for the analysis (MFeval number semantics).
    pub mode: Mode,
}

impl ConversionSettings {
    /// The thesis's choices for a tyre with static load `static_load_n` and trail test load
    /// `trail_load_n`.
    pub fn thesis(static_load_n: f64, trail_load_n: f64) -> Self {
        ConversionSettings {
            reference_load_n: 100.0,
            load_sens_final_n: 8000.0,
            static_load_n,
            trail_load_n,
            long_peak_load_n: 6000.0,
            lat_peak_max_load_n: 20000.0,
            step: 0.009,
            // No limit checks: the conversion extrapolates the MF over the whole load range.
            mode: Mode {
                limit_checks: false,
                alpha_star: true,
                turn_slip: false,
            },
        }
    }
}

fn curve(name: &str, step: f64, peak: f64, f: impl Fn(f64) -> f64) -> Result<SlipCurve, String> {
    let n = ((4.0 * peak / step).ceil() as usize).clamp(20, 200);
    let raw: Vec<f64> = (0..=n).map(|i| f(i as f64 * step)).collect();
    let max = raw.iter().cloned().fold(f64::MIN, f64::max);
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // also rejects NaN
    let none = !(max > 0.0);
    if none {
        return Err(format!("slip curve {name}: no positive force"));
    }
    SlipCurve::new(name, step, 1.0, raw.iter().map(|v| v / max).collect())
}

/// Convert an MF tyre to a TBC compound (see module docs for each step).
pub fn mf_to_tbc(tyre: &Tyre, s: &ConversionSettings, name: &str) -> Result<TbcCompound, String> {
    let m = s.mode;
    let fz0 = tyre.p.FNOMIN;
    let vx = tyre.p.LONGVL;
    let eval = |fz: f64, k: f64, a: f64| tyre.evaluate(&TyreInput::new(fz, k, a, 0.0, 0.0, vx), m);
    // B.2 slip curves at nominal load.
    let (a_pk, _) = peak_lateral(tyre, fz0, 0.0, m);
    let (k_pk, _) = peak_longitudinal(tyre, fz0, 0.0, m);
    let lat_curve = curve("Lateral", s.step, a_pk.abs().sin(), |sy| {
        let a = sy.min(1.0).asin();
        0.5 * (eval(fz0, 0.0, a).fy.abs() + eval(fz0, 0.0, -a).fy.abs()) / fz0
    })?;
    let long_curve = curve("Longitudinal", s.step, k_pk.abs(), |k| {
        0.5 * (eval(fz0, k, 0.0).fx.abs() + eval(fz0, -k, 0.0).fx.abs()) / fz0
    })?;
    // B.3 load sensitivity.
    let mu_y = |fz: f64| peak_lateral(tyre, fz, 0.0, m).1;
    let mu_x = |fz: f64| peak_longitudinal(tyre, fz, 0.0, m).1;
    let fl = s.load_sens_final_n;
    let fm_y = mu_y(fl) / mu_y(s.reference_load_n);
    let fm_x = mu_x(fl) / mu_x(s.reference_load_n);
    let load_sens_lat = ((fm_y - 1.0) / fl, fm_y, fl);
    let load_sens_long = ((fm_x - 1.0) / fl, fm_x, fl);
    // B.1 friction at zero load as the TBC model defines it.
    let dry = (
        mu_y(fz0) / load_sens_multiplier(load_sens_lat, fz0),
        mu_x(fz0) / load_sens_multiplier(load_sens_long, fz0),
    );
    // B.4 peak slips.
    let n = (s.lat_peak_max_load_n / 100.0).round() as usize;
    let peaks: Vec<(f64, f64)> = (1..=n)
        .map(|i| {
            let fz = 100.0 * i as f64;
            (fz, peak_lateral(tyre, fz, 0.0, m).0.abs().sin())
        })
        .collect();
    let p0 = peaks.iter().map(|p| p.1).fold(f64::MAX, f64::min);
    let (fl_lat, p1) = peaks
        .iter()
        .cloned()
        .fold((0.0, f64::MIN), |b, p| if p.1 > b.1 { p } else { b });
    if fl_lat >= 100.0 * n as f64 {
        // The thesis's FL is where the peak slip stops rising; here it is still rising at
        // the end of the search, so FL is only the search limit.
        tracing::warn!(
            "{name}: LatPeak: peak slip still rising at the search limit {fl_lat} N; \
             FL = that limit (ConversionSettings::lat_peak_max_load_n)"
        );
    }
    let lat_peak = (p0, p1, fl_lat);
    let long_peak = (
        peak_longitudinal(tyre, s.reference_load_n, 0.0, m).0.abs(),
        peak_longitudinal(tyre, s.long_peak_load_n, 0.0, m).0.abs(),
        s.long_peak_load_n,
    );
    // B.5 camber.
    let (g_pk, gain) = camber_peak(tyre, s.static_load_n, 8f64.to_radians(), m);
    let loss = 1.0
        - peak_longitudinal(tyre, s.static_load_n, g_pk, m).1
            / peak_longitudinal(tyre, s.static_load_n, 0.0, m).1;
    let l90 = if g_pk > 0.0 {
        loss / g_pk.to_degrees() * 90.0
    } else {
        0.0
    };
    let camber_lat_long = (g_pk.to_degrees(), gain, l90);
    // B.6 trail.
    let pt = trail_at_zero_slip(tyre, s.trail_load_n, m) / s.trail_load_n;
    Ok(TbcCompound {
        name: name.to_string(),
        dry_lat_long: dry,
        load_sens_lat,
        load_sens_long,
        lat_peak,
        long_peak,
        camber_lat_long,
        pneumatic_trail_m_per_n: pt,
        lat_curve,
        long_curve,
    })
}
