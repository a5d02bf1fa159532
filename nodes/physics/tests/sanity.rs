//! Physical sanity tests (issue 5 §4). Each expected number comes from a textbook formula
//! evaluated on the same vehicle data (cited per test), not from a previous run.
use rigsim_physics::model::G;
use rigsim_physics::*;
use rigsim_tyre::{Mode, TyreInput};
use rigsim_vehicle::Corner;
use std::path::Path;

fn setup() -> Setup {
    Setup::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312")).unwrap()
}

/// Settle at a prescribed speed and steering-wheel angle; return the final state.
fn steady(setup: &Setup, v: f64, sw: f64, secs: f64) -> ModelState {
    let mut m = Model::new(setup.clone()).unwrap();
    m.reset_at(v, 3);
    for _ in 0..(secs * 1000.0) as usize {
        m.step(&Inputs::prescribed(sw, v));
    }
    *m.state()
}

/// Linear bicycle model (Milliken ch. 5): r = V·δ / (L + K·V²), K = m/L·(b/Cf − a/Cr), δ the
/// mean road-wheel angle, Cf/Cr the axle cornering stiffnesses of the tyre file at each wheel's
/// actual load and camber (taken from the model's own straight-running state, so aero load and
/// static camber are the same in both). At 0.1 g load transfer and roll effects are second
/// order; the tolerance is 5 %.
#[test]
fn yaw_rate_matches_linear_bicycle_model_at_low_ay() {
    let s = setup();
    let v = 20.0;
    let straight = steady(&s, v, 0.0, 2.0);
    let sw = 2f64.to_radians();
    let turn = steady(&s, v, sw, 4.0);
    assert!(
        turn.acceleration[1].abs() / G < 0.2,
        "ay {} g should be low",
        turn.acceleration[1] / G
    );
    let mut c_axle = [0.0; 2];
    for (i, c) in straight.corners.iter().enumerate() {
        c_axle[i / 2] += s.tyres[i / 2].cornering_stiffness(c.fz, c.gamma).abs();
    }
    let mass = s.vehicle.masses.total_kg;
    let l = s.vehicle.masses.wheelbase_m;
    let a = s.vehicle.masses.cg_behind_front_axle_m();
    let b = l - a;
    // K&C: mean road-wheel angle at this rack travel, straight-running wheel travel.
    let rack = sw * s.vehicle.steering.pinion_radius_m();
    let d: f64 = [Corner::FL, Corner::FR]
        .iter()
        .enumerate()
        .map(|(i, c)| {
            s.kc.corner_kc(*c, straight.corners[i].travel, rack)
                .steer_rad
        })
        .sum::<f64>()
        / 2.0;
    let k = mass / l * (b / c_axle[0] - a / c_axle[1]);
    let r_bicycle = v * d / (l + k * v * v);
    let r = turn.angular_velocity[2];
    println!("yaw rate {r:.5} vs bicycle {r_bicycle:.5} rad/s, K = {k:.5}");
    assert!(
        (r / r_bicycle - 1.0).abs() < 0.05,
        "yaw rate {r:.5} vs bicycle {r_bicycle:.5} rad/s (K = {k:.5} rad/(m/s²))"
    );
}

/// Understeer: at the same radius the mean road-wheel angle grows with lateral acceleration
/// (δ = L/R + K·ay with K > 0), found from the constant-radius manoeuvre at two speeds.
#[test]
fn understeer_gradient_is_positive() {
    use rigsim_physics::manoeuvre::{run, Manoeuvre, RunSpec};
    let s = setup();
    let mut out = Vec::new();
    for kmh in [60.0, 100.0] {
        let mut m = Model::new(s.clone()).unwrap();
        let ch = run(
            &mut m,
            &RunSpec {
                manoeuvre: Manoeuvre::ConstantRadius { radius_m: 60.0 },
                speed_kmh: kmh,
                duration_s: 12.0,
                log_hz: 100.0,
            },
        );
        let n = ch.len();
        let mean = |name: &str| ch.column(name).unwrap()[n - 100..].iter().sum::<f64>() / 100.0;
        out.push((mean("ay"), mean("steer_angle")));
    }
    let grad = (out[1].1 - out[0].1) / (out[1].0 - out[0].0);
    println!("constant radius 60 m: {out:?}, gradient {grad:.3} deg/g");
    assert!(out[1].0 > out[0].0 + 0.5, "{out:?}");
    assert!(
        grad > 0.0,
        "steering-wheel angle vs ay at R = 60 m: {out:?}, gradient {grad} deg/g should be > 0"
    );
}

