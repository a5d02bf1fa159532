//! The steering-wheel angle as the physics node really gets it: the newest sample of a wheel that
//! publishes on its own 1 kHz clock, taken once per physics tick on another 1 kHz clock, after a
//! varying transport delay. Samples are then taken twice or skipped now and then. The rigid
//! column's inertia torque J·θ̈ needs the wheel's acceleration; this checks that
//! [`ColumnKinematics`] keeps it to what the wheel really does plus a bounded, small error, where
//! the raw second difference of the samples turns each repeat/skip into tens of N·m.

use rigsim_physics::steering::ColumnKinematics;
use rigsim_physics::Setup;
use std::f64::consts::TAU;
use std::path::Path;

const DT: f64 = 1e-3;

/// A driver's steering: θ = A(1 − cos ωt), from rest; 0.3 rad at 0.8 Hz (peak rate 1.5 rad/s,
/// peak acceleration ω²A = 7.6 rad/s²).
const A_RAD: f64 = 0.3;
const F_HZ: f64 = 0.8;

fn angle(t: f64) -> f64 {
    A_RAD * (1.0 - (TAU * F_HZ * t).cos())
}

/// The angle the physics tick k (at k·DT) sees: the newest wheel sample published at
/// j·period + phase that has arrived after a transport delay of 0.1..0.6 ms (xorshift, seeded).
/// The wheel's clock runs 0.2 % slow, so the two clocks slide past each other every 0.5 s.
fn bus_sampled(ticks: usize) -> Vec<f64> {
    let period = DT * 1.002;
    let phase = 0.37e-3;
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    // Arrival time of each wheel sample.
    let n = ticks + 10;
    let arrivals: Vec<(f64, f64)> = (0..n)
        .map(|j| {
            let sent = phase + j as f64 * period;
            (sent + 0.1e-3 + 0.5e-3 * rnd(), angle(sent))
        })
        .collect();
    let mut newest = 0.0;
    let mut next = 0;
    let mut out = Vec::with_capacity(ticks);
    for k in 0..ticks {
        let now = k as f64 * DT;
        // The newest sample arrived by now (delays vary by less than a period: no overtaking).
        while next < n && arrivals[next].0 <= now {
            newest = arrivals[next].1;
            next += 1;
        }
        out.push(newest);
    }
    out
}

/// Sum of |acceleration output| of the filter for a unit impulse of angle: the largest
/// acceleration any angle error of size 1 rad (of any shape) can cause (triangle inequality).
fn impulse_gain(filter_hz: f64) -> f64 {
    let mut k = ColumnKinematics::new(filter_hz);
    k.update(0.0, DT); // the first angle only sets the filter
    let mut sum = k.update(1.0, DT).1.abs();
    for _ in 0..5000 {
        sum += k.update(0.0, DT).1.abs();
    }
    sum
}

#[test]
fn bus_sampled_wheel_angle_gives_a_bounded_column_inertia_torque() {
    let setup =
        Setup::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312")).unwrap();
    let j = setup.options.steering.column_inertia;
    let filter_hz = setup.options.steering.column_filter_hz;
    assert!(j > 0.0, "the F312 column has inertia (options.toml)");
    let ticks = 4000;
    let sampled = bus_sampled(ticks);

    // Raw: the second difference the rigid column used before the filter.
    let mut raw_peak = 0.0f64;
    for w in sampled.windows(3) {
        raw_peak = raw_peak.max(((w[2] - 2.0 * w[1] + w[0]) / (DT * DT)).abs());
    }

    // Filtered, and the error of the sampled angle against the smooth one delayed by the mean
    // sampling delay (half a wheel period + the mean 0.35 ms transport).
    let mut kin = ColumnKinematics::new(filter_hz);
    let mut filt_peak = 0.0f64;
    let mut err_max = 0.0f64;
    for (k, &s) in sampled.iter().enumerate() {
        let (_, acc) = kin.update(s, DT);
        filt_peak = filt_peak.max(acc.abs());
        let t = k as f64 * DT;
        err_max = err_max.max((s - angle(t - 0.5 * DT - 0.35e-3)).abs());
    }
    let w = TAU * F_HZ;
    let true_peak = w * w * A_RAD;
    // Linearity: filter(sampled) = filter(smooth, delayed) + filter(error). The first part's
    // acceleration is the smooth one through a low-pass with a non-negative impulse response of
    // unit area, so at most ω²A; the second at most impulse_gain × max|error|.
    let bound = true_peak + impulse_gain(filter_hz) * err_max;
    eprintln!(
        "J = {j} kg m²: true peak J·θ̈ {:.3} N·m; raw second difference {:.1} N·m; filtered {:.3} N·m (bound {:.3}); max sampling error {:.2} mrad",
        j * true_peak,
        j * raw_peak,
        j * filt_peak,
        j * bound,
        err_max * 1e3
    );
    assert!(
        filt_peak <= bound,
        "filtered {filt_peak} rad/s² above the bound {bound}"
    );
    // The error is what two 1 kHz clocks make: the sample used is 0.1 to 1.6 ms old, never more
    // than 1 ms off the mean 0.85 ms, so at most 1 ms of motion at the peak rate ωA.
    assert!(err_max <= 1e-3 * w * A_RAD, "sampling error {err_max} rad");
    // And the reason for the filter: raw differences of the same samples are an order of
    // magnitude beyond both the true acceleration and the filtered one.
    assert!(
        raw_peak > 10.0 * filt_peak,
        "raw {raw_peak} vs filtered {filt_peak}"
    );
}
