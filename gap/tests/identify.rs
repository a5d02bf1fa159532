//! Issue 19 §5: the identification on sessions with an effect hidden in them. Each session is
//! made by `synth` (the autonomous driver lapping tracks/default.toml with a "truth" setup,
//! through realistic sensors); `identify` only sees the channels and the vehicle's own options.
//!
//! The truths are set here on the options' own fields, by hand, not through the effect
//! library, so a wrong mapping in the library would show as a wrong parameter.
//!
//! CI runs short sessions (60 s: the start straight, the 250 km/h sweeper, the hairpin) and a
//! few cases; `every_candidate_two_magnitudes_two_seeds` and `null_twenty_seeds` (ignored) run
//! the full matrix: `cargo test --release -p rigsim-gap --test identify -- --ignored
//! --nocapture`.

mod common;

use rigsim_gap::identify::{identify, Identification, IdentifyOptions, Verdict, WhereKind};
use rigsim_gap::synth::{session, Drive};
use rigsim_physics::channels::Channels;
use rigsim_physics::manoeuvre::{Manoeuvre, RunSpec};
use rigsim_physics::{Options, Setup};
use rigsim_track::Track;
use std::path::Path;

fn setup() -> Setup {
    Setup::load(&common::vehicle_dir()).expect("vehicle loads")
}

fn track() -> Track {
    rigsim_gap::synth::flat_track(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../tracks/default.toml"),
    )
    .expect("track loads")
}

/// Realistic sensors (assumed, of the size a race car's logger shows): a strain-gauge column
/// torque sensor 0.05 N·m noise, 0.01 N·m steps; an accelerometer 0.01 g; a yaw-rate gyro
/// 0.1 deg/s; the steering-angle encoder 0.05 deg noise, 0.01 deg steps.
fn realistic_sensors(o: &mut Options) {
    let m = &mut o.measurement;
    m.get_mut("steer_torque").noise_sd = 0.05;
    m.get_mut("steer_torque").quantum = 0.01;
    m.get_mut("ay").noise_sd = 0.01;
    m.get_mut("yaw_rate").noise_sd = 0.1;
    m.get_mut("steer_angle").noise_sd = 0.05;
    m.get_mut("steer_angle").quantum = 0.01;
}

/// A measured session: `truth` applied to the vehicle's options, realistic sensors, the
/// driver lapping for `seconds` at `log_hz`.
fn measured(truth: impl Fn(&mut Options), seconds: f64, log_hz: f64, seed: u64) -> Channels {
    let mut s = setup();
    realistic_sensors(&mut s.options);
    truth(&mut s.options);
    let t = track();
    session(
        s,
        &Drive::Laps {
            track: &t,
            laps: None,
            seconds,
        },
        log_hz,
        seed,
    )
    .expect("synthetic session")
}

fn run(m: &Channels) -> Identification {
    let o = IdentifyOptions::default();
    let id = identify(m, &setup(), &o).expect("identify");
    if std::env::var("RIGSIM_SHOW").is_ok() {
        eprintln!("{}", summary(&id));
    }
    // whatever the session, `unexplained` always says where
    assert!(
        id.verdict != Verdict::Unexplained || !id.unexplained_where.is_empty(),
        "unexplained without where\n{}",
        summary(&id)
    );
    id
}

fn summary(id: &Identification) -> String {
    let mut s = format!(
        "verdict {:?} effect {:?} {:?} gap {:.4} -> {:.4} (shrink {:.2}); alternatives {:?}; where {:?}\n",
        id.verdict,
        id.effect,
        id.parameters,
        id.gap_before,
        id.gap_after,
        id.gap_shrink,
        id.alternatives,
        id.unexplained_where
    );
    s += &format!("  before per channel {:?}\n", id.channel_gaps_before);
    for c in id.candidates.iter().take(6) {
        s += &format!(
            "  {:<40} screen {:.3} held-out {:.4} shrink {:+.2} aic {:.1} {:?} {:?}\n",
            c.name, c.screening, c.heldout_gap, c.shrink, c.criterion, c.parameters, c.channel_gaps
        );
    }
    if let Some(p) = &id.pedals {
        s += &format!(
            "  pedals: trim {:+.3} % se {:.3} % bound {:.3} % on {} pieces: {}\n",
            p.trim_pct,
            p.se_pct,
            p.bound_pct,
            p.pieces,
            if p.consistent {
                "consistent"
            } else {
                "INCONSISTENT"
            }
        );
    }
    s += &format!("  closest {:?}\n", id.closest);
    for c in &id.residual_checks {
        s += &format!(
            "  residual {} auto {} cross {} band {:.4}\n",
            c.channel, c.autocorrelation_outside, c.cross_correlation_outside, c.band
        );
    }
    s
}

