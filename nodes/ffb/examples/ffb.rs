//! `cargo run -p rigsim-ffb --example ffb -- calibrate run.csv --limit 16 --config ffb.toml`:
//! the same commands as `rigsim ffb ...`, until the root CLI wires them in.

use clap::Parser;

#[derive(Parser)]
struct Cli {
    #[command(subcommand)]
    cmd: rigsim_ffb::cli::FfbCommand,
}

fn main() -> anyhow::Result<()> {
    rigsim_ffb::cli::run(Cli::parse().cmd)
}
