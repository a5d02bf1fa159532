//! The comparison finds disagreements made by hand (issue 18 §6): an offset on one channel, a
//! gain on another, a delay on a third, each with the right signature on the right channel and
//! the right size (±10 %), and nothing large elsewhere.

use rigsim_gap::compare::{compare, CompareOptions, SignatureKind};
use rigsim_gap::segment::{segment, SegmentOptions};
use rigsim_physics::channels::Channels;
use rigsim_physics::manoeuvre::{run, Manoeuvre, RunSpec};
use rigsim_physics::{Model, Setup};
use std::path::Path;

mod common;

fn session() -> Channels {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles/f312");
    let mut m = Model::new(Setup::load(&dir).unwrap()).unwrap();
    run(
        &mut m,
        &RunSpec {
            manoeuvre: Manoeuvre::Weave {
                amplitude_deg: 15.0,
                freq_hz: 0.5,
            },
            speed_kmh: 150.0,
            duration_s: 24.0,
            log_hz: 100.0,
        },
    )
}

#[test]
fn offset_gain_and_delay_made_by_hand_are_found() {
    let sim = session();
    // yaw rate + 2 deg/s; ay × 1.1; steer torque 50 ms late (5 samples at 100 Hz)
    let m = common::with(&sim, "yaw_rate", |c| c.iter().map(|v| v + 2.0).collect());
    let m = common::with(&m, "ay", |c| c.iter().map(|v| v * 1.1).collect());
    let m = common::with(&m, "steer_torque", |c| {
        (0..c.len()).map(|k| c[k.saturating_sub(5)]).collect()
    });
    let segs = segment(&m, &SegmentOptions::default()).unwrap();
    let cmp = compare(&m, &sim, &segs, &CompareOptions::default());
    for s in &cmp.signatures {
        eprintln!(
            "{:14} {:18} {:?} size {:.4} value {:.5}",
            s.channel, s.class, s.kind, s.size, s.value
        );
    }
    // the largest signature of each changed channel is the one made, of the right size
    let top = |c: &str| {
        cmp.signatures
            .iter()
            .find(|s| s.channel == c)
            .unwrap_or_else(|| panic!("no signature on {c}"))
    };
    let y = top("yaw_rate");
    assert_eq!(y.kind, SignatureKind::Offset);
    assert!((y.value / 2.0 - 1.0).abs() < 0.1, "{y:?}");
    let a = top("ay");
    assert_eq!(a.kind, SignatureKind::Gain);
    assert!((a.value / 0.1 - 1.0).abs() < 0.1, "{a:?}");
    let t = top("steer_torque");
    assert_eq!(t.kind, SignatureKind::Lag);
    assert!((t.value / 0.05 - 1.0).abs() < 0.1, "{t:?}");
    // nothing on the channels left alone
    for s in &cmp.signatures {
        assert!(
            ["yaw_rate", "ay", "steer_torque"].contains(&s.channel.as_str()),
            "unexpected {s:?}"
        );
    }
}

#[test]
fn a_session_against_itself_has_no_disagreement() {
    let sim = session();
    let segs = segment(&sim, &SegmentOptions::default()).unwrap();
    let cmp = compare(&sim, &sim, &segs, &CompareOptions::default());
    assert!(cmp.signatures.is_empty(), "{:?}", cmp.signatures);
    for seg in &cmp.segments {
        for (c, st) in &seg.channels {
            assert_eq!(st.rms_error, 0.0, "{c}");
            assert!(
                (st.gain - 1.0).abs() < 1e-9 || st.samples < 3,
                "{c}: {}",
                st.gain
            );
        }
    }
}

/// Wheel-speed sensor noise made by hand: a fixed linear congruential sequence, uniform in
/// ±`amp` (standard deviation amp/√3).
fn noise(n: usize, seed: u64, amp: f64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            amp * (2.0 * ((s >> 11) as f64 / (1u64 << 53) as f64) - 1.0)
        })
        .collect()
}

