//! `rigsim node driver`: the autonomous driver node, told about the car from the vehicle files
//! when `--vehicle` is given (the driver crate cannot read them: the physics crate can).

use anyhow::{Context, Result};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct DriverNodeArgs {
    #[command(flatten)]
    pub node: rigsim_driver::node::NodeArgs,
    /// Vehicle directory: mass, weight split, tyre grip and cornering stiffness, downforce,
    /// power, brake force per bar and steering ratio come from its files. Without it the
    /// driver assumes Formula-3 figures.
    #[arg(long, value_name = "DIR")]
    pub vehicle: Option<PathBuf>,
}

pub fn run(a: DriverNodeArgs) -> Result<()> {
    let Some(dir) = &a.vehicle else {
        return rigsim_driver::node::run(a.node);
    };
    let setup = rigsim_physics::Setup::load(dir)
        .with_context(|| format!("loading the vehicle {}", dir.display()))?;
    let knowledge = rigsim_physics::driver_knowledge::driver_knowledge(&setup)
        .map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
    rigsim_driver::node::run_with(
        a.node,
        &knowledge,
        &format!("the vehicle files in {}", dir.display()),
    )
}
