//! Issue 16 §4: every message type's values serialise to JSON that validates against the type's
//! own JSON Schema (the one the logger writes into every MCAP file), checked by an independent
//! validator: python-jsonschema, the one nodes/logger/tests/py/check_mcap.py uses.
//!
//! For each type in `for_each_message!`: its default (or, without one, each variant), values with
//! every option, enum and list filled, and from each of those the edge values: every float set to
//! ±f64::MAX, ±f64::MIN_POSITIVE and −0.0, every integer to the largest and smallest value its
//! field holds. A negative control shows the validator does reject what the issue found (a NaN,
//! which JSON writes as `null`, in a `number` field).
//!
//! Without `python3` the test says so loudly and passes; without python-jsonschema it fails with
//! the command that installs it (`.ci/run` does).

use rigsim_schemas::*;
use serde_json::{json, Value};
use std::process::Command;

/// Hand-picked values of one message type: every variant, every option both ways.
trait Cases: Message {
    fn cases() -> Vec<Self>;
}

impl Cases for DriverInputs {
    fn cases() -> Vec<Self> {
        let mut v = vec![Self::default()];
        for device in all_devices() {
            v.push(Self {
                steer_target_rad: Some(0.3),
                gear_up: true,
                gear_down: true,
                device,
                ..Default::default()
            });
        }
        v
    }
}

impl Cases for WheelState {
    fn cases() -> Vec<Self> {
        let mut v = vec![Self::default()];
        v.extend(all_devices().into_iter().map(|device| Self {
            device,
            ..Default::default()
        }));
        v
    }
}

impl Cases for VehicleState {
    fn cases() -> Vec<Self> {
        vec![Self::default()]
    }
}

impl Cases for SteeringTorque {
    fn cases() -> Vec<Self> {
        vec![Self::default()]
    }
}

impl Cases for FfbStatus {
    fn cases() -> Vec<Self> {
        let mut v = vec![Self::default()];
        for watchdog in [
            WatchdogState::Starting,
            WatchdogState::Ok,
            WatchdogState::Fading,
            WatchdogState::Tripped,
            WatchdogState::EStop,
        ] {
            v.push(Self {
                watchdog,
                clipping: true,
                suggested_gain: Some(0.5),
                ..Default::default()
            });
        }
        v
    }
}

impl Cases for SimControl {
    fn cases() -> Vec<Self> {
        [
            SimCommand::Start,
            SimCommand::Stop,
            SimCommand::Reset,
            SimCommand::LoadSetup {
                path: "vehicles/f312/setup.toml".into(),
            },
            SimCommand::LoadSetup { path: "".into() },
            SimCommand::Step { ticks: 1 },
        ]
        .into_iter()
        .map(|command| Self {
            header: Header::default(),
            command,
        })
        .collect()
    }
}

impl Cases for NodeHealth {
    fn cases() -> Vec<Self> {
        let stats = LoopStats {
            period_us: 1000.0,
            ..Default::default()
        };
        vec![
            Self::default(),
            // The FFB node's first health message: loop stats before any input arrived.
            Self {
                node: "ffb".into(),
                loop_stats: Some(LoopStats {
                    input_age_ms: None,
                    ..stats.clone()
                }),
                ..Default::default()
            },
            Self {
                node: "physics".into(),
                loop_stats: Some(LoopStats {
                    input_age_ms: Some(1.5),
                    ..stats
                }),
                topics: vec![TopicCounters {
                    topic: "rigsim/desk/vehicle/state".into(),
                    ..Default::default()
                }],
                warnings: vec!["no SteeringTorque".into(), String::new()],
                ..Default::default()
            },
        ]
    }
}

impl Cases for SweepJob {
    fn cases() -> Vec<Self> {
        let spec = |manoeuvre, track| SweepJobSpec {
            vehicle: "f312".into(),
            vehicle_digest: 7,
            manoeuvre,
            speed_mps: 58.0,
            duration_s: 10.0,
            spin_sideslip_rad: 0.17,
            settings: vec![
                SweepSetting {
                    param: SweepParam::FrontDownforceScale,
                    value: 0.5,
                },
                SweepSetting {
                    param: SweepParam::SteerAmplitudeScale,
                    value: 0.45,
                },
            ],
            track,
        };
        [
            SweepManoeuvre::Weave {
                amplitude_rad: 0.2,
                freq_hz: 0.5,
            },
            SweepManoeuvre::RampSteer {
                amplitude_rad: 0.2,
                rate_rad_s: 0.1,
            },
            SweepManoeuvre::StepSteer { amplitude_rad: 0.1 },
            SweepManoeuvre::ConstantRadius { radius_m: -100.0 },
            SweepManoeuvre::SineSweep {
                amplitude_rad: 0.1,
                freq_hz: 3.0,
            },
            SweepManoeuvre::Lap {
                grip_share: 0.8,
                laps: None,
            },
            SweepManoeuvre::Lap {
                grip_share: 0.8,
                laps: Some(2),
            },
        ]
        .into_iter()
        .enumerate()
        .map(|(i, m)| Self {
            header: Header::default(),
            sweep: "s".into(),
            index: i as u32,
            spec: spec(
                m,
                matches!(m, SweepManoeuvre::Lap { .. }).then(|| SweepTrack {
                    path: "tracks/default.toml".into(),
                    digest: 9,
                }),
            ),
        })
        .collect()
    }
}

