//! Magic Formula 5.2 / 6.1 / 6.2 steady-state forces and moments, following the equations
//! MFeval 4.0 evaluates (Pacejka, *Tire and Vehicle Dynamics* 3rd ed. 2012, eqs. 4.E1–4.E78,
//! and Besselink, Schmeitz & Pacejka 2010, eqs. A54–A60 where MFeval prefers the paper),
//! including MFeval's documented deviations from the book (noted inline). ISO-W axes, SI.
//! Scalar, allocation-free: one call evaluates one operating point.
#![allow(non_snake_case)]

use super::radius;
use super::types::{Mode, TyreInput, TyreOutput};
use crate::params::MfCoefficients;
use crate::tir::{MfVersion, Tyre};
use std::f64::consts::PI;

/// Small number protecting divisions at zero speed / zero load (book eq. 4.E6a).
const EPS: f64 = 1e-6;

/// MATLAB `sign`: -1, 0 or +1.
#[inline]
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// cos(atan(x)) = 1/sqrt(1+x²) (exact identity, cheaper).
#[inline]
fn cos_atan(x: f64) -> f64 {
    1.0 / (1.0 + x * x).sqrt()
}

/// x^e with the common exponents 0 and 1 exact and cheap.
#[inline]
fn pow(x: f64, e: f64) -> f64 {
    if e == 0.0 {
        1.0
    } else if e == 1.0 {
        x
    } else {
        x.powf(e)
    }
}

/// sin(c·atan(u)); for the usual c = 2 the exact identity 2u/(1+u²).
#[inline]
fn sin_c_atan(c: f64, u: f64) -> f64 {
    if c == 2.0 {
        2.0 * u / (1.0 + u * u)
    } else {
        (c * u.atan()).sin()
    }
}

/// Magic Formula weighting cos(C·atan(B·x − E·(B·x − atan(B·x)))); 1 exactly at B·x = 0.
#[inline]
fn mf_cos(c: f64, bx: f64, e: f64) -> f64 {
    if bx == 0.0 {
        1.0
    } else {
        (c * (bx - e * (bx - bx.atan())).atan()).cos()
    }
}

/// `sign` with sign(0) = 1, used by MFeval to keep `x + eps·sign(x)` away from zero.
#[inline]
fn sign1(x: f64) -> f64 {
    if x < 0.0 {
        -1.0
    } else {
        1.0
    }
}

/// Inputs after MFeval's `parseInputs` (limits, low-speed model) plus shared basics.
pub(crate) struct State {
    pub mode: Mode,
    pub mf52: bool,
    /// Processed (limited) inputs.
    pub fz: f64,
    pub kappa: f64,
    pub alpha: f64,
    pub gamma: f64,
    pub phit: f64,
    pub p: f64,
    /// Fz with the FZMIN lower limit, used in parts of Mz and the MF6.1 radius.
    pub fz_low: f64,
    /// Unlimited copies.
    pub ufz: f64,
    pub ukappa: f64,
    pub ukappa_low: f64,
    pub ualpha: f64,
    pub ugamma: f64,
    pub vcx: f64,
    pub is_low_speed: bool,
    pub reduction_smooth: f64,
    pub dpi: f64,
    pub dfz: f64,
    pub fz0p: f64,
    pub alpha_star: f64,
    pub gamma_star: f64,
    /// cos(alpha') = Vcx/V'c (book 4.E6; cos(acos(x)) taken as x).
    pub cos_alpha_prime: f64,
    pub lmux_star: f64,
    pub lmuy_star: f64,
    pub omega: f64,
    pub romega: f64,
    pub re: f64,
    /// Spin (turn slip + camber) and camber reduction factor, only with turn slip.
    pub phi: f64,
    pub epsilong: f64,
}

/// Result of the pure lateral force (MFeval `calculateFy0`).
#[derive(Clone, Copy)]
struct Fy0 {
    fy0: f64,
    muy: f64,
    kya: f64,
    shy: f64,
    svy: f64,
    by: f64,
    cy: f64,
    zeta2: f64,
}

