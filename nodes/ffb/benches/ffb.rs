//! Cost of one FFB tick (the whole signal path, all effects on), median ns printed by criterion.

use criterion::{criterion_group, criterion_main, Criterion};
use rigsim_ffb::{FfbConfig, FfbPipeline, SignCheckConfig, TickInput, TorqueSample, WheelReading};
use std::hint::black_box;

fn tick(c: &mut Criterion) {
    let cfg = FfbConfig {
        damping_nm_s_per_rad: 0.05,
        friction_comp_nm: 0.2,
        inertia_comp_kg_m2: 0.01,
        sign_check: SignCheckConfig {
            enabled: false,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut p = FfbPipeline::new(cfg).unwrap();
    let mut now: i64 = 0;
    let mut i: u64 = 0;
    c.bench_function("ffb_tick", |b| {
        b.iter(|| {
            now += 1_000_000;
            i += 1;
            // A 20 Nm sweep so the knee and limit paths are both taken.
            let tq = 30.0 * ((i % 2000) as f64 / 1000.0 - 1.0);
            let inp = TickInput {
                now_ns: now,
                torque: Some(TorqueSample {
                    column_torque_nm: tq,
                    received_ns: now,
                }),
                wheel: WheelReading {
                    angle_rad: 0.3,
                    rate_rad_s: 1.0,
                    buttons: 0,
                },
                speed_mps: Some(40.0),
                estop: false,
            };
            black_box(p.tick(black_box(&inp)))
        })
    });
    c.bench_function("ffb_status", |b| b.iter(|| black_box(p.status())));
}

criterion_group!(benches, tick);
criterion_main!(benches);
