//! Magic Formula evaluator (steady state) for MF 5.2 / 6.1 / 6.2 files.
mod radius;
mod steady;
mod types;

pub use radius::effective_rolling_radius;
pub use steady::{evaluate, evaluate_forces, TyreForces};
pub use types::{Mode, TyreInput, TyreOutput, OUTPUT_COLUMNS};

use crate::tir::Tyre;

impl Tyre {
    /// Evaluate the steady-state Magic Formula at one operating point (no allocation).
    pub fn evaluate(&self, input: &TyreInput, mode: Mode) -> TyreOutput {
        steady::evaluate(self, input, mode)
    }

    /// Forces and moments only (Fx, Fy, Mx, My, Mz, trail, Mzr, mu, Kya, Kxk): the fast path
    /// for the vehicle model; identical numbers to [`Tyre::evaluate`].
    pub fn evaluate_forces(&self, input: &TyreInput, mode: Mode) -> TyreForces {
        steady::evaluate_forces(self, input, mode)
    }

    /// Cornering stiffness dFy/dalpha at alpha = 0 [N/rad] (ISO-W: negative for a normal tyre),
    /// at load `fz_n`, camber `gamma_rad`, the file's pressure, mode 121 conventions.
    pub fn cornering_stiffness(&self, fz_n: f64, gamma_rad: f64) -> f64 {
        self.evaluate(
            &TyreInput::new(fz_n, 0.0, 0.0, gamma_rad, 0.0, self.p.LONGVL),
            Mode::M121,
        )
        .kya_nprad
    }

    /// Longitudinal slip stiffness dFx/dkappa at kappa = 0 [N per unit slip].
    pub fn slip_stiffness(&self, fz_n: f64) -> f64 {
        self.evaluate(
            &TyreInput::new(fz_n, 0.0, 0.0, 0.0, 0.0, self.p.LONGVL),
            Mode::M121,
        )
        .kxk_n
    }

    /// Relaxation lengths (sigma_x, sigma_y) [m] at load `fz_n`, camber `gamma_rad`:
    /// MF 5.2 from PTX/PTY, MF 6.x from slip stiffness / carcass stiffness.
    pub fn relaxation_lengths(&self, fz_n: f64, gamma_rad: f64) -> (f64, f64) {
        let o = self.evaluate(
            &TyreInput::new(fz_n, 0.0, 0.0, gamma_rad, 0.0, self.p.LONGVL),
            Mode::M121,
        );
        (o.sigmax_m, o.sigmay_m)
    }
}
