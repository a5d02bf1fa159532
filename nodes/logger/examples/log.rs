//! `rigsim log ...` until the root CLI wires it in: `cargo run -p rigsim-logger --example log -- info FILE`.

use clap::Parser;

#[derive(Parser)]
#[command(name = "log", about = "rigsim log tools")]
struct Cli {
    #[command(subcommand)]
    cmd: rigsim_logger::cli::LogCommand,
}

fn main() -> anyhow::Result<()> {
    rigsim_logger::cli::run(Cli::parse().cmd)
}