#[test]
fn a_steer_torque_gain_outranks_wheel_speed_noise_and_offsets() {
    let sim = session();
    // Measured: steer torque × 1.2 (the hidden gain), and every wheel speed with a rolling-radius
    // offset of 0.3 % (0.45 km/h at 150 km/h) and ±0.5 km/h of sensor noise.
    let mut m = common::with(&sim, "steer_torque", |c| {
        c.iter().map(|v| 1.2 * v).collect()
    });
    for (i, w) in [
        "wheel_speed_fl",
        "wheel_speed_fr",
        "wheel_speed_rl",
        "wheel_speed_rr",
    ]
    .iter()
    .enumerate()
    {
        m = common::with(&m, w, |c| {
            let e = noise(c.len(), 17 + i as u64, 0.5);
            c.iter()
                .zip(e)
                .map(|(v, e)| v + 0.003 * 150.0 + e)
                .collect()
        });
        // The premise: at a steady 150 km/h a wheel speed hardly moves about its mean, so
        // without a floor the offset would be divided by less than 5 km/h.
        let col = m.column(w).unwrap();
        assert!(rigsim_gap::compare::scale_of(col) < 5.0, "{w}");
    }
    let segs = segment(&m, &SegmentOptions::default()).unwrap();
    let cmp = compare(&m, &sim, &segs, &CompareOptions::default());
    // Sizes by hand: the gain's is |1.2 − 1|·RMS(sim)/RMS(measured) = 0.2/1.2 = 0.167; a wheel
    // speed offset's is 0.45 km/h / 5 km/h (the floor) = 0.09.
    let top = &cmp.signatures[0];
    assert_eq!(
        (top.channel.as_str(), top.kind),
        ("steer_torque", SignatureKind::Gain),
        "{:?}",
        cmp.signatures
    );
    assert!((top.value / 0.2 - 1.0).abs() < 0.1, "{top:?}");
    assert!((top.size / (0.2 / 1.2) - 1.0).abs() < 0.1, "{top:?}");
    let wheel = cmp
        .signatures
        .iter()
        .find(|s| s.channel.starts_with("wheel_speed"))
        .expect("the wheel-speed offsets are still reported");
    assert_eq!(wheel.kind, SignatureKind::Offset);
    // its estimate is the 0.45 km/h plus the mean of the noise over the class's n samples,
    // whose standard deviation is (0.5/√3)/√n km/h: within 4 of those
    let n = cmp
        .classes
        .iter()
        .find(|(c, ch, _)| c == wheel.class && *ch == wheel.channel)
        .map(|(_, _, st)| st.samples)
        .unwrap();
    let sigma = 0.5 / 3f64.sqrt() / (n as f64).sqrt();
    assert!((wheel.value - 0.45).abs() < 4.0 * sigma, "{wheel:?}, n {n}");
    assert!(
        (wheel.size - wheel.value / 5.0).abs() < 1e-9,
        "divided by the floor: {wheel:?}"
    );
}

#[test]
fn scales_have_floors_in_the_channel_unit() {
    use rigsim_gap::compare::channel_scale;
    // a constant 150 km/h wheel speed: RMS about the mean 0, so the 5 km/h floor
    assert_eq!(channel_scale("wheel_speed_fl", &[150.0; 100]), 5.0);
    // a ±10 Nm sine (RMS 10/√2 = 7.07 Nm) is above the 1 Nm floor and keeps its RMS
    let s: Vec<f64> = (0..1000)
        .map(|k| 10.0 * (2.0 * std::f64::consts::PI * k as f64 / 100.0).sin())
        .collect();
    assert!((channel_scale("steer_torque", &s) - 10.0 / 2f64.sqrt()).abs() < 1e-9);
    // 0.01 g of lateral acceleration noise is below the 0.05 g floor
    assert_eq!(channel_scale("ay", &noise(500, 3, 0.01)), 0.05);
}

#[test]
fn steering_metrics_per_class_side_by_side() {
    let sim = session();
    // The robust fit is equivariant: scaling y by 1.2 scales its residuals and their MAD alike,
    // so the bisquare weights and hence the samples' weights are the same, and the gradient
    // and offset scale by 1.2 exactly.
    let m = common::with(&sim, "steer_torque", |c| {
        c.iter().map(|v| 1.2 * v).collect()
    });
    let segs = segment(&m, &SegmentOptions::default()).unwrap();
    let cmp = compare(&m, &sim, &segs, &CompareOptions::default());
    let weave = cmp
        .steering
        .iter()
        .find(|c| c.class == "weave")
        .expect("the weave class has steering metrics");
    let (ms, ss) = (weave.measured.unwrap(), weave.simulated.unwrap());
    let (tm, ts) = (ms.steering_torque_gradient, ss.steering_torque_gradient);
    assert!(ts.gradient > 0.0, "{ts:?}");
    assert!(
        (tm.gradient / ts.gradient - 1.2).abs() < 1e-6,
        "{tm:?} {ts:?}"
    );
    // the steering angle is the same on both sides: the same sensitivity
    let (am, as_) = (ms.steering_sensitivity, ss.steering_sensitivity);
    assert!((am.gradient - as_.gradient).abs() < 1e-9 * as_.gradient.abs());
    // straights have no steering metrics
    assert!(cmp.steering.iter().all(|c| c.class != "straight"));
    // and they are in summary.json's comparison
    let json = serde_json::to_value(&cmp).unwrap();
    assert!(json["steering"][0]["measured"]["steering_torque_gradient"]["gradient"].is_f64());
}
