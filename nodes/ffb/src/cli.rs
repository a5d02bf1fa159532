//! `rigsim ffb ...` commands (wired into the root CLI by the lead).

use crate::calibrate::{calibrate, CalibrationOptions};
use crate::config::FfbConfig;
use crate::config_file::write_gain;
use crate::session_csv::read_channels_csv;
use crate::session_mcap::read_mcap;
use anyhow::{bail, Context, Result};
use std::path::PathBuf;

#[derive(clap::Subcommand, Debug, Clone)]
pub enum FfbCommand {
    /// Compute the FFB gain from a recorded session so that the chosen percentile of its
    /// (spike-filtered) column torque sits at the soft knee, print before/after figures and write
    /// the gain into the FFB config.
    Calibrate {
        /// Session: rigsim-logger MCAP (`*.mcap`: JSON `.../steering/torque`, optional
        /// `.../vehicle/state` for lap distance) or a channels CSV (row 1 names, row 2 units;
        /// needs `t` [s], `steer_torque` [Nm], uses `lap_distance` [m] when present).
        input: PathBuf,
        /// Motor torque limit [Nm].
        #[arg(long = "limit", default_value_t = 16.0)]
        limit_nm: f64,
        /// FFB config TOML to update (created if missing; other keys and comments kept).
        #[arg(long, default_value = "ffb.toml")]
        config: PathBuf,
        /// Percentile of spike-filtered |torque| placed at the knee, in percent.
        #[arg(long, default_value_t = 99.0)]
        percentile: f64,
        /// Running-median window for spike rejection [ms].
        #[arg(long = "median-window-ms", default_value_t = 20.0)]
        median_window_ms: f64,
        /// Print the figures only; do not write the config.
        #[arg(long)]
        dry_run: bool,
    },
}

/// Runs one `rigsim ffb` command, printing to stdout.
pub fn run(cmd: FfbCommand) -> Result<()> {
    match cmd {
        FfbCommand::Calibrate {
            input,
            limit_nm,
            config,
            percentile,
            median_window_ms,
            dry_run,
        } => {
            if !(limit_nm > 0.0 && limit_nm.is_finite()) {
                bail!("--limit {limit_nm} Nm: expected a positive torque in Nm");
            }
            let ext = input
                .extension()
                .and_then(|e| e.to_str())
                .unwrap_or("")
                .to_ascii_lowercase();
            let existing = if config.exists() {
                Some(FfbConfig::load(&config)?)
            } else {
                None
            };
            let knee = existing
                .as_ref()
                .map_or(FfbConfig::default().knee_fraction, |c| c.knee_fraction);
            let previous_gain = existing.as_ref().map_or(1.0, |c| c.gain);
            let session = if ext == "mcap" {
                read_mcap(&input)?
            } else {
                read_channels_csv(&input)?
            };
            let opts = CalibrationOptions {
                limit_nm,
                knee_fraction: knee,
                percentile: percentile / 100.0,
                median_window_s: median_window_ms * 1e-3,
            };
            let cal = calibrate(&session, &opts, previous_gain)
                .with_context(|| format!("calibrating on {}", input.display()))?;
            println!("FFB calibration from {} (limit {limit_nm} Nm, knee {:.0} %, {percentile} th percentile at the knee)", input.display(), knee * 100.0);
            print!("{cal}");
            if dry_run {
                println!("dry run: {} not written", config.display());
            } else {
                write_gain(&config, cal.gain, limit_nm)?;
                println!(
                    "wrote gain = {:.6} and limit_nm = {limit_nm} to {}",
                    cal.gain,
                    config.display()
                );
            }
            Ok(())
        }
    }
}
