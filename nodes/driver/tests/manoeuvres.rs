//! The thesis's manoeuvres in closed loop with the test bicycle model (tests/common):
//! constant radius, weave, step steer; and determinism.

mod common;

use common::{Car, State};
use rigsim_driver::{Driver, DriverCommand, DriverMode, DriverParams};
use rigsim_track::Track;

fn track(name: &str) -> Track {
    Track::load(format!(
        "{}/../../tracks/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap_or_else(|e| panic!("{e}"))
}

fn params_for(car: &Car) -> DriverParams {
    // Plan for 80 % of the peak grip: the tanh tyres give the last 20 % only at huge slip.
    DriverParams::for_vehicle(&car.knowledge(), 0.8)
}

/// Runs `seconds` at 1 kHz from `start`, returning (time, state, command) per tick.
fn run(track: &Track, mode: DriverMode, start: State, seconds: f64) -> Vec<(State, DriverCommand)> {
    let car = Car::default();
    let mut driver = Driver::new(params_for(&car), mode, track).unwrap();
    let mut st = start;
    let mut out = Vec::with_capacity((seconds * 1000.0) as usize + 1);
    while st.time_s < seconds {
        let cmd = driver.step(&car.observe(&st), track);
        car.step(&mut st, &cmd, 0.001);
        out.push((st, cmd));
    }
    out
}

/// Least-squares circle through points (Kåsa fit): x² + y² + D·x + E·y + F = 0.
fn fit_circle(pts: &[(f64, f64)]) -> (f64, f64, f64) {
    let mut a = [[0.0f64; 3]; 3];
    let mut b = [0.0f64; 3];
    for &(x, y) in pts {
        let row = [x, y, 1.0];
        let rhs = -(x * x + y * y);
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] += row[i] * row[j];
            }
            b[i] += row[i] * rhs;
        }
    }
    // Cramer's rule on the 3×3 normal equations.
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d0 = det(&a);
    let mut sol = [0.0; 3];
    for k in 0..3 {
        let mut m = a;
        for i in 0..3 {
            m[i][k] = b[i];
        }
        sol[k] = det(&m) / d0;
    }
    let (cx, cy) = (-sol[0] / 2.0, -sol[1] / 2.0);
    (cx, cy, (cx * cx + cy * cy - sol[2]).sqrt())
}

#[test]
fn constant_radius_holds_the_circle_within_5_percent() {
    let t = track("skidpad.toml");
    for (speed, radius) in [(15.0, 50.0), (22.0, 50.0), (20.0, -80.0)] {
        let start = State {
            u_mps: speed,
            gear: 3,
            ..State::default()
        };
        let trace = run(
            &t,
            DriverMode::ConstantRadius {
                speed_mps: speed,
                radius_m: radius,
            },
            start,
            40.0,
        );
        // Fit the path over the last 15 s (after 25 s of settling).
        let pts: Vec<(f64, f64)> = trace[25_000..]
            .iter()
            .map(|(s, _)| (s.x_m, s.y_m))
            .collect();
        let (_, _, r) = fit_circle(&pts);
        let v_end = trace.last().unwrap().0.u_mps;
        println!("constant radius: asked {radius} m at {speed} m/s → fitted {r:.2} m, speed {v_end:.2} m/s");
        assert!(
            (r - radius.abs()).abs() < 0.05 * radius.abs(),
            "radius {r} m vs {radius} m"
        );
        assert!(
            (v_end - speed).abs() < 0.05 * speed,
            "speed {v_end} vs {speed}"
        );
        // And it turns the right way: yaw rate has the sign of the radius.
        assert!(trace.last().unwrap().0.r_radps * radius > 0.0);
    }
}

#[test]
fn weave_gives_the_requested_amplitude_and_frequency() {
    let t = track("straight.toml");
    let (amp_deg, f_hz, t0) = (20.0, 0.8, 6.0);
    let start = State {
        x_m: 10.0,
        u_mps: 30.0,
        gear: 4,
        ..State::default()
    };
    let mode = DriverMode::Weave {
        speed_mps: 30.0,
        amplitude_deg: amp_deg,
        frequency_hz: f_hz,
        start_time_s: t0,
    };
    let trace = run(&t, mode, start, 16.0);
    // Project the commanded steering over whole periods (t0 .. t0 + 8 periods) on sin/cos.
    let periods = 8.0;
    let (mut a, mut b, mut n) = (0.0, 0.0, 0.0);
    let mut crossings = 0;
    let mut prev: Option<f64> = None;
    for (s, c) in &trace {
        // The command of the tick that ended at s.time_s was computed at s.time_s − 1 ms.
        let tc = s.time_s - 0.001;
        if tc < t0 || tc >= t0 + periods / f_hz {
            continue;
        }
        let ph = 2.0 * std::f64::consts::PI * f_hz * (tc - t0);
        a += c.steering_wheel_angle_rad * ph.sin();
        b += c.steering_wheel_angle_rad * ph.cos();
        n += 1.0;
        if let Some(p) = prev {
            if (p < 0.0) != (c.steering_wheel_angle_rad < 0.0) {
                crossings += 1;
            }
        }
        prev = Some(c.steering_wheel_angle_rad);
    }
    let amp = 2.0 * (a * a + b * b).sqrt() / n;
    let phase = b.atan2(a);
    println!("weave: amplitude {:.3} deg (asked {amp_deg}), phase {:.2e} rad, {crossings} sign changes in {periods} periods", amp.to_degrees(), phase);
    assert!((amp.to_degrees() - amp_deg).abs() < 0.01 * amp_deg);
    assert!(phase.abs() < 0.01);
    // Two sign changes per period (the first zero at t0 is the start, not a crossing).
    assert!(
        (crossings as f64 - 2.0 * periods).abs() <= 1.0,
        "{crossings}"
    );
    // The car answers at the same frequency: yaw rate projected on the weave frequency is
    // large compared with its mean.
    let (mut ya, mut yb, mut ym, mut m) = (0.0, 0.0, 0.0, 0.0);
    for (s, _) in trace
        .iter()
        .filter(|(s, _)| s.time_s >= t0 + 1.0 / f_hz && s.time_s < t0 + periods / f_hz)
    {
        let ph = 2.0 * std::f64::consts::PI * f_hz * (s.time_s - t0);
        ya += s.r_radps * ph.sin();
        yb += s.r_radps * ph.cos();
        ym += s.r_radps;
        m += 1.0;
    }
    let yaw_amp = 2.0 * (ya * ya + yb * yb).sqrt() / m;
    assert!(
        yaw_amp > 0.1 && (ym / m).abs() < 0.2 * yaw_amp,
        "yaw amplitude {yaw_amp}, mean {}",
        ym / m
    );
    // Speed held during the weave.
    let v = trace.last().unwrap().0.u_mps;
    assert!((v - 30.0).abs() < 1.5, "speed {v}");
}

