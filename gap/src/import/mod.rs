//! One reader for every gap command: a measured or simulated session in, standard channels on a
//! regular time grid out.
//!
//! Sources ([`import`] picks by content, not by file name):
//! * an MCAP file (starts with the MCAP magic): a rigsim logger file, see [`mcap_log`];
//! * with a channel map: a foreign CSV export (MoTeC i2, WinDARAB style), see [`foreign_csv`];
//! * otherwise the standard-channels CSV of `rigsim sim`, see [`rigsim_csv`].
//!
//! The grid: from the first to the last sample of the main time base at the file's median sample
//! rate (or [`ImportOptions::rate_hz`]); values by linear interpolation (gear: last sample).
//! Every source must carry [`REQUIRED`] and at least one of [`RESPONSE_ONE_OF`].

pub mod assemble;
pub mod channel_map;
pub mod foreign_csv;
pub mod mcap_log;
pub mod rigsim_csv;

use crate::error::ImportError;
use rigsim_physics::channels::Channels;
use std::path::Path;

/// Channels every gap command needs.
pub const REQUIRED: &[&str] = &["t", "speed", "steer_angle"];
/// At least one of these response channels is needed.
pub const RESPONSE_ONE_OF: &[&str] = &["steer_torque", "ay", "yaw_rate"];

/// How to import.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImportOptions {
    /// Grid rate [Hz]; `None`: the file's median sample rate.
    pub rate_hz: Option<f64>,
}

const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

fn is_mcap(file: &Path) -> Result<bool, ImportError> {
    use std::io::Read;
    let mut head = [0u8; 8];
    let mut f = std::fs::File::open(file).map_err(|source| ImportError::Io {
        file: file.to_path_buf(),
        source,
    })?;
    let n = f.read(&mut head).map_err(|source| ImportError::Io {
        file: file.to_path_buf(),
        source,
    })?;
    Ok(n == 8 && head == MCAP_MAGIC)
}

/// Read `file` (through `map` for a foreign CSV) into standard channels on a regular grid.
pub fn import(
    file: &Path,
    map: Option<&Path>,
    opts: &ImportOptions,
) -> Result<Channels, ImportError> {
    let mcap = is_mcap(file)?;
    let (source, hint) = match (mcap, map) {
        (true, Some(m)) => {
            return Err(ImportError::Map {
                file: m.to_path_buf(),
                message: format!(
                "{} is an MCAP log: its channels are mapped by the importer, not by a channel map",
                file.display()
            ),
            })
        }
        (true, None) => {
            let s = mcap_log::read(file)?;
            (
                s,
                String::from(" (from the topics vehicle/state and steering/torque)"),
            )
        }
        (false, Some(m)) => {
            let map = channel_map::ChannelMap::load(m)?;
            let s = foreign_csv::read(file, &map)?;
            (s, format!(" (not mapped by {})", m.display()))
        }
        (false, None) => {
            let s = rigsim_csv::read(file)?;
            let names: Vec<String> = s.series.iter().map(|s| s.name.clone()).collect();
            (
                s,
                format!(
                    "; the file has: t, {} (a foreign export needs --channel-map)",
                    names.join(", ")
                ),
            )
        }
    };
    assemble::assemble(file, &source, opts, &hint)
}

/// [`import`], then write the standard channels to `out` (temporary file, then rename: nothing is
/// written when the import fails).
pub fn import_to_file(
    file: &Path,
    map: Option<&Path>,
    opts: &ImportOptions,
    out: &Path,
) -> Result<Channels, ImportError> {
    let ch = import(file, map, opts)?;
    ch.write(out)?;
    Ok(ch)
}