/// Lateral load transfer per axle in steady state: Milliken (RCVD) eq. 18.4 —
/// ΔFz_axle·t = m·ay·[(h − h_rc_axis)·K_axle/(K_f+K_r) + (axle weight share)·h_rc_axle] — with
/// K = springs (wheel rate k·ratio², × t²/2) + anti-roll bar, roll centres from the K&C
/// front-view swing-arm slope (h_rc = t/2 · slope), extended by the tyres' vertical compliance
/// in series per axle (the model has it, and the F312's tyres are about as stiff in roll as its
/// suspension: K_t = kz·t²/2 ≈ 2.1e5 N·m/rad front vs K_s ≈ 2.5e5). Rigid chassis, small
/// angles; per axle i with tyre roll φ_i and chassis roll φ:
///   ΔFz_i·t_i = K_t,i·φ_i = K_s,i·(φ − φ_i) + G_i,   G_i = m·ay·share_i·h_rc,i (geometric part),
///   Σ K_s,i·(φ − φ_i) = m·ay·(h − h_rc_axis)          (elastic part carries the rest),
/// a linear system solved below. Whole-car mass at the CG height: the model's own simplification
/// (its unsprung masses move with the body, module doc of model/mod.rs). ay is the ground-plane
/// lateral acceleration vx·r of the steady turn. Front share and total within 10 % (what the
/// formula leaves out: roll-centre migration with travel, the per-wheel jacking force with
/// unequal left/right Fy, the CG's lateral shift with roll).
#[test]
fn lateral_load_transfer_follows_roll_stiffness_split() {
    let s = setup();
    let st = steady(&s, 25.0, 8f64.to_radians(), 4.0);
    let v = &s.vehicle;
    let mut k_susp = [0.0; 2];
    let mut k_tyre = [0.0; 2];
    let mut h_rc = [0.0; 2];
    let mut track = [0.0; 2];
    for (ax, c) in [(0, Corner::FL), (1, Corner::RL)] {
        let kc = s.kc.corner_kc(c, 0.0, 0.0);
        let t = 2.0 * kc.contact_point_m.y;
        track[ax] = t;
        let kw = v.spring_rate_si(c) * kc.spring_ratio * kc.spring_ratio;
        let arb = v.arb_roll_stiffness_n_m_per_rad(c.axle());
        k_susp[ax] = kw * t * t / 2.0 + arb;
        k_tyre[ax] = s.tyres[ax].p.VERTICAL_STIFFNESS * t * t / 2.0;
        h_rc[ax] = t / 2.0 * kc.contact_lateral_per_travel;
    }
    let m = v.masses.total_kg;
    let l = v.masses.wheelbase_m;
    let a = v.masses.cg_behind_front_axle_m();
    let h = v.masses.cg_height_m;
    let h_axis = h_rc[0] + (h_rc[1] - h_rc[0]) * a / l;
    let ay = st.velocity[0] * st.angular_velocity[2];
    let share = [(l - a) / l, a / l];
    // φ_i = (K_s,i·φ + G_i)/(K_s,i + K_t,i); the elastic balance then gives φ.
    let g: Vec<f64> = (0..2).map(|i| m * ay * share[i] * h_rc[i]).collect();
    let k_ser: Vec<f64> = (0..2)
        .map(|i| k_susp[i] * k_tyre[i] / (k_susp[i] + k_tyre[i]))
        .collect();
    let phi = (m * ay * (h - h_axis)
        + (0..2)
            .map(|i| k_susp[i] * g[i] / (k_susp[i] + k_tyre[i]))
            .sum::<f64>())
        / (k_ser[0] + k_ser[1]);
    let pred: Vec<f64> = (0..2)
        .map(|i| {
            let phi_i = (k_susp[i] * phi + g[i]) / (k_susp[i] + k_tyre[i]);
            k_tyre[i] * phi_i / track[i]
        })
        .collect();
    // the same formula with rigid tyres (Milliken as printed), for the record
    let rigid: Vec<f64> = (0..2)
        .map(|i| {
            m * ay / track[i]
                * ((h - h_axis) * k_susp[i] / (k_susp[0] + k_susp[1]) + share[i] * h_rc[i])
        })
        .collect();
    let c = &st.corners;
    let got = [(c[1].fz - c[0].fz) / 2.0, (c[3].fz - c[2].fz) / 2.0];
    let frac = |x: &[f64]| x[0] / (x[0] + x[1]);
    println!(
        "front share of load transfer {:.3} vs {:.3} (rigid tyres: {:.3}); total {:.1} vs {:.1} N (ay {ay:.3} m/s²)",
        frac(&got),
        frac(&pred),
        frac(&rigid),
        got[0] + got[1],
        pred[0] + pred[1]
    );
    assert!(
        (frac(&got) / frac(&pred) - 1.0).abs() < 0.10,
        "front share of load transfer {:.3} vs {:.3} (pred {pred:?}, got {got:?})",
        frac(&got),
        frac(&pred)
    );
    let total = (got[0] + got[1]) / (pred[0] + pred[1]);
    assert!(
        (total - 1.0).abs() < 0.10,
        "total load transfer ratio {total}"
    );
}

