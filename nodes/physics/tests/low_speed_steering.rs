//! Steering torque at parking speed and standstill (issue 17 §4): the contact patches' bore
//! torque below the blend speed, MF turn slip above it (bore_torque.rs).

use rigsim_physics::*;
use std::path::Path;

fn setup() -> Setup {
    Setup::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312")).unwrap()
}

/// Column torque at the hands (+ towards the left) along a steering-wheel angle profile at
/// standstill, brakes on so the car cannot creep.
fn standstill(profile: &dyn Fn(f64) -> f64, seconds: f64, s: Setup) -> Vec<(f64, f64)> {
    let mut m = Model::new(s).unwrap();
    m.reset_at(0.0, 1);
    let n = (seconds * 1000.0) as usize;
    (0..n)
        .map(|k| {
            let sw = profile(k as f64 * 1e-3);
            m.step(&Inputs::closed(sw, 0.0, 30.0));
            (sw, m.state().steering.column_torque_nm)
        })
        .collect()
}

/// At standstill the torque resists the wheel: turning left (rate > 0) the hands feel a torque
/// to the right (< 0), growing with the angle; turning back it reverses (it opposes the rate:
/// at the same angle the torque on the way back is far above the torque on the way out, once
/// the patches have slid round), and without the bore model the resistance is much smaller
/// (column friction and jacking remain).
#[test]
fn at_standstill_torque_rises_with_angle_and_opposes_the_rate() {
    // 0 → 360° at 90 °/s (4 s), then back to 0 (4 s)
    let rate = 90f64.to_radians();
    let profile = move |t: f64| if t < 4.0 { rate * t } else { rate * (8.0 - t) };
    let run = standstill(&profile, 8.0, setup());
    let at = |t: f64| run[(t * 1000.0) as usize - 1].1;
    let (t30, t60, t90) = (at(30.0 / 90.0), at(60.0 / 90.0), at(1.0));
    eprintln!("turning left: {t30:.2} N·m at 30°, {t60:.2} at 60°, {t90:.2} at 90°");
    assert!(t30 < 0.0 && t60 < t30 && t90 < t60, "{t30} {t60} {t90}");
    let (out180, back180) = (at(2.0), at(6.0));
    eprintln!("at 180°: {out180:.2} N·m turning out, {back180:.2} turning back");
    assert!(
        out180 < 0.0 && back180 > out180 + 2.0,
        "{out180} vs {back180}"
    );

    let mut off = setup();
    off.options.tyre.bore_torque = false;
    let without = standstill(&profile, 8.0, off);
    let t180_off = without[1999].1;
    eprintln!("without bore torque: {t180_off:.2} N·m at 180° turning out");
    assert!(
        out180.abs() > 1.5 * t180_off.abs(),
        "{out180} vs {t180_off}"
    );
}

/// From standstill to 30 km/h with the wheel weaving: the torque is continuous across the
/// blend (no tick-to-tick step larger than the steering itself makes). The weave (±10° at
/// 0.5 Hz) changes the torque by at most a few hundredths of a N·m per tick, so a 0.5 N·m step
/// would be a jump.
#[test]
fn continuous_from_standstill_to_30_kmh() {
    let mut m = Model::new(setup()).unwrap();
    m.reset_at(0.0, 1);
    let n = 20_000;
    let mut prev: Option<f64> = None;
    let mut worst = (0.0, 0.0);
    for k in 0..n {
        let t = k as f64 * 1e-3;
        let v = (30.0 / 3.6) * t / 20.0;
        let sw = 10f64.to_radians() * (std::f64::consts::TAU * 0.5 * t).sin();
        m.step(&Inputs::prescribed(sw, v));
        let tq = m.state().steering.column_torque_nm;
        assert!(tq.is_finite());
        if let Some(p) = prev {
            if (tq - p).abs() > worst.0 {
                worst = ((tq - p).abs(), v);
            }
        }
        prev = Some(tq);
    }
    eprintln!(
        "largest tick-to-tick change {:.4} N·m at {:.2} m/s",
        worst.0, worst.1
    );
    assert!(worst.0 < 0.5, "jump of {} N·m at {} m/s", worst.0, worst.1);
}

/// At speed the low-speed terms change nothing that matters: a steady 20° corner and a 1 Hz,
/// 20° weave at 30 m/s with the bore model on and off give the same steering torque and
/// lateral acceleration within 1 %. (MF turn slip, off in the F312's file, is not part of this:
/// with MF's default coefficients it changes the at-speed torque by about 5 %, options.toml.)
#[test]
fn at_speed_the_result_is_unchanged_within_one_percent() {
    let run = |turn_slip: bool, bore: bool, weave: bool| {
        let mut s = setup();
        s.options.tyre.turn_slip = turn_slip;
        s.options.tyre.bore_torque = bore;
        let mut m = Model::new(s).unwrap();
        m.reset_at(30.0, 4);
        let (mut torque, mut ay) = (0.0, 0.0);
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            let sw = if weave {
                20f64.to_radians() * (std::f64::consts::TAU * t).sin()
            } else {
                20f64.to_radians() * t.min(1.0)
            };
            m.step(&Inputs::prescribed(sw, 30.0));
            let st = m.state();
            if !weave || k >= 1000 {
                // the steady corner: the last tick; the weave: mean magnitudes over 2 s
                if weave {
                    torque += st.steering.column_torque_nm.abs() / 2000.0;
                    ay += st.acceleration[1].abs() / 2000.0;
                } else {
                    torque = st.steering.column_torque_nm;
                    ay = st.acceleration[1];
                }
            }
        }
        (torque, ay)
    };
    for weave in [false, true] {
        let (t_on, ay_on) = run(false, true, weave);
        let (t_off, ay_off) = run(false, false, weave);
        eprintln!(
            "weave {weave}: torque {t_on:.4} vs {t_off:.4} N·m, ay {ay_on:.4} vs {ay_off:.4} m/s²"
        );
        assert!((t_on / t_off - 1.0).abs() < 0.01, "{t_on} vs {t_off}");
        assert!((ay_on / ay_off - 1.0).abs() < 0.01, "{ay_on} vs {ay_off}");
    }
}
