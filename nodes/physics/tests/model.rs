//! Model-level tests: determinism, robustness, steering torque (issue 5 §1, §2).
use rigsim_physics::*;
use std::path::Path;

fn setup() -> Setup {
    Setup::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312")).unwrap()
}

/// Same inputs → bit-identical state over 60 s (closed loop, throttle, brake, gears, steering):
/// every tick's full state (its Debug text, which prints each f64 exactly) is folded into a
/// checksum, and the per-second samples and the final state are compared field by field.
#[test]
fn deterministic_over_60_s() {
    let s = setup();
    let run = || {
        let mut m = Model::new(s.clone()).unwrap();
        m.reset_at(30.0, 3);
        let mut trace = Vec::new();
        let mut digest: u64 = 0xcbf2_9ce4_8422_2325;
        for k in 0..60_000 {
            let t = k as f64 * 1e-3;
            let mut i = Inputs::closed(
                0.1 * (t * 1.3).sin(),
                0.6 + 0.4 * (t * 0.2).sin(),
                if (t % 10.0) > 8.0 { 30.0 } else { 0.0 },
            );
            if let Drive::ClosedLoop(c) = &mut i.drive {
                c.gear_up = (t % 7.0) < 0.1 && t > 1.0;
                c.gear_down = (t % 11.0) < 0.1 && t > 1.0;
            }
            m.step(&i);
            // every tick: fold the bits of the whole state's Debug text into a checksum (FNV-1a)
            for b in format!("{:?}", m.state()).bytes() {
                digest = (digest ^ b as u64).wrapping_mul(0x100_0000_01b3);
            }
            if k % 1000 == 0 {
                let st = m.state();
                trace.push((
                    st.position,
                    st.velocity,
                    st.steering.column_torque_nm.to_bits(),
                    st.corners.map(|c| c.fz.to_bits()),
                ));
            }
        }
        (trace, *m.state(), digest)
    };
    let (a, sa, da) = run();
    let (b, sb, db) = run();
    assert_eq!(da, db, "some tick's state differs between the runs");
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.0.map(f64::to_bits), y.0.map(f64::to_bits));
        assert_eq!(x.1.map(f64::to_bits), y.1.map(f64::to_bits));
        assert_eq!(x.2, y.2);
        assert_eq!(x.3, y.3);
    }
    assert_eq!(format!("{sa:?}"), format!("{sb:?}"));
}

/// Seeded random bounded inputs for 10 minutes of simulated time: no NaN, no runaway.
#[test]
fn ten_minutes_of_random_inputs_stay_finite_and_bounded() {
    let mut m = Model::new(setup()).unwrap();
    let mut seed: u64 = 0x5eed_1234;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut sw, mut th, mut br) = (0.0, 0.0, 0.0);
    let (mut up, mut down) = (false, false);
    for k in 0..600_000 {
        if k % 200 == 0 {
            sw = (rnd() - 0.5) * 2.0 * 3.0; // ±3 rad at the wheel, beyond the rack limit
            th = rnd();
            br = if rnd() < 0.2 { rnd() * 110.0 } else { 0.0 };
            up = rnd() < 0.1;
            down = rnd() < 0.1;
        }
        let mut i = Inputs::closed(sw, th, br);
        if let Drive::ClosedLoop(c) = &mut i.drive {
            c.gear_up = up;
            c.gear_down = down;
        }
        m.step(&i);
        let s = m.state();
        let finite = s
            .position
            .iter()
            .chain(&s.velocity)
            .chain(&s.angular_velocity)
            .all(|v| v.is_finite())
            && s.steering.column_torque_nm.is_finite()
            && s.corners.iter().all(|c| {
                c.fz.is_finite() && c.fx.is_finite() && c.fy.is_finite() && c.spin.is_finite()
            });
        assert!(finite, "non-finite state at tick {k}: {s:?}");
        // Runaway bounds (physical: a car on tyres): speed < 120 m/s, body rates < 20 rad/s,
        // roll and pitch < 30°, tyre loads < 30 kN.
        assert!(s.speed < 120.0, "speed {} at tick {k}", s.speed);
        assert!(
            s.angular_velocity.iter().all(|w| w.abs() < 20.0),
            "rates {:?} at tick {k}",
            s.angular_velocity
        );
        assert!(
            s.orientation[0].abs() < 0.5 && s.orientation[1].abs() < 0.5,
            "attitude {:?} at tick {k}",
            s.orientation
        );
        assert!(
            s.corners.iter().all(|c| c.fz < 30_000.0),
            "loads at tick {k}"
        );
    }
}