impl State {
    /// MFeval `parseInputs` + `calculateBasic` for one point.
    pub fn new(
        p: &MfCoefficients,
        version: MfVersion,
        input: &TyreInput,
        mode: Mode,
        need_radius: bool,
    ) -> State {
        let mut fz = input.fz_n.max(0.0);
        if input.fz_n.is_nan() {
            fz = f64::NAN;
        }
        let (ufz, ukappa, ualpha0, ugamma, vcx) = (
            fz,
            input.kappa,
            input.alpha_rad,
            input.gamma_rad,
            input.vx_mps,
        );
        let mut ukappa_low = ukappa;
        let mut kappa = input.kappa;
        let mut alpha = input.alpha_rad;
        let mut gamma = input.gamma_rad;
        let mut phit = input.phit_per_m;
        let mut pr = match input.pressure_pa {
            Some(x) if x != 0.0 => x,
            _ => p.INFLPRES,
        };
        let mut fz_low = fz;
        let mut is_low_speed = false;
        let mut reduction_smooth = 1.0;
        if mode.limit_checks {
            // "Empirically discovered" in MFeval: turn slip scaled by cos(alpha).
            phit *= alpha.cos();
            is_low_speed = vcx.abs() <= p.VXLOW;
            let mut reduction_linear = 1.0;
            if is_low_speed {
                let wvlow = 0.5 * (1.0 + (PI * (vcx / p.VXLOW)).cos());
                reduction_smooth = 1.0 - wvlow;
                reduction_linear = (vcx / p.VXLOW).abs();
                ukappa_low *= reduction_linear;
                phit *= reduction_linear;
            }
            let vsy = alpha.tan() * vcx;
            if vcx < 0.0 {
                phit = -phit;
            }
            let speed_sum = vcx.abs() + vsy.abs();
            if is_low_speed {
                kappa *= reduction_linear;
            }
            if speed_sum < p.VXLOW {
                alpha *= speed_sum / p.VXLOW;
            }
            if alpha < p.ALPMIN {
                alpha = p.ALPMIN;
            }
            if alpha > p.ALPMAX {
                alpha = p.ALPMAX;
            }
            if gamma < p.CAMMIN {
                gamma = p.CAMMIN;
            }
            if gamma > p.CAMMAX {
                gamma = p.CAMMAX;
            }
            if fz > p.FZMAX {
                fz = p.FZMAX;
            }
            fz_low = if fz < p.FZMIN { p.FZMIN } else { fz };
            if pr < p.PRESMIN {
                pr = p.PRESMIN;
            }
            if pr > p.PRESMAX {
                pr = p.PRESMAX;
            }
            if kappa < p.KPUMIN {
                kappa = p.KPUMIN;
            }
            if kappa > p.KPUMAX {
                kappa = p.KPUMAX;
            }
        }
        let ualpha = if vcx == 0.0 { 0.0 } else { ualpha0 };
        let dpi = (pr - p.NOMPRES) / p.NOMPRES;
        // Re/omega only matter for turn slip and the extras: skipped on the forces-only path.
        let (re, romega, omega) = if need_radius || mode.turn_slip {
            radius::effective_rolling_radius(p, vcx, ufz, ukappa, dpi, input.omega_radps)
        } else {
            (f64::NAN, f64::NAN, f64::NAN)
        };
        let fz0p = p.LFZO * p.FNOMIN;
        let dfz = (fz - fz0p) / fz0p;

        let (mut phi, mut epsilong) = (0.0, 0.0);
        if mode.turn_slip {
            let vsy = -alpha.tan() * vcx.abs();
            let v = (vcx * vcx + vsy * vsy).sqrt();
            epsilong = p.PECP1 * (1.0 + p.PECP2 * dfz);
            // Singularity-protected speed (book p. 184; MFeval uses the total speed V).
            let vc_prime = if vcx.abs() < p.VXLOW {
                p.VXLOW * sign1(vcx)
            } else {
                v
            };
            let psi_dot = -phit * vc_prime;
            phi = (1.0 / vc_prime) * (psi_dot - (1.0 - epsilong) * omega * gamma.sin());
        }

        // calculateBasic
        let vsy = alpha.tan() * vcx.abs();
        let vc = (vcx * vcx + vsy * vsy).sqrt();
        let (alpha_star, gamma_star) = if mode.alpha_star {
            (alpha.tan() * sign(vcx), gamma.sin())
        } else {
            (alpha, gamma)
        };
        let vc_prime = vc + EPS * sign1(vc);
        let cos_alpha_prime = vcx / vc_prime;
        // LMUV = 0 (not in MF6.1 files) and Amu = 1 make the primed/starred scalings equal.
        State {
            mode,
            mf52: version == MfVersion::Mf52,
            fz,
            kappa,
            alpha,
            gamma,
            phit,
            p: pr,
            fz_low,
            ufz,
            ukappa,
            ukappa_low,
            ualpha,
            ugamma,
            vcx,
            is_low_speed,
            reduction_smooth,
            dpi,
            dfz,
            fz0p,
            alpha_star,
            gamma_star,
            cos_alpha_prime,
            lmux_star: p.LMUX,
            lmuy_star: p.LMUY,
            omega,
            romega,
            re,
            phi,
            epsilong,
        }
    }
}

