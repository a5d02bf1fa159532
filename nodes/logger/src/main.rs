//! `rigsim-logger`: the MCAP logger node (see [`rigsim_logger::node`]).

use clap::Parser;

/// Every message is allocated on zenoh's receive thread and freed on the writer thread: see
/// the README's "Allocator".
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(name = "rigsim-logger", about = "Records every rigsim topic to MCAP")]
struct Cli {
    #[command(flatten)]
    args: rigsim_logger::node::NodeArgs,
}

fn main() -> anyhow::Result<()> {
    // Before the node's zenoh session (and any thread) starts: see the function.
    rigsim_bus::zenoh_receive_on_one_thread();
    rigsim_bus::init_logging();
    rigsim_logger::node::run(Cli::parse().args)
}
