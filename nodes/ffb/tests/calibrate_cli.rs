//! `rigsim ffb calibrate` end to end: a session with torques up to 3× the 16 Nm limit, calibrated,
//! then replayed through the real signal path: clipping share under 1 % afterwards.

use rigsim_ffb::cli::{run, FfbCommand};
use rigsim_ffb::{FfbConfig, FfbPipeline, SignCheckConfig, TickInput, TorqueSample, WheelReading};
use std::fmt::Write;

/// 60 s at 1 kHz on a 1200 m "track" at 20 m/s: corners as 48 Nm (3 × 16 Nm) half-sine torque
/// humps, road texture, and a 300 Nm 4 ms kerb strike every 5 s.
fn session_csv() -> (String, Vec<f64>) {
    let mut s = String::from("t,steer_torque,lap_distance,speed\ns,Nm,m,m/s\n");
    let mut tq = Vec::new();
    for i in 0..60_000 {
        let t = i as f64 * 1e-3;
        let d = (20.0 * t) % 1200.0;
        let corner = if (200.0..400.0).contains(&d) {
            48.0 * (std::f64::consts::PI * (d - 200.0) / 200.0).sin()
        } else if (800.0..900.0).contains(&d) {
            -30.0 * (std::f64::consts::PI * (d - 800.0) / 100.0).sin()
        } else {
            0.0
        };
        let texture = 0.8 * (2.0 * std::f64::consts::PI * 23.0 * t).sin();
        let kerb = if i % 5000 < 4 { 300.0 } else { 0.0 };
        let v = corner + texture + kerb;
        tq.push(v);
        writeln!(s, "{t:.3},{v:.6},{d:.3},20").unwrap();
    }
    (s, tq)
}

#[test]
fn calibrate_writes_gain_and_clipping_drops_under_one_percent() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, tq) = session_csv();
    let input = dir.path().join("run.csv");
    std::fs::write(&input, csv).unwrap();
    let config = dir.path().join("ffb.toml");
    std::fs::write(&config, "# rig A\nslew_nm_per_ms = 3.0\n").unwrap();
    run(FfbCommand::Calibrate {
        input: input.clone(),
        limit_nm: 16.0,
        config: config.clone(),
        percentile: 99.0,
        median_window_ms: 20.0,
        dry_run: false,
    })
    .unwrap();
    let cfg = FfbConfig::load(&config).unwrap();
    assert_eq!(cfg.slew_nm_per_ms, 3.0, "other keys kept");
    assert!(std::fs::read_to_string(&config)
        .unwrap()
        .starts_with("# rig A"));
    // The 99th percentile of the filtered session is close to the 48 Nm hump top, so the gain is
    // about 12.8 / 48.8 (hump + texture): well below 16/48.
    assert!(cfg.gain > 0.2 && cfg.gain < 16.0 / 48.0, "{}", cfg.gain);

    // Replay through the signal path at the calibrated gain.
    let mut p = FfbPipeline::new(FfbConfig {
        sign_check: SignCheckConfig {
            enabled: false,
            ..Default::default()
        },
        fade_in_ms: 1.0,
        recover_ms: 1.0,
        ..cfg.clone()
    })
    .unwrap();
    let mut before = FfbPipeline::new(FfbConfig {
        gain: 1.0,
        sign_check: SignCheckConfig {
            enabled: false,
            ..Default::default()
        },
        fade_in_ms: 1.0,
        recover_ms: 1.0,
        ..cfg
    })
    .unwrap();
    for (i, t) in tq.iter().enumerate() {
        let now = (i as i64 + 1) * 1_000_000;
        let inp = TickInput {
            now_ns: now,
            torque: Some(TorqueSample {
                column_torque_nm: *t,
                received_ns: now,
            }),
            wheel: WheelReading::default(),
            speed_mps: Some(20.0),
            estop: false,
        };
        assert!(p.tick(&inp).motor_nm.abs() <= 16.0);
        before.tick(&inp);
    }
    let (b, a) = (before.clip_report(), p.clip_report());
    assert!(b.clip_share > 0.1, "before {}", b.clip_share);
    assert!(b.suggested_gain.is_some());
    assert!(a.clip_share < 0.01, "after {}", a.clip_share);
    // Peak request at 3× limit before; kerbs (300 Nm) are what remains above the limit after.
    assert!(b.peak_requested_nm >= 300.0);
}

#[test]
fn dry_run_leaves_config_and_a_broken_mcap_is_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, _) = session_csv();
    let input = dir.path().join("run.csv");
    std::fs::write(&input, csv).unwrap();
    let config = dir.path().join("ffb.toml");
    run(FfbCommand::Calibrate {
        input,
        limit_nm: 16.0,
        config: config.clone(),
        percentile: 99.0,
        median_window_ms: 20.0,
        dry_run: true,
    })
    .unwrap();
    assert!(!config.exists());
    let e = run(FfbCommand::Calibrate {
        input: dir.path().join("s.mcap"),
        limit_nm: 16.0,
        config,
        percentile: 99.0,
        median_window_ms: 20.0,
        dry_run: true,
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("s.mcap"), "{e}");
}
