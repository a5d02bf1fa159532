//! `rigsim inputs ...` until the lead wires it into the root CLI:
//! `cargo run -p rigsim-inputs --example inputs -- monitor --mock braking-zone --seconds 2`.

use clap::Parser;
use rigsim_inputs::cli::{run, InputsCommand};

#[derive(Parser)]
#[command(name = "rigsim inputs")]
struct Cli {
    #[command(subcommand)]
    cmd: InputsCommand,
}

fn main() -> anyhow::Result<()> {
    run(Cli::parse().cmd)
}
