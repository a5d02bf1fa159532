//! The speed profile against hand formulas, the gear shifter, and parameter checks.

use rigsim_driver::gears::GearShifter;
use rigsim_driver::{Driver, DriverMode, DriverParams, SpeedProfile};
use rigsim_track::Track;

fn track(name: &str) -> Track {
    Track::load(format!(
        "{}/../../tracks/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn skidpad_profile_is_the_cornering_limit() {
    let t = track("skidpad.toml");
    // Hand: v = sqrt(a_lat/κ) = sqrt(2·9.81·50) = 31.32 m/s everywhere on the R 50 m circle.
    let p = DriverParams::default();
    let prof = SpeedProfile::new(&t, &p);
    let v = (2.0 * 9.81 * 50.0f64).sqrt();
    for k in 0..20 {
        assert!((prof.speed_at(k as f64 * 15.0) - v).abs() < 1e-9);
    }
    // With downforce: v² = a0/(κ − k) (from v²κ = a0 + k·v²): k = 0.004 → v = sqrt(19.62/0.016).
    let p = DriverParams {
        a_lat_per_v2_1pm: 0.004,
        ..DriverParams::default()
    };
    let prof = SpeedProfile::new(&t, &p);
    assert!((prof.speed_at(100.0) - (19.62f64 / 0.016).sqrt()).abs() < 1e-9);
}

#[test]
fn straight_profile_brakes_to_a_stop_at_the_end() {
    let t = track("straight.toml");
    let p = DriverParams::default();
    let prof = SpeedProfile::new(&t, &p);
    // Hand: v(s) = min(v_max, sqrt(2·a_brake·(L − s))) near the end of the 2 km strip.
    for d in [10.0, 50.0, 150.0] {
        let want = (2.0 * p.a_brake_max_mps2 * d).sqrt().min(p.max_speed_mps);
        assert!(
            (prof.speed_at(2000.0 - d) - want).abs() < 1e-6,
            "at {d} m from the end"
        );
    }
    assert_eq!(prof.speed_at(2000.0), 0.0);
    // From s = 0 (v = v_max cap at the start, nothing to brake for) the top speed holds.
    assert!((prof.speed_at(500.0) - p.max_speed_mps).abs() < 1e-9);
}

#[test]
fn default_circuit_profile_brakes_into_the_hairpin() {
    let t = track("default.toml");
    let p = DriverParams::default();
    let prof = SpeedProfile::new(&t, &p);
    let hairpin = t
        .segments()
        .iter()
        .find(|s| s.name.as_deref() == Some("T2"))
        .unwrap();
    let apex = hairpin.s_start_m + 0.5 * hairpin.length_m;
    // Hand: at the R 30 m apex v = sqrt(2·9.81·30) = 24.26 m/s (≈ 87 km/h).
    assert!((prof.speed_at(apex) - (2.0 * 9.81 * 30.0f64).sqrt()).abs() < 0.05);
    // Braking never exceeds a_brake: d(v²/2)/ds ≥ −a_brake along the lap; acceleration never
    // exceeds a_accel.
    let mut s = 0.0;
    while s < t.length_m() {
        let a = prof.accel_at(s);
        assert!(
            a >= -p.a_brake_max_mps2 - 1e-6 && a <= p.a_accel_max_mps2 + 1e-6,
            "a = {a} at s = {s}"
        );
        s += 0.7;
    }
    // Periodic: the profile is continuous across the start line.
    assert!((prof.speed_at(t.length_m() - 1e-6) - prof.speed_at(0.0)).abs() < 1e-3);
}

#[test]
fn gear_shifter_uses_rpm_thresholds_with_a_holdoff() {
    // Defaults: up above 7300 rpm, down below 4200 rpm, paddle held 0.05 s, hold-off 0.3 s.
    let p = DriverParams::default();
    let mut g = GearShifter::default();
    assert_eq!(g.step(&p, 0, 1000.0, 0.0, true), (true, false)); // neutral → first: press
    assert_eq!(g.step(&p, 1, 1000.0, 0.049, true), (true, false)); // still held
    assert_eq!(g.step(&p, 1, 7500.0, 0.05, true), (false, false)); // released, hold-off
    assert_eq!(g.step(&p, 1, 7500.0, 0.29, true), (false, false));
    assert_eq!(g.step(&p, 1, 7500.0, 0.31, true), (true, false)); // over the threshold
    assert_eq!(g.step(&p, 3, 5000.0, 1.0, true), (false, false)); // in the band
    assert_eq!(g.step(&p, 3, 4000.0, 1.5, true), (false, true));
    assert_eq!(g.step(&p, 2, 4000.0, 1.52, true), (false, true)); // press held whatever the gear
    assert_eq!(g.step(&p, 1, 3000.0, 2.0, true), (false, false)); // never below first
    assert_eq!(g.step(&p, 6, 7600.0, 3.0, true), (false, false)); // no seventh
}

#[test]
fn bad_parameters_and_modes_are_refused_with_the_field_named() {
    let t = track("skidpad.toml");
    let p = DriverParams {
        steering_ratio: 0.0,
        ..DriverParams::default()
    };
    let e = Driver::new(p, DriverMode::Lap, &t).unwrap_err().to_string();
    assert_eq!(
        e,
        "driver parameter `steering_ratio` = 0: expected a positive finite number"
    );
    let p = DriverParams {
        downshift_rpm: 8000.0,
        ..DriverParams::default()
    };
    let e = Driver::new(p, DriverMode::Lap, &t).unwrap_err().to_string();
    assert!(
        e.contains("downshift_rpm") && e.contains("upshift_rpm"),
        "{e}"
    );
    let m = DriverMode::ConstantRadius {
        speed_mps: 10.0,
        radius_m: 0.0,
    };
    let e = Driver::new(DriverParams::default(), m, &t)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("radius_m") && e.contains("positive = left"),
        "{e}"
    );
    let m = DriverMode::Weave {
        speed_mps: 10.0,
        amplitude_deg: 10.0,
        frequency_hz: 0.0,
        start_time_s: 0.0,
    };
    assert!(Driver::new(DriverParams::default(), m, &t)
        .unwrap_err()
        .to_string()
        .contains("frequency_hz"));
}

#[test]
fn parameters_for_a_vehicle_follow_the_hand_formulas() {
    use rigsim_driver::VehicleKnowledge;
    let v = VehicleKnowledge {
        mass_kg: 500.0,
        wheelbase_m: 3.0,
        front_weight_share: 0.4,
        front_cornering_stiffness_npr: 50_000.0,
        rear_cornering_stiffness_npr: 100_000.0,
        mu: 2.0,
        cla_m2: 2.0,
        power_w: 150_000.0,
        brake_n_per_bar: 100.0,
        steering_ratio: 0.1,
    };
    let p = DriverParams::for_vehicle(&v, 0.5);
    // K = 500·(0.4/50 000 − 0.6/100 000) = 500·(8e-6 − 6e-6) = 1e-3 rad/(m/s²).
    assert!((p.understeer_gradient_rad_per_mps2 - 1e-3).abs() < 1e-15);
    // a_lat0 = 0.5·2·9.81 = 9.81 m/s²; k = 0.5·2·½·1.225·2/500 = 2.45e-3 1/m.
    assert!((p.a_lat_max_mps2 - 9.81).abs() < 1e-12);
    assert!((p.a_lat_per_v2_1pm - 2.45e-3).abs() < 1e-15);
    // 300 W/kg; 500 kg / 100 N/bar = 5 bar per m/s².
    assert!(
        (p.power_to_mass_wpkg - 300.0).abs() < 1e-12 && (p.brake_bar_per_mps2 - 5.0).abs() < 1e-12
    );
    assert_eq!((p.steering_ratio, p.wheelbase_m), (0.1, 3.0));
    p.validate().unwrap();
}
