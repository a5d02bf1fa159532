//! Every option of options.toml acts when a model is built from a changed `Setup` in memory
//! (issue 17 §1): for each option, a manoeuvre in which it must matter, run with the file's value
//! and with a changed one; the output must change, in the direction physics says where it says
//! one (the reason is given per row). The measurement chain's options are tested in
//! `measurement.rs` (they act on the measured channels, not on the model).

use rigsim_physics::setup::TyreModelKind;
use rigsim_physics::*;
use std::path::Path;

fn setup() -> Setup {
    Setup::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312")).unwrap()
}

/// A manoeuvre: runs a fresh model of `setup`, returns one figure of its output.
type Manoeuvre = fn(Setup) -> f64;

/// Steady left corner at a prescribed 30 m/s: steering wheel ramped to `deg` over 1 s, held 2 s.
/// Returns the state after it.
fn corner(s: Setup, deg: f64, speed: f64) -> ModelState {
    let mut m = Model::new(s).unwrap();
    m.reset_at(speed, 4);
    for k in 0..3000 {
        let sw = deg.to_radians() * (k as f64 / 1000.0).min(1.0);
        m.step(&Inputs::prescribed(sw, speed));
    }
    *m.state()
}

/// Lateral acceleration [m/s²] in a 20° corner at 30 m/s (about 1 g: the linear range).
fn ay_linear(s: Setup) -> f64 {
    corner(s, 20.0, 30.0).acceleration[1]
}
/// Lateral acceleration [m/s²] at the limit: 150° of steering at 20 m/s.
fn ay_limit(s: Setup) -> f64 {
    corner(s, 150.0, 20.0).acceleration[1]
}
/// Body roll [rad] in the 20° corner (left turn: the body rolls to the right, roll > 0 in ISO).
fn roll(s: Setup) -> f64 {
    corner(s, 20.0, 30.0).orientation[0].abs()
}
/// Driver's steering torque magnitude [N·m] in the 20° corner.
fn torque_linear(s: Setup) -> f64 {
    corner(s, 20.0, 30.0).steering.column_torque_nm.abs()
}
/// Front-left travel [m] (bump +) when the inside wheel of a hard left corner unloads.
fn inner_travel(s: Setup) -> f64 {
    corner(s, 150.0, 20.0).corners[0].travel
}
/// Front / rear axle loads [N] and front travel [m] on a straight at 70 m/s (downforce).
fn straight(s: Setup) -> ModelState {
    let mut m = Model::new(s).unwrap();
    m.reset_at(70.0, 6);
    for _ in 0..1500 {
        m.step(&Inputs::prescribed(0.0, 70.0));
    }
    *m.state()
}
fn front_load(s: Setup) -> f64 {
    let st = straight(s);
    st.corners[0].fz + st.corners[1].fz
}
fn rear_load(s: Setup) -> f64 {
    let st = straight(s);
    st.corners[2].fz + st.corners[3].fz
}
fn front_travel(s: Setup) -> f64 {
    straight(s).corners[0].travel
}
/// Speed [m/s] after coasting 2 s from 60 m/s in 6th, off throttle.
fn coast_speed(s: Setup) -> f64 {
    let mut m = Model::new(s).unwrap();
    m.reset_at(60.0, 6);
    for _ in 0..2000 {
        m.step(&Inputs::closed(0.0, 0.0, 0.0));
    }
    m.state().speed
}
/// Lateral acceleration [m/s²] 60 ms after a 20° step of the steering wheel at 30 m/s (the
/// transient, where tyre lag and integration show).
fn ay_transient(s: Setup) -> f64 {
    let mut m = Model::new(s).unwrap();
    m.reset_at(30.0, 4);
    for k in 0..60 {
        let sw = 20f64.to_radians() * (k as f64 / 10.0).min(1.0);
        m.step(&Inputs::prescribed(sw, 30.0));
    }
    m.state().acceleration[1]
}
/// Driver's torque [N·m] summed in magnitude over a fast 2 Hz, 30° weave at 30 m/s (column
/// inertia, damping, friction and compliance all act through the steering rate).
fn torque_weave(s: Setup) -> f64 {
    let mut m = Model::new(s).unwrap();
    m.reset_at(30.0, 4);
    let mut sum = 0.0;
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        let sw = 30f64.to_radians() * (std::f64::consts::TAU * 2.0 * t).sin();
        m.step(&Inputs::prescribed(sw, 30.0));
        sum += m.state().steering.column_torque_nm.abs();
    }
    sum * 1e-3
}
/// Driver's torque [N·m] at the end of a slow steering ramp (0.5 °/s for 2 s) at 10 m/s: the
/// rate is tiny, so the friction's smoothing speed decides how much friction acts.
fn torque_slow_ramp(s: Setup) -> f64 {
    let mut m = Model::new(s).unwrap();
    m.reset_at(10.0, 2);
    for k in 0..2000 {
        let sw = 0.5f64.to_radians() * k as f64 * 1e-3;
        m.step(&Inputs::prescribed(sw, 10.0));
    }
    m.state().steering.column_torque_nm
}

