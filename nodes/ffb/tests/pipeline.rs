//! Behaviour of the whole signal path, tick by tick (1 ms ticks, times in ns passed in).

use rigsim_ffb::{
    FfbConfig, FfbPipeline, SignCheckConfig, SignCheckState, TickInput, TorqueSample, WheelReading,
};
use rigsim_schemas::WatchdogState;

const MS: i64 = 1_000_000;

/// A pipeline with no sign check, no slew, instant fade-in and recovery: isolates one feature.
fn plain() -> FfbConfig {
    FfbConfig {
        sign_check: SignCheckConfig {
            enabled: false,
            ..Default::default()
        },
        slew_nm_per_ms: 0.0,
        fade_in_ms: 1.0,
        recover_ms: 1.0,
        ..Default::default()
    }
}

struct Rig {
    p: FfbPipeline,
    now: i64,
    angle: f64,
    rate: f64,
    buttons: u32,
    speed: Option<f64>,
    estop: bool,
}

impl Rig {
    fn new(cfg: FfbConfig) -> Self {
        Rig {
            p: FfbPipeline::new(cfg).unwrap(),
            now: 0,
            angle: 0.0,
            rate: 0.0,
            buttons: 0,
            speed: Some(30.0),
            estop: false,
        }
    }
    /// Advances 1 ms with a fresh torque sample (or none).
    fn tick(&mut self, torque: Option<f64>) -> f64 {
        self.now += MS;
        let inp = TickInput {
            now_ns: self.now,
            torque: torque.map(|t| TorqueSample {
                column_torque_nm: t,
                received_ns: self.now,
            }),
            wheel: WheelReading {
                angle_rad: self.angle,
                rate_rad_s: self.rate,
                buttons: self.buttons,
            },
            speed_mps: self.speed,
            estop: self.estop,
        };
        self.p.tick(&inp).motor_nm
    }
    fn settle(&mut self, torque: f64) -> f64 {
        let mut y = 0.0;
        for _ in 0..20 {
            y = self.tick(Some(torque));
        }
        y
    }
}

#[test]
fn gain_then_identity_below_knee() {
    let mut r = Rig::new(FfbConfig {
        gain: 0.5,
        ..plain()
    });
    // 10 Nm physics × 0.5 = 5 Nm, below the knee (12.8 Nm): passed unchanged.
    assert_eq!(r.settle(10.0), 5.0);
    assert_eq!(r.settle(-10.0), -5.0);
}

#[test]
fn soft_knee_above_knee_compresses_not_cuts() {
    let mut r = Rig::new(plain());
    let a = r.settle(20.0);
    let b = r.settle(24.0);
    // Both above the knee, both below the limit, and the 4 Nm difference is still felt.
    assert!(a > 12.8 && b < 16.0 && b > a + 0.05, "a {a} b {b}");
    // Hand value: 12.8 + 3.2·tanh((20−12.8)/3.2) = 12.8 + 3.2·tanh(2.25) = 12.8 + 3.2·0.97803 = 15.930.
    assert!((a - 15.930).abs() < 1e-3, "{a}");
}

#[test]
fn slew_rate_limits_steps() {
    let mut r = Rig::new(FfbConfig {
        slew_nm_per_ms: 2.0,
        ..plain()
    });
    r.settle(0.0);
    // A 10 Nm step at 2 Nm/ms over 1 ms ticks: 2, 4, 6, 8, 10.
    let y: Vec<f64> = (0..6).map(|_| r.tick(Some(10.0))).collect();
    assert_eq!(y, vec![2.0, 4.0, 6.0, 8.0, 10.0, 10.0]);
}

#[test]
fn damping_opposes_wheel_rate() {
    let mut r = Rig::new(FfbConfig {
        damping_nm_s_per_rad: 0.5,
        ..plain()
    });
    r.rate = 4.0;
    // 0 physics, 4 rad/s × 0.5 Nm s/rad = −2 Nm.
    assert_eq!(r.settle(0.0), -2.0);
}

