//! `rigsim study thesis` (issue 22 §1): the thesis's three comparison cases (chapter 6: weave at
//! 210 km/h, turns 3 and 2 of Barcelona) run with rigsim's model in three variants ([`Variant`]:
//! the Magic Formula tyre, the rFactor TBC tyre converted as thesis App. B, and a lateral-only
//! simplification like the thesis's SimMechanics model), their steering metrics laid out as
//! the thesis's Tables 6.1–6.6 beside the real car's and the thesis's models' values.
//!
//! The cases, the real-car values and the thesis's model values all come from the targets file
//! ([`crate::targets::TargetsFile`], `targets/thesis-f312.toml`): nothing of the thesis is
//! written in code here. [`run::run_study`] computes everything in memory; [`output`] renders
//! the text, `study.json` and `report.html` and writes them only when all of them are ready.

pub mod cli;
pub mod output;
pub mod report;
pub mod run;
pub mod table;
pub mod variant;

pub use run::{run_study, CaseResult, Study, VariantRun};
pub use table::{MetricTable, Row};
pub use variant::Variant;
