use super::impl_message;
use crate::Header;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A message of chosen size for bus benchmarks and transport tests; carries no simulation data.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BenchProbe {
    pub header: Header,
    /// Padding bytes to reach the wanted message size.
    pub padding: Vec<u8>,
}
impl_message!(
    BenchProbe,
    id = 100,
    version = 1,
    name = "rigsim.BenchProbe",
    topic = "bench/probe",
    delivery = RealTime
);
