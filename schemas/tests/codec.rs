//! The wire codec refuses everything that is not exactly one message of the expected type and
//! version, and never panics on any input.

use proptest::prelude::*;
use rigsim_schemas::*;

fn sample_vehicle_state() -> VehicleState {
    let mut v = VehicleState {
        header: Header {
            seq: 7,
            tick: 1234,
            sim_time_ns: 1_234_000_000,
            sent_mono_ns: 99,
        },
        speed_mps: 61.3,
        gear: 4,
        ..Default::default()
    };
    v.corners[2].fz_n = 1520.5;
    v
}

fn samples() -> Vec<Vec<u8>> {
    vec![
        encode(&DriverInputs {
            throttle: 0.5,
            brake_bar: 42.0,
            steer_target_rad: Some(0.1),
            ..Default::default()
        }),
        encode(&WheelState {
            angle_rad: -0.3,
            ..Default::default()
        }),
        encode(&sample_vehicle_state()),
        encode(&SteeringTorque {
            column_torque_nm: 12.5,
            ..Default::default()
        }),
        encode(&FfbStatus {
            suggested_gain: Some(0.4),
            ..Default::default()
        }),
        encode(&SimControl {
            header: Header::default(),
            command: SimCommand::LoadSetup {
                path: "x.toml".into(),
            },
        }),
        encode(&NodeHealth {
            node: "physics".into(),
            topics: vec![TopicCounters::default()],
            ..Default::default()
        }),
        encode(&BenchProbe {
            padding: vec![1; 200],
            ..Default::default()
        }),
        encode(&sample_sweep_job()),
        encode(&SweepResult {
            header: Header::default(),
            sweep: "s".into(),
            index: 3,
            worker: "w".into(),
            reply: SweepReply::Refused("no vehicle f312".into()),
        }),
    ]
}

fn sample_sweep_job() -> SweepJob {
    SweepJob {
        header: Header::default(),
        sweep: "thesis-table-6-7".into(),
        index: 1,
        spec: SweepJobSpec {
            vehicle: "f312".into(),
            vehicle_digest: 0x1234_5678_9abc_def0,
            manoeuvre: SweepManoeuvre::Weave {
                amplitude_rad: 0.2,
                freq_hz: 0.5,
            },
            speed_mps: 58.3,
            duration_s: 10.0,
            spin_sideslip_rad: 0.17,
            settings: vec![SweepSetting {
                param: SweepParam::RearSpringRate,
                value: 105_000.0,
            }],
            track: None,
        },
    }
}

/// Decodes `bytes` as every message type; returns how many accepted it.
fn accepted_by(bytes: &[u8]) -> usize {
    let mut n = 0;
    macro_rules! try_t {
        ($t:ty) => {
            if decode::<$t>(bytes).is_ok() {
                n += 1;
            }
        };
    }
    for_each_message!(try_t);
    n
}

#[test]
fn every_type_round_trips() {
    let v = sample_vehicle_state();
    assert_eq!(decode::<VehicleState>(&encode(&v)).unwrap(), v);
    let j = sample_sweep_job();
    assert_eq!(decode::<SweepJob>(&encode(&j)).unwrap(), j);
    for bytes in samples() {
        // Each sample is accepted by exactly its own type.
        assert_eq!(accepted_by(&bytes), 1);
        let any = registry::decode_any(&bytes).unwrap();
        assert!(any.name.starts_with("rigsim."));
    }
}

#[test]
fn wrong_type_and_version_are_refused_by_name() {
    let bytes = encode(&WheelState::default());
    let err = decode::<VehicleState>(&bytes).unwrap_err();
    assert!(
        matches!(
            err,
            DecodeError::WrongSchema {
                expected: "rigsim.VehicleState",
                found_id: 2,
                ..
            }
        ),
        "{err}"
    );

    let mut other_version = bytes.clone();
    other_version[4] = other_version[4].wrapping_add(1);
    let err = decode::<WheelState>(&other_version).unwrap_err();
    assert!(
        matches!(
            err,
            DecodeError::WrongVersion {
                expected: 1,
                found: 2,
                ..
            }
        ),
        "{err}"
    );

    let mut trailing = bytes.clone();
    trailing.push(0);
    assert!(decode::<WheelState>(&trailing).is_err());

    assert!(matches!(
        decode::<WheelState>(b"{\"json\":1}"),
        Err(DecodeError::BadMagic { .. })
    ));
    assert!(matches!(
        decode::<WheelState>(b"RS"),
        Err(DecodeError::TooShort { len: 2 })
    ));
}

#[test]
fn every_schema_exports_json_schema() {
    let all = registry::all_schemas();
    assert_eq!(all.len(), 10);
    let mut ids: Vec<u16> = all.iter().map(|s| s.id).collect();
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), all.len(), "schema ids must be unique");
    for s in &all {
        let v: serde_json::Value = serde_json::from_str(&s.json_schema).unwrap();
        assert_eq!(v["type"], "object", "{}", s.name);
        assert!(
            v["properties"]["header"].is_object(),
            "{} has no header",
            s.name
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, .. ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        // Random bytes are (with overwhelming probability) refused by every type.
        let _ = accepted_by(&bytes);
        let _ = registry::decode_any(&bytes);
    }

    #[test]
    fn truncated_messages_are_refused(which in 0usize..10, cut in 0usize..1000) {
        let bytes = &samples()[which];
        let cut = cut % bytes.len();
        prop_assert_eq!(accepted_by(&bytes[..cut]), 0);
        prop_assert!(registry::decode_any(&bytes[..cut]).is_err());
    }

    #[test]
    fn bit_flips_are_refused(which in 0usize..10, bit in 0usize..100_000) {
        let mut bytes = samples()[which].clone();
        let bit = bit % (bytes.len() * 8);
        bytes[bit / 8] ^= 1 << (bit % 8);
        prop_assert_eq!(accepted_by(&bytes), 0);
        prop_assert!(registry::decode_any(&bytes).is_err());
    }
}
