//! The contact forces act in the road frame, not along the tilted body axes.
//!
//! Physical law used throughout: the car's centre of mass accelerates, in the ground frame, by
//! (sum of the external forces) / mass. The external forces are gravity (vertical), aero and,
//! at each contact, the tyre's longitudinal / lateral force in the road plane (along / across the
//! wheel's heading projected on the road) and its normal load along the road normal. None of
//! these depends on how the sprung body is pitched or rolled on its springs, so a body attitude
//! alone must not push the car along the ground. (A model that applies the tyre and suspension
//! forces along body axes while resolving gravity into them gets an unbalanced g·sin(pitch)
//! along x and g·sin(roll) along y.)
use rigsim_physics::model::{DT, G};
use rigsim_physics::*;
use std::path::Path;

fn setup() -> Setup {
    Setup::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312")).unwrap()
}

/// Body → world rotation for ModelState::orientation (roll φ, pitch θ, yaw ψ), from nalgebra —
/// not the model's own code: `from_euler_angles` applies roll, then pitch, then yaw
/// (R = Rz·Ry·Rx, the convention ModelState documents).
fn rotation(e: [f64; 3]) -> nalgebra::Rotation3<f64> {
    nalgebra::Rotation3::from_euler_angles(e[0], e[1], e[2])
}

fn mul(r: &nalgebra::Rotation3<f64>, v: [f64; 3]) -> [f64; 3] {
    (r * nalgebra::Vector3::from(v)).into()
}

/// CG velocity in the world frame [m/s].
fn world_velocity(s: &ModelState) -> [f64; 3] {
    mul(&rotation(s.orientation), s.velocity)
}

/// Parked in neutral, brakes off, on level ground with one pair of wheels on a level 20 mm
/// plank (its edge between the axles, so every contact patch is level): returns the body
/// attitude [roll, pitch] after 3 s of settling and the mean ground-frame acceleration of the
/// CG over the next 5 s (Δv / 5 s, world x/y) [m/s²].
fn parked_on_a_plank(plank: impl Fn(f64, f64) -> f64) -> ([f64; 2], [f64; 2]) {
    let mut m = Model::new(setup()).unwrap();
    m.reset_at(0.0, 0);
    let park = Inputs::closed(0.0, 0.0, 0.0);
    for _ in 0..3000 {
        m.step_on(&park, &plank);
    }
    let v0 = world_velocity(m.state());
    for _ in 0..5000 {
        m.step_on(&park, &plank);
    }
    let s = m.state();
    let v1 = world_velocity(s);
    (
        [s.orientation[0], s.orientation[1]],
        [(v1[0] - v0[0]) / 5.0, (v1[1] - v0[1]) / 5.0],
    )
}

/// Front wheels on the plank: the body sits nose-up by ≈ 20 mm / 2.8 m wheelbase = 0.41° more
/// than its static attitude, yet every external force is vertical, so the free car must not
/// accelerate along the ground. Expected: 0 (what remains is the rolling-resistance decay of
/// the settling bounce's leftover speed, < 1 cm/s, i.e. < 0.002 m/s² over the 5 s). Bound: a
/// tenth of g·sin(pitch) — the push a body-axis gravity term would give (≈ 0.07 m/s² here).
#[test]
fn parked_nose_up_on_a_plank_does_not_creep() {
    let ([_, pitch], a) = parked_on_a_plank(|x: f64, _y: f64| if x > 0.0 { 0.02 } else { 0.0 });
    // The setup does what the test needs: the body is pitched nose-up (ISO pitch < 0).
    assert!(
        pitch < -0.004,
        "pitch {pitch} rad: the plank should tilt the body nose-up"
    );
    let bound = 0.1 * G * pitch.sin().abs();
    println!(
        "plank under the front wheels: pitch {:.3}°, mean ground acceleration ({:+.2e}, {:+.2e}) m/s², bound {bound:.2e}",
        pitch.to_degrees(),
        a[0],
        a[1]
    );
    assert!(
        a[0].hypot(a[1]) < bound,
        "pitched {:.3}° at rest on level ground, the car accelerates by {a:?} m/s²",
        pitch.to_degrees()
    );
}

