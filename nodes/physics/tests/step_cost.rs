//! Cost of one 1 ms model step, for comparing model changes on this machine without a release
//! build: `cargo test --workspace --test step_cost -- --ignored --nocapture` prints the median
//! and p99 of 20 000 individually timed steps of the bench's weave at 210 km/h (benches/step.rs
//! is the release-profile figure). Nothing about time is asserted (shared, noisy machine); the
//! test only checks that the timed run stayed a car driving (finite, on its wheels, at speed).
use rigsim_physics::rt::road::{Anchor, TrackRoad};
use rigsim_physics::{FlatRoad, Inputs, Model, Road, Setup};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

#[test]
#[ignore = "timing figure, run on demand"]
fn step_cost_median() {
    timed("flat road", &FlatRoad);
    let track = rigsim_track::Track::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tracks/straight.toml"),
    )
    .unwrap();
    timed(
        "straight.toml track road",
        &TrackRoad::new(&track, Anchor::grid(&track)),
    );
}

fn timed(name: &str, road: &dyn Road) {
    let setup =
        Setup::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312")).unwrap();
    let mut m = Model::new(setup).unwrap();
    m.reset_at(210.0 / 3.6, 5);
    // The bench's inputs: 0.15 rad weave at 0.5 Hz, 70 % throttle.
    let inputs = |k: usize| {
        Inputs::closed(
            0.15 * (std::f64::consts::PI * k as f64 * 1e-3).sin(),
            0.7,
            0.0,
        )
    };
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
    println!(
        "model step on the {name} (dev profile): median {:.2} us, p99 {:.2} us over {n} steps",
        ns[n / 2] / 1e3,
        ns[n * 99 / 100] / 1e3
    );
    let s = m.state();
    assert!(s.speed.is_finite() && s.speed > 30.0, "speed {}", s.speed);
    assert!(
        s.corners.iter().all(|c| c.fz.is_finite() && c.fz > 0.0),
        "{:?}",
        s.corners
    );
}
