//! Runs the `rigsim sim` / `rigsim metrics` commands before the lead wires them into the root CLI:
//! `cargo run -p rigsim-physics --release --example sim -- sim --manoeuvre weave --speed 210 --out w.csv`
use clap::Parser;

#[derive(Parser)]
struct Cli {
    #[command(subcommand)]
    cmd: rigsim_physics::cli::SimCliCommand,
}

fn main() -> anyhow::Result<()> {
    rigsim_physics::cli::run(Cli::parse().cmd)
}