/// Driver's torque magnitude [N·m] at the end of a 45 °/s steering ramp to 30° at standstill,
/// brakes on (the bore torque's regime).
fn torque_standstill(s: Setup) -> f64 {
    let mut m = Model::new(s).unwrap();
    m.reset_at(0.0, 1);
    for k in 0..667 {
        let sw = 45f64.to_radians() * k as f64 * 1e-3;
        m.step(&Inputs::closed(sw, 0.0, 30.0));
    }
    m.state().steering.column_torque_nm.abs()
}
/// Driver's torque [N·m] over a 1 Hz, 20° weave at a prescribed 2.5 m/s (parking speed, above
/// the file's 1.5 m/s blend: turn slip's regime), summed in magnitude.
fn torque_parking(s: Setup) -> f64 {
    let mut m = Model::new(s).unwrap();
    m.reset_at(2.5, 1);
    let mut sum = 0.0;
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        let sw = 20f64.to_radians() * (std::f64::consts::TAU * t).sin();
        m.step(&Inputs::prescribed(sw, 2.5));
        sum += m.state().steering.column_torque_nm.abs();
    }
    sum * 1e-3
}

/// How the figure must move when the option grows (or changes as given).
#[derive(Debug, Clone, Copy)]
enum Expect {
    Up,
    Down,
    /// Changes; physics gives no single direction for this manoeuvre (reason in the row).
    Changes,
}

struct Row {
    option: &'static str,
    change: fn(&mut Options),
    manoeuvre: Manoeuvre,
    expect: Expect,
    why: &'static str,
}