impl Cases for SweepResult {
    fn cases() -> Vec<Self> {
        let summary = |outcome, metrics: Option<f64>, lap| SweepRunSummary {
            outcome,
            simulated_s: 10.0,
            max_abs_ay_mps2: 15.0,
            max_abs_sideslip_rad: 0.02,
            max_abs_yaw_rate_rad_s: 0.3,
            steering_sensitivity_deg_per_g: metrics,
            steering_torque_gradient_nm_per_g: metrics,
            channels_digest: 1,
            lap,
        };
        let lap = |best_lap_s| {
            Some(SweepLapSummary {
                distance_m: 3500.0,
                laps: 1,
                best_lap_s,
                max_abs_offset_m: 4.0,
            })
        };
        [
            SweepReply::Done(summary(SweepOutcome::Success, Some(2.5), None)),
            SweepReply::Done(summary(
                SweepOutcome::Spin {
                    t_s: 2.0,
                    sideslip_rad: 0.2,
                },
                None,
                None,
            )),
            SweepReply::Done(summary(SweepOutcome::Diverged { t_s: 1.0 }, None, None)),
            SweepReply::Done(summary(SweepOutcome::Success, None, lap(Some(95.0)))),
            SweepReply::Done(summary(
                SweepOutcome::OffTrack {
                    t_s: 12.0,
                    lateral_offset_m: -7.5,
                },
                None,
                lap(None),
            )),
            SweepReply::Refused("other vehicle data".into()),
        ]
        .into_iter()
        .map(|reply| Self {
            header: Header::default(),
            sweep: "s".into(),
            index: 0,
            worker: "w".into(),
            reply,
        })
        .collect()
    }
}

impl Cases for BenchProbe {
    fn cases() -> Vec<Self> {
        vec![
            Self::default(),
            Self {
                padding: vec![0, 255, 7],
                ..Default::default()
            },
        ]
    }
}

fn all_devices() -> Vec<DeviceStatus> {
    vec![
        DeviceStatus::Live,
        DeviceStatus::Mock,
        DeviceStatus::Replay,
        DeviceStatus::Disconnected,
        DeviceStatus::Fault,
    ]
}

/// Integers tried for an integer field, largest first: the first one the field accepts is its
/// maximum, and likewise its minimum from the negative list.
const INT_MAXIMA: [u64; 8] = [
    u64::MAX,
    i64::MAX as u64,
    u32::MAX as u64,
    i32::MAX as u64,
    u16::MAX as u64,
    i16::MAX as u64,
    u8::MAX as u64,
    i8::MAX as u64,
];
const INT_MINIMA: [i64; 4] = [i64::MIN, i32::MIN as i64, i16::MIN as i64, i8::MIN as i64];