/// Coast-down in neutral from 50 m/s: deceleration = (drag + rolling resistance) / (m + ΣJ/R²)
/// with drag = ½ρ·CxA·v² (aero.toml) and rolling resistance = |My|/R from the tyre file at each
/// wheel's load (QSY1 term). Within 5 %.
#[test]
fn coast_down_follows_drag_and_rolling_resistance() {
    let s = setup();
    let mut m = Model::new(s.clone()).unwrap();
    m.reset_at(50.0, 0);
    for _ in 0..1500 {
        m.step(&Inputs::closed(0.0, 0.0, 0.0));
    }
    let v0 = m.state().speed;
    let st0 = *m.state();
    for _ in 0..200 {
        m.step(&Inputs::closed(0.0, 0.0, 0.0));
    }
    let decel = (v0 - m.state().speed) / 0.2;
    let aero = &s.vehicle.aero;
    let vm = 0.5 * (v0 + m.state().speed);
    let drag = 0.5 * aero.air_density_kg_per_m3 * aero.drag_area_m2 * vm * vm;
    let mut rr = 0.0;
    let mut j_eff = 0.0;
    for (i, c) in st0.corners.iter().enumerate() {
        let t = &s.tyres[i / 2];
        let f = t.evaluate_forces(
            &TyreInput::new(c.fz, 0.0, 0.0, c.gamma, 0.0, vm),
            Mode::M121,
        );
        rr += f.my.abs() / c.rolling_radius;
        let j = if i < 2 {
            s.vehicle.masses.front_corner.wheel_spin_inertia_kg_m2
        } else {
            s.vehicle.masses.rear_corner.wheel_spin_inertia_kg_m2
        };
        j_eff += j / (c.rolling_radius * c.rolling_radius);
    }
    let pred = (drag + rr) / (s.vehicle.masses.total_kg + j_eff);
    println!("coast-down {decel:.4} vs {pred:.4} m/s^2 (drag {drag:.0} N, rolling {rr:.0} N)");
    assert!(
        (decel / pred - 1.0).abs() < 0.05,
        "coast-down {decel:.4} m/s² vs predicted {pred:.4} (drag {drag:.0} N, rolling {rr:.0} N)"
    );
}

/// Braking at 110 bar from 50 m/s: the deceleration never exceeds what the tyres can give, i.e.
/// Σ peak μx·Fz (peak over κ of the tyre file at each wheel's instantaneous load) plus drag.
#[test]
fn braking_at_110_bar_stays_within_tyre_mux() {
    let s = setup();
    let mut m = Model::new(s.clone()).unwrap();
    m.reset_at(50.0, 5);
    for _ in 0..500 {
        m.step(&Inputs::closed(0.0, 0.0, 0.0));
    }
    let mut max_ratio: f64 = 0.0;
    for _ in 0..1500 {
        m.step(&Inputs::closed(0.0, 0.0, 110.0));
        let st = m.state();
        if st.speed < 5.0 {
            break;
        }
        let mut cap = st.aero_n[2].abs();
        for (i, c) in st.corners.iter().enumerate() {
            let t = &s.tyres[i / 2];
            let peak = (1..60)
                .map(|k| {
                    t.evaluate_forces(
                        &TyreInput::new(c.fz, -(k as f64) * 0.005, 0.0, c.gamma, 0.0, st.speed),
                        Mode::M121,
                    )
                    .fx
                    .abs()
                })
                .fold(0.0, f64::max);
            cap += peak;
        }
        let decel_force = -st.acceleration[0] * s.vehicle.masses.total_kg;
        max_ratio = max_ratio.max(decel_force / cap);
    }
    println!("braking 110 bar: max decel force / tyre capacity {max_ratio:.3}");
    assert!(max_ratio > 0.5, "110 bar should brake hard: {max_ratio}");
    assert!(
        max_ratio <= 1.02,
        "deceleration exceeds the tyres' peak: ratio {max_ratio}"
    );
}