/// Pure longitudinal force (book 4.E9–4.E18, turn-slip zeta1 4.105). Returns (Fx0, mux, Kxk).
fn fx0(p: &MfCoefficients, s: &State) -> (f64, f64, f64) {
    let (fz, dfz, dpi) = (s.fz, s.dfz, s.dpi);
    let zeta1 = if s.mode.turn_slip {
        let bxp = p.PDXP1 * (1.0 + p.PDXP2 * dfz) * cos_atan(p.PDXP3 * s.kappa);
        cos_atan(bxp * p.UNLOADED_RADIUS * s.phi)
    } else {
        1.0
    };
    let cx = p.PCX1 * p.LCX;
    let mut mux = (p.PDX1 + p.PDX2 * dfz)
        * (1.0 + p.PPX3 * dpi + p.PPX4 * dpi * dpi)
        * (1.0 - p.PDX3 * s.gamma * s.gamma)
        * s.lmux_star;
    if fz == 0.0 {
        mux = 0.0;
    }
    let dx = mux * fz * zeta1;
    let kxk = fz
        * (p.PKX1 + p.PKX2 * dfz)
        * (p.PKX3 * dfz).exp()
        * (1.0 + p.PPX1 * dpi + p.PPX2 * dpi * dpi)
        * p.LKX;
    let bx = kxk / (cx * dx + EPS * sign1(dx));
    let mut shx = (p.PHX1 + p.PHX2 * dfz) * p.LHX;
    let mut svx = fz * (p.PVX1 + p.PVX2 * dfz) * p.LVX * s.lmux_star * zeta1;
    if s.is_low_speed {
        svx *= s.reduction_smooth;
        shx *= s.reduction_smooth;
    }
    let kx = s.kappa + shx;
    let mut ex = (p.PEX1 + p.PEX2 * dfz + p.PEX3 * dfz * dfz) * (1.0 - p.PEX4 * sign(kx)) * p.LEX;
    if s.mode.limit_checks && ex > 1.0 {
        ex = 1.0;
    }
    let bk = bx * kx;
    let mut f = dx * (cx * (bk - ex * (bk - bk.atan())).atan()).sin() + svx;
    if s.vcx < 0.0 {
        f = -f;
    }
    (f, mux, kxk)
}

