//! The measurement chain (issue 17 §7), each stage against a hand calculation.

use rigsim_physics::measurement::{MeasurementOptions, Sensor, SensorSpec};
use std::f64::consts::PI;

const DT: f64 = 1e-3;

fn run(spec: SensorSpec, xs: &[f64], seed: u64) -> Vec<f64> {
    let mut s = Sensor::new(spec, DT, seed);
    xs.iter().map(|&x| s.step(x)).collect()
}

/// Least-squares amplitude of a sine of `f` Hz in (t, y) samples: fits a·sin + b·cos + c.
fn amplitude(ts: &[f64], ys: &[f64], f: f64) -> f64 {
    // normal equations of the 3-parameter fit, solved by Cramer's rule
    let w = 2.0 * PI * f;
    let mut m = [[0.0; 3]; 3];
    let mut r = [0.0; 3];
    for (&t, &y) in ts.iter().zip(ys) {
        let b = [(w * t).sin(), (w * t).cos(), 1.0];
        for i in 0..3 {
            r[i] += b[i] * y;
            for j in 0..3 {
                m[i][j] += b[i] * b[j];
            }
        }
    }
    let det = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det(m);
    let mut sol = [0.0; 2];
    for (k, s) in sol.iter_mut().enumerate() {
        let mut mk = m;
        for i in 0..3 {
            mk[i][k] = r[i];
        }
        *s = det(mk) / d;
    }
    sol[0].hypot(sol[1])
}

#[test]
fn the_ideal_sensor_passes_values_bit_for_bit() {
    let xs: Vec<f64> = (0..500)
        .map(|k| (k as f64 * 0.37).sin() * 1e3 + 1e-7)
        .collect();
    assert_eq!(run(SensorSpec::IDEAL, &xs, 1), xs);
}

#[test]
fn gain_and_offset() {
    let spec = SensorSpec {
        gain: 2.0,
        offset: 0.5,
        ..SensorSpec::IDEAL
    };
    let ys = run(spec, &[0.0, 1.0, -3.0], 0);
    assert_eq!(ys, vec![0.5, 2.5, -5.5]); // 2·x + 0.5 by hand
}

/// A delay of 2.5 samples on a ramp x_k = k gives y_k = k − 2.5 once the history is full (the
/// first sample primes the history, so the first outputs read x_0 = 0).
#[test]
fn fractional_pure_delay() {
    let spec = SensorSpec {
        delay_s: 2.5 * DT,
        ..SensorSpec::IDEAL
    };
    let xs: Vec<f64> = (0..20).map(|k| k as f64).collect();
    let ys = run(spec, &xs, 0);
    // k is the sample number in the expected value as well as the index
    #[allow(clippy::needless_range_loop)]
    for k in 3..20 {
        assert!((ys[k] - (k as f64 - 2.5)).abs() < 1e-12, "k={k}: {}", ys[k]);
    }
    assert_eq!(ys[0], 0.0);
}