/// Paths (object keys / array indices) of every number in `v`.
fn number_paths(v: &Value, path: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    match v {
        Value::Number(_) => out.push(path.clone()),
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(json!(i));
                number_paths(x, path, out);
                path.pop();
            }
        }
        Value::Object(o) => {
            for (k, x) in o {
                path.push(json!(k));
                number_paths(x, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn at<'a>(v: &'a mut Value, path: &[Value]) -> &'a mut Value {
    path.iter().fold(v, |v, p| match p {
        Value::String(k) => &mut v[k.as_str()],
        Value::Number(i) => &mut v[i.as_u64().unwrap() as usize],
        _ => unreachable!(),
    })
}

/// The value with the number at `path` replaced by `x`, if that is still a value of `T`
/// (re-serialised from `T`, so it is exactly what the bus and the logger would write).
fn with<T: Message>(v: &Value, path: &[Value], x: Value) -> Option<Value> {
    let mut w = v.clone();
    *at(&mut w, path) = x;
    let t: T = serde_json::from_value(w).ok()?;
    Some(serde_json::to_value(&t).unwrap())
}

/// Each case, and from each case every float at its extremes (all at once) and every integer at
/// its own field's largest and smallest value (one at a time).
fn instances<T: Cases>() -> Vec<Value> {
    let mut out = Vec::new();
    for case in T::cases() {
        let v = serde_json::to_value(&case).unwrap();
        let mut paths = Vec::new();
        number_paths(&v, &mut Vec::new(), &mut paths);
        let (floats, ints): (Vec<_>, Vec<_>) = paths
            .into_iter()
            .partition(|p| at(&mut v.clone(), p).is_f64());
        for x in [
            f64::MAX,
            -f64::MAX,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            -0.0,
        ] {
            let mut w = v.clone();
            for p in &floats {
                *at(&mut w, p) = json!(x);
            }
            let t: T = serde_json::from_value(w).expect("floats stay floats");
            out.push(serde_json::to_value(&t).unwrap());
        }
        for p in &ints {
            let max = INT_MAXIMA.iter().find_map(|&m| with::<T>(&v, p, json!(m)));
            out.push(max.expect("some maximum fits every integer field"));
            if let Some(min) = INT_MINIMA.iter().find_map(|&m| with::<T>(&v, p, json!(m))) {
                out.push(min);
            }
        }
        out.push(v);
    }
    out
}

fn schema_of<T: Message>() -> Value {
    let info = rigsim_schemas::registry::all_schemas()
        .into_iter()
        .find(|s| s.name == T::NAME)
        .expect("every message type is in the registry");
    serde_json::from_str(&info.json_schema).unwrap()
}

/// Validates `{name: {"schema": .., "valid": [..], "invalid": [..]}}` with python-jsonschema:
/// every "valid" instance must validate and every "invalid" one must not. Returns the report.
fn python_validate(doc: &Value) -> Result<String, String> {
    const SCRIPT: &str = r#"
import json, sys
import jsonschema
doc = json.load(open(sys.argv[1]))
problems = 0
for name, t in doc.items():
    cls = jsonschema.validators.validator_for(t["schema"])
    cls.check_schema(t["schema"])
    v = cls(t["schema"])
    bad = [(i, e.message) for i, x in enumerate(t["valid"]) for e in [next(iter(v.iter_errors(x)), None)] if e]
    missed = [i for i, x in enumerate(t["invalid"]) if v.is_valid(x)]
    problems += len(bad) + len(missed)
    print(f"{name:24s} {len(t['valid']):4d} valid instances, {len(bad)} rejected; {len(t['invalid'])} invalid, {len(missed)} accepted")
    for i, m in bad[:5]:
        print(f"  FAIL {name} instance {i}: {m}: {json.dumps(t['valid'][i])[:300]}")
    for i in missed[:5]:
        print(f"  FAIL {name} invalid instance {i} accepted: {json.dumps(t['invalid'][i])[:300]}")
sys.exit(1 if problems else 0)
"#;
    let dir = tempfile_dir();
    let path = dir.join("instances.json");
    std::fs::write(&path, serde_json::to_vec(doc).unwrap()).unwrap();
    let out = Command::new("python3")
        .arg("-c")
        .arg(SCRIPT)
        .arg(&path)
        .output()
        .expect("running python3");
    let _ = std::fs::remove_dir_all(&dir);
    let report = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if out.status.success() {
        Ok(report)
    } else {
        Err(report)
    }
}

fn tempfile_dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("rigsim-schemas-json-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn every_message_value_validates_against_its_own_schema() {
    if Command::new("python3").arg("--version").output().is_err() {
        eprintln!("\n!!!!!!!! SKIPPED: python3 is not installed, the JSON Schema check did not run !!!!!!!!\n");
        return;
    }
    let has_jsonschema = Command::new("python3")
        .args(["-c", "import jsonschema"])
        .status()
        .is_ok_and(|s| s.success());
    assert!(
        has_jsonschema,
        "python3 lacks jsonschema: `python3 -m pip install jsonschema` (.ci/run does it)"
    );

    let mut doc = serde_json::Map::new();
    let mut types = 0;
    macro_rules! add {
        ($t:ty) => {{
            types += 1;
            let valid = instances::<$t>();
            assert!(!valid.is_empty());
            doc.insert(
                <$t as Message>::NAME.to_string(),
                json!({"schema": schema_of::<$t>(), "valid": valid, "invalid": []}),
            );
        }};
    }
    rigsim_schemas::for_each_message!(add);
    // Negative control: a NaN (JSON `null`) where the schema says number must be rejected, as it
    // was in the FFB node's first health message.
    let nan = serde_json::to_value(WheelState {
        angle_rad: f64::NAN,
        ..Default::default()
    })
    .unwrap();
    assert_eq!(
        nan["angle_rad"],
        Value::Null,
        "serde_json writes NaN as null"
    );
    let control = json!({
        "schema": schema_of::<WheelState>(),
        "valid": [],
        "invalid": [nan],
    });
    doc.insert("negative control".into(), control);

    match python_validate(&Value::Object(doc)) {
        Ok(report) => {
            println!("{report}");
            assert_eq!(report.lines().count(), types + 1, "{report}");
        }
        Err(report) => panic!("JSON Schema validation failed:\n{report}"),
    }
}