/// Pure lateral force (book 4.E19–4.E30 and turn slip 4.77–4.89; MF5.2 branches from the
/// MF-Tyre manual as in MFeval). `gamma`/`gamma_star` are passed so the camber-free
/// evaluations Mz needs can reuse it; `turn_slip` likewise.
fn fy0(p: &MfCoefficients, s: &State, gamma_star: f64, turn_slip: bool) -> Fy0 {
    let (fz, dfz, dpi, fz0p) = (s.fz, s.dfz, s.dpi, s.fz0p);
    let r0 = p.UNLOADED_RADIUS;
    let (mut zeta2, mut zeta3) = (1.0, 1.0);
    if turn_slip {
        let phi = s.phi;
        zeta3 = cos_atan(p.PKYP1 * r0 * r0 * phi * phi);
        let byp = p.PDYP1 * (1.0 + p.PDYP2 * dfz) * cos_atan(p.PDYP3 * s.alpha.tan());
        let rp = r0 * phi.abs();
        zeta2 = cos_atan(byp * (rp + p.PDYP4 * rp.sqrt()));
    }
    let gs = gamma_star;
    let kya = p.PKY1
        * fz0p
        * (1.0 + p.PPY1 * dpi)
        * (1.0 - p.PKY3 * gs.abs())
        * sin_c_atan(
            p.PKY4,
            (fz / fz0p) / ((p.PKY2 + p.PKY5 * gs * gs) * (1.0 + p.PPY2 * dpi)),
        )
        * zeta3
        * p.LKY;
    let svyg = fz * (p.PVY3 + p.PVY4 * dfz) * gs * p.LKYC * s.lmuy_star * zeta2;
    let kyg0 = if s.mf52 {
        let kya0 = p.PKY1 * fz0p * sin_c_atan(p.PKY4, fz / (p.PKY2 * fz0p)) * p.LKYC;
        (p.PHY3 * kya0 + fz * (p.PVY3 + p.PVY4 * dfz)) * p.LKYC
    } else {
        fz * (p.PKY6 + p.PKY7 * dfz) * (1.0 + p.PPY5 * dpi) * p.LKYC
    };
    let (zeta0, zeta4) = if turn_slip {
        let kya0 = p.PKY1
            * fz0p
            * (1.0 + p.PPY1 * dpi)
            * sin_c_atan(p.PKY4, (fz / fz0p) / (p.PKY2 * (1.0 + p.PPY2 * dpi)))
            * zeta3
            * p.LKY;
        let kya_prime = kya + EPS * sign1(kya);
        let kyao_prime = kya0 + EPS * sign1(kya0);
        let chyp = p.PHYP1;
        let dhyp = (p.PHYP2 + p.PHYP3 * dfz) * sign(s.vcx);
        let mut ehyp = p.PHYP4;
        if s.mode.limit_checks && ehyp > 1.0 {
            ehyp = 1.0;
        }
        let kyrp0 = kyg0 / (1.0 - s.epsilong);
        let bhyp = kyrp0 / (chyp * dhyp * kyao_prime);
        let x = bhyp * r0 * s.phi;
        let shyp = dhyp * (chyp * (x - ehyp * (x - x.atan())).atan()).sin() * sign(s.vcx);
        (0.0, 1.0 + shyp - svyg / kya_prime)
    } else {
        (1.0, 1.0)
    };
    let mut shy = if s.mf52 {
        (p.PHY1 + p.PHY2 * dfz) * p.LHY + p.PHY3 * gs * p.LKYC
    } else {
        (p.PHY1 + p.PHY2 * dfz) * p.LHY
            + ((kyg0 * gs - svyg) / (kya + EPS * sign1(kya))) * zeta0
            + zeta4
            - 1.0
    };
    let mut svy = fz * (p.PVY1 + p.PVY2 * dfz) * p.LVY * s.lmuy_star * zeta2 + svyg;
    if s.is_low_speed {
        svy *= s.reduction_smooth;
        shy *= s.reduction_smooth;
    }
    let ay = s.alpha_star + shy;
    let cy = p.PCY1 * p.LCY;
    let mut muy = (p.PDY1 + p.PDY2 * dfz)
        * (1.0 + p.PPY3 * dpi + p.PPY4 * dpi * dpi)
        * (1.0 - p.PDY3 * gs * gs)
        * s.lmuy_star;
    let dy = muy * fz * zeta2;
    let mut ey = (p.PEY1 + p.PEY2 * dfz)
        * (1.0 + p.PEY5 * gs * gs - (p.PEY3 + p.PEY4 * gs) * sign1(ay))
        * p.LEY;
    if s.mode.limit_checks && ey > 1.0 {
        ey = 1.0;
    }
    let by = kya / (cy * dy + EPS * sign1(dy));
    let ba = by * ay;
    let mut f = dy * (cy * (ba - ey * (ba - ba.atan())).atan()).sin() + svy;
    if s.mode.alpha_star && s.vcx < 0.0 {
        f = -f;
    }
    if fz == 0.0 {
        muy = 0.0;
    }
    Fy0 {
        fy0: f,
        muy,
        kya,
        shy,
        svy,
        by,
        cy,
        zeta2,
    }
}

/// Combined-slip weighting of Fy (book 4.E58–4.E67): the slip-dependent factors, shared by
/// the main evaluation and the camber-free one inside Mz (MFeval evaluates both with the
/// actual gamma*, so Gyk is the same; only muy and zeta2 differ in SVyk).
#[derive(Clone, Copy)]
struct FyWeights {
    gyk: f64,
    /// SVyk / (muy·Fz·zeta2).
    svyk_per_muy_fz: f64,
}

