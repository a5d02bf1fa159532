//! Inputs, outputs and mode switches of the Magic Formula evaluator (ISO-W axes, SI units).

/// MFeval's `useMode`, decoded. The number is three digits written as a sum:
/// units 1 = combined slip, 2 = combined slip + turn slip; tens +10 = alpha* off,
/// +20 = alpha* on (`alpha* = tan(alpha)·sign(Vx)`, `gamma* = sin(gamma)`);
/// hundreds +100 = limit checks on, +200 = limit checks off.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mode {
    /// Saturate inputs to the file's ranges, low-speed model, clip E factors ≤ 1, phit·cos(alpha).
    pub limit_checks: bool,
    /// Use `alpha* = tan(alpha)·sign(Vx)` and `gamma* = sin(gamma)`.
    pub alpha_star: bool,
    /// Include turn slip (zeta factors from `phit`).
    pub turn_slip: bool,
}

impl Mode {
    /// MFeval's most common mode: limit checks, alpha*, no turn slip.
    pub const M121: Mode = Mode {
        limit_checks: true,
        alpha_star: true,
        turn_slip: false,
    };
    /// Limit checks, alpha* off, no turn slip (TNO MF-Tyre convention).
    pub const M111: Mode = Mode {
        limit_checks: true,
        alpha_star: false,
        turn_slip: false,
    };

    /// Decode an MFeval mode number (111, 112, 121, 122, 211, 212, 221, 222).
    pub fn from_mfeval(number: u32) -> Result<Mode, String> {
        let (h, t, u) = (number / 100, (number / 10) % 10, number % 10);
        if !(100..1000).contains(&number)
            || !(1..=2).contains(&h)
            || !(1..=2).contains(&t)
            || !(1..=2).contains(&u)
        {
            return Err(format!(
                "mode {number} not valid: expected three digits, each 1 or 2 (e.g. 121)"
            ));
        }
        Ok(Mode {
            limit_checks: h == 1,
            alpha_star: t == 2,
            turn_slip: u == 2,
        })
    }

    /// The MFeval mode number of this mode.
    pub fn number(&self) -> u32 {
        (if self.limit_checks { 100 } else { 200 })
            + (if self.alpha_star { 20 } else { 10 })
            + (if self.turn_slip { 2 } else { 1 })
    }
}

/// One operating point. ISO-W contact-patch axes: positive alpha gives negative Fy at small slip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TyreInput {
    /// Vertical load [N] (negative is treated as 0).
    pub fz_n: f64,
    /// Longitudinal slip [-] (-1 = locked wheel).
    pub kappa: f64,
    /// Slip angle [rad].
    pub alpha_rad: f64,
    /// Inclination (camber) angle [rad].
    pub gamma_rad: f64,
    /// Turn slip [1/m] (only used when `Mode::turn_slip`).
    pub phit_per_m: f64,
    /// Forward speed of the contact centre [m/s].
    pub vx_mps: f64,
    /// Inflation pressure [Pa]; `None` uses the file's `INFLPRES`.
    pub pressure_pa: Option<f64>,
    /// Wheel spin [rad/s]; `None` lets the model estimate it as `(1+kappa)·Vx/Re`.
    pub omega_radps: Option<f64>,
}

impl TyreInput {
    /// An operating point with the file's pressure and estimated wheel speed.
    pub fn new(
        fz_n: f64,
        kappa: f64,
        alpha_rad: f64,
        gamma_rad: f64,
        phit_per_m: f64,
        vx_mps: f64,
    ) -> Self {
        TyreInput {
            fz_n,
            kappa,
            alpha_rad,
            gamma_rad,
            phit_per_m,
            vx_mps,
            pressure_pa: None,
            omega_radps: None,
        }
    }
}

/// Everything MFeval 4.0 returns except `iKya` (a finite difference across rows, not a model
/// quantity). Field order follows MFeval's output columns. Forces [N], moments [N·m], lengths [m].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TyreOutput {
    pub fx: f64,
    pub fy: f64,
    /// Input Fz with negative values set to 0 [N].
    pub fz: f64,
    pub mx: f64,
    pub my: f64,
    pub mz: f64,
    /// Input kappa after the low-speed reduction [-].
    pub kappa: f64,
    /// Input alpha (0 when Vx = 0) [rad].
    pub alpha_rad: f64,
    pub gamma_rad: f64,
    /// Turn slip after processing (phit·cos(alpha) with limit checks) [1/m].
    pub phit_per_m: f64,
    pub vx_mps: f64,
    /// Pressure used [Pa].
    pub pressure_pa: f64,
    /// Effective rolling radius [m].
    pub re_m: f64,
    /// Vertical deflection [m].
    pub rho_m: f64,
    /// Contact-patch length 2a [m].
    pub contact_length_m: f64,
    /// Pneumatic trail [m].
    pub trail_m: f64,
    pub mux: f64,
    pub muy: f64,
    /// Wheel speed used [rad/s].
    pub omega_radps: f64,
    /// Loaded radius [m].
    pub rl_m: f64,
    /// Contact-patch width 2b [m].
    pub contact_width_m: f64,
    /// Residual aligning torque [N·m].
    pub mzr: f64,
    /// Overall longitudinal carcass stiffness [N/m].
    pub cx_npm: f64,
    /// Overall lateral carcass stiffness [N/m].
    pub cy_npm: f64,
    /// Vertical stiffness Fz/rho [N/m].
    pub cz_npm: f64,
    /// Cornering stiffness dFy0/dalpha at alpha_y = 0 [N/rad] (negative in ISO-W).
    pub kya_nprad: f64,
    /// Longitudinal relaxation length [m].
    pub sigmax_m: f64,
    /// Lateral relaxation length [m].
    pub sigmay_m: f64,
    /// Longitudinal slip stiffness dFx0/dkappa at kappa_x = 0 [N].
    pub kxk_n: f64,
}

/// Names of the [`TyreOutput`] fields as MFeval's CSV column names, in MFeval's order.
pub const OUTPUT_COLUMNS: &[&str] = &[
    "Fx",
    "Fy",
    "Fz_out",
    "Mx",
    "My",
    "Mz",
    "kappa_out",
    "alpha_out",
    "gamma_out",
    "phit_out",
    "Vx_out",
    "P",
    "Re",
    "rho",
    "2a",
    "t",
    "mux",
    "muy",
    "omega",
    "Rl",
    "2b",
    "Mzr",
    "Cx",
    "Cy",
    "Cz",
    "Kya",
    "sigmax",
    "sigmay",
    "Kxk",
];

impl TyreOutput {
    /// The output values in [`OUTPUT_COLUMNS`] order.
    pub fn values(&self) -> [f64; 29] {
        [
            self.fx,
            self.fy,
            self.fz,
            self.mx,
            self.my,
            self.mz,
            self.kappa,
            self.alpha_rad,
            self.gamma_rad,
            self.phit_per_m,
            self.vx_mps,
            self.pressure_pa,
            self.re_m,
            self.rho_m,
            self.contact_length_m,
            self.trail_m,
            self.mux,
            self.muy,
            self.omega_radps,
            self.rl_m,
            self.contact_width_m,
            self.mzr,
            self.cx_npm,
            self.cy_npm,
            self.cz_npm,
            self.kya_nprad,
            self.sigmax_m,
            self.sigmay_m,
            self.kxk_n,
        ]
    }
}
