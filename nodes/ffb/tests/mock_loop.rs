//! The signal path closed around the mock wheel (no bus): the default start-up sign check passes
//! with the driver's hands on the wheel, a reversed motor is caught, and the loop is deterministic.

use rigsim_ffb::device::mock::{MockWheel, MockWheelParams};
use rigsim_ffb::device::WheelDevice;
use rigsim_ffb::{FfbConfig, FfbPipeline, SignCheckState, TickInput, TorqueSample, WheelReading};

/// Runs `ticks` 1 ms ticks with a constant 8 Nm physics torque; `reversed` wires the motor the
/// wrong way round. Returns the pipeline and the angle trace.
fn run(ticks: usize, reversed: bool) -> (FfbPipeline, Vec<u64>) {
    let mut p = FfbPipeline::new(FfbConfig::default()).unwrap();
    let mut w = MockWheel::new(MockWheelParams::default());
    w.set_enabled(true).unwrap();
    w.set_hands_target(Some(0.0));
    let mut trace = Vec::new();
    for i in 0..ticks {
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
        trace.push(s.angle_rad.to_bits());
    }
    (p, trace)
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
