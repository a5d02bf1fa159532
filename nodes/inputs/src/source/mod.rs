//! Stand-ins for the real pedals: scripted mock profiles and replay of recordings. Both are pure
//! functions of time, so they are deterministic in lockstep runs.

pub mod mock;
pub mod replay;

pub use mock::MockProfile;
pub use replay::Replay;
