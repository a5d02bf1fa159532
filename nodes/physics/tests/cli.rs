//! `rigsim sim` / `rigsim metrics` through the CLI module; messages conversion.
use rigsim_physics::channels::Channels;
use rigsim_physics::cli::{run_metrics, run_sim, ManoeuvreKind, MetricsArgs, SimArgs};
use rigsim_physics::*;
use std::path::{Path, PathBuf};

fn vehicle() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312")
}

fn args(out: PathBuf) -> SimArgs {
    SimArgs {
        manoeuvre: ManoeuvreKind::Weave,
        speed: 150.0,
        radius: 100.0,
        amplitude: 10.0,
        freq: 0.5,
        duration: 6.0,
        log_hz: 100.0,
        vehicle: vehicle(),
        options: None,
        seed: 0,
        out,
    }
}

/// Same inputs → byte-identical CSV, with the standard channels, readable back; metrics run on it.
#[test]
fn sim_writes_byte_identical_standard_channels() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    run_sim(&args(a.clone())).unwrap();
    run_sim(&args(b.clone())).unwrap();
    let (ta, tb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert_eq!(ta, tb);
    let ch = Channels::read(&a).unwrap();
    for (n, u) in rigsim_physics::channels::STANDARD_CHANNELS {
        assert_eq!(ch.unit(n), Some(*u));
    }
    assert_eq!(ch.len(), 600);
    run_metrics(&MetricsArgs {
        file: a.clone(),
        from: Some(1.0),
        to: None,
        min_ay: None,
        json: true,
    })
    .unwrap();
    let m = rigsim_physics::metrics::steering_metrics_of_file(&a, Default::default()).unwrap();
    // A weave of a real car: steering angle and driver torque both rise with ay.
    assert!(
        m.steering_sensitivity.gradient > 0.0 && m.steering_torque_gradient.gradient > 0.0,
        "{m:?}"
    );
}

#[test]
fn bad_arguments_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = args(dir.path().join("x.csv"));
    a.speed = -5.0;
    assert!(run_sim(&a).unwrap_err().to_string().contains("--speed"));
    let mut a = args(dir.path().join("x.csv"));
    a.vehicle = dir.path().to_path_buf();
    assert!(run_sim(&a).is_err());
}

/// The bus messages carry the model's numbers.
#[test]
fn messages_mirror_the_state() {
    let setup = Setup::load(&vehicle()).unwrap();
    let mut m = Model::new(setup).unwrap();
    m.reset_at(30.0, 3);
    for _ in 0..1500 {
        m.step(&Inputs::prescribed(0.1, 30.0));
    }
    let vs = m.to_vehicle_state();
    let st = m.steering_torque();
    let s = m.state();
    assert_eq!(vs.header.tick, 1500);
    assert_eq!(vs.speed_mps, s.speed);
    assert_eq!(vs.corners[1].fz_n, s.corners[1].fz);
    assert_eq!(st.column_torque_nm, s.steering.column_torque_nm);
    let sum = st.aligning_part_nm
        + st.trail_part_nm
        + st.jacking_part_nm
        + st.scrub_part_nm
        + st.column_part_nm;
    assert!((sum - st.column_torque_nm).abs() < 1e-9);
}

/// Every manoeuvre of `rigsim sim` runs, with the speed-holding driver: after the first second
/// the speed stays within 3 km/h of the target without a gear change (at 120 km/h the engine sits
/// between the driver's 4000 / 6500 rpm shift points in 2nd), and each steering script does what
/// its definition says (checked on the `steer_angle` channel against the script's formula, and on
/// the car's answer for constant radius: yaw rate → V/R, the controller's target).
#[test]
fn every_manoeuvre_runs_and_holds_speed_and_gear() {
    let dir = tempfile::tempdir().unwrap();
    let kinds = [
        ManoeuvreKind::Weave,
        ManoeuvreKind::RampSteer,
        ManoeuvreKind::StepSteer,
        ManoeuvreKind::ConstantRadius,
        ManoeuvreKind::SineSweep,
    ];
    for kind in kinds {
        let out = dir.path().join(format!("{kind:?}.csv"));
        let mut a = args(out.clone());
        a.manoeuvre = kind;
        a.speed = 120.0;
        a.amplitude = 6.0;
        a.freq = if kind == ManoeuvreKind::RampSteer {
            3.0
        } else {
            0.5
        };
        a.radius = 80.0;
        a.duration = 12.0;
        run_sim(&a).unwrap();
        let ch = Channels::read(&out).unwrap();
        let col = |n: &str| ch.column(n).unwrap().to_vec();
        let (t, speed, gear, sw) = (col("t"), col("speed"), col("gear"), col("steer_angle"));
        assert!(gear.iter().all(|g| *g == gear[0]), "{kind:?}: gear changed");
        for i in (0..t.len()).filter(|&i| t[i] >= 1.0) {
            assert!(
                (speed[i] - 120.0).abs() < 3.0,
                "{kind:?}: {} km/h at {} s",
                speed[i],
                t[i]
            );
        }
        let at = |s: f64| sw[t.iter().position(|v| *v >= s).unwrap()];
        match kind {
            // 6 deg · sin(2π · 0.5 Hz · (t − 1)): +6 at t = 1.5 s, −6 at 2.5 s
            ManoeuvreKind::Weave => {
                assert!((at(1.5) - 6.0).abs() < 0.01 && (at(2.5) + 6.0).abs() < 0.01)
            }
            // 3 deg/s from t = 1 s: 3 deg at 2 s, held at 6 deg from 3 s
            ManoeuvreKind::RampSteer => {
                assert!((at(2.0) - 3.0).abs() < 0.01 && (at(8.0) - 6.0).abs() < 1e-9)
            }
            // 0 before 1 s, 6 deg from 1.05 s
            ManoeuvreKind::StepSteer => assert!(at(0.9) == 0.0 && (at(2.0) - 6.0).abs() < 1e-9),
            // yaw rate V/R = 33.33 m/s / 80 m = 23.87 deg/s at the end, within 1 %
            ManoeuvreKind::ConstantRadius => {
                let r = col("yaw_rate");
                let want = (120.0 / 3.6 / 80.0f64).to_degrees();
                assert!(
                    (r[r.len() - 1] / want - 1.0).abs() < 0.01,
                    "{} vs {want}",
                    r[r.len() - 1]
                );
            }
            // chirp 0.1 → 0.5 Hz: more sign changes in the last 4 s than in the first 4 s
            ManoeuvreKind::SineSweep => {
                let changes = |a: f64, b: f64| {
                    (1..t.len())
                        .filter(|&i| t[i] > a && t[i] <= b && sw[i].signum() != sw[i - 1].signum())
                        .count()
                };
                assert!(changes(8.0, 12.0) > changes(1.0, 5.0), "{kind:?}");
            }
        }
    }
}