fn fy_weights(p: &MfCoefficients, s: &State) -> FyWeights {
    let (dfz, gs, as_) = (s.dfz, s.gamma_star, s.alpha_star);
    let mut svyk = (p.RVY1 + p.RVY2 * dfz + p.RVY3 * gs)
        * cos_atan(p.RVY4 * as_)
        * (p.RVY5 * (p.RVY6 * s.kappa).atan()).sin()
        * p.LVYKA;
    let shyk = p.RHY1 + p.RHY2 * dfz;
    let mut eyk = p.REY1 + p.REY2 * dfz;
    if s.mode.limit_checks && eyk > 1.0 {
        eyk = 1.0;
    }
    let cyk = p.RCY1;
    let byk = (p.RBY1 + p.RBY4 * gs * gs) * cos_atan(p.RBY2 * (as_ - p.RBY3)) * p.LYKA;
    let ks = s.kappa + shyk;
    let gyk = mf_cos(cyk, byk * ks, eyk) / mf_cos(cyk, byk * shyk, eyk);
    if s.is_low_speed {
        svyk *= s.reduction_smooth;
    }
    FyWeights {
        gyk,
        svyk_per_muy_fz: svyk,
    }
}

/// Combined Fy = Gyk·Fy0 + SVyk. Returns (Fy, Gyk, SVyk).
#[inline]
fn fy_combined(w: &FyWeights, s: &State, zeta2: f64, fy0: f64, muy: f64) -> (f64, f64, f64) {
    let svyk = muy * s.fz * zeta2 * w.svyk_per_muy_fz;
    (w.gyk * fy0 + svyk, w.gyk, svyk)
}

/// Combined-slip weighting of Fx (book 4.E50–4.E57).
fn fx_combined(p: &MfCoefficients, s: &State, fx0: f64) -> f64 {
    let cxa = p.RCX1;
    let mut exa = p.REX1 + p.REX2 * s.dfz;
    if s.mode.limit_checks && exa > 1.0 {
        exa = 1.0;
    }
    let shxa = p.RHX1;
    let bxa = (p.RBX1 + p.RBX3 * s.gamma_star * s.gamma_star) * cos_atan(p.RBX2 * s.kappa) * p.LXAL;
    let alphas = s.alpha_star + shxa;
    let gxa = mf_cos(cxa, bxa * alphas, exa) / mf_cos(cxa, bxa * shxa, exa);
    gxa * fx0
}

/// Overturning moment: Besselink draft-paper eq. (49), as MFeval 4.0 uses it, with MFeval's
/// low-load reduction Fz·(Fz/FZMIN)² below FZMIN.
fn mx(p: &MfCoefficients, s: &State, fy: f64) -> f64 {
    let mut fz = s.fz;
    if fz < p.FZMIN {
        fz *= (fz / p.FZMIN).powi(2);
    }
    let (fz0, r0, g) = (p.FNOMIN, p.UNLOADED_RADIUS, s.gamma);
    r0 * fz
        * p.LMX
        * (p.QSX1 * p.LVMX - p.QSX2 * g * (1.0 + p.PPMX1 * s.dpi) - p.QSX12 * g * g.abs()
            + p.QSX3 * fy / fz0
            + if p.QSX4 == 0.0 {
                0.0
            } else {
                p.QSX4
                    * (p.QSX5 * ((p.QSX6 * fz / fz0).powi(2)).atan()).cos()
                    * (p.QSX7 * g + p.QSX8 * (p.QSX9 * fy / fz0).atan()).sin()
            }
            + p.QSX10 * (p.QSX11 * fz / fz0).atan() * g)
        + r0 * fy * p.LMX * (p.QSX13 + p.QSX14 * g.abs())
}