/// Standstill on centre at low speed: the column torque is (almost) zero — the symmetric car
/// has no net kingpin moment with the wheels straight.
#[test]
fn low_speed_on_centre_torque_is_about_zero() {
    let mut m = Model::new(setup()).unwrap();
    m.reset_at(2.0, 1);
    for _ in 0..3000 {
        m.step(&Inputs::prescribed(0.0, 2.0));
    }
    let t = m.state().steering.column_torque_nm;
    assert!(t.abs() < 0.01, "column torque {t} N·m on centre");
}

/// Steady left cornering: the column pushes the driver's hands back to the right (restoring,
/// negative), and right cornering the other way. In steady state (wheel held still) the column's
/// own terms vanish, so the tyre parts (aligning, trail, jacking, scrub) are the whole torque.
/// Last, a bookkeeping check, not physics: the reported rack force times the pinion radius
/// (7.80 mm) is the sum of the reported parts. Both are accumulated from the same per-corner
/// kingpin moments, so this holds by construction whatever the moments are; it catches only a
/// part left out of one of the two outputs. The physics here is the sign and the vanishing
/// column terms.
#[test]
fn steady_cornering_torque_is_restoring_and_decomposes() {
    for sign in [1.0, -1.0] {
        let mut m = Model::new(setup()).unwrap();
        m.reset_at(30.0, 3);
        for _ in 0..4000 {
            m.step(&Inputs::prescribed(sign * 10f64.to_radians(), 30.0));
        }
        let s = m.state();
        let st = &s.steering;
        assert!(sign * s.acceleration[1] > 3.0, "ay {}", s.acceleration[1]);
        assert!(
            sign * st.column_torque_nm < -1.0,
            "column torque {} for steer sign {sign}",
            st.column_torque_nm
        );
        let tyres =
            st.parts_nm.aligning + st.parts_nm.trail + st.parts_nm.jacking + st.parts_nm.scrub;
        // the wheel has been still for 3.9 s: friction, damping and inertia terms are ~0
        assert!(
            st.column_part_nm.abs() < 1e-6,
            "column part {}",
            st.column_part_nm
        );
        assert!(
            (tyres - st.column_torque_nm).abs() < 1e-6,
            "{tyres} vs {}",
            st.column_torque_nm
        );
        let r_pinion = m.setup().vehicle.steering.pinion_radius_m();
        assert!((r_pinion - 7.80e-3).abs() < 1e-12);
        // bookkeeping (see the doc): the two outputs agree
        assert!((st.rack_force_n * r_pinion - tyres).abs() < 1e-9 * tyres.abs());
    }
}

/// While the wheel moves, the column part of the decomposition is exactly the column's own
/// terms, −J·θ̈ − c·θ̇ − F·tanh(θ̇/v_F) (rigid column, options.toml values). The model reports
/// `column_part_nm` as the remainder (column torque minus the tyre parts); this test computes
/// the column's terms itself, with θ̇ and θ̈ from its own `ColumnKinematics` filter fed the same
/// angles, and checks that the remainder is them: a column torque assembled with a wrong or
/// missing term fails here.
#[test]
fn moving_wheel_column_part_is_friction_damping_and_inertia() {
    use rigsim_physics::steering::ColumnKinematics;
    let s = setup();
    let c = s.options.steering.clone();
    assert!(!c.column_compliance);
    let mut m = Model::new(s).unwrap();
    m.reset_at(30.0, 3);
    let mut kin = ColumnKinematics::new(c.column_filter_hz);
    let mut worst: f64 = 0.0;
    let mut largest: f64 = 0.0;
    for k in 0..4000 {
        let sw = 0.15 * (std::f64::consts::TAU * 1.5 * k as f64 * 1e-3).sin();
        let (rate, acc) = kin.update(sw, DT);
        m.step(&Inputs::prescribed(sw, 30.0));
        let st = m.state().steering;
        let own = -c.column_inertia * acc
            - c.column_damping * rate
            - c.column_friction * (rate / c.friction_velocity).tanh();
        worst = worst.max((st.column_part_nm - own).abs());
        largest = largest.max(own.abs());
        let tyres =
            st.parts_nm.aligning + st.parts_nm.trail + st.parts_nm.jacking + st.parts_nm.scrub;
        assert!(
            (tyres + own - st.column_torque_nm).abs() < 1e-9 * st.column_torque_nm.abs().max(1.0)
        );
    }
    assert!(
        largest > 0.2,
        "the column terms were exercised: {largest} N·m"
    );
    assert!(worst < 1e-9, "column part vs its terms: {worst} N·m");
}