/// The verdict is `effect` naming `name`, its main parameter within 15 % of `truth` (of the
/// change from neutral for parameters whose neutral value is not 0: `neutral`), and the
/// held-out gap shrinks by at least 70 %.
fn assert_effect(id: &Identification, name: &str, truth: f64, neutral: f64) {
    let s = summary(id);
    assert_eq!(id.verdict, Verdict::Effect, "{s}");
    assert_eq!(id.effect.as_deref(), Some(name), "{s}");
    let p = id.parameters[0].1;
    let err = ((p - neutral) - (truth - neutral)).abs() / (truth - neutral).abs();
    assert!(
        err <= 0.15,
        "parameter {p} against truth {truth}: {err:.3} off\n{s}"
    );
    assert!(id.gap_shrink >= 0.7, "{s}");
}

#[test]
fn no_hidden_effect_is_none() {
    let id = run(&measured(|_| {}, 60.0, 200.0, 1));
    assert_eq!(id.verdict, Verdict::None, "{}", summary(&id));
}

#[test]
fn a_steering_torque_sensor_gain_is_found() {
    let id = run(&measured(
        |o| o.measurement.get_mut("steer_torque").gain = 1.2,
        60.0,
        200.0,
        2,
    ));
    assert_effect(&id, "steer_torque_gain", 1.2, 1.0);
}

#[test]
fn less_tyre_grip_is_found() {
    let id = run(&measured(|o| o.tyre.grip_scale = 0.85, 60.0, 200.0, 3));
    assert_effect(&id, "tyre_grip", 0.85, 1.0);
}

#[test]
fn a_delayed_lateral_accelerometer_is_found() {
    let id = run(&measured(
        |o| o.measurement.get_mut("ay").delay_s = 0.05,
        60.0,
        200.0,
        4,
    ));
    assert_effect(&id, "ay_delay", 0.05, 0.0);
}

/// aero_balance moves the front share of the downforce at a constant total. By hand from
/// vehicles/f312/aero.toml: front share s = 0.8384 / (0.8384 + 1.3657) = 0.3804; a shift of
/// +0.05 scales the front by 1 + 0.05/0.3804 and the rear by 1 − 0.05/0.6196.
#[test]
fn a_forward_aero_balance_is_found() {
    let s = 0.8384 / (0.8384 + 1.3657);
    let id = run(&measured(
        |o| {
            o.front_downforce_scale = 1.0 + 0.05 / s;
            o.rear_downforce_scale = 1.0 - 0.05 / (1.0 - s);
        },
        60.0,
        200.0,
        5,
    ));
    assert_effect(&id, "aero_balance", 0.05, 0.0);
}

/// An effect outside the library: a 6 Hz, 1 N·m torque ripple on the measured steering torque
/// (as a motor's cogging or a worn UJ would leave). No candidate makes a ripple: the verdict
/// must be `unexplained` and name the steering torque, never an effect.
#[test]
fn a_torque_ripple_is_unexplained() {
    let mut m = measured(|_| {}, 60.0, 200.0, 6);
    let t: Vec<f64> = m.column("t").unwrap().to_vec();
    let col = m.index("steer_torque").unwrap();
    for (v, t) in m.column_mut(col).iter_mut().zip(&t) {
        *v += 1.0 * (2.0 * std::f64::consts::PI * 6.0 * t).sin();
    }
    let id = run(&m);
    let s = summary(&id);
    assert_eq!(id.verdict, Verdict::Unexplained, "{s}");
    assert!(
        id.unexplained_where
            .iter()
            .any(|w| w.channel == "steer_torque"),
        "{s}"
    );
}

/// An effect outside the library: half as much drag again as the model has (a car set up
/// with more wing, or a damaged floor). At 140 km/h the model's drag is ½ρ·C_xA·v² =
/// ½·1.225·0.65·38.9² ≈ 600 N (vehicles/f312/aero.toml), so the car has ≈ 300 N more — a
/// few per cent of throttle at that speed. The lateral channels change with it, and a
/// lateral candidate can partly mimic that (the aero balance was named for it, shrinking
/// the gap 66 %, before this check). The pedals tell: the model needs less throttle than the car had to hold the
/// same speed. The verdict must be `unexplained`, naming the pedals, never an effect.
#[test]
fn more_drag_is_unexplained_by_the_pedals() {
    let spec = RunSpec {
        manoeuvre: Manoeuvre::SineSweep {
            amplitude_deg: 20.0,
            freq_hz: 2.0,
        },
        speed_kmh: 140.0,
        duration_s: 40.0,
        log_hz: 200.0,
    };
    let id = run(&measured_manoeuvre(|o| o.drag_scale = 1.5, spec, 21));
    let s = summary(&id);
    assert_eq!(id.verdict, Verdict::Unexplained, "{s}");
    let p = id
        .pedals
        .as_ref()
        .expect("a session on its pedals has a pedal check");
    // less drag in the model than in the car: it needs less throttle (negative trim)
    assert!(!p.consistent && p.trim_pct < 0.0, "{s}");
    assert_eq!(id.unexplained_where[0].channel, "throttle", "{s}");
}