/// Rolling-resistance moment: paper eq. (A48) for MF6.x, MF-Tyre manual form for MF5.2, with
/// MFeval's low-load and low-speed treatments.
fn my(p: &MfCoefficients, s: &State, fx: f64) -> f64 {
    let mut fz = s.ufz;
    if fz < p.FZMIN {
        fz *= fz / p.FZMIN;
    }
    let (vcx, kappa, fz0, v0, r0) = (s.vcx, s.ukappa, p.FNOMIN, p.LONGVL, p.UNLOADED_RADIUS);
    let base =
        p.QSY1 + p.QSY2 * (fx / fz0) + p.QSY3 * (vcx / v0).abs() + p.QSY4 * (vcx / v0).powi(4);
    let mut m = if s.mf52 {
        -r0 * fz * p.LMY * base
    } else {
        -r0 * fz0
            * p.LMY
            * (base + (p.QSY5 + p.QSY6 * (fz / fz0)) * s.gamma * s.gamma)
            * (pow(fz / fz0, p.QSY7) * pow(s.p / p.NOMPRES, p.QSY8))
    };
    if vcx < 0.0 {
        m = -m;
    }
    let high = p.VXLOW / vcx.abs() - 1.0;
    let low = -1.0 - p.VXLOW - high;
    if kappa >= low && kappa <= high {
        // Linear interpolation from (-1, 0) to (high, pi/2), then sin().
        let (x0, y0, x1, y1) = (-1.0, 0.0, high, PI / 2.0);
        let red = (y0 * (x1 - kappa) + y1 * (kappa - x0)) / (x1 - x0);
        m *= red.sin();
    }
    if kappa < low {
        m = -m;
    }
    if vcx == 0.0 {
        m = 0.0;
    }
    m
}

/// Forces and moments without the extras (radii, contact patch, stiffnesses).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TyreForces {
    pub fx: f64,
    pub fy: f64,
    pub fz: f64,
    pub mx: f64,
    pub my: f64,
    pub mz: f64,
    /// Pneumatic trail [m].
    pub trail_m: f64,
    /// Residual aligning torque [N·m].
    pub mzr: f64,
    pub mux: f64,
    /// Lateral friction coefficient (made ≥ 0 with limit checks, as MFeval).
    pub muy: f64,
    /// Cornering stiffness [N/rad].
    pub kya_nprad: f64,
    /// Longitudinal slip stiffness [N].
    pub kxk_n: f64,
    /// Longitudinal relaxation length [m] (as [`TyreOutput::sigmax_m`]).
    pub sigmax_m: f64,
    /// Lateral relaxation length [m] (as [`TyreOutput::sigmay_m`]).
    pub sigmay_m: f64,
}

/// Forces and moments only: the hot path for the vehicle model (skips the effective rolling
/// radius iteration unless turn slip needs omega, and the extras). Same numbers as [`evaluate`].
pub fn evaluate_forces(tyre: &Tyre, input: &TyreInput, mode: Mode) -> TyreForces {
    let s = State::new(&tyre.p, tyre.version, input, mode, false);
    let (mut f, f0kya) = forces(&tyre.p, &s);
    let (_, _, sigmax, sigmay) = radius::relaxation(&tyre.p, &s, f.kxk_n, f0kya);
    f.sigmax_m = sigmax;
    f.sigmay_m = sigmay;
    f
}

/// Evaluate one operating point. No allocation; deterministic.
pub fn evaluate(tyre: &Tyre, input: &TyreInput, mode: Mode) -> TyreOutput {
    let p = &tyre.p;
    let s = State::new(p, tyre.version, input, mode, true);
    let (f, f0kya) = forces(p, &s);
    let (rho, rl, cz) = radius::loaded_radius(p, tyre.version, &s, f.fx, f.fy);
    let (a, b) = radius::contact_patch(p, tyre.version, s.ufz, s.dpi);
    let (cx, cy, sigmax, sigmay) = radius::relaxation(p, &s, f.kxk_n, f0kya);
    TyreOutput {
        fx: f.fx,
        fy: f.fy,
        fz: f.fz,
        mx: f.mx,
        my: f.my,
        mz: f.mz,
        kappa: s.ukappa_low,
        alpha_rad: s.ualpha,
        gamma_rad: s.ugamma,
        phit_per_m: s.phit,
        vx_mps: s.vcx,
        pressure_pa: s.p,
        re_m: s.re,
        rho_m: rho,
        contact_length_m: 2.0 * a,
        trail_m: f.trail_m,
        mux: f.mux,
        muy: f.muy,
        omega_radps: s.omega,
        rl_m: rl,
        contact_width_m: 2.0 * b,
        mzr: f.mzr,
        cx_npm: cx,
        cy_npm: cy,
        cz_npm: cz,
        kya_nprad: f.kya_nprad,
        sigmax_m: sigmax,
        sigmay_m: sigmay,
        kxk_n: f.kxk_n,
    }
}

