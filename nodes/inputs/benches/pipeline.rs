//! Cost of one 1 kHz pedal tick: decode a BU0836-style report, then calibrate/filter/convert.
//! `cargo bench -p rigsim-inputs` prints the figures (budget: a small fraction of 1 ms).

use criterion::{criterion_group, criterion_main, Criterion};
use rigsim_inputs::hid::hex::parse_hex;
use rigsim_inputs::hid::{FieldMap, RawInputs, ReportDescriptor};
use rigsim_inputs::{Binding, Calibration, PedalProcessor};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let desc = parse_hex(include_str!("../tests/data/bu0836-joystick.desc.hex")).unwrap();
    let map = FieldMap::from_descriptor(&ReportDescriptor::parse(&desc).unwrap());
    let cal = Calibration::default();
    let binding = Binding::new(&cal, &map).unwrap();
    let mut report = [0u8; 20];
    report[0..2].copy_from_slice(&2048u16.to_le_bytes());
    report[2..4].copy_from_slice(&2253u16.to_le_bytes());
    c.bench_function("parse BU0836 descriptor", |b| {
        b.iter(|| ReportDescriptor::parse(black_box(&desc)).unwrap())
    });
    let mut raw = RawInputs::default();
    c.bench_function("decode one report", |b| {
        b.iter(|| map.decode_into(black_box(&report), &mut raw).unwrap())
    });
    let mut p = PedalProcessor::new(&cal, 1e-3);
    let mut t = 0i64;
    c.bench_function("decode + process one tick", |b| {
        b.iter(|| {
            map.decode_into(black_box(&report), &mut raw).unwrap();
            let r = binding.reading(&raw);
            t += 1_000_000;
            black_box(p.step(t, r.as_ref()))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
