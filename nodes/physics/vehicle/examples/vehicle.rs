//! Runs the `rigsim vehicle` commands of this crate without the root binary (same code as
//! `rigsim vehicle ...`):
//! `cargo run -p rigsim-vehicle --example vehicle -- info vehicles/f312 [--json]`.

use clap::Parser;
use rigsim_vehicle::cli::{run, VehicleCommand};

#[derive(Parser)]
struct Args {
    #[command(subcommand)]
    cmd: VehicleCommand,
}

fn main() -> anyhow::Result<()> {
    run(Args::parse().cmd)
}