#[test]
fn friction_compensation_adds_along_rate() {
    let mut r = Rig::new(FfbConfig {
        friction_comp_nm: 0.4,
        friction_comp_rate_rad_s: 0.2,
        ..plain()
    });
    r.rate = 10.0;
    // tanh(50) = 1 to f64 precision → +0.4 Nm.
    assert!((r.settle(0.0) - 0.4).abs() < 1e-12);
}

#[test]
fn inertia_compensation_from_encoder_acceleration() {
    let mut r = Rig::new(FfbConfig {
        inertia_comp_kg_m2: 0.05,
        ..plain()
    });
    // Rate rising 0.02 rad/s per ms = 20 rad/s²; J·α = 0.05 × 20 = 1 Nm after the filter settles.
    let mut y = 0.0;
    for i in 0..200 {
        r.rate = 0.02 * i as f64;
        y = r.tick(Some(0.0));
    }
    assert!((y - 1.0).abs() < 1e-6, "{y}");
}

#[test]
fn parked_fade_scales_physics_torque() {
    let mut r = Rig::new(plain());
    r.speed = Some(0.0);
    // Parked: 10 Nm × 0.3 = 3 Nm.
    assert!((r.settle(10.0) - 3.0).abs() < 1e-12);
    r.speed = Some(30.0);
    assert_eq!(r.settle(10.0), 10.0);
}

#[test]
fn min_force_off_by_default() {
    let mut r = Rig::new(plain());
    assert_eq!(r.settle(0.05), 0.05);
    let mut r = Rig::new(FfbConfig {
        min_force_nm: 0.5,
        ..plain()
    });
    // 0.5 + 0.05·15.5/16 = 0.548 Nm.
    assert!((r.settle(0.05) - 0.5484375).abs() < 1e-12);
}

#[test]
fn end_stop_pushes_back_beyond_lock() {
    let mut r = Rig::new(plain());
    let lock = r.p.config().lock_rad;
    r.angle = lock - 0.01;
    assert_eq!(r.settle(0.0), 0.0);
    r.angle = lock + 0.05;
    // −100 Nm/rad × 0.05 rad = −5 Nm (wheel at rest).
    assert!((r.settle(0.0) + 5.0).abs() < 1e-9);
    r.angle = -lock - 0.05;
    assert!((r.settle(0.0) - 5.0).abs() < 1e-9);
}

#[test]
fn non_finite_torque_gives_zero_at_once() {
    let mut r = Rig::new(FfbConfig {
        slew_nm_per_ms: 2.0,
        ..plain()
    });
    r.settle(10.0);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(r.tick(Some(bad)), 0.0);
    }
    assert_eq!(r.p.non_finite_inputs(), 3);
    // Finite data again: back via the slew limit (2 Nm/ms), not a step.
    assert_eq!(r.tick(Some(10.0)), 2.0);
}

#[test]
fn watchdog_fades_within_50ms_and_recovers_smoothly() {
    let mut r = Rig::new(FfbConfig {
        recover_ms: 200.0,
        ..plain()
    });
    // Let the 200 ms recovery of the first data finish.
    for _ in 0..300 {
        r.tick(Some(10.0));
    }
    assert_eq!(r.tick(Some(10.0)), 10.0);
    // Physics stops: the last sample is held for the 20 ms timeout, then gone within 50 ms.
    let gap: Vec<f64> = (0..100).map(|_| r.tick(None)).collect();
    assert_eq!(gap[18], 10.0);
    assert!(gap[25] < 10.0 && gap[25] > 0.0);
    assert_eq!(gap[70], 0.0, "zero by 20 + 50 ms");
    assert_eq!(r.p.last().watchdog, WatchdogState::Tripped);
    assert_eq!(r.p.watchdog_trips(), 1);
    // Data returns: ramps in over 200 ms (0.05 Nm per ms at 10 Nm), no step.
    let back: Vec<f64> = (0..250).map(|_| r.tick(Some(10.0))).collect();
    assert!((back[0] - 0.05).abs() < 1e-9, "{}", back[0]);
    assert!(back.windows(2).all(|w| w[1] - w[0] <= 0.05 + 1e-9));
    assert_eq!(back[249], 10.0);
    assert_eq!(r.p.last().watchdog, WatchdogState::Ok);
}

