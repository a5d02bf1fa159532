//! `rigsim bench sweep` (issue 22 §2): runs per second of one sweep made in this process (on
//! one thread and on rayon's whole pool) and by 1 and 2 local `rigsim worker` processes of one
//! thread each, medians of `--repeats` rounds, all in one run. The workers are children of this
//! process on a private rig (this process is their hub on a free loopback port). Figures only,
//! no asserts; build with `--release`.

use crate::cli::sweep::prepare;
use crate::cli::sweep_remote::{run_remote, wait_for_workers};
use anyhow::{anyhow, Result};
use rigsim_bus::{BusArgs, Node};
use rigsim_sweep::run_all;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

#[derive(clap::Args, Debug)]
pub struct BenchSweepArgs {
    /// Sweep file whose jobs are run (repeated to `--runs`).
    #[arg(long, default_value = "sweeps/thesis-table-6-7.toml")]
    pub file: PathBuf,
    #[arg(long, default_value = "vehicles")]
    pub vehicles_dir: PathBuf,
    /// Runs per round.
    #[arg(long, default_value_t = 24)]
    pub runs: usize,
    /// Rounds per configuration (the median is printed).
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
}

/// Worker children, killed when dropped.
struct Workers(Vec<Child>);

impl Drop for Workers {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

pub fn run(a: BenchSweepArgs) -> Result<()> {
    let mut p = prepare(&a.file, &a.vehicles_dir)?;
    let n = a.runs.max(1);
    p.jobs = p.jobs.iter().cycle().take(n).cloned().collect();
    let repeats = a.repeats.max(1);
    let hidden = rigsim_sweep::pool::ProgressBar::hidden();
    let per_s = |wall: f64| n as f64 / wall.max(1e-9);
    let report = |what: &str, walls: Vec<f64>| {
        let m = median(walls);
        println!(
            "{what:<34} {:>8.2} runs/s  ({:.1} ms per run, median of {repeats} rounds of {n} runs of {} s)",
            per_s(m),
            1e3 * m / n as f64,
            p.sweep.duration_s
        );
    };
    // Other processes' load shapes these figures on a small PC: print it with them.
    let load = std::fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into());
    println!(
        "sweep {} ({} jobs repeated to {n}), {} cores on this PC, load average {load}",
        p.sweep.name,
        p.sweep.rows.len(),
        std::thread::available_parallelism().map_or(1, |c| c.get())
    );
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let mut walls = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        one.install(|| run_all(&p.base, p.track.as_ref(), &p.jobs, &hidden));
        walls.push(t.elapsed().as_secs_f64());
    }
    report("in-process, 1 thread", walls);
    let mut walls = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        run_all(&p.base, p.track.as_ref(), &p.jobs, &hidden);
        walls.push(t.elapsed().as_secs_f64());
    }
    report(
        &format!("in-process, {} threads", rayon::current_num_threads()),
        walls,
    );

    let bus = BusArgs {
        rig: format!("bench-sweep-{}", std::process::id()),
        connect: vec!["none".into()],
        listen: vec!["tcp/127.0.0.1:0".into()],
        zenoh_config: None,
    };
    let node = Node::start("bench-sweep", &bus)?;
    let child_bus = BusArgs::connecting_to(node.topics().rig(), &node.locators()).to_cli_args();
    let exe = std::env::current_exe()?;
    let mut workers = Workers(Vec::new());
    for k in 1..=2usize {
        let name = format!("bench-worker-{k}");
        let child = Command::new(&exe)
            .args([
                "worker",
                "--name",
                &name,
                "--threads",
                "1",
                "--vehicles-dir",
            ])
            .arg(&a.vehicles_dir)
            .args(&child_bus)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| anyhow!("starting {name}: {e}"))?;
        workers.0.push(child);
        let found = wait_for_workers(&node, k, Duration::from_secs(30))?;
        let mut walls = Vec::new();
        let mut failed = 0;
        for r in 0..repeats + 1 {
            let t = Instant::now();
            let out = run_remote(
                &node,
                &format!("bench-{k}-{r}"),
                &found,
                &p.jobs,
                Duration::from_secs(600),
                &|| {},
            );
            let wall = t.elapsed().as_secs_f64();
            failed += out.iter().filter(|r| r.is_err()).count();
            // the first round warms the workers (vehicle loading): not counted
            if r > 0 {
                walls.push(wall);
            }
        }
        report(&format!("{k} worker(s) of 1 thread, over zenoh"), walls);
        if failed > 0 {
            println!("  ({failed} runs failed on the workers: figures are not valid)");
        }
    }
    Ok(())
}
