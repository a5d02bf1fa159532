//! `cargo run -p rigsim-tyre --example tyre -- <command>`: the `rigsim tyre` commands until the
//! root CLI wires in `rigsim_tyre::cli::TyreCommand`.
use clap::Parser;

#[derive(Parser)]
#[command(name = "tyre")]
struct Args {
    #[command(subcommand)]
    cmd: rigsim_tyre::cli::TyreCommand,
}

fn main() -> anyhow::Result<()> {
    rigsim_tyre::cli::run(Args::parse().cmd)
}
