//! `rigsim gap ...`: the command-line side of the workflow (the root CLI wires [`GapCommand`]).
//! Thin: parse, call the library, print.

use crate::import::{import_to_file, ImportOptions};
use std::path::PathBuf;

#[derive(Debug, Clone, clap::Subcommand)]
pub enum GapCommand {
    /// Read a measured or simulated session (standard-channels CSV, rigsim MCAP log, or a foreign
    /// CSV export through a channel map) and write standard channels on a regular grid.
    Import(ImportArgs),
}

/// The session every gap command reads.
#[derive(Debug, Clone, clap::Args)]
pub struct SessionArgs {
    /// The session: a `rigsim sim` CSV, a logger .mcap, or a MoTeC/WinDARAB CSV (with --channel-map).
    pub file: PathBuf,
    /// Channel map (TOML) of a foreign CSV export: see gap/README.md.
    #[arg(long)]
    pub channel_map: Option<PathBuf>,
    /// Grid rate [Hz]; default: the file's median sample rate.
    #[arg(long)]
    pub rate: Option<f64>,
}

impl SessionArgs {
    fn options(&self) -> ImportOptions {
        ImportOptions { rate_hz: self.rate }
    }
}

#[derive(Debug, Clone, clap::Args)]
pub struct ImportArgs {
    #[command(flatten)]
    pub session: SessionArgs,
    /// Output standard-channels CSV (written only when the whole import succeeds).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(cmd: GapCommand) -> anyhow::Result<()> {
    match cmd {
        GapCommand::Import(a) => {
            let s = &a.session;
            let ch = import_to_file(&s.file, s.channel_map.as_deref(), &s.options(), &a.out)?;
            let t = ch.column("t").unwrap_or(&[]);
            let span = t.last().zip(t.first()).map_or(0.0, |(b, a)| b - a);
            let rate = if t.len() > 1 {
                (t.len() - 1) as f64 / span
            } else {
                0.0
            };
            println!(
                "{}: {} samples at {rate:.1} Hz ({span:.3} s), channels: {}",
                a.out.display(),
                ch.len(),
                ch.names().join(", ")
            );
            Ok(())
        }
    }
}