fn rows() -> Vec<Row> {
    use Expect::*;
    vec![
        Row {
            option: "integration.substeps",
            change: |o| o.substeps = 4,
            manoeuvre: ay_transient,
            expect: Changes,
            why: "a smaller integration step changes the discretisation error, either sign",
        },
        Row {
            option: "tyre.model",
            change: |o| o.tyre.model = TyreModelKind::Tbc,
            manoeuvre: ay_limit,
            expect: Changes,
            why: "another tyre model: the TBC fit's limit differs from the MF's",
        },
        Row {
            option: "tyre.relaxation_front",
            change: |o| o.tyre.relaxation[0] = !o.tyre.relaxation[0],
            manoeuvre: ay_transient,
            expect: Changes,
            why: "relaxation lags the front slip build-up (which sign depends on the file's setting)",
        },
        Row {
            option: "tyre.relaxation_rear",
            change: |o| o.tyre.relaxation[1] = !o.tyre.relaxation[1],
            manoeuvre: ay_transient,
            expect: Changes,
            why: "relaxation lags the rear slip build-up",
        },
        Row {
            option: "tyre.relaxation_length_scale",
            change: |o| o.tyre.relaxation_length_scale = 2.0,
            manoeuvre: ay_transient,
            expect: Down,
            why: "longer relaxation lengths: the lateral force builds up more slowly after a step",
        },
        Row {
            option: "tyre.load_sensitivity_scale",
            change: |o| o.tyre.load_sensitivity_scale = 2.0,
            manoeuvre: ay_limit,
            expect: Changes,
            why: "friction rises below the nominal load and falls above it; the corner mixes both",
        },
        Row {
            option: "tyre.grip_scale",
            change: |o| o.tyre.grip_scale = 1.2,
            manoeuvre: ay_limit,
            expect: Up,
            why: "the limit lateral acceleration is set by the friction level",
        },
        Row {
            option: "tyre.camber_sensitivity",
            change: |o| o.tyre.camber_sensitivity = 3.0,
            manoeuvre: ay_linear,
            expect: Changes,
            why: "camber thrust's sign depends on each wheel's camber to the road",
        },
        Row {
            option: "tyre.turn_slip",
            change: |o| o.tyre.turn_slip = !o.tyre.turn_slip,
            manoeuvre: torque_parking,
            expect: Changes,
            why: "turn slip adds the spin moment of a wheel turning on its patch",
        },
        Row {
            option: "tyre.bore_torque",
            change: |o| o.tyre.bore_torque = !o.tyre.bore_torque,
            manoeuvre: torque_standstill,
            expect: Changes,
            why: "the twisting patch resists steering at standstill (which way the row goes depends on the file's switch)",
        },
        Row {
            option: "tyre.low_speed_blend",
            change: |o| o.tyre.low_speed_blend_mps = 5.0,
            manoeuvre: torque_parking,
            expect: Changes,
            why: "at 2.5 m/s the bore model acts only when the blend speed is above it",
        },
        Row {
            option: "tyre.lateral_only",
            change: |o| o.tyre.lateral_only = !o.tyre.lateral_only,
            manoeuvre: coast_speed,
            expect: Up,
            why: "without the tyres' Fx and My, engine braking and rolling resistance no longer \
                  slow the coasting car, only the aero drag does",
        },
        Row {
            option: "aero.front_downforce_scale",
            change: |o| o.front_downforce_scale = 1.5,
            manoeuvre: front_load,
            expect: Up,
            why: "more front downforce loads the front tyres",
        },
        Row {
            option: "aero.rear_downforce_scale",
            change: |o| o.rear_downforce_scale = 1.5,
            manoeuvre: rear_load,
            expect: Up,
            why: "more rear downforce loads the rear tyres",
        },
        Row {
            option: "aero.drag_scale",
            change: |o| o.drag_scale = 2.0,
            manoeuvre: coast_speed,
            expect: Down,
            why: "more drag slows a coasting car faster",
        },
        Row {
            option: "suspension.arb_front_scale",
            change: |o| o.arb_front_scale = 3.0,
            manoeuvre: roll,
            expect: Down,
            why: "a stiffer bar raises the roll stiffness",
        },
        Row {
            option: "suspension.arb_rear_scale",
            change: |o| o.arb_rear_scale = 3.0,
            manoeuvre: roll,
            expect: Down,
            why: "a stiffer bar raises the roll stiffness",
        },
        Row {
            option: "suspension.bump_stop_gap",
            change: |o| o.bump_stop_gap = 0.002,
            manoeuvre: front_travel,
            expect: Down,
            why: "a stop engaging after 2 mm limits the downforce's compression",
        },
        Row {
            option: "suspension.bump_stop_rate",
            change: |o| {
                o.bump_stop_gap = 0.002;
                o.bump_stop_rate *= 4.0;
            },
            manoeuvre: front_travel,
            expect: Down,
            why: "with the stop engaged (2 mm gap in both runs' second one) a stiffer stop compresses less; \
                  the first run has the file's gap, so this row also checks the rate acts at all",
        },
        Row {
            option: "suspension.bump_stop_progression",
            change: |o| {
                o.bump_stop_gap = 0.002;
                o.bump_stop_progression = 0.0005;
            },
            manoeuvre: front_travel,
            expect: Down,
            why: "with the stop engaged a quicker progression stiffens it (first run: the file's gap)",
        },
        Row {
            option: "steering.column_filter_frequency",
            change: |o| o.steering.column_filter_hz = 3.0,
            manoeuvre: torque_weave,
            expect: Changes,
            why: "a slower filter lags the rate and acceleration the column terms see",
        },
        Row {
            option: "suspension.droop_limit",
            change: |o| o.droop_limit = 0.001,
            manoeuvre: inner_travel,
            expect: Up,
            why: "a 1 mm droop strap stops the unloading inner wheel from drooping further",
        },
        Row {
            option: "steering.column_inertia",
            change: |o| o.steering.column_inertia = 0.2,
            manoeuvre: torque_weave,
            expect: Changes,
            why: "inertia torque J·θ̈ adds to or subtracts from the rack torque over the weave",
        },
        Row {
            option: "steering.column_damping",
            change: |o| o.steering.column_damping = 2.0,
            manoeuvre: torque_weave,
            expect: Changes,
            why: "damping torque c·θ̇ is in phase with rate, the rack torque with angle",
        },
        Row {
            option: "steering.column_friction",
            change: |o| o.steering.column_friction = 3.0,
            manoeuvre: torque_weave,
            expect: Changes,
            why: "friction opposes the rate, not the angle",
        },
        Row {
            option: "steering.friction_velocity",
            change: |o| o.steering.friction_velocity = 1.0,
            manoeuvre: torque_slow_ramp,
            expect: Changes,
            why: "at 0.5 °/s the tanh smoothing speed decides how much of the friction acts",
        },
        Row {
            option: "steering.column_compliance",
            change: |o| o.steering.column_compliance = !o.steering.column_compliance,
            manoeuvre: torque_weave,
            expect: Changes,
            why: "a twisting column filters the torque at the hands",
        },
        Row {
            option: "steering.column_stiffness",
            change: |o| {
                o.steering.column_compliance = true;
                o.steering.column_stiffness = 300.0;
            },
            manoeuvre: torque_weave,
            expect: Changes,
            why: "acts only with column_compliance on (documented); the soft column lags the wheel",
        },
        Row {
            option: "steering.column_twist_damping",
            change: |o| {
                o.steering.column_compliance = true;
                o.steering.column_twist_damping = 20.0;
            },
            manoeuvre: torque_weave,
            expect: Changes,
            why: "acts only with column_compliance on: damping of the twist adds a rate term at the hands",
        },
        Row {
            option: "steering.steering_ratio_scale",
            change: |o| o.steering.steering_ratio_scale = 1.2,
            manoeuvre: ay_linear,
            expect: Down,
            why: "a larger ratio gives less road-wheel angle for the same steering-wheel angle",
        },
        Row {
            option: "steering.caster_trail_offset",
            change: |o| o.steering.caster_trail_offset = 0.010,
            manoeuvre: torque_linear,
            expect: Up,
            why: "more mechanical trail: a longer lever for the lateral force about the kingpin",
        },
    ]
}

