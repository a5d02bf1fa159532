//! The model variants of the study: which tyre model, and how the car is driven.

use rigsim_physics::channels::Channels;
use rigsim_physics::manoeuvre::{run, run_prescribed, RunSpec};
use rigsim_physics::setup::TyreModelKind;
use rigsim_physics::{Model, Setup};

/// A rigsim model variant. Everything else of the setup (vehicle, options) is as loaded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// The Magic Formula tyre of the .tir files, the speed-holding driver.
    MagicFormula,
    /// The rFactor TBC tyre converted from the .tir files as thesis App. B (what the thesis's
    /// updated rFactor ran), the speed-holding driver.
    Tbc,
    /// Like the thesis's SimMechanics model (§5.1.7, §5.1.9): the Magic Formula tyre at zero
    /// slip ratio giving lateral force and aligning moment only (`tyre.lateral_only`), the
    /// forward speed prescribed and the wheels rolling freely. The thesis's other changes to
    /// its multibody model (aero balance 50 % front / 150 % rear, 45 % of the weave's steering
    /// angle) are not made: they were fixes for that model, not part of the simplification.
    LateralOnly,
}

impl Variant {
    pub const ALL: [Variant; 3] = [Variant::MagicFormula, Variant::Tbc, Variant::LateralOnly];

    /// The row label of the tables.
    pub fn label(self) -> &'static str {
        match self {
            Variant::MagicFormula => "rigsim MF",
            Variant::Tbc => "rigsim TBC",
            Variant::LateralOnly => "rigsim lateral-only",
        }
    }

    /// What the variant is, in a sentence (the report's legend of the tables).
    pub fn description(self) -> &'static str {
        match self {
            Variant::MagicFormula => {
                "Magic Formula tyre (.tir, mode 121), throttle, brake and gears from a PI \
                 driver holding the speed"
            }
            Variant::Tbc => {
                "rFactor TBC tyre converted from the .tir as thesis Appendix B, the same driver"
            }
            Variant::LateralOnly => {
                "like the thesis's SimMechanics model (§5.1.9): Magic Formula tyre at zero slip \
                 ratio, lateral force and aligning moment only (no Fx, Mx, My), forward speed \
                 prescribed, wheels rolling freely (§5.1.7); the thesis's aero-balance change \
                 and 45 % weave steering for that model are not applied"
            }
        }
    }

    /// `base` with this variant's tyre options.
    pub fn setup(self, base: &Setup) -> Setup {
        let mut s = base.clone();
        let t = &mut s.options.tyre;
        (t.model, t.lateral_only) = match self {
            Variant::MagicFormula => (TyreModelKind::MagicFormula, false),
            Variant::Tbc => (TyreModelKind::Tbc, false),
            Variant::LateralOnly => (TyreModelKind::MagicFormula, true),
        };
        s
    }

    /// Run `spec` on `model` (built from [`Variant::setup`]) as this variant drives.
    pub fn run(self, model: &mut Model, spec: &RunSpec) -> Channels {
        match self {
            Variant::MagicFormula | Variant::Tbc => run(model, spec),
            Variant::LateralOnly => run_prescribed(model, spec),
        }
    }
}
