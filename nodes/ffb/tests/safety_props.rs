//! Property tests of the safety promises: for ANY input sequence (NaN, ±Inf, huge spikes, random
//! values and random timing, including stalls of 10–500 ms) the output is finite and within the
//! limit, and a non-finite torque gives zero on that tick.

use proptest::prelude::*;
use rigsim_ffb::{
    FfbConfig, FfbPipeline, SignCheckConfig, SignCheckState, TickInput, TorqueSample, WheelReading,
};

fn wild_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -100.0..100.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => prop_oneof![Just(1e300), Just(-1e300), Just(f64::MAX), Just(f64::MIN), Just(1e6), Just(-1e6)],
        1 => any::<f64>(),
    ]
}

fn dt_ns() -> impl Strategy<Value = i64> {
    prop_oneof![
        8 => 900_000i64..1_100_000,          // nominal 1 ms with jitter
        1 => 0i64..100_000,                   // bursts
        1 => 10_000_000i64..500_000_000,      // VM stalls of 10–500 ms
        1 => -5_000_000i64..0,                // a clock that steps back
    ]
}

#[derive(Debug, Clone)]
struct Step {
    dt_ns: i64,
    torque: Option<f64>,
    sample_late_ns: i64,
    angle: f64,
    rate: f64,
    buttons: u32,
    speed: Option<f64>,
    estop: bool,
}

fn step() -> impl Strategy<Value = Step> {
    (
        dt_ns(),
        proptest::option::weighted(0.8, wild_f64()),
        0i64..50_000_000,
        wild_f64(),
        wild_f64(),
        any::<u32>(),
        proptest::option::of(wild_f64()),
        proptest::bool::weighted(0.05),
    )
        .prop_map(
            |(dt_ns, torque, sample_late_ns, angle, rate, buttons, speed, estop)| Step {
                dt_ns,
                torque,
                sample_late_ns,
                angle,
                rate,
                buttons,
                speed,
                estop,
            },
        )
}

fn config() -> impl Strategy<Value = FfbConfig> {
    (
        0.1..40.0f64,
        0.05..1.0f64,
        0.0..50.0f64,
        0.0..5.0f64,
        0.0..2.0f64,
        0.0..1.0f64,
        any::<bool>(),
        0.0..0.5f64,
    )
        .prop_map(
            |(limit, knee, gain, slew, damp, inertia, sign, minf)| FfbConfig {
                limit_nm: limit,
                knee_fraction: knee,
                gain,
                slew_nm_per_ms: slew,
                damping_nm_s_per_rad: damp,
                inertia_comp_kg_m2: inertia,
                friction_comp_nm: damp,
                min_force_nm: minf * limit,
                estop_button_mask: 0x8000_0000,
                fade_in_ms: 5.0,
                sign_check: SignCheckConfig {
                    enabled: sign,
                    torque_nm: limit * 0.1,
                    ..Default::default()
                },
                ..Default::default()
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn output_never_exceeds_limit(cfg in config(), steps in proptest::collection::vec(step(), 1..400)) {
        let limit = cfg.limit_nm;
        let mut p = FfbPipeline::new(cfg).unwrap();
        let mut now: i64 = 1_000_000_000;
        for s in &steps {
            now = now.saturating_add(s.dt_ns);
            let inp = TickInput {
                now_ns: now,
                torque: s.torque.map(|t| TorqueSample { column_torque_nm: t, received_ns: now - s.sample_late_ns }),
                wheel: WheelReading { angle_rad: s.angle, rate_rad_s: s.rate, buttons: s.buttons },
                speed_mps: s.speed,
                estop: s.estop,
            };
            let out = p.tick(&inp);
            prop_assert!(out.motor_nm.is_finite(), "non-finite output {:?} for {:?}", out, s);
            prop_assert!(out.motor_nm.abs() <= limit, "|{}| > {} for {:?}", out.motor_nm, limit, s);
            // The start-up sign check commands its own small test torque and does not use the
            // physics torque at all; everywhere else a non-finite physics torque gives zero.
            let testing_sign = matches!(out.sign_check, SignCheckState::Running { .. });
            if let (Some(t), false) = (s.torque, testing_sign) {
                if !t.is_finite() {
                    prop_assert_eq!(out.motor_nm, 0.0, "non-finite torque must give zero");
                }
            }
            if s.estop || s.buttons & 0x8000_0000 != 0 {
                prop_assert_eq!(out.motor_nm, 0.0, "e-stop must give zero");
            }
            let st = p.status();
            prop_assert!(st.output_nm.abs() <= limit && st.clip_share.is_finite());
        }
    }

    #[test]
    fn knee_never_exceeds_limit(x in wild_f64(), limit in 0.01..100.0f64, knee in 0.01..1.0f64) {
        let y = rigsim_ffb::knee::soft_knee(x, limit, knee);
        prop_assert!(y.is_finite() && y.abs() <= limit);
    }
}
