//! `rigsim-driver`: the autonomous driver as its own process (same as `rigsim node driver`).

use clap::Parser;

/// The rigsim autonomous driver on the bus.
#[derive(Parser)]
#[command(name = "rigsim-driver", version)]
struct Cli {
    #[command(flatten)]
    args: rigsim_driver::node::NodeArgs,
}

fn main() -> anyhow::Result<()> {
    // Before the node's zenoh session (and any thread) starts: see the function.
    rigsim_bus::zenoh_receive_on_one_thread();
    rigsim_bus::init_logging();
    rigsim_driver::node::run(Cli::parse().args)
}
