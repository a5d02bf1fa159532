//! One combined-slip MF 6.1 evaluation (Fx, Fy, Mz, My, Mx and the extras) on the F3 front tyre.
//! Criterion prints the median; target ≤ 500 ns.
use criterion::{criterion_group, criterion_main, Criterion};
use rigsim_tyre::{Mode, Tyre, TyreInput};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../vehicles/f312/tyres/front.tir"
    );
    let tyre = Tyre::from_file(path).unwrap();
    let input = TyreInput::new(2100.0, 0.04, 0.05, -0.03, 0.0, 30.0);
    c.bench_function("mf61_combined_evaluate", |b| {
        b.iter(|| tyre.evaluate(black_box(&input), black_box(Mode::M121)))
    });
    c.bench_function("mf61_combined_forces_only", |b| {
        b.iter(|| tyre.evaluate_forces(black_box(&input), black_box(Mode::M121)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
