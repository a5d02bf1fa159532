//! Cost of one 1 ms step of the full model (issue 5 §5): criterion's estimate, plus our own median
//! and p99 over 20 000 individually timed steps of a weave at 210 km/h, and the real-time factor —
//! on the flat road and on a track road (`tracks/straight.toml` through the node's `TrackRoad`,
//! what the 1 kHz node runs: each contact's height and normal come from the track crate).
use criterion::{criterion_group, criterion_main, Criterion};
use rigsim_physics::rt::road::{Anchor, TrackRoad};
use rigsim_physics::{FlatRoad, Inputs, Model, Road, Setup};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

fn model() -> Model {
    let setup =
        Setup::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312")).unwrap();
    let mut m = Model::new(setup).unwrap();
    m.reset_at(210.0 / 3.6, 5);
    m
}

fn inputs(k: usize) -> Inputs {
    let t = k as f64 * 1e-3;
    Inputs::closed(0.15 * (std::f64::consts::PI * t).sin(), 0.7, 0.0)
}

fn percentiles(name: &str, road: &dyn Road) {
    let mut m = model();
    for k in 0..2000 {
        m.step_on(&inputs(k), road);
    }
    let n = 20_000;
    let mut ns = Vec::with_capacity(n);
    for k in 0..n {
        let i = inputs(2000 + k);
        let t0 = Instant::now();
        m.step_on(black_box(&i), road);
        ns.push(t0.elapsed().as_nanos() as f64);
    }
    ns.sort_by(f64::total_cmp);
    let med = ns[n / 2];
    let p99 = ns[n * 99 / 100];
    let mean = ns.iter().sum::<f64>() / n as f64;
    println!("physics step (1 ms, full 14-DOF model, {name}): median {:.2} us, p99 {:.2} us, mean {:.2} us, real-time factor {:.0}x (at the median)", med / 1e3, p99 / 1e3, mean / 1e3, 1e6 / med);
}

fn bench(c: &mut Criterion) {
    percentiles("flat road", &FlatRoad);
    let track = rigsim_track::Track::load(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tracks/straight.toml"),
    )
    .unwrap();
    percentiles(
        "straight.toml track road",
        &TrackRoad::new(&track, Anchor::grid(&track)),
    );
    let mut m = model();
    let mut k = 0usize;
    c.bench_function("model_step_1ms", |b| {
        b.iter(|| {
            k += 1;
            m.step(black_box(&inputs(k)));
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
