//! `rigsim bench loop`: the physics loop at 1 kHz in real time against a bare 1 ms
//! sleep-then-spin loop doing nothing (the platform's floor), measured in the same run.

use anyhow::{Context, Result};
use rigsim_physics::rt::bench::{run_loop_bench, LoopFigures};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct BenchLoopArgs {
    /// Length of each of the two runs [s].
    #[arg(long, default_value_t = 60.0)]
    pub seconds: f64,
    #[arg(long, default_value = "vehicles/f312")]
    pub vehicle: PathBuf,
    #[arg(long, default_value = "tracks/default.toml")]
    pub track: PathBuf,
    /// Length of the end-to-end run through a real physics node [s] (0 = skip it).
    #[arg(long, default_value_t = 20.0)]
    pub e2e_seconds: f64,
}

fn row(name: &str, f: &LoopFigures) {
    println!(
        "{name:<12} {:>8} {:>8.1} {:>8.1} {:>9.1} {:>9.1} {:>8} {:>7} {:>7} {:>9.2} {:>9.2}",
        f.ticks,
        f.period_error_p50_us,
        f.period_error_p99_us,
        f.period_error_p999_us,
        f.period_error_max_us,
        f.skipped_ticks,
        f.stalls,
        f.bursts,
        f.step_cost_p50_us,
        f.step_cost_p99_us
    );
}

pub fn run(a: BenchLoopArgs) -> Result<()> {
    let setup = rigsim_physics::Setup::load(&a.vehicle)
        .with_context(|| format!("loading {}", a.vehicle.display()))?;
    let model = rigsim_physics::Model::new(setup)?;
    let track = rigsim_track::Track::load(&a.track)?;
    let mut sim = rigsim_physics::rt::sim::Sim::new(model, &track, 20.0);
    println!(
        "1 kHz loop for {} s each: the physics model, then a bare sleep-then-spin loop",
        a.seconds
    );
    let r = run_loop_bench(a.seconds, &mut sim);
    println!(
        "{:<12} {:>8} {:>8} {:>8} {:>9} {:>9} {:>8} {:>7} {:>7} {:>9} {:>9}",
        "loop",
        "ticks",
        "p50 µs",
        "p99 µs",
        "p99.9 µs",
        "max µs",
        "skipped",
        "stalls",
        "bursts",
        "step p50",
        "step p99"
    );
    row("physics", &r.model);
    row("bare", &r.bare);
    println!(
        "ratio physics/bare: p50 {:.2}, p99 {:.2} (target ≤ 1.5); bursts after stalls: {}",
        r.model.period_error_p50_us / r.bare.period_error_p50_us.max(1e-9),
        r.model.period_error_p99_us / r.bare.period_error_p99_us.max(1e-9),
        r.model.bursts
    );
    if a.e2e_seconds > 0.0 {
        println!("end to end for {} s: this process plays the wheel at 1 kHz, `rigsim node physics` answers", a.e2e_seconds);
        let e = super::bench_e2e::measure(a.e2e_seconds, &a.vehicle, &a.track)?;
        println!(
            "WheelState publish -> SteeringTorque that used it: p50 {:.0} µs, p99 {:.0} µs, max {:.0} µs (target p50 ≤ 1500 µs); {} of {} wheel states used",
            e.p50_us, e.p99_us, e.max_us, e.used, e.published
        );
    }
    Ok(())
}
