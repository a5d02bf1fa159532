//! `rigsim sweep FILE`: every run of a sweep file (issue 22 §2), in this process on all cores
//! (default) or spread over `rigsim worker`s on the bus (`--remote`, `--workers N`). A lap
//! sweep's track is read from the working directory's `tracks/`. Prints the
//! table (like the thesis's Table 6.7) and writes it with the plot into `--out`.

use crate::cli::sweep_remote::{run_remote, wait_for_workers};
use anyhow::{anyhow, Context, Result};
use rigsim_bus::{BusArgs, Node};
use rigsim_sweep::pool::progress_bar;
use rigsim_sweep::{plan, run_all, Base, RunResult, Sweep, Table, TrackBase};
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// Sweep file (TOML), e.g. sweeps/thesis-table-6-7.toml.
    pub file: PathBuf,
    /// Directory for table.txt, table.csv, table.json and sideslip.svg (and a lap sweep's
    /// distance.svg), written only when every run has finished. Without it only the table is
    /// printed.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The directory holding the vehicle directory the sweep file names.
    #[arg(long, default_value = "vehicles")]
    pub vehicles_dir: PathBuf,
    /// Send the runs to every `rigsim worker` on the rig instead of running them here.
    #[arg(long)]
    pub remote: bool,
    /// Send the runs to remote workers, waiting for at least this many first.
    #[arg(long, value_name = "N")]
    pub workers: Option<usize>,
    /// How long to wait for the workers [s].
    #[arg(long, default_value_t = 30.0)]
    pub wait_workers: f64,
    /// How long one run may take on a worker before it is sent to another [s].
    #[arg(long, default_value_t = 600.0)]
    pub job_timeout: f64,
    /// Print the table as JSON instead of text.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub bus: BusArgs,
}

/// Where the runs of a sweep are made.
pub enum Where<'a> {
    /// Rayon's pool in this process.
    Here,
    /// Remote workers: at least `min` of them, waited for up to `wait`.
    Workers {
        bus: &'a BusArgs,
        min: usize,
        wait: Duration,
        job_timeout: Duration,
    },
}

/// The sweep file, its vehicle (and a lap sweep's track) and job list, ready to run.
pub struct Prepared {
    pub sweep: Sweep,
    pub base: Base,
    /// A lap sweep's track, from the working directory's tracks/.
    pub track: Option<TrackBase>,
    pub jobs: Vec<rigsim_schemas::SweepJobSpec>,
}

pub fn prepare(file: &std::path::Path, vehicles_dir: &std::path::Path) -> Result<Prepared> {
    let sweep = Sweep::load(file).map_err(|e| anyhow!("{e}"))?;
    let base =
        Base::load(vehicles_dir, &sweep.vehicle).map_err(|e| anyhow!("{}: {e}", file.display()))?;
    let track = match &sweep.track {
        None => None,
        Some(path) => {
            let root = std::env::current_dir().context("the working directory")?;
            Some(
                TrackBase::load(&root, path)
                    .map_err(|e| anyhow!("{}: run.track: {e}", file.display()))?,
            )
        }
    };
    let jobs = plan::jobs(&sweep, &base, track.as_ref())
        .map_err(|e| anyhow!("{}: {e}", file.display()))?;
    Ok(Prepared {
        sweep,
        base,
        track,
        jobs,
    })
}

/// Runs every job of `p` where asked; results in job order.
pub fn execute(p: &Prepared, at: &Where) -> Result<Vec<RunResult>> {
    match at {
        Where::Here => {
            let bar = progress_bar(p.jobs.len(), &p.sweep.name);
            Ok(run_all(&p.base, p.track.as_ref(), &p.jobs, &bar))
        }
        Where::Workers {
            bus,
            min,
            wait,
            job_timeout,
        } => {
            let node = Node::start(&format!("sweep-{}", std::process::id()), bus)?;
            let workers = wait_for_workers(&node, *min, *wait)?;
            eprintln!(
                "sweep {}: {} runs on {} worker(s): {}",
                p.sweep.name,
                p.jobs.len(),
                workers.len(),
                workers
                    .iter()
                    .map(|w| format!("{} ({} threads)", w.name, w.threads))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            let bar = progress_bar(p.jobs.len(), &p.sweep.name);
            let id = format!("{}-{}", p.sweep.name, std::process::id());
            let r = run_remote(&node, &id, &workers, &p.jobs, *job_timeout, &|| bar.inc(1));
            bar.finish_and_clear();
            Ok(r)
        }
    }
}

pub fn run(a: SweepArgs) -> Result<()> {
    let p = prepare(&a.file, &a.vehicles_dir)?;
    let at = if a.remote || a.workers.is_some() {
        Where::Workers {
            bus: &a.bus,
            min: a.workers.unwrap_or(1),
            wait: Duration::from_secs_f64(a.wait_workers.max(0.0)),
            job_timeout: Duration::from_secs_f64(a.job_timeout.max(0.001)),
        }
    } else {
        Where::Here
    };
    let t0 = Instant::now();
    let results = execute(&p, &at)?;
    let wall = t0.elapsed().as_secs_f64();
    let table = Table::new(&p.sweep, &results);
    if a.json {
        println!("{}", table.json());
    } else {
        print!("{}", table.text());
    }
    eprintln!(
        "{} runs of {} s in {wall:.2} s wall ({:.2} runs/s)",
        results.len(),
        p.sweep.duration_s,
        results.len() as f64 / wall.max(1e-9)
    );
    if let Some(dir) = &a.out {
        let files = rigsim_sweep::write_outputs(dir, &table)
            .map_err(|e| anyhow!(e))
            .with_context(|| format!("writing the sweep's outputs into {}", dir.display()))?;
        for f in files {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}
