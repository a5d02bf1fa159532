//! The signal path closed around the mock wheel (no bus): the default start-up sign check passes
//! with the driver's hands on the wheel, a reversed motor is caught, a driver steering during the
//! check fails it safe, and the loop is deterministic.

use rigsim_ffb::device::mock::{MockWheel, MockWheelParams};
use rigsim_ffb::device::WheelDevice;
use rigsim_ffb::{
    FfbConfig, FfbPipeline, SignCheckState, TickInput, TickOutput, TorqueSample, WheelReading,
};

/// Runs `ticks` 1 ms ticks with a constant 8 Nm physics torque; `reversed` wires the motor the
/// wrong way round. Returns the pipeline and the angle trace.
fn run(ticks: usize, reversed: bool) -> (FfbPipeline, Vec<u64>) {
    let mut p = FfbPipeline::new(FfbConfig::default()).unwrap();
    let mut w = MockWheel::new(MockWheelParams::default());
    w.set_enabled(true).unwrap();
    w.set_hands_target(Some(0.0));
    let ticks = run_on(&mut p, &mut w, 0..ticks, reversed, |_, _| {});
    (p, ticks.iter().map(|(a, _)| a.to_bits()).collect())
}

/// Runs the 1 ms ticks `ms` (times in ms since the start) of `p` around `w`, with a constant
/// 8 Nm physics torque and `hands(wheel, last output)` before each tick; returns each tick's
/// wheel angle [rad] and output.
fn run_on(
    p: &mut FfbPipeline,
    w: &mut MockWheel,
    ms: std::ops::Range<usize>,
    reversed: bool,
    mut hands: impl FnMut(&mut MockWheel, TickOutput),
) -> Vec<(f64, TickOutput)> {
    let mut trace = Vec::new();
    for i in ms {
        hands(w, p.last());
        let now = (i as i64 + 1) * 1_000_000;
        let s = w.read().unwrap();
        let out = p.tick(&TickInput {
            now_ns: now,
            torque: Some(TorqueSample {
                column_torque_nm: 8.0,
                received_ns: now,
            }),
            wheel: WheelReading {
                angle_rad: s.angle_rad,
                rate_rad_s: s.rate_rad_s,
                buttons: s.buttons,
            },
            speed_mps: Some(30.0),
            estop: false,
        });
        w.write_torque(if reversed {
            -out.motor_nm
        } else {
            out.motor_nm
        })
        .unwrap();
        w.advance(1e-3);
        trace.push((s.angle_rad, out));
    }
    trace
}

#[test]
fn sign_check_passes_on_mock_wheel_with_hands_on_then_full_torque() {
    let (p, _) = run(3000, false);
    assert_eq!(p.last().sign_check, SignCheckState::Passed);
    // After the 1 s fade-in: 8 Nm (gain 1, below the 12.8 Nm knee).
    assert!(
        (p.last().motor_nm - 8.0).abs() < 1e-9,
        "{}",
        p.last().motor_nm
    );
}

#[test]
fn reversed_motor_is_caught_and_output_stays_zero() {
    let (p, _) = run(3000, true);
    assert_eq!(p.last().sign_check, SignCheckState::FailedInverted);
    assert_eq!(p.last().motor_nm, 0.0);
}

#[test]
fn closed_loop_is_bit_identical() {
    assert_eq!(run(1500, false).1, run(1500, false).1);
}

/// A driver who steers during the start-up check: hands pulling to 0.2 rad from the first tick,
/// at 40 Nm/rad (the mock's grip), i.e. 8 Nm at the start, against the check's 1 Nm test torque.
/// The positive phase sees the wheel move positive; in the negative phase the hands still pull
/// it positive (the net torque −1 + 40·(0.2 − θ) stays positive until θ ≈ 0.175 rad), so the
/// wheel moves against the test torque: the check reads it as a reversed motor. That is the safe
/// mistake: output zero (the 8 Nm physics torque never reaches the motor) until a Reset. With
/// the hands then resting where the wheel settled, the retry passes (1 Nm against 40 Nm/rad moves
/// it 0.025 rad each way, over the 0.01 rad the check needs) and the physics torque comes through.
#[test]
fn a_driver_steering_during_the_check_fails_it_safe_and_a_retry_with_resting_hands_passes() {
    let mut p = FfbPipeline::new(FfbConfig::default()).unwrap();
    let mut w = MockWheel::new(MockWheelParams::default());
    w.set_enabled(true).unwrap();
    w.set_hands_target(Some(0.2));
    let first = run_on(&mut p, &mut w, 0..2000, false, |_, _| {});
    assert_eq!(p.last().sign_check, SignCheckState::FailedInverted);
    let failed_at = first
        .iter()
        .position(|(_, o)| o.sign_check.failed())
        .unwrap();
    // The check runs ~0.1 s (tests/mock_loop.rs's other cases); after its failure, once the
    // slewed test torque is back at zero (2 Nm/ms: one tick), nothing is commanded.
    assert!(failed_at < 1000, "failed only at {failed_at} ms");
    assert!(
        first[failed_at + 1..]
            .iter()
            .all(|(_, o)| o.motor_nm == 0.0),
        "torque commanded after a failed check"
    );
    // The wheel has settled on the hands' 0.2 rad (no motor torque): the retry.
    let settled = first.last().unwrap().0;
    assert!((settled - 0.2).abs() < 1e-6, "settled at {settled} rad");
    p.retry_sign_check();
    let second = run_on(&mut p, &mut w, 2000..5000, false, |_, _| {});
    assert_eq!(p.last().sign_check, SignCheckState::Passed);
    // After the 1 s fade-in: 8 Nm (gain 1, below the 12.8 Nm knee).
    assert!((second.last().unwrap().1.motor_nm - 8.0).abs() < 1e-9);
}

/// The FFB node's mock hands (`MockWheel::set_driver_hands`): the same steering driver (target
/// 0.2 rad from the first tick) no longer fails the check, because the hands rest until it is
/// over and only then pull towards the target. Static balance after the fade-in: motor 8 Nm =
/// 40 Nm/rad × (θ − 0.2 rad) → θ = 0.4 rad.
#[test]
fn resting_hands_during_the_check_let_it_pass_then_follow_the_driver() {
    let mut p = FfbPipeline::new(FfbConfig::default()).unwrap();
    let mut w = MockWheel::new(MockWheelParams::default());
    w.set_enabled(true).unwrap();
    let trace = run_on(&mut p, &mut w, 0..4000, false, |w, last| {
        w.set_driver_hands(last.sign_check.is_over(), Some(0.2));
    });
    assert_eq!(p.last().sign_check, SignCheckState::Passed);
    let angle = trace.last().unwrap().0;
    assert!((angle - 0.4).abs() < 1e-3, "{angle} rad");
}
