//! The workflow on measured steering metrics instead of a measured session (issue 22 §3):
//! a targets file ([`file`]) gives, per case, the manoeuvre that approximates it and the
//! measured metric values; the effect library's candidates are fitted to them with
//! leave-one-case-out validation, and the same verdict is given as for a session.

pub mod evaluate;
pub mod file;
pub mod identify;

pub use file::{Case, Metric, Reference, Target, TargetsError, TargetsFile};
pub use identify::{identify_targets, TargetIdentification, TargetOptions};