/// Σ over the corners of the tyre force in the (flat, level) road plane, world x/y [N]: Fx
/// along the wheel's heading projected on the road, Fy across it (ISO-W axes). `attitude` is
/// the body orientation the forces were computed at.
fn horizontal_contact_force(s: &ModelState, attitude: [f64; 3]) -> [f64; 2] {
    let r = rotation(attitude);
    let mut f = [0.0; 2];
    for c in &s.corners {
        let (sd, cd) = c.steer.sin_cos();
        let w = mul(&r, [cd, sd, 0.0]);
        let n = w[0].hypot(w[1]);
        let tx = [w[0] / n, w[1] / n];
        let ty = [-tx[1], tx[0]];
        f[0] += c.fx * tx[0] + c.fy * ty[0];
        f[1] += c.fx * tx[1] + c.fy * ty[1];
    }
    f
}

/// Newton's second law in the ground frame, tick by tick, while cornering at 150 km/h at
/// ≈ 1.3 g with a 20 bar brake application in the turn (body rolled ≈ 0.4° and pitched up to
/// ≈ 0.4° by the load transfer): the change of the CG's horizontal velocity over each 1 ms tick
/// times the total mass equals the sum of the horizontal external forces of that tick — the
/// tyre forces in the road plane (at the attitude the tick started from) and the aero drag
/// against the CG's velocity (flat road: the normal loads and the downforce are vertical).
/// Exact in the model's discrete dynamics up to rounding (≈ m·|v|·ε/dt ≈ 1e-8 N); bound
/// 0.01 N, a millionth of the ≈ 7 kN acting. A body-axis term m·g·sin(roll) at 0.4° of roll
/// would be ≈ 40 N.
#[test]
fn ground_frame_acceleration_is_the_contact_and_aero_forces_over_the_mass() {
    let s = setup();
    let mass = s.vehicle.masses.total_kg;
    let mut m = Model::new(s).unwrap();
    m.reset_at(150.0 / 3.6, 4);
    let input = |k: usize| {
        let t = k as f64 * DT;
        // Turn in over 1 s, hold; brake 20 bar from 2 s to 2.5 s, part throttle otherwise.
        let sw = 0.2 * (t / 1.0).min(1.0);
        if (2.0..2.5).contains(&t) {
            Inputs::closed(sw, 0.0, 20.0)
        } else {
            Inputs::closed(sw, 0.35, 0.0)
        }
    };
    let mut k = 0;
    while k < 1500 {
        m.step(&input(k));
        k += 1;
    }
    let (mut worst, mut worst_at, mut max_roll, mut max_pitch, mut max_ay) =
        (0.0f64, 0, 0.0f64, 0.0f64, 0.0f64);
    let mut prev = *m.state();
    while k < 3000 {
        m.step(&input(k));
        let now = *m.state();
        let v0 = world_velocity(&prev);
        let v1 = world_velocity(&now);
        let accel = [(v1[0] - v0[0]) / DT, (v1[1] - v0[1]) / DT];
        let tyres = horizontal_contact_force(&now, prev.orientation);
        // Drag against the CG's velocity at the start of the tick (its horizontal part).
        let vmag = (v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2]).sqrt();
        let drag = now.aero_n[2].abs();
        let force = [
            tyres[0] - drag * v0[0] / vmag,
            tyres[1] - drag * v0[1] / vmag,
        ];
        let err = (mass * accel[0] - force[0]).hypot(mass * accel[1] - force[1]);
        if err > worst {
            worst = err;
            worst_at = k;
        }
        max_roll = max_roll.max(now.orientation[0].abs());
        max_pitch = max_pitch.max(now.orientation[1].abs());
        max_ay = max_ay.max(accel[1].hypot(accel[0]));
        prev = now;
        k += 1;
    }
    println!(
        "worst |m·a − ΣF| {worst:.3e} N at tick {worst_at} (max roll {:.2}°, max pitch {:.2}°, max |a| {:.1} m/s²)",
        max_roll.to_degrees(),
        max_pitch.to_degrees(),
        max_ay
    );
    // The manoeuvre does what the test needs: hard cornering (> 1.2 g) with the body rolled.
    assert!(
        max_ay > 12.0 && max_roll > 0.005,
        "max |a| {max_ay}, max roll {max_roll}"
    );
    assert!(
        worst < 0.01,
        "m·a − ΣF reached {worst:.2} N at tick {worst_at} (max roll {:.2}°, pitch {:.2}°)",
        max_roll.to_degrees(),
        max_pitch.to_degrees()
    );
}

