//! `rigsim-physics`: the physics node as its own process (same as `rigsim node physics`).

use clap::Parser;

/// The rigsim vehicle model at 1 kHz on the bus.
#[derive(Parser)]
#[command(name = "rigsim-physics", version)]
struct Cli {
    #[command(flatten)]
    args: rigsim_physics::node::NodeArgs,
}

fn main() -> anyhow::Result<()> {
    // Before the node's zenoh session (and any thread) starts: see the function.
    rigsim_bus::zenoh_receive_on_one_thread();
    rigsim_bus::init_logging();
    rigsim_physics::node::run(Cli::parse().args)
}
