//! Cost of the per-contact-point queries on the default circuit (printed by criterion).
use criterion::{criterion_group, criterion_main, Criterion};
use rigsim_track::Track;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../tracks/default.toml");
    let track = Track::load(path).expect("default track");
    let l = track.length_m();
    // Points along the lap, 3 m left of the centreline.
    let pts: Vec<(f64, f64, f64)> = (0..1000)
        .map(|i| {
            let s = l * i as f64 / 1000.0;
            let (x, y, _) = track.point_at(s, 3.0);
            (s, x, y)
        })
        .collect();
    c.bench_function("road_at_hinted (tracking)", |b| {
        let mut k = 0;
        b.iter(|| {
            let (s, x, y) = pts[k % pts.len()];
            k += 1;
            black_box(track.road_at_hinted(x, y, Some(s - 0.05)))
        })
    });
    c.bench_function("project (tracking)", |b| {
        let mut k = 0;
        b.iter(|| {
            let (s, x, y) = pts[k % pts.len()];
            k += 1;
            black_box(track.project(x, y, Some(s - 0.05)))
        })
    });
    let positions: Vec<_> = pts
        .iter()
        .map(|&(s, x, y)| track.project(x, y, Some(s)))
        .collect();
    c.bench_function("road_at_position (height, normal, kerbs, roughness)", |b| {
        let mut k = 0;
        b.iter(|| {
            k += 1;
            black_box(track.road_at_position(&positions[k % positions.len()]))
        })
    });
    c.bench_function("road_at (cold, grid)", |b| {
        let mut k = 0;
        b.iter(|| {
            let (_, x, y) = pts[k % pts.len()];
            k += 1;
            black_box(track.road_at(x, y))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