/// Coasting in neutral from 30 m/s on a uniform grade (after a smooth 30 m transition from the
/// flat): the deceleration along the road is the hand calculation from the forces,
///
/// d · (m + Σ J_i / (re_i · rl_i)) = ½ ρ CxA v² + Σ |My_i| / rl_i + m g sin α,
///
/// (each wheel: J ω̇ = −Fx·rl − |My| with ω̇ = −d / re; the car: m d = −ΣFx + drag + m g sin α),
/// with α = atan(grade), My from the tyre file at each wheel's load, camber and speed,
/// rl = R0 − Fz/Kz, CxA and ρ from aero.toml, J from masses.toml. The grade acts only through
/// the tilted road normals (the contact forces) — without them an uphill would cost nothing.
/// Measured: least-squares slope of speed over the 1 s window; hand: its mean over the window.
/// Tolerance: 0.5 % of the force budget (drag + rolling + |grade| over the effective mass) —
/// what the calculation leaves out (tyre damping in rl, slip relaxation, the speed's curvature
/// within the window) is far smaller; a grade term missing or on the wrong mass is > 5 %.
#[test]
fn coasting_on_a_grade_decelerates_by_the_forces() {
    use rigsim_tyre::{Mode, TyreInput};
    let s = setup();
    let mass = s.vehicle.masses.total_kg;
    let aero = &s.vehicle.aero;
    let half_rho_cxa = 0.5 * aero.air_density_kg_per_m3 * aero.drag_area_m2;
    let j = [
        s.vehicle.masses.front_corner.wheel_spin_inertia_kg_m2,
        s.vehicle.masses.rear_corner.wheel_spin_inertia_kg_m2,
    ];
    for grade in [0.0, 0.05, -0.05] {
        // Flat to x0, a parabolic blend over L, then the grade: continuous height and slope.
        let (x0, l) = (5.0, 30.0);
        let road = move |x: f64, _y: f64| {
            if x < x0 {
                0.0
            } else if x < x0 + l {
                grade * (x - x0) * (x - x0) / (2.0 * l)
            } else {
                grade * (x - x0 - 0.5 * l)
            }
        };
        let mut m = Model::new(s.clone()).unwrap();
        m.reset_at(30.0, 0);
        let coast = Inputs::closed(0.0, 0.0, 0.0);
        let mut window = Vec::new();
        for k in 0..3500 {
            m.step_on(&coast, &road);
            if k >= 2500 {
                window.push(*m.state());
            }
        }
        assert!(
            window[0].position[0] > x0 + l + 20.0,
            "on the grade by the window"
        );
        let n = window.len() as f64;
        let tm = window.iter().map(|w| w.t).sum::<f64>() / n;
        let vm = window.iter().map(|w| w.speed).sum::<f64>() / n;
        let sxy: f64 = window.iter().map(|w| (w.t - tm) * (w.speed - vm)).sum();
        let sxx: f64 = window.iter().map(|w| (w.t - tm) * (w.t - tm)).sum();
        let measured = -sxy / sxx;
        let sin_a = grade / (1.0f64 + grade * grade).sqrt();
        let mut hand = 0.0;
        let mut budget = 0.0;
        for w in &window {
            let v = w.velocity[0];
            let drag = half_rho_cxa * v * v;
            let (mut roll, mut m_eff) = (0.0, mass);
            for (i, c) in w.corners.iter().enumerate() {
                let t = &s.tyres[i / 2];
                let rl = t.p.UNLOADED_RADIUS - c.fz / t.p.VERTICAL_STIFFNESS;
                let f =
                    t.evaluate_forces(&TyreInput::new(c.fz, 0.0, 0.0, c.gamma, 0.0, v), Mode::M121);
                roll += f.my.abs() / rl;
                m_eff += j[i / 2] / (c.rolling_radius * rl);
            }
            hand += (drag + roll + mass * G * sin_a) / m_eff / n;
            budget += (drag + roll + mass * G * sin_a.abs()) / m_eff / n;
        }
        println!(
            "grade {:+.0} %: measured {measured:.4} m/s², hand calculation {hand:.4} m/s² ({:+.3} % of the {budget:.3} m/s² budget)",
            grade * 100.0,
            100.0 * (measured - hand) / budget
        );
        assert!(
            (measured - hand).abs() <= 0.005 * budget,
            "grade {grade}: measured {measured:.4} m/s², hand {hand:.4} m/s²"
        );
    }
}