/// A bad options file is refused by Setup::load with the file and key named.
#[test]
fn bad_options_are_refused_with_file_and_key() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312");
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(dir.join("options.toml"))
        .unwrap()
        .replace(
            "column_inertia = { value = 0.02, unit = \"kg*m^2\"",
            "column_inertia = { value = 0.02, unit = \"kg\"",
        );
    let p = tmp.path().join("options.toml");
    std::fs::write(&p, text).unwrap();
    let e = Setup::load_with_options(&dir, &p).unwrap_err().to_string();
    assert!(
        e.contains("options.toml: key 'steering.column_inertia': unit 'kg'"),
        "{e}"
    );
}

/// Hand formula on the real F312 geometry (design position): with r = C − A = (−trail,
/// side·scrub, 0) and the kingpin axis e = e_z·(−tan caster, −side·tan KPI, 1), the moment of
/// the vertical load about the axis is e·(r × Fz·ẑ) = −side·e_z·Fz·(scrub·tan caster +
/// trail·tan KPI). Compared with the vector computation of `kingpin_moment` from the K&C
/// sample's points and axis.
#[test]
fn jacking_moment_at_static_matches_caster_kpi_formula() {
    use rigsim_physics::steering::{kingpin_moment, WheelLoads};
    use rigsim_vehicle::Corner;
    let s = setup();
    for (c, side) in [(Corner::FL, 1.0), (Corner::FR, -1.0)] {
        let kc = s.kc.corner_kc(c, 0.0, 0.0);
        let fz = s.vehicle.static_wheel_load_n(c);
        let e = [kc.kingpin_axis.x, kc.kingpin_axis.y, kc.kingpin_axis.z];
        let cp = [
            kc.contact_point_m.x,
            kc.contact_point_m.y,
            kc.contact_point_m.z,
        ];
        let ap = [
            kc.kingpin_ground_point_m.x,
            kc.kingpin_ground_point_m.y,
            kc.kingpin_ground_point_m.z,
        ];
        let p = kingpin_moment(
            &WheelLoads {
                fz,
                ..Default::default()
            },
            &rigsim_physics::steering::TyreAxes::level(kc.steer_rad),
            cp.into(),
            ap.into(),
            e.into(),
        );
        let hand = -side
            * e[2]
            * fz
            * (kc.scrub_radius_m * kc.caster_rad.tan() + kc.mechanical_trail_m * kc.kpi_rad.tan());
        assert!(
            (p.jacking - hand).abs() < 1e-3 * hand.abs().max(1.0),
            "{c:?}: {} vs hand {hand}",
            p.jacking
        );
        // Physically: load through KPI and caster pushes each wheel towards straight ahead —
        // the two front wheels' moments are equal and opposite at static.
        assert!(hand.abs() > 1.0);
    }
}

/// With the compliant column, the steady-state torque at the hands equals the rigid column's
/// (the torsion spring only adds dynamics), within 2 %.
#[test]
fn compliant_column_has_the_same_steady_torque() {
    let mut s = setup();
    let mut rigid = Model::new(s.clone()).unwrap();
    s.options.steering.column_compliance = true;
    let mut soft = Model::new(s).unwrap();
    for m in [&mut rigid, &mut soft] {
        m.reset_at(30.0, 3);
        for _ in 0..4000 {
            m.step(&Inputs::prescribed(8f64.to_radians(), 30.0));
        }
    }
    let (a, b) = (
        rigid.state().steering.column_torque_nm,
        soft.state().steering.column_torque_nm,
    );
    assert!((a - b).abs() < 0.02 * a.abs(), "rigid {a} vs compliant {b}");
    assert!(
        soft.state().steering.pinion_rad < 8f64.to_radians(),
        "the column twists under load"
    );
}

