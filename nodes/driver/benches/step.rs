//! Cost of one driver tick on the default circuit (printed by criterion).
use criterion::{criterion_group, criterion_main, Criterion};
use rigsim_driver::{Driver, DriverMode, DriverObservation, DriverParams};
use rigsim_track::Track;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tracks/default.toml");
    let track = Track::load(path).expect("default track");
    let mut driver = Driver::new(DriverParams::default(), DriverMode::Lap, &track).unwrap();
    // A car moving along the centreline 1 m left of it at 50 m/s, one tick per iteration.
    let mut s = 0.0;
    let mut t = 0.0;
    c.bench_function("Driver::step (lap mode, tracking)", |b| {
        b.iter(|| {
            s = (s + 0.05) % track.length_m();
            t += 0.001;
            let (x, y, h) = track.point_at(s, 1.0);
            let obs = DriverObservation {
                x_m: x,
                y_m: y,
                yaw_rad: h,
                speed_mps: 50.0,
                gear: 5,
                engine_rpm: 6500.0,
                time_s: t,
                ..DriverObservation::default()
            };
            black_box(driver.step(&obs, &track))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
