//! Cost of one combined-slip MF 6.1 evaluation of the F3 front tyre, as the median over
//! batches of CPU time (from /proc/thread-self/schedstat, so time the thread spent
//! preempted on a loaded machine does not count) and of wall-clock time.
//! `cargo build --release --workspace --example timing && target/release/examples/timing`.
use rigsim_tyre::{Mode, Tyre, TyreInput};
use std::hint::black_box;

/// CPU time this thread has run [ns].
fn cpu_ns() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(f64::NAN)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Median CPU and wall nanoseconds per call of `f` over `batches` batches of `n` calls.
fn measure(batches: usize, n: usize, mut f: impl FnMut() -> f64) -> (f64, f64) {
    let (mut cpu, mut wall) = (Vec::new(), Vec::new());
    let mut acc = 0.0;
    for _ in 0..batches {
        let (c0, w0) = (cpu_ns(), std::time::Instant::now());
        for _ in 0..n {
            acc += f();
        }
        wall.push(w0.elapsed().as_nanos() as f64 / n as f64);
        cpu.push((cpu_ns() - c0) / n as f64);
    }
    black_box(acc);
    (median(&mut cpu), median(&mut wall))
}

fn main() {
    let t = Tyre::from_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../vehicles/f312/tyres/front.tir"
    ))
    .unwrap();
    // Combined slip and camber at about the static load (all of Fx, Fy, Mz, My, Mx active).
    let i = TyreInput::new(2100.0, 0.04, 0.05, -0.03, 0.0, 30.0);
    let (batches, n) = (41, 50_000);
    let (fc, fw) = measure(batches, n, || {
        let f = t.evaluate_forces(black_box(&i), Mode::M121);
        f.fx + f.fy + f.mz + f.my + f.mx
    });
    let (ec, ew) = measure(batches, n, || t.evaluate(black_box(&i), Mode::M121).fy);
    println!("one combined-slip MF 6.1 evaluation, median of {batches} batches x {n} calls:");
    println!("  evaluate_forces (Fx, Fy, Mz, My, Mx, trail, Mzr): {fc:.0} ns CPU, {fw:.0} ns wall");
    println!("  evaluate (all MFeval outputs incl. Re iteration, Rl, contact patch): {ec:.0} ns CPU, {ew:.0} ns wall");
}
