//! Speed of the K&C lookup (real-time path), one linkage solve, and the whole table build.
//! `cargo bench -p rigsim-vehicle` prints the figures.

use criterion::{criterion_group, criterion_main, Criterion};
use rigsim_vehicle::{Corner, CornerPose, Vehicle};
use std::hint::black_box;
use std::path::Path;

fn benches(c: &mut Criterion) {
    let v = Vehicle::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../vehicles/f312"))
        .unwrap();
    let tables = v.build_kc_tables().unwrap();
    c.bench_function("corner_kc lookup (4 corners)", |b| {
        b.iter(|| {
            for corner in Corner::ALL {
                black_box(tables.corner_kc(corner, black_box(0.0123), black_box(-0.0071)));
            }
        })
    });
    let g = v.corner_geometry(Corner::FL);
    c.bench_function(
        "solve FL linkage from design pose (12 mm bump, 7 mm rack)",
        |b| {
            b.iter(|| {
                black_box(
                    g.solve(black_box(0.012), black_box(0.007), &CornerPose::design())
                        .unwrap(),
                )
            })
        },
    );
    c.bench_function("build K&C tables (4 corners)", |b| {
        b.iter(|| black_box(v.build_kc_tables().unwrap()))
    });
}

criterion_group!(kinematics, benches);
criterion_main!(kinematics);
