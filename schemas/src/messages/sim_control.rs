use super::impl_message;
use crate::Header;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A command to the simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub enum SimCommand {
    /// Start (or resume) stepping.
    Start,
    /// Stop stepping. Also the e-stop: the FFB node drops its torque to zero at once.
    Stop,
    /// Put the car back on the grid, at rest.
    Reset,
    /// Load another setup file (validated first; a bad file is refused and the running one stays).
    LoadSetup { path: String },
    /// Lockstep mode: advance this many ticks now.
    Step { ticks: u64 },
}

/// A command to the simulation, delivered reliably.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimControl {
    pub header: Header,
    pub command: SimCommand,
}
impl_message!(
    SimControl,
    id = 6,
    version = 1,
    name = "rigsim.SimControl",
    topic = "control",
    delivery = Reliable
);
