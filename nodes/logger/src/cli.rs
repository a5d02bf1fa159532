//! `rigsim log ...` commands. The root CLI wires [`LogCommand`] in as `rigsim log`.

use crate::export::export_csv;
use crate::info::read_info;
use crate::recover::recover;
use std::path::PathBuf;

#[derive(clap::Subcommand, Debug, Clone)]
pub enum LogCommand {
    /// Topics, message counts, rates, duration and drops of a log file.
    Info {
        /// The .mcap file.
        file: PathBuf,
    },
    /// One topic as CSV: a row of column names, a row of units, then one row per message.
    Export {
        /// The .mcap file.
        file: PathBuf,
        /// Topic: full key (`rigsim/desk/vehicle/state`) or its end (`vehicle/state`).
        #[arg(long)]
        topic: String,
        /// CSV file to write.
        #[arg(long)]
        csv: PathBuf,
    },
    /// Rewrites a file cut short by a crash so that every MCAP reader opens it (in place, via a
    /// temporary file and rename, unless --output is given).
    Recover {
        /// The truncated .mcap file.
        file: PathBuf,
        /// Write the recovered file here and leave the original as it is.
        #[arg(long)]
        output: Option<PathBuf>,
    },
    /// Republishes a recording on the bus, at real time (or --speed times faster), or with
    /// --lockstep one SimControl::Step at a time.
    Replay {
        /// The .mcap file.
        file: PathBuf,
        /// Recording seconds per wall-clock second.
        #[arg(long, default_value_t = 1.0)]
        speed: f64,
        /// Publish `ticks` ms of recording per `SimControl::Step { ticks }` on the control topic.
        #[arg(long)]
        lockstep: bool,
        /// Also replay what commands a live rig: SteeringTorque (an FFB node puts it on its
        /// motor), SimControl, DriverInputs and WheelState (a physics node steps on them).
        /// Default: telemetry only.
        #[arg(long)]
        with_commands: bool,
        #[command(flatten)]
        bus: rigsim_bus::BusArgs,
    },
}

/// Runs one command, printing to stdout.
pub fn run(cmd: LogCommand) -> anyhow::Result<()> {
    match cmd {
        LogCommand::Info { file } => print!("{}", read_info(&file)?),
        LogCommand::Export { file, topic, csv } => {
            let r = export_csv(&file, &topic, &csv)?;
            println!(
                "{}: {} rows, {} columns of {} written to {}",
                file.display(),
                r.rows,
                r.columns,
                r.topic,
                csv.display()
            );
        }
        LogCommand::Recover { file, output } => {
            let r = recover(&file, output.as_deref())?;
            if r.already_complete {
                println!(
                    "{} is complete (footer present); nothing to recover",
                    file.display()
                );
            } else {
                println!(
                    "{}: read {} bytes up to: {}; wrote {} messages on {} channels, {} metadata records, {} attachments to {}",
                    file.display(),
                    r.input_bytes,
                    r.stop_reason.as_deref().unwrap_or("end of file"),
                    r.messages,
                    r.channels,
                    r.metadata,
                    r.attachments,
                    r.output.display()
                );
            }
        }
        LogCommand::Replay {
            file,
            speed,
            lockstep,
            with_commands,
            bus,
        } => {
            let node = rigsim_bus::Node::start("replay", &bus)?;
            let options = crate::replay::ReplayOptions {
                speed,
                lockstep,
                commands: with_commands,
            };
            let r = crate::replay::replay(&node, &file, options)?;
            println!(
                "{}: published {} messages ({:.3} s of recording), skipped {}",
                file.display(),
                r.published,
                r.span_s,
                r.skipped
            );
            if !r.withheld_topics.is_empty() {
                println!(
                    "  not replayed (commands a live rig; --with-commands replays them): {}",
                    r.withheld_topics.join(", ")
                );
            }
        }
    }
    Ok(())
}
