//! rFactor suspension (.pm) export (thesis §5.2, App. D). Placeholder until the exporter lands.

use crate::Vehicle;

/// Writes the PM text for a vehicle.
pub fn export_pm(_v: &Vehicle) -> anyhow::Result<String> {
    anyhow::bail!("export-pm is not implemented yet")
}