#[test]
fn vm_stall_counts_a_trip_and_gives_zero() {
    let mut r = Rig::new(plain());
    r.settle(8.0);
    // The whole process froze for 300 ms: next tick sees an old sample.
    r.now += 300 * MS;
    let y = r.tick(None);
    assert_eq!(y, 0.0);
    assert_eq!(r.p.watchdog_trips(), 1);
}

#[test]
fn fade_in_at_start() {
    let mut r = Rig::new(FfbConfig {
        fade_in_ms: 100.0,
        ..plain()
    });
    let y: Vec<f64> = (0..150).map(|_| r.tick(Some(10.0))).collect();
    // First tick has dt = 0 (no previous time), then 1/100 per ms.
    assert_eq!(y[0], 0.0);
    assert!((y[50] - 5.0).abs() < 1e-9, "{}", y[50]);
    assert_eq!(y[120], 10.0);
    assert!(y.windows(2).all(|w| w[1] >= w[0]));
}

#[test]
fn estop_zero_immediately_until_released() {
    let mut r = Rig::new(FfbConfig {
        estop_button_mask: 0b100,
        recover_ms: 100.0,
        ..plain()
    });
    r.settle(10.0);
    for _ in 0..200 {
        r.tick(Some(10.0));
    }
    r.estop = true;
    assert_eq!(r.tick(Some(10.0)), 0.0);
    assert_eq!(r.p.last().watchdog, WatchdogState::EStop);
    assert_eq!(r.settle(10.0), 0.0);
    r.estop = false;
    // Released: ramps back in over 100 ms.
    let y = r.tick(Some(10.0));
    assert!(y > 0.0 && y <= 0.1 + 1e-9, "{y}");
    for _ in 0..200 {
        r.tick(Some(10.0));
    }
    // Rim button 3 is an e-stop while held.
    r.buttons = 0b100;
    assert_eq!(r.tick(Some(10.0)), 0.0);
    r.buttons = 0b001;
    assert!(r.tick(Some(10.0)) > 0.0);
}

#[test]
fn sign_check_passes_with_a_wheel_that_follows() {
    let cfg = FfbConfig {
        sign_check: SignCheckConfig::default(),
        ..plain()
    };
    let mut r = Rig::new(cfg);
    // A wheel that follows the torque: angle += 0.001 rad per ms in the torque's direction.
    let mut out = Vec::new();
    for _ in 0..100 {
        let y = r.tick(Some(10.0));
        r.angle += 0.001 * y.signum() * (y != 0.0) as i32 as f64;
        out.push(y);
        if r.p.last().sign_check == SignCheckState::Passed {
            break;
        }
    }
    // During the check only the ±1 Nm test torque was applied (positive, then negative), never
    // physics torque.
    assert!(out.iter().all(|&y| y.abs() == 1.0 || y == 0.0), "{out:?}");
    assert!(
        out.contains(&1.0) && out.contains(&-1.0),
        "both directions tested: {out:?}"
    );
    assert_eq!(r.p.last().sign_check, SignCheckState::Passed);
    assert!(r.settle(10.0) > 0.0);
}

#[test]
fn sign_check_inverted_wheel_stays_at_zero() {
    let cfg = FfbConfig {
        sign_check: SignCheckConfig::default(),
        ..plain()
    };
    let mut r = Rig::new(cfg);
    for _ in 0..100 {
        let y = r.tick(Some(10.0));
        r.angle -= 0.001 * (y > 0.0) as i32 as f64; // reversed wiring
    }
    assert_eq!(r.p.last().sign_check, SignCheckState::FailedInverted);
    assert_eq!(r.settle(10.0), 0.0);
    assert_eq!(r.p.last().motor_nm, 0.0);
}