#[test]
fn step_steer_steps_and_the_car_reaches_the_linear_yaw_gain() {
    let t = track("straight.toml");
    let (t_step, angle_deg, rate) = (4.0, 10.0, 400.0);
    let start = State {
        x_m: 10.0,
        u_mps: 30.0,
        gear: 4,
        ..State::default()
    };
    let mode = DriverMode::StepSteer {
        speed_mps: 30.0,
        step_time_s: t_step,
        angle_deg,
        rate_degps: rate,
    };
    let trace = run(&t, mode, start, 7.0);
    let at = |time: f64| {
        trace
            .iter()
            .find(|(s, _)| s.time_s - 0.001 >= time - 1e-9)
            .unwrap()
    };
    // Before: straight ahead; during the ramp: rate × time; after: the angle, throttle frozen.
    assert!(at(t_step - 0.1).1.steering_wheel_angle_rad.abs() < 1e-3);
    let mid = at(t_step + 0.0125).1.steering_wheel_angle_rad.to_degrees();
    assert!(
        (mid - 5.0).abs() < 0.5,
        "ramp {mid} deg at 12.5 ms (400 deg/s)"
    );
    let held: Vec<_> = trace
        .iter()
        .filter(|(s, _)| s.time_s - 0.001 >= t_step + 0.03)
        .collect();
    assert!(held
        .iter()
        .all(|(_, c)| (c.steering_wheel_angle_rad.to_degrees() - angle_deg).abs() < 1e-9));
    let thr = held[0].1.throttle;
    assert!(held
        .iter()
        .all(|(_, c)| c.throttle == thr && c.brake_bar == 0.0));
    // 2.5 s after the step the yaw rate is steady; hand formula for the linear bicycle:
    // r = u·δ / (L + K·u²), δ = 10°/12, K = m_f/C_f − m_r/C_r. Within 5 % (tanh tyres at
    // ~4 m/s² are nearly linear; speed taken at the same instant).
    let car = Car::default();
    let (s, _) = at(t_step + 2.5);
    let k = car.mass_kg * (car.front_share / car.cf_npr - (1.0 - car.front_share) / car.cr_npr);
    let delta = angle_deg.to_radians() * car.steering_ratio;
    let r_lin = s.u_mps * delta / (car.wheelbase_m + k * s.u_mps * s.u_mps);
    println!(
        "step steer: yaw rate {:.4} rad/s vs linear {:.4} rad/s at {:.1} m/s",
        s.r_radps, r_lin, s.u_mps
    );
    assert!((s.r_radps - r_lin).abs() < 0.05 * r_lin);
}

#[test]
fn the_driver_is_deterministic() {
    let t = track("default.toml");
    let s0 = t.length_m() - 60.0;
    let (x, y, h) = t.point_at(s0, 0.0);
    let start = State {
        x_m: x,
        y_m: y,
        yaw_rad: h,
        u_mps: 20.0,
        gear: 2,
        ..State::default()
    };
    let a = run(&t, DriverMode::Lap, start, 20.0);
    let b = run(&t, DriverMode::Lap, start, 20.0);
    assert_eq!(a.len(), b.len());
    for ((sa, ca), (sb, cb)) in a.iter().zip(&b) {
        assert_eq!(
            ca.steering_wheel_angle_rad.to_bits(),
            cb.steering_wheel_angle_rad.to_bits()
        );
        assert_eq!(ca.throttle.to_bits(), cb.throttle.to_bits());
        assert_eq!(ca.brake_bar.to_bits(), cb.brake_bar.to_bits());
        assert_eq!((ca.shift_up, ca.shift_down), (cb.shift_up, cb.shift_down));
        assert_eq!(sa.x_m.to_bits(), sb.x_m.to_bits());
    }
}
