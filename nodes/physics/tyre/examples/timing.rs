//! CPU-time (not wall-clock) cost of one evaluation, from /proc/thread-self/schedstat, so the
//! figure is meaningful on a loaded machine. `cargo run --release --example timing`.
use rigsim_tyre::{Mode, Tyre, TyreInput};
use std::hint::black_box;

fn cpu_ns() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(f64::NAN)
}

fn main() {
    let t = Tyre::from_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../vehicles/f312/tyres/front.tir"
    ))
    .unwrap();
    let i = TyreInput::new(2100.0, 0.04, 0.05, -0.03, 0.0, 30.0);
    let n = 2_000_000;
    for _ in 0..3 {
        let (c0, w0) = (cpu_ns(), std::time::Instant::now());
        let mut acc = 0.0;
        for _ in 0..n {
            acc += t.evaluate_forces(black_box(&i), Mode::M121).fy;
        }
        let (c1, w1) = (cpu_ns(), w0.elapsed().as_nanos() as f64);
        for _ in 0..n {
            acc += t.evaluate(black_box(&i), Mode::M121).fy;
        }
        let c2 = cpu_ns();
        println!(
            "evaluate_forces: {:.0} ns CPU ({:.0} ns wall); evaluate: {:.0} ns CPU  [{acc:.0}]",
            (c1 - c0) / n as f64,
            w1 / n as f64,
            (c2 - c1) / n as f64
        );
    }
}
