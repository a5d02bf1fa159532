//! `rigsim-inputs`: the pedals node (see [`rigsim_inputs::node`]).

use clap::Parser;

/// Pedals (throttle, hydraulic brake pressure, paddles) → DriverInputs at 1 kHz.
#[derive(Parser)]
#[command(name = "rigsim-inputs", version)]
struct Cli {
    #[command(flatten)]
    args: rigsim_inputs::node::NodeArgs,
}

fn main() -> anyhow::Result<()> {
    // Before the node's zenoh session (and any thread) starts: see the function.
    rigsim_bus::zenoh_receive_on_one_thread();
    rigsim_bus::init_logging();
    rigsim_inputs::node::run(Cli::parse().args)
}
