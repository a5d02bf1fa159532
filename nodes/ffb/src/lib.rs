//! # rigsim-ffb — steering-wheel force feedback: clip-aware scaling and hard safety limits
//!
//! The thesis rig's motor (Leo Bodnar SimSteering) gives at most 16 Nm, while the simulation
//! computes column torques well above that; naive scaling cuts everything above the limit flat and
//! the driver loses the grip information exactly where it matters (thesis §2.3.2, §6). This crate
//! maps physics torque to motor torque with a calibrated gain and a soft knee, adds the usual FFB
//! shaping, and puts a safety layer last that no input can get past.
//!
//! Pure modules (no clock, bus or device; time is passed in):
//! [`config`], [`knee`], [`slew`], [`effects`], [`watchdog`], [`sign_check`], [`clip_report`],
//! [`freshness`] (a torque's age from its own header), [`pipeline`] (the whole chain), [`calibrate`] (gain from a recorded session).
//! Edges: [`device`] (the wheel: mock and USB HID PID), [`cli`] (`rigsim ffb ...`).

pub mod calibrate;
pub mod cli;
pub mod clip_report;
pub mod config;
pub mod config_file;
pub mod device;
pub mod effects;
pub mod freshness;
pub mod knee;
#[cfg(feature = "node")]
pub mod node;
pub mod pipeline;
pub mod session_csv;
pub mod session_mcap;
pub mod sign_check;
pub mod slew;
pub mod watchdog;

pub use clip_report::{ClipReport, ClipStats};
pub use config::{FfbConfig, SignCheckConfig};
pub use pipeline::{limit_output, FfbPipeline, TickInput, TickOutput, TorqueSample, WheelReading};
pub use sign_check::SignCheckState;