/// Each option's row, one line of output per option so a failure says which.
#[test]
fn every_option_acts_when_the_model_is_rebuilt() {
    let base = setup();
    let mut failures = Vec::new();
    for r in rows() {
        let before = (r.manoeuvre)(base.clone());
        let mut changed = base.clone();
        (r.change)(&mut changed.options);
        let after = (r.manoeuvre)(changed);
        let rel = (after - before) / before.abs().max(1e-9);
        let ok = match r.expect {
            Expect::Up => rel > 1e-3,
            Expect::Down => rel < -1e-3,
            Expect::Changes => rel.abs() > 1e-4,
        };
        eprintln!(
            "{:32} {:>12.5} -> {:>12.5} ({:+.3} %) expect {:?}: {}",
            r.option,
            before,
            after,
            100.0 * rel,
            r.expect,
            if ok { "ok" } else { "FAIL" }
        );
        if !ok {
            failures.push(format!("{} ({})", r.option, r.why));
        }
    }
    assert!(
        failures.is_empty(),
        "options that did not act: {failures:?}"
    );
}

/// The table covers every numeric and switch option the options file has (a new option without
/// a row fails here). The file's keys are read from the F312 options.toml.
#[test]
fn the_table_covers_every_option_of_the_file() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312/options.toml"),
    )
    .unwrap();
    let doc: toml::Table = text.parse().unwrap();
    let covered: Vec<&str> = rows().iter().map(|r| r.option).collect();
    let mut missing = Vec::new();
    for (section, v) in &doc {
        if section == "measurement" {
            continue; // measured channels, tested in measurement.rs
        }
        for key in v.as_table().unwrap().keys() {
            let name = format!("{section}.{key}");
            if !covered.contains(&name.as_str()) {
                missing.push(name);
            }
        }
    }
    assert!(missing.is_empty(), "options without a row: {missing:?}");
}
