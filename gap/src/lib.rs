//! # rigsim-gap — the disagreement workflow (issue 18)
//!
//! Pure library: no bus, no clock, no device. Measured data in, standard channels
//! ([`rigsim_physics::channels`]) on a regular grid out ([`import`]); segments and the track map
//! ([`segment`], [`track_map`]); the measured inputs replayed through the model ([`replay`]);
//! where and how the two disagree ([`compare`], with [`spectrum`] and [`steering`]).
//! The HTML report is [`report`]; the `rigsim gap` commands are in [`cli`].

pub mod cli;
pub mod cli_identify;
pub mod cli_synth;
pub mod cli_targets;
pub mod compare;
pub mod error;
pub mod identify;
pub mod import;
pub mod replay;
pub mod report;
pub mod resample;
pub mod segment;
pub mod spectrum;
pub mod steering;
pub mod study;
pub mod synth;
pub mod targets;
pub mod track_map;
pub mod units;

pub use error::ImportError;
pub use import::{import, import_to_file, ImportOptions};