/// An effect outside the library that a candidate mimics on the lateral channels: MF 6.1
/// turn slip (`tyre.turn_slip`), which costs the tyres cornering force in tight corners. On
/// a lap a 3 % slower steering ratio shrinks the gap by about 80 % — but leaves a residual
/// that is anything but noise (nearly every autocorrelation lag outside the 99 % band on ay
/// and yaw rate, where a right model leaves at most 6 of 20). The verdict must be `unexplained`, naming the structured channels and a
/// closest candidate, but no effect.
#[test]
fn turn_slip_is_unexplained_not_a_steering_ratio() {
    let id = run(&measured(|o| o.tyre.turn_slip = true, 60.0, 200.0, 33));
    let s = summary(&id);
    assert_eq!(id.verdict, Verdict::Unexplained, "{s}");
    assert!(id.effect.is_none() && id.closest.is_some(), "{s}");
    assert!(
        id.unexplained_where
            .iter()
            .any(|w| w.kind == WhereKind::Structured),
        "{s}"
    );
}

/// `channels` without the named ones (a logger that did not record them).
fn without(m: &Channels, drop: &[&str]) -> Channels {
    let names: Vec<(&str, &str)> = m
        .names()
        .iter()
        .zip(m.units())
        .filter(|(n, _)| !drop.contains(&n.as_str()))
        .map(|(n, u)| (n.as_str(), u.as_str()))
        .collect();
    let mut out = Channels::new(&names);
    let cols: Vec<&[f64]> = names.iter().map(|(n, _)| m.column(n).unwrap()).collect();
    for i in 0..m.len() {
        out.push_row(&cols.iter().map(|c| c[i]).collect::<Vec<_>>());
    }
    out
}

/// Robustness: a logger at 100 Hz (the sensors' noise the same, so half the samples).
#[test]
fn a_100_hz_session_still_names_the_effect() {
    let id = run(&measured(
        |o| o.measurement.get_mut("steer_torque").gain = 0.85,
        60.0,
        100.0,
        8,
    ));
    assert_effect(&id, "steer_torque_gain", 0.85, 1.0);
}

/// Robustness: a session without a yaw-rate channel (no gyro logged).
#[test]
fn a_session_without_yaw_rate_still_names_the_effect() {
    let m = measured(
        |o| o.measurement.get_mut("steer_angle").offset = 1.0,
        60.0,
        200.0,
        9,
    );
    let id = run(&without(&m, &["yaw_rate"]));
    assert_effect(&id, "steer_angle_offset", 1.0, 0.0);
}

/// Without a steering-torque channel, a slower steering ratio and a steering-angle sensor that
/// reads high by the same factor are the same thing to ay and yaw rate (both turn the road
/// wheels by measured angle / (1.1 × ratio)): `ambiguous`, naming both.
#[test]
fn steering_ratio_and_steering_sensor_gain_are_ambiguous_without_torque() {
    let m = measured(|o| o.steering.steering_ratio_scale = 1.1, 60.0, 200.0, 7);
    let no_torque = without(&m, &["steer_torque"]);
    let id = run(&no_torque);
    let s = summary(&id);
    assert_eq!(id.verdict, Verdict::Ambiguous, "{s}");
    for name in ["steering_ratio", "steer_angle_gain"] {
        assert!(id.alternatives.iter().any(|a| a == name), "{name}: {s}");
    }
}

/// One case of the matrix: the candidate, its parameter's neutral value, two truths, how the
/// truth is set on the options (by hand, in the parameter's unit), and the session that tells
/// it from the others (`None`: 120 s of laps).
struct Case {
    name: &'static str,
    neutral: f64,
    truths: [f64; 2],
    set: fn(&mut Options, f64),
    session: Option<RunSpec>,
}

/// A measured session of a scripted manoeuvre through realistic sensors.
fn measured_manoeuvre(truth: impl Fn(&mut Options), spec: RunSpec, seed: u64) -> Channels {
    let mut s = setup();
    realistic_sensors(&mut s.options);
    truth(&mut s.options);
    session(s, &Drive::Manoeuvre(spec), spec.log_hz, seed).expect("synthetic session")
}