/// MFeval `doForcesAndMoments` for one point. Returns the forces and Kya.
fn forces(p: &MfCoefficients, s: &State) -> (TyreForces, f64) {
    let mode = s.mode;
    let r0 = p.UNLOADED_RADIUS;

    let (fx0v, mux, kxk) = fx0(p, s);
    let f0 = fy0(p, s, s.gamma_star, mode.turn_slip);
    let wy = fy_weights(p, s);

    // ---- calculateMz0: the pieces of the aligning moment (book 4.E31–4.E47, paper A58/A60).
    let fzm = if mode.limit_checks {
        if s.fz <= 0.0 {
            0.0
        } else {
            s.fz_low
        }
    } else {
        s.fz
    };
    let (dfz, dpi, gs, gamma) = (s.dfz, s.dpi, s.gamma_star, s.gamma);
    let sht = p.QHZ1 + p.QHZ2 * dfz + (p.QHZ3 + p.QHZ4 * dfz) * gs;
    let kya_prime = f0.kya + EPS * sign1(f0.kya);
    let shf = f0.shy + f0.svy / kya_prime;
    let alphar = s.alpha_star + shf;
    let alphat = s.alpha_star + sht;
    let zeta5 = if mode.turn_slip {
        cos_atan(p.QDTP1 * r0 * s.phi)
    } else {
        1.0
    };
    // Paper (A60): QDZ3 multiplies gamma, not |gamma*| as in book 4.E43 (MFeval: matches TNO).
    let dt = (p.QDZ1 + p.QDZ2 * dfz)
        * (1.0 - p.PPZ1 * dpi)
        * (1.0 + p.QDZ3 * gamma + p.QDZ4 * gamma * gamma)
        * fzm
        * (r0 / s.fz0p)
        * p.LTR
        * zeta5;
    // Paper (A58) instead of book 4.E40 (no QBZ6).
    let bt = (p.QBZ1 + p.QBZ2 * dfz + p.QBZ3 * dfz * dfz)
        * (1.0 + p.QBZ4 * gamma + p.QBZ5 * gamma.abs())
        * p.LKY
        / s.lmuy_star;
    let ct = p.QCZ1;
    let mut et = (p.QEZ1 + p.QEZ2 * dfz + p.QEZ3 * dfz * dfz)
        * (1.0 + (p.QEZ4 + p.QEZ5 * gs) * (2.0 / PI) * (bt * ct * alphat).atan());
    if mode.limit_checks && et > 1.0 {
        et = 1.0;
    }

    let (zeta0, zeta2, zeta6, zeta8);
    // Cr = zeta7. When MFeval's acos argument exceeds 1 it goes complex, Cr = i·c, and
    // cos(Cr·x) = cosh(c·x) is real: `cr_imag` carries that case.
    let (mut cr, mut cr_imag) = (1.0, false);
    if mode.turn_slip {
        zeta0 = 0.0;
        zeta2 = f0.zeta2;
        zeta6 = cos_atan(p.QBRP1 * r0 * s.phi);
        let mut mzp_inf = p.QCRP1 * f0.muy.abs() * r0 * fzm * (fzm / s.fz0p).sqrt() * p.LMP;
        if mzp_inf < 0.0 {
            mzp_inf = 1e-6;
        }
        let cdrp = p.QDRP1;
        let ddrp = mzp_inf / (0.5 * PI * cdrp).sin();
        let kzgr0 =
            fzm * r0 * (p.QDZ8 * p.QDZ9 * dfz + (p.QDZ10 + p.QDZ11 * dfz * gamma.abs())) * p.LKZC;
        let bdrp = kzgr0 / (cdrp * ddrp * (1.0 - s.epsilong));
        let drp = ddrp * (cdrp * (bdrp * r0 * s.phit).atan()).sin();
        let (_, gyk, _) = fy_combined(&wy, s, f0.zeta2, f0.fy0, f0.muy);
        let mzp90 = mzp_inf * (2.0 / PI) * (p.QCRP2 * r0 * s.phit.abs()).atan() * gyk;
        // x = Mzp90/|Drp|. At phit = 0 both are 0 and MFeval 4.0 returns NaN (acos(0/0));
        // the limit phit -> 0 is finite (both grow linearly in |phit|):
        //   Mzp90 ~ Mzp_inf·(2/pi)·QCRP2·R0·|phit|·Gyk,  |Drp| ~ |Ddrp·Cdrp·Bdrp|·R0·|phit|,
        // so we use that ratio there instead of copying MFeval's NaN.
        let x = if s.phit == 0.0 {
            mzp_inf * (2.0 / PI) * p.QCRP2 * gyk / (ddrp * cdrp * bdrp).abs()
        } else {
            mzp90 / drp.abs()
        };
        if x > 1.0 {
            cr = (2.0 / PI) * x.acosh();
            cr_imag = true;
        } else {
            cr = (2.0 / PI) * x.acos();
        }
        zeta8 = 1.0 + drp;
    } else {
        zeta0 = 1.0;
        zeta2 = 1.0;
        zeta6 = 1.0;
        zeta8 = 1.0;
    }
    let dr = fzm
        * r0
        * ((p.QDZ6 + p.QDZ7 * dfz) * p.LRES * zeta2
            + ((p.QDZ8 + p.QDZ9 * dfz) * (1.0 + p.PPZ2 * dpi)
                + (p.QDZ10 + p.QDZ11 * dfz) * gs.abs())
                * gs
                * p.LKZC
                * zeta0)
        * s.lmuy_star
        * sign(s.vcx)
        * s.alpha_star.cos()
        + zeta8
        - 1.0;
    let br = (p.QBZ9 * p.LKY / s.lmuy_star + p.QBZ10 * f0.by * f0.cy) * zeta6;

    // ---- combined forces and moments
    let fx = fx_combined(p, s, fx0v);
    let (fy, _, _) = fy_combined(&wy, s, f0.zeta2, f0.fy0, f0.muy);
    let mxv = mx(p, s, fy);
    let myv = my(p, s, fx);

    // ---- calculateMz (book 4.E71–4.E78 with paper A54–A56)
    let kk = (kxk / kya_prime).powi(2) * s.kappa * s.kappa;
    let alphar_eq = (alphar.tan().powi(2) + kk).sqrt().atan() * sign(alphar);
    let alphat_eq = (alphat.tan().powi(2) + kk).sqrt().atan() * sign(alphat);
    let sarm = r0 * (p.SSZ1 + p.SSZ2 * (fy / p.FNOMIN) + (p.SSZ3 + p.SSZ4 * dfz) * gamma) * p.LS;
    let arg = (br * alphar_eq).atan();
    // A residual torque with zero peak Dr is zero. Needed with turn slip when the file has no
    // camber/turn-slip residual stiffness (Kzgr0 = 0, e.g. QDZ8..QDZ11 = 0): then Drp = 0,
    // Cr = (2/pi)·acosh(Mzp90/0) is infinite and MFeval 4.0 returns 0·Inf = NaN.
    let mut mzr = if dr == 0.0 {
        0.0
    } else {
        dr * if cr_imag {
            (cr * arg).cosh()
        } else {
            (cr * arg).cos()
        }
    };
    // Fy0 and Gyk without camber (MFeval keeps turn slip on here and uses gamma* in Gyk).
    let f0_sub = if s.gamma_star == 0.0 {
        f0
    } else {
        fy0(p, s, 0.0, mode.turn_slip)
    };
    let (_, gyk_sub, svyk_sub) = fy_combined(&wy, s, 1.0, f0_sub.fy0, f0_sub.muy);
    let fy_prime = gyk_sub * f0_sub.fy0;
    let ba = bt * alphat_eq;
    // MFeval: t multiplied by LFZO, as TNO's dteval does.
    let mut t = dt * (ct * (ba - et * (ba - ba.atan())).atan()).cos() * s.cos_alpha_prime * p.LFZO;
    if s.is_low_speed {
        t *= s.reduction_smooth;
        mzr *= s.reduction_smooth;
    }
    let mz = if s.mf52 {
        -t * (fy - svyk_sub) + mzr + sarm * fx
    } else {
        -t * fy_prime + mzr + sarm * fx
    };

    let mut muy = f0.muy;
    if mode.limit_checks && muy < 0.0 {
        muy = muy.abs();
    }
    (
        TyreForces {
            fx,
            fy,
            fz: s.ufz,
            mx: mxv,
            my: myv,
            mz,
            trail_m: t,
            mzr,
            mux,
            muy,
            kya_nprad: f0.kya,
            kxk_n: kxk,
            sigmax_m: 0.0,
            sigmay_m: 0.0,
        },
        f0.kya,
    )
}
