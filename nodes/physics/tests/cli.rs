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
