//! Radii, deflection, contact patch and relaxation lengths (MFeval `calculateRe`,
//! `calculateRhoRl61/62`, `calculateContactPatch`, `calculateRelax`; Besselink et al. 2010
//! eqs. 1–19 and the MF-Tyre 6.2 manual's vertical-force equation).
#![allow(non_snake_case)]

use super::steady::State;
use crate::params::MfCoefficients;
use crate::tir::MfVersion;

/// Effective rolling radius Re, free-spinning radius R_omega and wheel speed omega [m, m, rad/s].
/// Without a given omega it iterates omega = (1+kappa)·Vx/Re until Re changes by ≤ 1e-9 m
/// (MFeval's loop, started from Re = 0.965·R0).
pub fn effective_rolling_radius(
    p: &MfCoefficients,
    vcx: f64,
    fz: f64,
    kappa: f64,
    dpi: f64,
    omega_in: Option<f64>,
) -> (f64, f64, f64) {
    let (fz0, r0, v0) = (p.FNOMIN, p.UNLOADED_RADIUS, p.LONGVL);
    let cz = p.VERTICAL_STIFFNESS * (1.0 + p.PFZ1 * dpi);
    let deflection = (fz0 / cz) * (p.DREFF * (p.BREFF * (fz / fz0)).atan() + p.FREFF * (fz / fz0));
    let romega_of = |omega: f64| r0 * (p.Q_RE0 + p.Q_V1 * ((omega * r0) / v0).powi(2));
    if let Some(w) = omega_in.filter(|w| *w != 0.0) {
        let omega = w + f64::EPSILON;
        let romega = romega_of(omega);
        return (romega - deflection, romega, omega);
    }
    let mut re = r0 * 0.965;
    let mut re_old = r0;
    let (mut omega, mut romega) = (0.0, romega_of(0.0));
    let mut n = 0;
    while (re_old - re).abs() > 1e-9 && n < 200 {
        re_old = re;
        omega = (kappa * vcx + vcx) / re;
        romega = romega_of(omega);
        re = romega - deflection;
        n += 1;
    }
    (re, romega, omega)
}

/// Vertical deflection rho, loaded radius Rl and vertical stiffness Cz = Fz/rho [m, m, N/m].
pub(crate) fn loaded_radius(
    p: &MfCoefficients,
    version: MfVersion,
    s: &State,
    fx: f64,
    fy: f64,
) -> (f64, f64, f64) {
    match version {
        MfVersion::Mf61 => rho_rl_61(p, s, fx, fy),
        // MFeval sends every FITTYP other than 61 (MF5.2 too) down the MF6.2 path.
        MfVersion::Mf52 | MfVersion::Mf62 => rho_rl_62(p, s, fx, fy),
    }
}

/// `Q_FZ1` from the nominal stiffness (paper eq. 4 rearranged).
fn q_fz1(p: &MfCoefficients) -> f64 {
    ((p.VERTICAL_STIFFNESS * p.UNLOADED_RADIUS / p.FNOMIN).powi(2) - 4.0 * p.Q_FZ2).sqrt()
}

/// MF6.1: closed-form deflection from book eq. A3.3 (quadratic in rho/R0).
fn rho_rl_61(p: &MfCoefficients, s: &State, fx: f64, fy: f64) -> (f64, f64, f64) {
    let fz = s.fz_low;
    let (fz0, r0) = (p.FNOMIN, p.UNLOADED_RADIUS);
    let speed = p.Q_V2 * (r0 / p.LONGVL) * s.omega.abs();
    let fxe = (p.Q_FCX * fx / fz0).powi(2);
    let fye = (p.Q_FCY * fy / fz0).powi(2);
    let ext = (1.0 + speed - fxe - fye) * (1.0 + p.PFZ1 * s.dpi) * fz0;
    let (a, b, c) = (p.Q_FZ2, q_fz1(p), -(fz / ext));
    // With Q_FZ2 = 0 the quadratic is linear: x = -c/b. (MFeval 4.0 divides 0 by 0 here and
    // reports rho = 0, Cz = Inf; we solve the linear equation instead.)
    let x = if a == 0.0 {
        -c / b
    } else {
        (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a)
    };
    let rho_fr = matlab_max(x * r0, 0.0);
    let rl = matlab_max(s.romega - rho_fr, 0.0);
    let rho = if fz == 0.0 { 1e-6 } else { rho_fr };
    (rho, rl, fz / rho)
}

/// MATLAB `max(x, y)` ignores NaN.
fn matlab_max(x: f64, y: f64) -> f64 {
    if x.is_nan() {
        y
    } else if x > y {
        x
    } else {
        y
    }
}

#[allow(clippy::too_many_arguments)]
/// MF6.2 vertical force for a given loaded radius (MF-Tyre/MF-Swift 6.2 manual). Returns (Fz, rho).
pub(crate) fn fz62(
    p: &MfCoefficients,
    gamma: f64,
    omega: f64,
    romega: f64,
    dpi: f64,
    rl: f64,
    fx: f64,
    fy: f64,
) -> (f64, f64) {
    let (fz0, r0) = (p.FNOMIN, p.UNLOADED_RADIUS);
    let sfyg = (p.Q_FYS1 + p.Q_FYS2 * (rl / romega) + p.Q_FYS3 * (rl / romega).powi(2)) * gamma;
    let rho_zfr = (romega - rl).max(0.0);
    let rtw = (1.075 - 0.5 * p.ASPECT_RATIO) * p.WIDTH;
    let num = ((p.Q_CAM1 * rl + p.Q_CAM2 * rl * rl) * gamma).powi(2);
    let den = ((p.Q_CAM1 * romega + p.Q_CAM2 * romega * romega) * gamma).powi(2);
    let mut rho_zg = num * (rtw / 8.0) * gamma.tan().abs() / den - p.Q_CAM3 * rho_zfr * gamma.abs();
    if rho_zg.is_nan() {
        rho_zg = 0.0;
    }
    let rho_z = (rho_zfr + rho_zg).max(0.0);
    let fcorr = (1.0 + p.Q_V2 * (r0 / p.LONGVL) * omega.abs()
        - (p.Q_FCX * fx / fz0).powi(2)
        - ((rho_z / r0).powf(p.Q_FCY2) * (p.Q_FCY * (fy - sfyg) / fz0)).powi(2))
        * (1.0 + p.PFZ1 * dpi);
    let fz = fcorr * (q_fz1(p) * (rho_z / r0) + p.Q_FZ2 * (rho_z / r0).powi(2)) * fz0;
    (fz, rho_z)
}

