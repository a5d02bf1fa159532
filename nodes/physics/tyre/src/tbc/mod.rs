//! rFactor TBC tyre model (the thesis's baseline simulator tyre, ch. 4 and App. A) and the
//! Magic Formula → TBC conversion of App. B.
//!
//! Model, as the thesis describes it (rFactor's source is closed; where the thesis is silent
//! the choice is marked *assumed*):
//! * a normalised slip curve (peak 1.0) sampled every `Step` of slip, interpolated with a
//!   natural cubic spline, last value held beyond the data; lateral slip is sin(alpha)
//!   (thesis eq. 4.1 and text), longitudinal slip the slip ratio;
//! * the curve's peak is moved to the load-dependent peak slip of `LatPeak`/`LongPeak`
//!   (value at zero load, value at load FL, half a sine wave in between starting and ending
//!   level, constant beyond FL);
//! * friction = DryLatLong × grip multiplier TLS(Fz) (thesis eq. 4.3 from LoadSens, constant
//!   FM beyond FL) × camber factor;
//! * camber (CamberLatLong = peak camber [deg], lateral gain at the peak, longitudinal loss at
//!   90°): lateral gain = gain·sin(π/2·|γ|/γp) up to γp, then a linear drop-off (*assumed*:
//!   the same slope magnitude as the sine's mean slope, gain·(2 − |γ|/γp)); longitudinal loss
//!   linear in |γ| reaching the given loss at 90°;
//! * combined slip (*assumed*): normalised slips sx/px, sy/py combined to one magnitude and
//!   the force shared in proportion (friction-ellipse similarity);
//! * aligning moment Mz = −t·Fy with trail t = PneumaticTrail·Fz at zero slip falling linearly
//!   to zero at the peak slip angle (*assumed*; gives the thesis's "max self-aligning torque at
//!   half max slip angle"), zero beyond.

pub mod convert;
mod text;

pub use text::{parse_tbc, parse_thesis_table, write_tbc};

/// A normalised slip curve (rFactor `[SLIPCURVE]`).
#[derive(Debug, Clone, PartialEq)]
pub struct SlipCurve {
    pub name: String,
    /// Slip increment between data points [-].
    pub step: f64,
    /// rFactor's DropoffFunction (kept, not used by this model).
    pub dropoff_function: f64,
    /// Curve values at slip = i·step, peak 1.0.
    pub data: Vec<f64>,
    /// Natural cubic spline second derivatives at the points (computed once).
    m: Vec<f64>,
}

impl SlipCurve {
    /// Build a curve (computes the spline).
    pub fn new(
        name: &str,
        step: f64,
        dropoff_function: f64,
        data: Vec<f64>,
    ) -> Result<Self, String> {
        #[allow(clippy::neg_cmp_op_on_partial_ord)] // also rejects NaN
        let bad_step = !(step > 0.0);
        if bad_step || data.len() < 3 || data.iter().any(|v| !v.is_finite()) {
            return Err(format!("slip curve {name}: need Step > 0 and ≥ 3 finite data points (Step {step}, {} points)", data.len()));
        }
        let m = natural_spline(&data, step);
        Ok(SlipCurve {
            name: name.to_string(),
            step,
            dropoff_function,
            data,
            m,
        })
    }

    /// Slip at the curve's peak [-].
    pub fn peak_slip(&self) -> f64 {
        let (i, _) = self
            .data
            .iter()
            .enumerate()
            .fold((0, f64::MIN), |b, (i, &v)| if v > b.1 { (i, v) } else { b });
        i as f64 * self.step
    }

    /// Curve value at slip `x ≥ 0` (spline inside the data, last value beyond).
    pub fn value(&self, x: f64) -> f64 {
        let x = x.abs();
        let n = self.data.len();
        let last = (n - 1) as f64 * self.step;
        if x >= last {
            return self.data[n - 1];
        }
        let i = ((x / self.step) as usize).min(n - 2);
        let h = self.step;
        let (a, b) = (i as f64 * h, (i + 1) as f64 * h);
        let (ta, tb) = ((b - x) / h, (x - a) / h);
        ta * self.data[i]
            + tb * self.data[i + 1]
            + ((ta.powi(3) - ta) * self.m[i] + (tb.powi(3) - tb) * self.m[i + 1]) * h * h / 6.0
    }
}

/// Second derivatives of the natural cubic spline through equally spaced points.
fn natural_spline(y: &[f64], h: f64) -> Vec<f64> {
    let n = y.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    // Tridiagonal system for interior points: m[i-1] + 4 m[i] + m[i+1] = 6 (y[i-1] - 2y[i] + y[i+1]) / h².
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    for i in 1..n - 1 {
        let rhs = 6.0 * (y[i - 1] - 2.0 * y[i] + y[i + 1]) / (h * h);
        let denom = 4.0 - c[i - 1];
        c[i] = 1.0 / denom;
        d[i] = (rhs - d[i - 1]) / denom;
    }
    for i in (1..n - 1).rev() {
        m[i] = d[i] - c[i] * m[i + 1];
    }
    m
}