fn arb(axle: rigsim_vehicle::Axle) -> f64 {
    setup().vehicle.arb_roll_stiffness_n_m_per_rad(axle)
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "tyre_relaxation",
            neutral: 1.0,
            truths: [2.0, 3.0],
            set: |o, v| o.tyre.relaxation_length_scale = v,
            // a lag of a length shows at low speed and quick steering: a 60 km/h, 1.5 Hz weave
            session: Some(RunSpec {
                manoeuvre: Manoeuvre::Weave {
                    amplitude_deg: 40.0,
                    freq_hz: 1.5,
                },
                speed_kmh: 60.0,
                duration_s: 40.0,
                log_hz: 200.0,
            }),
        },
        Case {
            name: "tyre_load_sensitivity",
            neutral: 1.0,
            truths: [1.5, 2.0],
            set: |o, v| o.tyre.load_sensitivity_scale = v,
            session: None,
        },
        Case {
            name: "tyre_grip",
            neutral: 1.0,
            truths: [0.85, 0.8],
            set: |o, v| o.tyre.grip_scale = v,
            session: None,
        },
        Case {
            name: "aero_balance",
            neutral: 0.0,
            truths: [0.05, -0.05],
            set: |o, v| {
                let s = 0.8384 / (0.8384 + 1.3657); // aero.toml Cz·A front / total
                o.front_downforce_scale = 1.0 + v / s;
                o.rear_downforce_scale = 1.0 - v / (1.0 - s);
            },
            session: None,
        },
        Case {
            name: "aero_downforce",
            neutral: 1.0,
            truths: [1.2, 0.8],
            set: |o, v| {
                o.front_downforce_scale = v;
                o.rear_downforce_scale = v;
            },
            session: None,
        },
        Case {
            name: "column_compliance",
            neutral: 0.0,
            // deg/(N·m): 800 and 500 N·m/rad (at 1500 N·m/rad the fit is right within 1.2 %
            // but the 20 Hz steering pre-filter leaves 0.019 of the twist-rate torque: 58 %)
            truths: [(1.0f64 / 800.0).to_degrees(), (1.0f64 / 500.0).to_degrees()],
            set: |o, v| {
                o.steering.column_compliance = true;
                o.steering.column_stiffness = 1.0 / v.to_radians();
            },
            session: None,
        },
        Case {
            name: "column_friction",
            neutral: 0.3,
            truths: [1.0, 2.0],
            set: |o, v| o.steering.column_friction = v,
            session: None,
        },
        Case {
            name: "caster_trail",
            neutral: 0.0,
            truths: [5.0, 10.0],
            set: |o, v| o.steering.caster_trail_offset = v / 1000.0,
            session: None,
        },
        Case {
            name: "steering_ratio",
            neutral: 1.0,
            truths: [1.1, 0.92],
            set: |o, v| o.steering.steering_ratio_scale = v,
            session: None,
        },
        Case {
            name: "roll_stiffness_split",
            neutral: 0.0,
            truths: [0.3, -0.3],
            set: |o, v| {
                let (f, r) = (
                    arb(rigsim_vehicle::Axle::Front),
                    arb(rigsim_vehicle::Axle::Rear),
                );
                o.arb_front_scale = (f + v * (f + r)) / f;
                o.arb_rear_scale = (r - v * (f + r)) / r;
            },
            // the split of the lateral load transfer shows near the limit: a slow ramp steer
            // at 120 km/h into the limit (on laps at 80 % of the grip its gap is at the replay
            // floor, 0.007 for a ±0.3 shift)
            session: Some(RunSpec {
                manoeuvre: Manoeuvre::RampSteer {
                    amplitude_deg: 90.0,
                    rate_deg_s: 4.0,
                },
                speed_kmh: 120.0,
                duration_s: 30.0,
                log_hz: 200.0,
            }),
        },
        Case {
            name: "steer_angle_offset",
            neutral: 0.0,
            truths: [1.0, -2.0],
            set: |o, v| o.measurement.get_mut("steer_angle").offset = v,
            session: None,
        },
        Case {
            name: "steer_angle_gain",
            neutral: 1.0,
            truths: [1.1, 0.9],
            set: |o, v| o.measurement.get_mut("steer_angle").gain = v,
            session: None,
        },
        Case {
            name: "steer_torque_offset",
            neutral: 0.0,
            truths: [0.5, -1.0],
            set: |o, v| o.measurement.get_mut("steer_torque").offset = v,
            session: None,
        },
        Case {
            name: "steer_torque_gain",
            neutral: 1.0,
            truths: [1.2, 0.85],
            set: |o, v| o.measurement.get_mut("steer_torque").gain = v,
            session: None,
        },
        Case {
            name: "steer_torque_clip",
            neutral: 60.0,
            truths: [10.0, 7.0],
            set: |o, v| o.measurement.get_mut("steer_torque").clip = Some(v),
            session: None,
        },
        Case {
            name: "steer_torque_lag",
            neutral: 0.0,
            truths: [0.03, 0.08],
            set: |o, v| o.measurement.get_mut("steer_torque").lag_s = v,
            session: None,
        },
        Case {
            name: "ay_delay",
            neutral: 0.0,
            truths: [0.05, 0.08],
            set: |o, v| o.measurement.get_mut("ay").delay_s = v,
            session: None,
        },
        Case {
            name: "ay_offset",
            neutral: 0.0,
            truths: [0.03, -0.05],
            set: |o, v| o.measurement.get_mut("ay").offset = v,
            session: None,
        },
        Case {
            name: "yaw_rate_gain",
            neutral: 1.0,
            truths: [1.1, 0.9],
            set: |o, v| o.measurement.get_mut("yaw_rate").gain = v,
            session: None,
        },
    ]
}

