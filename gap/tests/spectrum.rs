//! Coherence, phase and gain per band (issue 18 §4) against numbers worked out by hand, and the
//! frequency-dependent phase signature.
//!
//! The test signals are sums of tones on the 0.5 Hz bin grid of the 2 s Welch window (3.0 Hz
//! and 5.5 Hz): a Hann-windowed tone on a bin has power in that bin and its two neighbours only,
//! so the 3 Hz tone stays in the 1.75–3.75 Hz band and the 5.5 Hz one in the 3.75–7.75 Hz band,
//! and every bin of a band carries the phase of that band's one tone.

use rigsim_gap::compare::{compare, phase_residual, CompareOptions, Comparison, SignatureKind};
use rigsim_gap::segment::{Kind, Segment};
use rigsim_gap::spectrum::{cross_spectrum, delayed};
use rigsim_physics::channels::Channels;
use std::f64::consts::PI;

const DT: f64 = 0.01;
const TONES_HZ: [f64; 2] = [3.0, 5.5];

/// Σ a·sin(2π f t + φ(f)) over the tones, with per-tone amplitude factor and phase [rad].
fn tones(n: usize, amp: f64, response: impl Fn(f64) -> (f64, f64)) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let t = k as f64 * DT;
            TONES_HZ
                .iter()
                .map(|&f| {
                    let (g, phi) = response(f);
                    amp * g * (2.0 * PI * f * t + phi).sin()
                })
                .sum()
        })
        .collect()
}

#[test]
fn a_pure_gain_has_coherence_one_zero_phase_and_that_gain() {
    // 8 s at 100 Hz: 7 windows of 2 s with 50 % overlap
    let x = tones(800, 1.0, |_| (1.0, 0.0));
    let y: Vec<f64> = x.iter().map(|v| 1.5 * v).collect();
    let bands = cross_spectrum(&x, &y, DT)
        .expect("8 s is long enough")
        .bands();
    // the two tones' bands; y = 1.5·x in every bin, so |Pxy|² = Pxx·Pyy (coherence 1),
    // arg Pxy = 0 and |Pxy|/Pxx = 1.5 exactly
    assert_eq!(bands.len(), 2, "{bands:?}");
    for (b, f) in bands.iter().zip(TONES_HZ) {
        assert!(b.f_lo_hz <= f && f < b.f_hi_hz, "{b:?}");
        // the power-weighted frequency of a tone and its two equal neighbours is the tone's
        assert!((b.f_hz - f).abs() < 1e-9, "{b:?}");
        assert!((b.coherence - 1.0).abs() < 1e-9, "{b:?}");
        assert!(b.phase_deg.abs() < 1e-9, "{b:?}");
        assert!((b.gain - 1.5).abs() < 1e-9, "{b:?}");
        // equal amplitudes: half the power each
        assert!((b.power_share - 0.5).abs() < 1e-6, "{b:?}");
    }
}

#[test]
fn a_delay_has_phase_minus_360_f_tau() {
    // y(t) = x(t − τ), τ = 50 ms, computed exactly (not by shifting samples)
    let tau = 0.05;
    let x = tones(800, 1.0, |_| (1.0, 0.0));
    let y = tones(800, 1.0, |f| (1.0, -2.0 * PI * f * tau));
    let bands = cross_spectrum(&x, &y, DT).unwrap().bands();
    assert_eq!(bands.len(), 2);
    for (b, f) in bands.iter().zip(TONES_HZ) {
        // −360°·f·τ: −54° at 3 Hz, −99° at 5.5 Hz
        let expect = -360.0 * f * tau;
        assert!(
            (b.phase_deg - expect).abs() < 1e-6,
            "{b:?} expected {expect}"
        );
        assert!((b.coherence - 1.0).abs() < 1e-9, "{b:?}");
        assert!((b.gain - 1.0).abs() < 1e-9, "{b:?}");
    }
    // a pure lag leaves no phase residual once the simulated side is delayed by it (5 samples;
    // only the first 5 samples, held at x[0] = 0 and under the Hann window's edge, differ)
    let bands = cross_spectrum(&delayed(&x, tau / DT), &y, DT)
        .unwrap()
        .bands();
    let (rel, worst) = phase_residual(&bands).unwrap();
    assert!(rel < 0.01 && worst.abs() < 0.5, "{rel} {worst}");
}

#[test]
fn a_delay_by_a_fraction_of_a_sample() {
    // x delayed by 2.5 samples at 100 Hz = 25 ms: phase −360°·f·0.025 = −27° at 3 Hz, −49.5° at
    // 5.5 Hz (at ½ sample linear interpolation's phase is exact)
    let x = tones(800, 1.0, |_| (1.0, 0.0));
    let bands = cross_spectrum(&x, &delayed(&x, 2.5), DT).unwrap().bands();
    for (b, expect) in bands.iter().zip([-27.0, -49.5]) {
        assert!(
            (b.phase_deg - expect).abs() < 0.3,
            "{b:?} expected {expect}"
        );
    }
}

