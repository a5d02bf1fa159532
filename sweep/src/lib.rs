//! # rigsim-sweep — setup sweeps (issue 22 §2)
//!
//! A sweep file ([`file`]) names a manoeuvre, a vehicle and the setup parameters to vary (aero
//! balance, spring rates, anti-roll bars, steering amplitude) with their values and units. Every
//! run ([`plan::jobs`]) is the vehicle's setup with one row of values, driven faster than real time
//! by the speed-holding driver ([`run::run_job`], deterministic), classified success / spin
//! ([`outcome`], [`off_track`]) and measured (steering metrics, max |ay|, max |sideslip|). [`pool::run_all`] runs
//! them in parallel in this process; the `rigsim sweep --remote` command sends the same
//! [`rigsim_schemas::SweepJobSpec`]s to `rigsim worker`s over the bus, which call the same
//! [`run::run_job`]. The result is a table like the thesis's Table 6.7 ([`table`]) and a plot
//! ([`plot`]). No bus in this crate.
//!
//! A lap sweep ([`lap`]) runs the autonomous driver round a track instead of a scripted
//! manoeuvre and adds off-track detection ([`off_track`]) to spin and divergence.

pub mod digest;
pub mod file;
pub mod lap;
pub mod off_track;
pub mod outcome;
pub mod plan;
pub mod plot;
pub mod pool;
pub mod run;
pub mod table;

pub use file::Sweep;
pub use lap::TrackBase;
pub use pool::{run_all, RunResult};
pub use run::{run_job, Base, JobError};
pub use table::Table;

/// Writes the table (text, CSV, JSON) and the plots (a lap sweep's distance too) into `dir`, all computed before the first
/// file is written, so a failure leaves nothing half-written. Returns the paths written.
pub fn write_outputs(dir: &std::path::Path, t: &Table) -> Result<Vec<std::path::PathBuf>, String> {
    let mut files = vec![
        ("table.txt", t.text()),
        ("table.csv", t.csv()),
        ("table.json", t.json()),
        ("sideslip.svg", plot::sideslip_svg(t)?),
    ];
    if t.lap {
        files.push(("distance.svg", plot::distance_svg(t)?));
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut out = Vec::new();
    for (name, text) in files {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))?;
        out.push(p);
    }
    Ok(out)
}