/// A three-value rFactor vector `(a, b, c)`.
pub type Triple = (f64, f64, f64);

/// An rFactor TBC compound (the parameters of thesis App. A that shape forces).
#[derive(Debug, Clone, PartialEq)]
pub struct TbcCompound {
    pub name: String,
    /// (lateral, longitudinal) peak friction coefficient at zero load.
    pub dry_lat_long: (f64, f64),
    /// Lateral load sensitivity (initial slope [1/N], final multiplier, final load [N]).
    pub load_sens_lat: Triple,
    /// Longitudinal load sensitivity.
    pub load_sens_long: Triple,
    /// Peak lateral slip sin(alpha): (at 0 N, at load FL, FL [N]).
    pub lat_peak: Triple,
    /// Peak slip ratio: (at 0 N, at load FL, FL [N]).
    pub long_peak: Triple,
    /// (peak camber [deg], lateral gain at the peak, longitudinal loss at 90°).
    pub camber_lat_long: Triple,
    /// Pneumatic trail per unit load [m/N].
    pub pneumatic_trail_m_per_n: f64,
    pub lat_curve: SlipCurve,
    pub long_curve: SlipCurve,
}

/// Thesis eq. 4.3: grip multiplier for `fz` [N] from LoadSens (IS, FM, FL); FM beyond FL.
pub fn load_sens_multiplier(ls: Triple, fz: f64) -> f64 {
    let (is, fm, fl) = ls;
    let f = fz.clamp(0.0, fl);
    let tls = (2.0 + fl * is - 2.0 * fm) / fl.powi(3) * f.powi(3)
        + (3.0 * fm - 3.0 - 2.0 * fl * is) / (fl * fl) * f * f
        + is * f
        + 1.0;
    if fz > fl {
        fm
    } else {
        tls
    }
}

/// Peak slip at load `fz` from a LatPeak/LongPeak triple: half sine, level at both ends.
pub fn peak_slip_at(peak: Triple, fz: f64) -> f64 {
    let (p0, p1, fl) = peak;
    if fz >= fl {
        return p1;
    }
    let f = fz.max(0.0) / fl;
    p0 + (p1 - p0) * 0.5 * (1.0 - (std::f64::consts::PI * f).cos())
}

/// Forces of the TBC model [N, N, N·m], ISO-W signs (positive alpha → negative Fy).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TbcForces {
    pub fx: f64,
    pub fy: f64,
    pub mz: f64,
}

impl TbcCompound {
    /// Lateral camber gain factor (1 + gain(γ)).
    pub fn camber_lat_factor(&self, gamma_rad: f64) -> f64 {
        let (gp_deg, gain, _) = self.camber_lat_long;
        let g = gamma_rad.abs().to_degrees();
        if gp_deg <= 0.0 {
            return 1.0;
        }
        let inc = if g <= gp_deg {
            gain * (std::f64::consts::FRAC_PI_2 * g / gp_deg).sin()
        } else {
            gain * (2.0 - g / gp_deg)
        };
        1.0 + inc
    }

    /// Longitudinal camber factor (1 − loss·|γ|/90°).
    pub fn camber_long_factor(&self, gamma_rad: f64) -> f64 {
        1.0 - self.camber_lat_long.2 * gamma_rad.abs().to_degrees() / 90.0
    }

    /// Evaluate at load `fz` [N], slip ratio `kappa`, slip angle `alpha_rad`, camber `gamma_rad`.
    pub fn evaluate(&self, fz: f64, kappa: f64, alpha_rad: f64, gamma_rad: f64) -> TbcForces {
        if fz <= 0.0 {
            return TbcForces {
                fx: 0.0,
                fy: 0.0,
                mz: 0.0,
            };
        }
        let sy = alpha_rad.sin();
        let sx = kappa;
        let py = peak_slip_at(self.lat_peak, fz);
        let px = peak_slip_at(self.long_peak, fz);
        let (ny, nx) = (sy / py, sx / px);
        let n = (nx * nx + ny * ny).sqrt();
        let muy = self.dry_lat_long.0
            * load_sens_multiplier(self.load_sens_lat, fz)
            * self.camber_lat_factor(gamma_rad);
        let mux = self.dry_lat_long.1
            * load_sens_multiplier(self.load_sens_long, fz)
            * self.camber_long_factor(gamma_rad);
        let (fx, fy) = if n == 0.0 {
            (0.0, 0.0)
        } else {
            let cy = self.lat_curve.value(n * self.lat_curve.peak_slip());
            let cx = self.long_curve.value(n * self.long_curve.peak_slip());
            (mux * fz * cx * nx / n, -muy * fz * cy * ny / n)
        };
        let t0 = self.pneumatic_trail_m_per_n * fz;
        let t = if sy.abs() < py {
            t0 * (1.0 - sy.abs() / py)
        } else {
            0.0
        };
        TbcForces {
            fx,
            fy,
            mz: -t * fy,
        }
    }
}
