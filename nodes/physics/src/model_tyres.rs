//! The tyres the model evaluates, built from the setup's tyre files and its `[tyre]` options.
//!
//! This is the one place where tyre options act: [`crate::Model::new`] calls [`ModelTyres::build`]
//! on every build, so a fitting loop may change `setup.options.tyre` in memory and build a new
//! model. [`crate::Setup`] keeps the tyres exactly as their files give them.
//!
//! * `grip_scale` multiplies LMUX and LMUY: the friction level at every load.
//! * `load_sensitivity_scale` multiplies how friction and stiffness *change with load* and leaves
//!   every value at the nominal load (FNOMIN × LFZO) unchanged, so a fit can tell it from grip:
//!   - PDX2, PDY2 (peak friction's fall per unit of normalised load change dfz) and PKX2, PKX3
//!     (slip stiffness's load terms) are multiplied by the scale: each multiplies dfz, which is
//!     zero at the nominal load;
//!   - PKY2, the load (in units of the nominal load) at which the cornering stiffness peaks, is
//!     divided by the scale (a larger scale: the stiffness saturates at a lower load), and PKY1 is
//!     rescaled so that the cornering stiffness at the nominal load stays what the file gives.
//! * `model`: "mf" evaluates the Magic Formula; "tbc" converts the (scaled) tyres to rFactor TBC
//!   compounds by the thesis's App. B method (rigsim-tyre `tbc::convert`).

use crate::model::ModelError;
use crate::setup::{Setup, TyreModelKind, TyreOptions};
use rigsim_tyre::tbc::convert::{mf_to_tbc, ConversionSettings};
use rigsim_tyre::tbc::TbcCompound;
use rigsim_tyre::Tyre;
use rigsim_vehicle::Corner;

/// Front and rear tyre with the options applied, and the TBC compounds when the options ask
/// for the TBC model (the MF tyres still give the relaxation stiffnesses then).
#[derive(Debug, Clone)]
pub struct ModelTyres {
    /// Magic Formula tyres, front and rear, options applied.
    pub mf: [Tyre; 2],
    /// TBC compounds (front, rear) when `options.tyre.model` is "tbc".
    pub tbc: Option<[TbcCompound; 2]>,
}

/// The thesis's test loads for the pneumatic-trail analysis of the TBC conversion [N]
/// (980.7 N front, 1471.0 N rear; thesis App. B, issue 3 §5).
const TBC_TRAIL_LOAD_N: [f64; 2] = [980.7, 1471.0];

impl ModelTyres {
    /// Apply `setup.options.tyre` to the setup's file tyres (see the module docs).
    pub fn build(setup: &Setup) -> Result<ModelTyres, ModelError> {
        let o = &setup.options.tyre;
        let mf = [
            apply_options(&setup.tyres[0], o),
            apply_options(&setup.tyres[1], o),
        ];
        let tbc = match o.model {
            TyreModelKind::MagicFormula => None,
            TyreModelKind::Tbc => {
                // Thesis App. B: camber analysis at the static wheel load of the axle.
                let v = &setup.vehicle;
                let conv = |a: usize, corner: Corner, name: &str| {
                    let settings = ConversionSettings::thesis(
                        v.static_wheel_load_n(corner),
                        TBC_TRAIL_LOAD_N[a],
                    );
                    mf_to_tbc(&mf[a], &settings, name).map_err(|e| {
                        ModelError::Invalid(format!("TBC conversion of the {name} tyre: {e}"))
                    })
                };
                Some([conv(0, Corner::FL, "front")?, conv(1, Corner::RL, "rear")?])
            }
        };
        Ok(ModelTyres { mf, tbc })
    }
}

