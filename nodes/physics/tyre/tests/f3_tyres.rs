//! The F3 tyre files reproduce every figure the thesis gives (within 2 %), computed by the
//! evaluator from vehicles/f312/tyres/{front,rear}.tir. Expected numbers are the thesis's.

use rigsim_tyre::analysis::*;
use rigsim_tyre::{Mode, Tyre, TyreInput};
use std::path::PathBuf;

const G: f64 = 9.81;
const M: Mode = Mode::M121;

fn tyre(side: &str) -> Tyre {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../../../vehicles/f312/tyres/{side}.tir"));
    Tyre::from_file(p).unwrap()
}

fn within(actual: f64, expected: f64, what: &str) {
    let rel = (actual - expected).abs() / expected.abs();
    println!(
        "{what}: {actual:.6} (thesis {expected}, {:.3} %)",
        rel * 100.0
    );
    assert!(
        rel <= 0.02,
        "{what}: {actual} vs {expected} ({:.2} %)",
        rel * 100.0
    );
}

#[test]
fn dimensions_and_nominal_loads() {
    for (side, fnom) in [("front", 2244.4), ("rear", 2339.0)] {
        let t = tyre(side);
        assert_eq!(t.p.FITTYP, 61.0);
        assert_eq!(t.p.FNOMIN, fnom); // thesis App. B.1
        assert_eq!(t.p.UNLOADED_RADIUS, 0.2755);
        assert_eq!(t.p.WIDTH, 0.20);
        assert!((t.p.RIM_RADIUS - 13.0 * 0.0254 / 2.0).abs() < 1e-9);
        assert!(t.unknown_keys().is_empty(), "{:?}", t.unknown_keys());
    }
    let f = tyre("front");
    assert_eq!((f.p.PDX1, f.p.PDX2, f.p.PDX3), (2.111, -0.16207, 19.902)); // thesis eq. B.3
}

#[test]
fn front_peak_friction_at_static_load() {
    let t = tyre("front");
    let fz = 120.0 * G; // thesis 4.2.2: static front wheel load 120 kg
    within(peak_lateral(&t, fz, 0.0, M).1, 1.8018, "front peak Fy/Fz");
    within(
        peak_longitudinal(&t, fz, 0.0, M).1,
        2.1982,
        "front peak Fx/Fz",
    );
}

#[test]
fn pneumatic_trail() {
    // thesis App. B.6: 9.674 mm at 980.7 N (front), 14.894 mm at 1471.0 N (rear).
    within(
        trail_at_zero_slip(&tyre("front"), 980.7, M),
        9.674e-3,
        "front trail",
    );
    within(
        trail_at_zero_slip(&tyre("rear"), 1471.0, M),
        14.894e-3,
        "rear trail",
    );
}

#[test]
fn lateral_load_sensitivity() {
    // thesis App. B.3: grip multiplier 0.816 at 8000 N, reference load 100 N (thesis 4.2.3).
    within(
        grip_multiplier_lateral(&tyre("front"), 8000.0, 100.0, M),
        0.816,
        "front grip multiplier 8000 N",
    );
    // thesis §4.2.3 / App. B.3: the decrease is linear in load, so in between the multiplier
    // lies on the straight line from 1.0 at the reference load to 0.816 at 8000 N.
    for fz in [1000.0, 2500.0, 4000.0, 6000.0] {
        let line = 1.0 - (1.0 - 0.816) * (fz - 100.0) / (8000.0 - 100.0);
        within(
            grip_multiplier_lateral(&tyre("front"), fz, 100.0, M),
            line,
            &format!("front grip multiplier {fz} N (linear)"),
        );
    }
}

#[test]
fn camber_gain() {
    // thesis App. B.5 / issue 3: ≈1.7 % peak lateral gain at ≈2.2° (front) and ≈3.2° (rear),
    // evaluated at the static loads (120 kg front, 165 kg rear).
    for (side, fz, deg) in [("front", 120.0 * G, 2.2), ("rear", 165.0 * G, 3.2)] {
        let (g, gain) = camber_peak(&tyre(side), fz, 6f64.to_radians(), M);
        within(
            g.to_degrees(),
            deg,
            &format!("{side} peak-grip camber [deg]"),
        );
        within(gain, 0.017, &format!("{side} camber grip gain"));
    }
}

#[test]
fn vertical_stiffness() {
    for side in ["front", "rear"] {
        let t = tyre(side);
        let o = t.evaluate(&TyreInput::new(t.p.FNOMIN, 0.0, 0.0, 0.0, 0.0, 16.7), M);
        within(o.cz_npm, 170e3, &format!("{side} Cz at FNOMIN [N/m]"));
    }
}

#[test]
fn rear_is_physically_sane_from_250_to_5000_n() {
    // thesis §4.2.5/§6.5: the real rear fit collapses and reverses Fy at high load; ours must
    // not. Checked: Fy < 0 for every alpha in (0, 0.35] (ISO-W), no collapse beyond the peak
    // (|Fy| at 0.35 rad ≥ 60 % of peak), peak |Fy| and |Kya| increasing with load, same for Fx.
    let t = tyre("rear");
    let (mut last_peak, mut last_kya, mut last_fx) = (0.0, 0.0, 0.0);
    for i in 1..=20 {
        let fz = 250.0 * i as f64;
        let mut peak: f64 = 0.0;
        for j in 1..=70 {
            let a = 0.005 * j as f64;
            let fy = t
                .evaluate(&TyreInput::new(fz, 0.0, a, 0.0, 0.0, 30.0), M)
                .fy;
            assert!(fy < 0.0, "Fz {fz}: Fy({a}) = {fy} reverses");
            peak = peak.max(-fy);
        }
        let end = -t
            .evaluate(&TyreInput::new(fz, 0.0, 0.35, 0.0, 0.0, 30.0), M)
            .fy;
        assert!(
            end >= 0.6 * peak,
            "Fz {fz}: Fy collapses ({end} vs peak {peak})"
        );
        assert!(peak > last_peak, "Fz {fz}: peak Fy not increasing");
        let kya = -t.cornering_stiffness(fz, 0.0);
        assert!(kya > last_kya, "Fz {fz}: |Kya| not increasing");
        let fx = peak_longitudinal(&t, fz, 0.0, M).1 * fz;
        assert!(fx > last_fx, "Fz {fz}: peak Fx not increasing");
        (last_peak, last_kya, last_fx) = (peak, kya, fx);
    }
}

#[test]
fn front_peak_slip_angle_minimum() {
    // thesis App. B.2: lowest peak slip angle 4.3° at 2010 N.
    let t = tyre("front");
    within(
        peak_lateral(&t, 2010.0, 0.0, M).0.abs().to_degrees(),
        4.3,
        "front peak slip angle at 2010 N",
    );
}