/// MF6.2: solve Fz62(Rl) = Fz for the loaded radius on the physical branch (Rl ≤ R_omega) by
/// bracketing and bisection to machine precision. MFeval uses fminsearch from 0.3 m with
/// TolX 1e-6, so its values agree only to about 1e-6 m, and for some low-load cambered points
/// it lands on a second, non-physical root with Rl > R0 that we do not reproduce.
fn rho_rl_62(p: &MfCoefficients, s: &State, fx: f64, fy: f64) -> (f64, f64, f64) {
    let fz = s.fz;
    let g = |rl: f64| fz62(p, s.gamma, s.omega, s.romega, s.dpi, rl, fx, fy).0 - fz;
    let hi0 = s.romega;
    let rl = if g(hi0) >= 0.0 {
        hi0
    } else {
        let mut step = (fz / p.VERTICAL_STIFFNESS).max(1e-4);
        let mut lo = hi0 - step;
        let mut n = 0;
        while g(lo) < 0.0 && n < 60 {
            step *= 2.0;
            lo = (hi0 - step).max(0.0);
            n += 1;
            if lo == 0.0 {
                break;
            }
        }
        let mut hi = hi0;
        if g(lo) < 0.0 {
            lo
        } else {
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if g(mid) >= 0.0 {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            0.5 * (lo + hi)
        }
    };
    let (_, rho_raw) = fz62(p, s.gamma, s.omega, s.romega, s.dpi, rl, fx, fy);
    let rho = if fz == 0.0 { 1e-6 } else { rho_raw };
    (rho, rl, fz / rho)
}

/// Contact-patch half length a and half width b [m] (paper eqs. 9–10; MF5.2 manual form).
pub(crate) fn contact_patch(
    p: &MfCoefficients,
    version: MfVersion,
    ufz: f64,
    dpi: f64,
) -> (f64, f64) {
    let (r0, w, fz0) = (p.UNLOADED_RADIUS, p.WIDTH, p.FNOMIN);
    let ncz = p.VERTICAL_STIFFNESS * (1.0 + p.PFZ1 * dpi);
    let mut fz = ufz;
    // Bottoming (MFeval, "empirically discovered"): cap the load at the rim contact load.
    if r0 - fz / ncz - (p.RIM_RADIUS + p.BOTTOM_OFFST) < 0.0 {
        fz = (r0 - p.RIM_RADIUS - p.BOTTOM_OFFST) * ncz;
    }
    if version == MfVersion::Mf52 {
        let (mut qa1, mut qa2) = (p.Q_A1, p.Q_A2);
        if qa1 == 0.0 && qa2 == 0.0 {
            let y = (r0 * (p.VERTICAL_STIFFNESS / fz0)).log10();
            qa1 = -0.0388 * y.powi(3) + 0.2509 * y * y - 0.6283 * y + 0.6279;
            qa2 = 1.693 * qa1 * qa1;
        }
        (r0 * (qa2 * (fz / fz0) + qa1 * (fz / fz0).sqrt()), w / 2.0)
    } else {
        let q = fz / (ncz * r0);
        (
            r0 * (p.Q_RA2 * q + p.Q_RA1 * q.sqrt()),
            w * (p.Q_RB2 * q + p.Q_RB1 * q.powf(1.0 / 3.0)),
        )
    }
}

/// Carcass stiffnesses Cx, Cy [N/m] and relaxation lengths sigma_x, sigma_y [m]
/// (paper eqs. 17–19 for MF6.x: sigma = K/C; MF5.2: PTX/PTY formulas).
pub(crate) fn relaxation(
    p: &MfCoefficients,
    s: &State,
    kxk: f64,
    kya: f64,
) -> (f64, f64, f64, f64) {
    let fz0p = p.LFZO * p.FNOMIN;
    let dfz = (s.fz - fz0p) / fz0p;
    let dpi = s.dpi;
    let cx = p.LONGITUDINAL_STIFFNESS
        * (1.0 + p.PCFX1 * dfz + p.PCFX2 * dfz * dfz)
        * (1.0 + p.PCFX3 * dpi);
    let cy =
        p.LATERAL_STIFFNESS * (1.0 + p.PCFY1 * dfz + p.PCFY2 * dfz * dfz) * (1.0 + p.PCFY3 * dpi);
    if s.mf52 {
        let r0 = p.UNLOADED_RADIUS;
        let sx = (p.PTX1 + p.PTX2 * dfz) * (-p.PTX3 * dfz).exp() * p.LSGKP * r0 * s.fz / p.FNOMIN;
        let syg = 1.0 - p.PKY3 * s.gamma.abs();
        let sy =
            p.PTY1 * (2.0 * (s.fz / (p.PTY2 * fz0p)).atan()).sin() * syg * r0 * p.LFZO * p.LSGAL;
        (cx, cy, sx, sy)
    } else {
        (cx, cy, (kxk / cx).abs(), (kya / cy).abs())
    }
}