/// One tyre with `grip_scale` and `load_sensitivity_scale` applied (module docs).
pub fn apply_options(file_tyre: &Tyre, o: &TyreOptions) -> Tyre {
    let mut t = file_tyre.clone();
    let p = &mut t.p;
    p.LMUX *= o.grip_scale;
    p.LMUY *= o.grip_scale;
    let s = o.load_sensitivity_scale;
    if s != 1.0 {
        p.PDX2 *= s;
        p.PDY2 *= s;
        p.PKX2 *= s;
        p.PKX3 *= s;
        // Kya(Fz0) = PKY1 · Fz0 · sin(PKY4 · atan(1 / PKY2)) (γ = 0, nominal pressure): keep it.
        let before = (p.PKY4 * (1.0 / p.PKY2).atan()).sin();
        p.PKY2 /= s;
        let after = (p.PKY4 * (1.0 / p.PKY2).atan()).sin();
        if after.abs() > 1e-9 {
            p.PKY1 *= before / after;
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use rigsim_tyre::{analysis, Mode};
    use std::path::Path;

    fn front() -> Tyre {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312/tyres");
        Tyre::from_file(dir.join("front.tir")).unwrap()
    }
    fn opts(grip: f64, load_sensitivity: f64) -> TyreOptions {
        TyreOptions {
            model: TyreModelKind::MagicFormula,
            relaxation: [true; 2],
            relaxation_length_scale: 1.0,
            load_sensitivity_scale: load_sensitivity,
            grip_scale: grip,
            camber_sensitivity: 1.0,
            turn_slip: true,
            bore_torque: true,
            low_speed_blend_mps: 1.5,
            lateral_only: false,
        }
    }
    fn mu(t: &Tyre, fz: f64) -> f64 {
        analysis::peak_lateral(t, fz, 0.0, Mode::M121).1
    }

    /// Load sensitivity leaves the nominal-load friction and cornering stiffness as the file has
    /// them and steepens their change with load. By hand (MF 6.1, γ = 0, PVY1 = PVY2 = 0 in the
    /// file, so peak Fy/Fz = μy = (PDY1 + PDY2·dfz)·(pressure factor)): at Fz = 2·Fz0 (dfz = 1)
    /// a scale of 2 turns μ in the ratio (PDY1 + 2·PDY2) / (PDY1 + PDY2).
    #[test]
    fn load_sensitivity_keeps_the_nominal_load_and_steepens_the_slope() {
        let base = front();
        let fz0 = base.p.FNOMIN * base.p.LFZO;
        let scaled = apply_options(&base, &opts(1.0, 2.0));
        assert!((mu(&scaled, fz0) / mu(&base, fz0) - 1.0).abs() < 1e-9);
        let k0 = |t: &Tyre| t.cornering_stiffness(fz0, 0.0);
        assert!((k0(&scaled) / k0(&base) - 1.0).abs() < 1e-9);
        let (d1, d2) = (base.p.PDY1, base.p.PDY2);
        let want = (d1 + 2.0 * d2) / (d1 + d2);
        let got = mu(&scaled, 2.0 * fz0) / mu(&base, 2.0 * fz0);
        assert!((got / want - 1.0).abs() < 1e-4, "{got} vs {want}");
        // cornering stiffness grows less than in proportion to load: less at twice the load
        let k2 = |t: &Tyre| t.cornering_stiffness(2.0 * fz0, 0.0).abs();
        assert!(
            k2(&scaled) < 0.95 * k2(&base),
            "{} vs {}",
            k2(&scaled),
            k2(&base)
        );
    }

    /// Grip scales the friction at every load by its factor (μy ∝ LMUY) and leaves the
    /// cornering stiffness alone (MF 6.1 Kya has no LMUY).
    #[test]
    fn grip_scales_friction_at_every_load() {
        let base = front();
        let scaled = apply_options(&base, &opts(1.1, 1.0));
        for fz in [800.0, 2000.0, 4000.0] {
            let r = mu(&scaled, fz) / mu(&base, fz);
            assert!((r - 1.1).abs() < 1e-4, "{fz} N: {r}");
            let k = scaled.cornering_stiffness(fz, 0.0) / base.cornering_stiffness(fz, 0.0);
            assert!((k - 1.0).abs() < 1e-12);
        }
    }
}