/// A 0.5 Hz weave (the lowest bin of a 2 s window leaks a fifth of its power into the 1 Hz bin,
/// in the next band) delayed by 50 ms: still a lag and no phase signature.
#[test]
fn a_delayed_low_frequency_weave_has_no_phase_signature() {
    let n = 2000;
    let mk = |tau: f64| {
        let mut c = Channels::new(&[("t", "s"), ("speed", "km/h"), ("steer_torque", "Nm")]);
        for k in 0..n {
            let t = k as f64 * DT;
            c.push_row(&[t, 120.0, 8.0 * (2.0 * PI * 0.5 * (t - tau)).sin()]);
        }
        c
    };
    let (m, sim) = (mk(0.05), mk(0.0));
    let segs = vec![weave_segment(n)];
    let cmp = compare(&m, &sim, &segs, &CompareOptions::default());
    let (_, bands) = &cmp.segments[0].spectra[0];
    assert_eq!(
        bands.len(),
        2,
        "the tone's band and the leakage band: {bands:?}"
    );
    assert_eq!(
        cmp.signatures[0].kind,
        SignatureKind::Lag,
        "{:?}",
        cmp.signatures
    );
    assert_no_phase_signature(&cmp);
}

#[test]
fn a_short_segment_has_no_spectrum() {
    // 3.9 s < the 4 s minimum (three 2 s windows at 50 % overlap)
    let x = vec![0.0; 390];
    assert!(cross_spectrum(&x, &x, DT).is_none());
}

/// A session of `secs` at 100 Hz: constant speed, ay and steer torque both the simulated tones
/// (`sim`) or the measured response (`meas`), one weave segment over all of it.
fn pair(secs: f64, meas: impl Fn(f64) -> (f64, f64)) -> (Channels, Channels, Vec<Segment>) {
    let n = (secs / DT) as usize;
    let mk = |tq: Vec<f64>| {
        let mut c = Channels::new(&[("t", "s"), ("speed", "km/h"), ("steer_torque", "Nm")]);
        for (k, v) in tq.iter().enumerate() {
            c.push_row(&[k as f64 * DT, 120.0, *v]);
        }
        c
    };
    let sim = mk(tones(n, 5.0, |_| (1.0, 0.0)));
    let m = mk(tones(n, 5.0, meas));
    (m, sim, vec![weave_segment(n)])
}

fn assert_no_phase_signature(cmp: &Comparison) {
    assert!(
        !cmp.signatures
            .iter()
            .any(|s| s.kind == SignatureKind::Phase),
        "{:?}",
        cmp.signatures
    );
}

/// One weave segment over samples 0..n.
fn weave_segment(n: usize) -> Segment {
    Segment {
        number: 1,
        kind: Kind::Weave,
        first: 0,
        last: n - 1,
        start_s: 0.0,
        end_s: (n - 1) as f64 * DT,
        mean_speed_kmh: 120.0,
        min_speed_kmh: 120.0,
        peak_abs_ay_g: 1.0,
        radius_m: None,
        direction: None,
        lobes: 8,
    }
}

#[test]
fn a_pure_delay_is_a_lag_not_a_phase_signature() {
    let (m, sim, segs) = pair(10.0, |f| (1.0, -2.0 * PI * f * 0.05));
    let cmp = compare(&m, &sim, &segs, &CompareOptions::default());
    let top = &cmp.signatures[0];
    assert_eq!(
        (top.channel.as_str(), top.kind),
        ("steer_torque", SignatureKind::Lag)
    );
    assert!((top.value / 0.05 - 1.0).abs() < 0.1, "{top:?}");
    assert_no_phase_signature(&cmp);
    // the segment's spectrum is in the comparison: two bands at −54° and −99° (as above)
    let (_, bands) = &cmp.segments[0].spectra[0];
    assert!((bands[0].phase_deg + 54.0).abs() < 1e-6 && (bands[1].phase_deg + 99.0).abs() < 1e-6);
}

#[test]
fn a_first_order_lag_is_a_frequency_dependent_phase() {
    // measured = simulated through 1/(1 + sT), T = 80 ms: gain 1/√(1 + (2πfT)²), phase
    // −atan(2πfT) = −56.4° at 3 Hz and −70.1° at 5.5 Hz. A pure lag τ gives −1080°·τ and
    // −1980°·τ; the τ making both residuals equal and opposite is (56.4 + 70.1)/(1080 + 1980)
    // = 41.3 ms, where each is 11.8°: whatever lag the cross-correlation finds, one band's
    // residual is at least 11.8°.
    let tc = 0.08;
    let (m, sim, segs) = pair(10.0, |f| {
        let w = 2.0 * PI * f * tc;
        (1.0 / (1.0 + w * w).sqrt(), -w.atan())
    });
    let cmp = compare(&m, &sim, &segs, &CompareOptions::default());
    let phase = cmp
        .signatures
        .iter()
        .find(|s| s.kind == SignatureKind::Phase)
        .unwrap_or_else(|| panic!("no phase signature in {:?}", cmp.signatures));
    assert_eq!(phase.channel, "steer_torque");
    assert!(phase.value.abs() >= 11.8 - 0.1, "{phase:?}");
    let (_, bands) = &cmp.segments[0].spectra[0];
    let expect = [-(2.0 * PI * 3.0 * tc).atan(), -(2.0 * PI * 5.5 * tc).atan()];
    for (b, e) in bands.iter().zip(expect) {
        assert!(
            (b.phase_deg - e.to_degrees()).abs() < 1e-6,
            "{b:?} vs {}",
            e.to_degrees()
        );
    }
}
