//! Pedal sources: scripted mock profiles and replay of recordings (pure functions of time, so
//! deterministic in lockstep runs), [`Pedals`], one interface over those and the real device,
//! and follow mode ([`Follower`]): a simulated pedal box that turns another node's pedal demand
//! into board reports and runs them through the real device path.

pub mod follow;
pub mod mock;
pub mod pedal_box;
pub mod pedals;
pub mod replay;
pub mod sim_board;

pub use follow::Follower;
pub use mock::MockProfile;
pub use pedals::{Pedals, PERIOD_S};
pub use replay::Replay;