/// Prescribed motion (thesis §5.1.7): the forward speed and the front wheel speeds are imposed.
#[test]
fn prescribed_motion_imposes_speed_and_front_wheel_speeds() {
    let mut m = Model::new(setup()).unwrap();
    m.reset_at(40.0, 4);
    for k in 0..3000 {
        let v = 40.0 + k as f64 * 1e-3; // +1 m/s²
        let w = v / 0.27;
        m.step(&Inputs {
            steering_wheel_rad: 0.05,
            drive: Drive::Prescribed(PrescribedMotion {
                speed_mps: v,
                front_wheel_speeds_rad_s: Some([w, w * 1.01]),
            }),
        });
    }
    let s = m.state();
    assert_eq!(s.velocity[0], 40.0 + 2999.0 * 1e-3);
    assert_eq!(s.corners[0].spin, (40.0 + 2999.0 * 1e-3) / 0.27);
    assert!(s.acceleration[1] > 0.0, "left steer turns left");
}

/// A road height function is felt: a 20 mm step under the front wheels compresses the front
/// suspension (bump) while the wheels pass it.
#[test]
fn road_height_function_moves_the_wheels() {
    let mut m = Model::new(setup()).unwrap();
    m.reset_at(10.0, 2);
    for _ in 0..1000 {
        m.step(&Inputs::prescribed(0.0, 10.0));
    }
    let x0 = m.state().position[0];
    let bump = move |x: f64, _y: f64| {
        if x > x0 + 3.0 && x < x0 + 3.5 {
            0.02
        } else {
            0.0
        }
    };
    let mut max_travel: f64 = 0.0;
    for _ in 0..600 {
        m.step_on(&Inputs::prescribed(0.0, 10.0), &bump);
        max_travel = max_travel.max(m.state().corners[0].travel);
    }
    assert!(
        max_travel > 0.005,
        "front wheel travel over a 20 mm bump: {max_travel}"
    );
}

/// The TBC tyre (thesis App. B conversion of the same .tir files) is selectable from the options
/// file and drives the car: steady left cornering with restoring column torque.
#[test]
fn tbc_tyre_is_selectable_and_corners() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312");
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(dir.join("options.toml")).unwrap();
    let text = text.replacen("model = \"mf\"", "model = \"tbc\"", 1);
    let p = tmp.path().join("options.toml");
    std::fs::write(&p, text).unwrap();
    let s = Setup::load_with_options(&dir, &p).unwrap();
    let mut m = Model::new(s).unwrap();
    assert!(m.tyres().tbc.is_some());
    m.reset_at(30.0, 3);
    for _ in 0..4000 {
        m.step(&Inputs::prescribed(10f64.to_radians(), 30.0));
    }
    let st = m.state();
    assert!(
        st.acceleration[1] > 3.0 && st.steering.column_torque_nm < 0.0,
        "{:?}",
        (st.acceleration, st.steering)
    );
}

/// Replacing the setup of a running model swaps it in (here: a stiffer front bar changes the
/// load transfer), and the model keeps running.
#[test]
fn replace_setup_swaps_in_a_validated_setup() {
    let s = setup();
    let mut m = Model::new(s.clone()).unwrap();
    m.reset_at(25.0, 3);
    let mut stiff = s.clone();
    stiff.options.arb_front_scale = 2.0;
    let run = |m: &mut Model| {
        for _ in 0..3000 {
            m.step(&Inputs::prescribed(8f64.to_radians(), 25.0));
        }
        let c = m.state().corners;
        (c[1].fz - c[0].fz) / (c[3].fz - c[2].fz)
    };
    let before = run(&mut m);
    m.replace_setup(stiff).unwrap();
    assert_eq!(m.setup().options.arb_front_scale, 2.0);
    let after = run(&mut m);
    assert!(
        after > before * 1.05,
        "front/rear load-transfer ratio {before} -> {after}"
    );
}

