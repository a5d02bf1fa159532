//! In-process parallel execution: every job on rayon's pool, a progress bar on stderr.

use crate::lap::TrackBase;
use crate::run::{run_job, Base};
use rayon::prelude::*;
use rigsim_schemas::{SweepJobSpec, SweepRunSummary};

/// A run's result as the table takes it: the summary, or why the run could not be made.
pub type RunResult = Result<SweepRunSummary, String>;

/// The progress bar type [`run_all`] takes (`ProgressBar::hidden()` for none).
pub use indicatif::ProgressBar;

/// A progress bar over `n` runs on stderr, hidden when stderr is not a terminal (a test, a log).
pub fn progress_bar(n: usize, what: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(n as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
        "{what}: {{pos}}/{{len}} runs {{wide_bar}} {{elapsed}} (ETA {{eta}})"
    )) {
        bar.set_style(style);
    }
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

/// Runs every job on rayon's global pool, results in job order.
/// `track`: a lap sweep's track (`None` for manoeuvres).
pub fn run_all(
    base: &Base,
    track: Option<&TrackBase>,
    jobs: &[SweepJobSpec],
    bar: &indicatif::ProgressBar,
) -> Vec<RunResult> {
    let out = jobs
        .par_iter()
        .map(|j| {
            let r = run_job(base, track, j).map_err(|e| e.to_string());
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    out
}