#[test]
fn clip_report_and_status() {
    let mut r = Rig::new(FfbConfig {
        gain: 1.0,
        ..plain()
    });
    for _ in 0..10 {
        r.tick(Some(5.0));
    }
    // 900 ticks at 10 Nm, 100 ticks at 20 Nm (above the 16 Nm limit): 10 % clipping.
    let base = r.p.clip_report().counted_ticks;
    for i in 0..1000 {
        r.tick(Some(if i % 10 == 0 { 20.0 } else { 10.0 }));
    }
    let rep = r.p.clip_report();
    let clipped_share = 100.0 / (1000 + base) as f64;
    assert!((rep.clip_share - clipped_share).abs() < 1e-12);
    assert_eq!(rep.peak_requested_nm, 20.0);
    // 97.5th percentile of |physics| = 20 Nm → suggested gain 16/20 = 0.8 (bin edge 20.05 → 0.798).
    let g = rep.suggested_gain.unwrap();
    assert!(g <= 0.8 && g > 0.79, "{g}");
    let st = r.p.status();
    assert_eq!(st.limit_nm, 16.0);
    assert_eq!(st.suggested_gain, Some(g));
    assert!(st.output_nm.abs() <= 16.0);
}

/// Issue 16 §1: a stall while the watchdog recovers must not step the output. Before the slew
/// stage was moved last, the watchdog's recovery and the fade-in integrated the whole stall
/// (300 ms of a 200 ms recovery) and the output jumped from 0 to the full 10 Nm in one tick.
#[test]
fn stall_during_watchdog_recovery_is_slewed_not_a_step() {
    let mut r = Rig::new(FfbConfig {
        slew_nm_per_ms: 2.0,
        recover_ms: 200.0,
        ..plain()
    });
    for _ in 0..300 {
        r.tick(Some(10.0));
    }
    assert_eq!(r.tick(Some(10.0)), 10.0);
    // Data stops: tripped, output 0 (20 ms timeout + 50 ms ramp; the slew of 2 Nm/ms is faster).
    for _ in 0..100 {
        r.tick(None);
    }
    assert_eq!(r.p.last().motor_nm, 0.0);
    // The process freezes for 300 ms; when it runs again a fresh sample is there.
    r.now += 300 * MS;
    let y = r.tick(Some(10.0));
    // At most 2 Nm/ms × MAX_SLEW_DT_MS (2 ms) = 4 Nm, not 10 Nm.
    assert!(y <= 4.0 + 1e-12, "output stepped to {y} Nm after the stall");
    // And then on at most 2 Nm per 1 ms tick.
    let mut prev = y;
    for _ in 0..20 {
        let y = r.tick(Some(10.0));
        assert!((y - prev).abs() <= 2.0 + 1e-12, "{prev} -> {y}");
        prev = y;
    }
    assert_eq!(prev, 10.0);
}

/// Issue 16 §1: the same for the fade-in at start — a stall during the 1 s fade-in.
#[test]
fn stall_during_fade_in_is_slewed_not_a_step() {
    let mut r = Rig::new(FfbConfig {
        slew_nm_per_ms: 2.0,
        fade_in_ms: 1000.0,
        ..plain()
    });
    for _ in 0..10 {
        r.tick(Some(10.0));
    }
    let before = r.p.last().motor_nm;
    assert!(before < 0.2, "{before}");
    // 800 ms frozen, then a fresh sample: the fade-in factor jumps by 0.8, the output may not.
    r.now += 800 * MS;
    let y = r.tick(Some(10.0));
    assert!(
        y - before <= 4.0 + 1e-12,
        "output stepped {before} -> {y} Nm"
    );
}
