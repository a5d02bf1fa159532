//! Pedal sources: scripted mock profiles and replay of recordings (pure functions of time, so
//! deterministic in lockstep runs), and [`Pedals`], one interface over those and the real device.

pub mod mock;
pub mod pedals;
pub mod replay;

pub use mock::MockProfile;
pub use pedals::{Pedals, PERIOD_S};
pub use replay::Replay;
