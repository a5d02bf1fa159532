//! `rigsim bench logger`: how fast the MCAP writer sustains messages, its CPU share at the rig's
//! load and its write latency. The same code as `cargo bench -p rigsim-logger`
//! ([`rigsim_logger::bench`], whose documentation says what each figure measures).

use anyhow::Result;
use rigsim_logger::bench::{run as run_bench, BenchOptions};
use rigsim_logger::ChunkCompression;

#[derive(clap::Args, Debug)]
pub struct BenchLoggerArgs {
    /// Length of the run at the rig's real load (4 101 messages/s) [s].
    #[arg(long, default_value_t = 5.0)]
    pub rig_seconds: f64,
    /// Length of the paced zero-drop run at 80 % of the measured rate [s].
    #[arg(long, default_value_t = 3.0)]
    pub paced_seconds: f64,
    /// 300-byte messages in each throughput run.
    #[arg(long, default_value_t = 200_000)]
    pub messages: usize,
    /// Measure zstd only (the logger's default) instead of zstd, lz4 and none.
    #[arg(long)]
    pub zstd_only: bool,
}

pub fn run(a: BenchLoggerArgs) -> Result<()> {
    let mut opts = BenchOptions::full();
    opts.rig_seconds = a.rig_seconds;
    opts.paced_seconds = a.paced_seconds;
    opts.probe_messages = a.messages;
    if a.zstd_only {
        opts.compressions = vec![ChunkCompression::Zstd];
    }
    run_bench(&opts, &mut std::io::stdout())?;
    Ok(())
}
