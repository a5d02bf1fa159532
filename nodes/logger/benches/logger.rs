//! `cargo bench -p rigsim-logger --bench logger`: the same benchmark as `rigsim bench logger`
//! (both run [`rigsim_logger::bench::run`]; its module documentation says what each figure is).
//!
//! Targets (issue 9): ≥ 200 000 messages/s sustained with zero drops; < 5 % of one core at rig
//! load. Printed, not asserted: timings on a shared VM are no test.

use rigsim_logger::bench::{run, BenchOptions};

/// The allocator the logger binaries use (README, "Allocator"), so the figures are theirs.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    // `cargo bench` passes --bench; `cargo test --benches` does not: keep that a smoke run.
    let opts = if std::env::args().any(|a| a == "--bench") {
        BenchOptions::full()
    } else {
        BenchOptions::quick()
    };
    if let Err(e) = run(&opts, &mut std::io::stdout()) {
        eprintln!("logger benchmark failed: {e:#}");
        std::process::exit(1);
    }
}