/// Tyre relaxation only delays the slips (first-order lag towards the kinematic slip), so with
/// it switched off in the setup the steady-state turn is the same: lateral acceleration and
/// column torque within 0.5 % after 4 s at a fixed steering angle (prescribed 30 m/s).
#[test]
fn relaxation_off_gives_the_same_steady_turn() {
    let on = setup();
    assert_eq!(on.options.tyre.relaxation, [true; 2]);
    let mut off = on.clone();
    off.options.tyre.relaxation = [false; 2];
    let run = |s: Setup| {
        let mut m = Model::new(s).unwrap();
        m.reset_at(30.0, 3);
        for _ in 0..4000 {
            m.step(&Inputs::prescribed(10f64.to_radians(), 30.0));
        }
        (
            m.state().acceleration[1],
            m.state().steering.column_torque_nm,
        )
    };
    let (a, b) = (run(on), run(off));
    println!("relaxation on {a:?}, off {b:?}");
    assert!((a.0 / b.0 - 1.0).abs() < 0.005, "ay {a:?} vs {b:?}");
    assert!(
        (a.1 / b.1 - 1.0).abs() < 0.005,
        "column torque {a:?} vs {b:?}"
    );
}

/// The measurement options act on the measured channels only, by their definition
/// (measurement/sensor.rs): measured = gain · true(t − delay) + offset, here
/// 2·θ(t − 10 ms) + 0.5° for the angle and −1.5·T(t − 5 ms) + 0.2 N·m for the driver-torque
/// sensor; every other channel, the physics, is bit for bit the same.
#[test]
fn measurement_gain_offset_delay_apply_to_the_measured_channels() {
    use rigsim_physics::manoeuvre::{run, Manoeuvre, RunSpec};
    let plain = setup();
    let mut sensed = plain.clone();
    let m = &mut sensed.options.measurement;
    let a = m.get_mut("steer_angle");
    a.gain = 2.0;
    a.offset = 0.5; // deg, the channel's unit
    a.delay_s = 0.010;
    let t = m.get_mut("steer_torque");
    t.gain = -1.5;
    t.offset = 0.2;
    t.delay_s = 0.005;
    let spec = RunSpec {
        manoeuvre: Manoeuvre::Weave {
            amplitude_deg: 5.0,
            freq_hz: 0.8,
        },
        speed_kmh: 108.0,
        duration_s: 2.0,
        log_hz: 1000.0,
    };
    let truth = run(&mut Model::new(plain).unwrap(), &spec);
    let measured = run(&mut Model::new(sensed).unwrap(), &spec);
    for name in truth.names() {
        let (x, y) = (truth.column(name).unwrap(), measured.column(name).unwrap());
        match name.as_str() {
            "steer_angle" => {
                for k in 10..x.len() {
                    assert!(
                        (y[k] - (2.0 * x[k - 10] + 0.5)).abs() < 1e-9,
                        "angle at {k}"
                    );
                }
            }
            "steer_torque" => {
                for k in 5..x.len() {
                    assert!(
                        (y[k] - (-1.5 * x[k - 5] + 0.2)).abs() < 1e-9,
                        "torque at {k}"
                    );
                }
            }
            _ => assert_eq!(x, y, "{name} changed"),
        }
    }
}

/// With the ride-height aero map (aero.toml, issue 17 §6), braking pitches the nose down and the
/// aero balance moves forward: the front share of the downforce while braking hard at about
/// 150 km/h (ride heights inside the map's working range) is above its share at steady speed just
/// before. The map's front sensitivity to front ride height (−1 %/mm) is twice the rear's to rear
/// ride height, so nose-down pitch must do this.
#[test]
fn aero_balance_moves_forward_under_braking() {
    let mut m = Model::new(setup()).unwrap();
    m.reset_at(42.0, 5);
    let share = |s: &ModelState| s.aero_n[0] / (s.aero_n[0] + s.aero_n[1]);
    for _ in 0..1500 {
        m.step(&Inputs::closed(0.0, 0.6, 0.0));
    }
    let steady = share(m.state());
    let pitch_steady = m.state().orientation[1];
    for _ in 0..300 {
        m.step(&Inputs::closed(0.0, 0.0, 90.0));
    }
    let braking = share(m.state());
    let pitch_braking = m.state().orientation[1];
    // ISO pitch: + is nose down
    assert!(
        pitch_braking > pitch_steady,
        "pitch {pitch_steady} -> {pitch_braking}"
    );
    eprintln!("front share {steady:.4} -> {braking:.4} braking, pitch {pitch_steady:.5} -> {pitch_braking:.5} rad");
    assert!(
        braking > steady + 0.002,
        "front share {steady} -> {braking}"
    );
}
