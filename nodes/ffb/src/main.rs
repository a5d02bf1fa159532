//! `rigsim-ffb`: the FFB node as its own process (the same as `rigsim node ffb`).

use clap::Parser;

/// rigsim force-feedback node: physics column torque → clip-aware, safety-limited motor torque.
#[derive(Parser)]
#[command(name = "rigsim-ffb", version)]
struct Cli {
    #[command(flatten)]
    args: rigsim_ffb::node::NodeArgs,
}

fn main() -> anyhow::Result<()> {
    // Before the node's zenoh session (and any thread) starts: see the function.
    rigsim_bus::zenoh_receive_on_one_thread();
    rigsim_bus::init_logging();
    rigsim_ffb::node::run(Cli::parse().args)
}
