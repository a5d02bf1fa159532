//! Property tests of the safety promises: for ANY input sequence (NaN, ±Inf, huge spikes, random
//! values and random timing, including stalls of 10–500 ms) the output is finite and within the
//! limit, and a non-finite torque gives zero on that tick.

use proptest::prelude::*;
use rigsim_ffb::slew::MAX_SLEW_DT_MS;
use rigsim_ffb::{FfbConfig, FfbPipeline, SignCheckConfig, TickInput, TorqueSample, WheelReading};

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
            // The start-up sign check commands its own small test torque and does not use the
            // physics torque at all: a tick that starts before the check has passed is the check's
            // (its test torque is slew-limited, also down to zero when the check ends). Everywhere
            // else a non-finite physics torque gives zero.
            let testing_sign = !p.last().sign_check.allows_output();
            let out = p.tick(&inp);
            prop_assert!(out.motor_nm.is_finite(), "non-finite output {:?} for {:?}", out, s);
            prop_assert!(out.motor_nm.abs() <= limit, "|{}| > {} for {:?}", out.motor_nm, limit, s);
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

/// One tick of the slew property: real time since the last tick, what arrived, what the wheel
/// reads, and the events around it.
#[derive(Debug, Clone)]
struct SlewStep {
    dt_ns: i64,
    /// A torque sample this tick and how old it already is [ns] (0 = just sent; up to 2 s for a
    /// burst delivered after a stall, beyond any watchdog timeout).
    torque: Option<(f64, i64)>,
    angle: f64,
    rate: f64,
    speed: Option<f64>,
    estop: bool,
    estop_button: bool,
    /// `SimControl::Reset` before this tick (restarts a failed or interrupted sign check).
    retry_sign_check: bool,
}

fn slew_step() -> impl Strategy<Value = SlewStep> {
    let dt = prop_oneof![
        16 => 900_000i64..1_100_000,          // nominal 1 ms with jitter
        2 => 0i64..100_000,                   // bursts
        2 => 10_000_000i64..2_000_000_000,    // stalls of 10 ms – 2 s
        1 => -5_000_000i64..0,                // a clock that steps back
    ];
    let torque_value = prop_oneof![
        6 => -200.0..200.0f64,                // input jumps anywhere, far beyond the limit
        1 => Just(0.0),
        1 => Just(f64::NAN),
    ];
    let age = prop_oneof![4 => Just(0i64), 1 => 0i64..2_000_000_000];
    (
        dt,
        proptest::option::weighted(0.7, (torque_value, age)),
        prop_oneof![8 => -10.0..10.0f64, 1 => Just(f64::NAN)],
        -20.0..20.0f64,
        proptest::option::of(0.0..90.0f64),
        proptest::bool::weighted(0.02),
        proptest::bool::weighted(0.01),
        proptest::bool::weighted(0.02),
    )
        .prop_map(
            |(dt_ns, torque, angle, rate, speed, estop, estop_button, retry_sign_check)| SlewStep {
                dt_ns,
                torque,
                angle,
                rate,
                speed,
                estop,
                estop_button,
                retry_sign_check,
            },
        )
}

/// Any safe configuration, with the slew limit on and random watchdog and fade timings.
fn slew_config() -> impl Strategy<Value = FfbConfig> {
    (
        (0.5..40.0f64, 0.05..1.0f64, 0.0..50.0f64, 0.01..5.0f64),
        (0.0..2.0f64, 0.0..0.2f64, any::<bool>(), 0.0..0.5f64),
        (1.0..100.0f64, 1.0..100.0f64, 1.0..500.0f64, 1.0..1500.0f64),
    )
        .prop_map(
            |(
                (limit, knee, gain, slew),
                (damp, inertia, sign, minf),
                (timeout, ramp, recover, fade_in),
            )| FfbConfig {
                limit_nm: limit,
                knee_fraction: knee,
                gain,
                slew_nm_per_ms: slew,
                damping_nm_s_per_rad: damp,
                inertia_comp_kg_m2: inertia,
                friction_comp_nm: damp,
                min_force_nm: minf * limit,
                estop_button_mask: 0x8000_0000,
                watchdog_timeout_ms: timeout,
                watchdog_ramp_ms: ramp,
                recover_ms: recover,
                fade_in_ms: fade_in,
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
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Issue 16 §1: whatever happens (stalls up to 2 s, old samples, gaps that trip the watchdog
    /// and its recovery, the fade-in, the sign check and its restarts, e-stops, input jumps), the
    /// output changes per tick by at most `slew_nm_per_ms` × the real time since the last tick,
    /// that time capped at `MAX_SLEW_DT_MS` — except the two documented drops straight to zero:
    /// an e-stop, and a non-finite physics torque once physics torque is in use.
    #[test]
    fn output_changes_by_at_most_the_slew_limit(
        cfg in slew_config(),
        steps in proptest::collection::vec(slew_step(), 1..1500),
    ) {
        let (limit, slew) = (cfg.limit_nm, cfg.slew_nm_per_ms);
        let mut p = FfbPipeline::new(cfg).unwrap();
        let mut now: i64 = 1_000_000_000;
        let mut prev_out = 0.0f64;
        let mut prev_now: Option<i64> = None;
        let mut last_torque: Option<f64> = None;
        for s in &steps {
            now = now.saturating_add(s.dt_ns);
            if s.retry_sign_check {
                p.retry_sign_check();
            }
            let physics_path = p.last().sign_check.allows_output();
            if let Some((t, _)) = s.torque {
                last_torque = Some(t);
            }
            let inp = TickInput {
                now_ns: now,
                torque: s.torque.map(|(t, age)| TorqueSample { column_torque_nm: t, received_ns: now - age }),
                wheel: WheelReading {
                    angle_rad: s.angle,
                    rate_rad_s: s.rate,
                    buttons: if s.estop_button { 0x8000_0000 } else { 0 },
                },
                speed_mps: s.speed,
                estop: s.estop,
            };
            let out = p.tick(&inp).motor_nm;
            prop_assert!(out.is_finite() && out.abs() <= limit, "|{}| > {} for {:?}", out, limit, s);
            let dt_ms = prev_now.map_or(0.0, |t| (now.saturating_sub(t) as f64 * 1e-6).max(0.0));
            prev_now = Some(now);
            let estop = s.estop || s.estop_button;
            let broken_physics = physics_path && last_torque.is_some_and(|t| !t.is_finite());
            if estop || broken_physics {
                prop_assert_eq!(out, 0.0, "e-stop / non-finite torque must give zero: {:?}", s);
            } else {
                let bound = slew * dt_ms.min(MAX_SLEW_DT_MS);
                let change = (out - prev_out).abs();
                prop_assert!(
                    change <= bound * (1.0 + 1e-12) + 1e-12,
                    "output {} -> {} ({} Nm) after {} ms: more than {} Nm/ms allows ({} Nm) for {:?}",
                    prev_out, out, change, dt_ms, slew, bound, s
                );
            }
            prev_out = out;
        }
    }
}