/// The whole matrix (issue 19 §5): every candidate, two magnitudes, two seeds, on one lap.
/// Prints a table and fails if any case misses.
#[test]
#[ignore = "the full matrix: about 76 identifications; run in release (see the module docs)"]
fn every_candidate_two_magnitudes_two_seeds() {
    let only: Vec<String> = std::env::var("RIGSIM_CASES")
        .map(|v| v.split(',').map(String::from).collect())
        .unwrap_or_default();
    let mut failures = Vec::new();
    let mut n = 0;
    for case in cases() {
        if !only.is_empty() && !only.iter().any(|o| o == case.name) {
            continue;
        }
        for truth in case.truths {
            for seed in [11u64, 12] {
                let set = case.set;
                let m = match case.session {
                    None => measured(|o| set(o, truth), 120.0, 200.0, seed),
                    Some(spec) => measured_manoeuvre(|o| set(o, truth), spec, seed),
                };
                let id = run(&m);
                n += 1;
                let p = id.parameters.first().map_or(f64::NAN, |p| p.1);
                let err = ((p - case.neutral) - (truth - case.neutral)).abs()
                    / (truth - case.neutral).abs();
                let ok = id.verdict == Verdict::Effect
                    && id.effect.as_deref() == Some(case.name)
                    && err <= 0.15
                    && id.gap_shrink >= 0.7;
                println!(
                    "{:<22} truth {:>8.4} seed {seed}: {:<11} {:<22} p {:>8.4} ({:>5.1} % off) gap {:.4} -> {:.4} shrink {:>4.0} %  {}",
                    case.name,
                    truth,
                    format!("{:?}", id.verdict),
                    id.effect.clone().unwrap_or_else(|| id.alternatives.join("|")),
                    p,
                    100.0 * err,
                    id.gap_before,
                    id.gap_after,
                    100.0 * id.gap_shrink,
                    if ok { "ok" } else { "MISS" }
                );
                println!(
                    "    pedal trim {:?} %; residual lags outside (auto of 20, cross of 41): {:?}",
                    id.pedals.as_ref().map(|p| (p.trim_pct, p.se_pct)),
                    id.residual_checks
                        .iter()
                        .map(|c| (
                            c.channel.as_str(),
                            c.autocorrelation_outside,
                            c.cross_correlation_outside
                        ))
                        .collect::<Vec<_>>()
                );
                if !ok {
                    failures.push(format!(
                        "{} {truth} seed {seed}\n{}",
                        case.name,
                        summary(&id)
                    ));
                }
            }
        }
    }
    println!("{} of {n} cases right", n - failures.len());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Null (issue 19 §5): no hidden effect, 20 seeds: at most one verdict other than `none`.
#[test]
#[ignore = "20 identifications; run in release (see the module docs)"]
fn null_twenty_seeds() {
    let mut other = Vec::new();
    for seed in 100..120u64 {
        let id = run(&measured(|_| {}, 120.0, 200.0, seed));
        println!(
            "seed {seed}: {:?} {:?} gap {:.4} pedal trim {:?}",
            id.verdict,
            id.effect,
            id.gap_before,
            id.pedals.as_ref().map(|p| (p.trim_pct, p.se_pct))
        );
        if id.verdict != Verdict::None {
            other.push(format!("seed {seed}: {}", summary(&id)));
        }
    }
    assert!(other.len() <= 1, "{}", other.join("\n"));
}