/// First-order lag τ = 50 ms on a unit step at sample 1: y_n = 1 − e^(−n·dt/τ) exactly for the
/// exact discretisation; at n = 50 (t = τ) that is 1 − 1/e = 0.6321.
#[test]
fn first_order_lag_follows_the_exponential() {
    let spec = SensorSpec {
        lag_s: 0.050,
        ..SensorSpec::IDEAL
    };
    let mut xs = vec![1.0; 301];
    xs[0] = 0.0;
    let ys = run(spec, &xs, 0);
    for n in [1usize, 10, 50, 150, 300] {
        let want = 1.0 - (-(n as f64) * DT / 0.050).exp();
        assert!((ys[n] - want).abs() < 1e-12, "n={n}: {} vs {want}", ys[n]);
    }
    assert!((ys[50] - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
}

/// Sampling at 100 Hz from 1 kHz input: the value changes only at every 10th input (the
/// sample instants k/100 s) and is held in between.
#[test]
fn sample_rate_holds_between_samples() {
    let spec = SensorSpec {
        sample_hz: Some(100.0),
        ..SensorSpec::IDEAL
    };
    let xs: Vec<f64> = (0..1000).map(|k| k as f64 * 1e-3).collect();
    let ys = run(spec, &xs, 0);
    for k in 1..1000 {
        if k % 10 != 0 {
            assert_eq!(ys[k], ys[k - 1], "changed between samples at {k}");
        } else {
            assert_ne!(ys[k], ys[k - 1], "no new sample at {k}");
        }
    }
}

/// The anti-alias filter (2nd-order Butterworth at 0.25 × 100 Hz = 25 Hz, bilinear with its
/// cut-off exact) has |H(f)| = 1 / sqrt(1 + (tan(π f/fs) / tan(π fc/fs))⁴) at the 1 kHz input
/// rate fs: 0.98752 at 10 Hz and 0.07319 at 90 Hz (hand-calculated). A 90 Hz sine sampled at
/// 100 Hz aliases to 10 Hz: the filter cuts it to 7.3 % of its amplitude.
#[test]
fn anti_alias_filter_and_sampling() {
    let spec = SensorSpec {
        sample_hz: Some(100.0),
        ..SensorSpec::IDEAL
    };
    for (f, want) in [(10.0, 0.98752), (90.0, 0.07319)] {
        let n = 4000;
        let xs: Vec<f64> = (0..n)
            .map(|k| (2.0 * PI * f * k as f64 * DT).sin())
            .collect();
        let ys = run(spec, &xs, 0);
        // the new samples of the last 2 s (the filter settled), at their own instants
        let (mut ts, mut vs) = (Vec::new(), Vec::new());
        for k in (2000..n).step_by(10) {
            ts.push(k as f64 * DT);
            vs.push(ys[k]);
        }
        let seen = if f > 50.0 { 100.0 - f } else { f }; // the alias frequency
        let a = amplitude(&ts, &vs, seen);
        assert!(
            (a / want - 1.0).abs() < 0.02,
            "{f} Hz: amplitude {a}, expected {want}"
        );
    }
}

/// White noise: standard deviation as given (within 1.5 % over 40 000 samples: the sample sd's
/// relative standard error is 1/sqrt(2n) = 0.35 %), zero mean, repeatable by seed.
#[test]
fn noise_is_white_seeded_and_of_the_given_size() {
    let spec = SensorSpec {
        noise_sd: 0.5,
        ..SensorSpec::IDEAL
    };
    let xs = vec![3.0; 40_000];
    let a = run(spec, &xs, 7);
    assert_eq!(a, run(spec, &xs, 7), "same seed, same noise");
    assert_ne!(a, run(spec, &xs, 8), "another seed, other noise");
    let n = a.len() as f64;
    let mean = a.iter().sum::<f64>() / n;
    let sd = (a.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    assert!((mean - 3.0).abs() < 0.02, "mean {mean}");
    assert!((sd / 0.5 - 1.0).abs() < 0.015, "sd {sd}");
    // lag-1 autocorrelation of white noise: within ±3/sqrt(n) = ±0.015
    let r1 = a
        .windows(2)
        .map(|w| (w[0] - mean) * (w[1] - mean))
        .sum::<f64>()
        / ((n - 1.0) * sd * sd);
    assert!(r1.abs() < 0.015, "lag-1 autocorrelation {r1}");
}

#[test]
fn clip_and_quantisation() {
    let clip = SensorSpec {
        clip: Some(2.0),
        ..SensorSpec::IDEAL
    };
    assert_eq!(run(clip, &[1.5, 2.5, -7.0], 0), vec![1.5, 2.0, -2.0]);
    let q = SensorSpec {
        quantum: 0.1,
        ..SensorSpec::IDEAL
    };
    let ys = run(q, &[0.26, 0.24, -0.26, 1.0], 0);
    let want = [0.3, 0.2, -0.3, 1.0];
    for (y, w) in ys.iter().zip(want) {
        assert!((y - w).abs() < 1e-12, "{y} vs {w}");
    }
}

fn options_from(text: &str) -> Result<MeasurementOptions, String> {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("options.toml");
    std::fs::write(&p, text).unwrap();
    MeasurementOptions::load(&p).map_err(|e| e.to_string())
}

/// Options are read with units and converted to the channel's CSV unit (g, deg, ...): an ay
/// offset of 0.980665 m/s² is 0.1 g, a steer-angle offset of 0.01 rad is 0.5730°.
#[test]
fn options_file_units_and_errors() {
    let o = options_from(
        r#"
[measurement.ay]
offset = { value = 0.980665, unit = "m/s^2", source = "test" }
delay = { value = 20, unit = "ms", source = "test" }
sample_rate = { value = 100, unit = "Hz", source = "test" }
[measurement.steer_angle]
offset = { value = 0.01, unit = "rad", source = "test" }
clip = { value = 90, unit = "deg", source = "test" }
"#,
    )
    .unwrap();
    let ay = o.get("ay");
    assert!((ay.offset - 0.1).abs() < 1e-12);
    assert!((ay.delay_s - 0.020).abs() < 1e-15);
    assert_eq!(ay.sample_hz, Some(100.0));
    let sa = o.get("steer_angle");
    assert!((sa.offset - 0.01f64.to_degrees()).abs() < 1e-12);
    assert!((sa.clip.unwrap() - 90.0).abs() < 1e-12);
    assert!(o.get("yaw_rate").is_ideal());

    let e = options_from(
        "[measurement.lateral_g]\ngain = { value = 1, unit = \"1\", source = \"x\" }\n",
    )
    .unwrap_err();
    assert!(
        e.contains("measurement.lateral_g") && e.contains("not a measured channel"),
        "{e}"
    );
    let e =
        options_from("[measurement.ay]\noffset = { value = 1, unit = \"deg\", source = \"x\" }\n")
            .unwrap_err();
    assert!(
        e.contains("measurement.ay.offset") && e.contains("deg"),
        "{e}"
    );
}
