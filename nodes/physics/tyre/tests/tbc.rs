//! rFactor TBC model (thesis ch. 4, App. A) and MF → TBC conversion (App. B).

use rigsim_tyre::tbc::convert::{mf_to_tbc, ConversionSettings};
use rigsim_tyre::tbc::*;
use rigsim_tyre::{MfCoefficients, Tyre};
use std::path::PathBuf;

/// The App. A parameter table, copied verbatim from the thesis text
/// (shared/seed/thesis-steering-forces-f3-simulator.txt, "Parameter Value Description" to
/// "Figure A.1").
fn thesis_text() -> String {
    std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/thesis_app_a.txt"),
    )
    .unwrap()
}

/// A made-up curve (the thesis does not print the baseline slip-curve data): rises to 1 at
/// slip 0.09, falls to 0.8.
fn test_curve() -> SlipCurve {
    let data: Vec<f64> = (0..=40)
        .map(|i| {
            let x = i as f64 / 10.0; // in units of the peak slip
            if x <= 1.0 {
                (std::f64::consts::FRAC_PI_2 * x).sin()
            } else {
                1.0 - 0.2 * ((x - 1.0) / 3.0)
            }
        })
        .collect();
    SlipCurve::new("Default", 0.009, 1.0, data).unwrap()
}

#[test]
fn load_sensitivity_eq_4_3_hand_values() {
    // LoadSens (0.0, 0.5, 16000) at 8000 N: (2+0−1)/16000³·8000³ + (1.5−3)/16000²·8000² + 1
    // = 0.125 − 0.375 + 1 = 0.75 (hand calculation).
    assert!((load_sens_multiplier((0.0, 0.5, 16000.0), 8000.0) - 0.75).abs() < 1e-12);
    assert_eq!(load_sens_multiplier((0.0, 0.5, 16000.0), 0.0), 1.0);
    assert!((load_sens_multiplier((0.0, 0.5, 16000.0), 16000.0) - 0.5).abs() < 1e-12);
    assert_eq!(load_sens_multiplier((0.0, 0.5, 16000.0), 30000.0), 0.5);
    // Half sine: LatPeak (0.1, 0.22, 12000) at 6000 N = 0.1 + 0.12·½ = 0.16.
    assert!((peak_slip_at((0.1, 0.22, 12000.0), 6000.0) - 0.16).abs() < 1e-12);
    assert_eq!(peak_slip_at((0.1, 0.22, 12000.0), 20000.0), 0.22);
}

#[test]
fn parses_thesis_appendix_a_table() {
    let c = parse_thesis_table(&thesis_text(), test_curve()).unwrap();
    assert_eq!(c.dry_lat_long, (1.605, 1.605));
    assert_eq!(c.load_sens_lat, (0.0, 0.5, 16000.0));
    assert_eq!(c.lat_peak, (0.100, 0.22, 12000.0));
    assert_eq!(c.long_peak, (0.100, 0.22, 12000.0));
    assert_eq!(c.camber_lat_long, (3.50, 0.12, 0.28));
    assert_eq!(c.pneumatic_trail_m_per_n, 0.000012);
}

#[test]
fn tbc_model_forces_follow_the_definitions() {
    let c = parse_thesis_table(&thesis_text(), test_curve()).unwrap();
    let fz = 3000.0;
    let py = peak_slip_at(c.lat_peak, fz);
    let mu = 1.605 * load_sens_multiplier(c.load_sens_lat, fz);
    // At the peak slip the normalised curve is 1: |Fy| = DryLat·TLS·Fz, and the trail is 0.
    let f = c.evaluate(fz, 0.0, py.asin(), 0.0);
    assert!((f.fy + mu * fz).abs() < 1e-9 * mu * fz, "{f:?}");
    assert!(f.mz.abs() < 1e-9);
    // At half the peak slip: trail = PneumaticTrail·Fz/2 and Mz = −t·Fy > 0.
    let h = c.evaluate(fz, 0.0, (0.5 * py).asin(), 0.0);
    assert!((h.mz - (-0.5 * 0.000012 * fz * h.fy)).abs() < 1e-9 && h.mz > 0.0);
    // Camber: quarter sine, gain 0.12 at 3.5°: at 1.75° the factor is 1 + 0.12·sin(π/4).
    let g = c.evaluate(fz, 0.0, py.asin(), 1.75f64.to_radians());
    assert!((g.fy / f.fy - (1.0 + 0.12 * std::f64::consts::FRAC_PI_4.sin())).abs() < 1e-12);
    // Longitudinal: loss 0.28 at 90° → at 9° the factor is 0.972.
    let px = peak_slip_at(c.long_peak, fz);
    let x0 = c.evaluate(fz, px, 0.0, 0.0).fx;
    let x9 = c.evaluate(fz, px, 0.0, 9f64.to_radians()).fx;
    assert!((x9 / x0 - 0.972).abs() < 1e-12);
}

#[test]
fn spline_interpolates_the_data() {
    let cv = test_curve();
    for (i, v) in cv.data.iter().enumerate() {
        assert!((cv.value(i as f64 * cv.step) - v).abs() < 1e-12);
    }
    assert!((cv.peak_slip() - 0.09).abs() < 1e-12);
    assert_eq!(cv.value(10.0), *cv.data.last().unwrap());
}

#[test]
fn tbc_text_round_trip() {
    let c = parse_thesis_table(&thesis_text(), test_curve()).unwrap();
    let txt = write_tbc(&c, "round trip");
    let back = parse_tbc(&txt, "rt").unwrap();
    assert_eq!(back.dry_lat_long, c.dry_lat_long);
    assert_eq!(back.camber_lat_long, c.camber_lat_long);
    assert_eq!(back.pneumatic_trail_m_per_n, c.pneumatic_trail_m_per_n);
    for (a, b) in back.lat_curve.data.iter().zip(&c.lat_curve.data) {
        assert!((a - b).abs() < 1e-6);
    }
}

/// A Magic Formula tyre simple enough to convert by hand: pure slip with no shifts, E = 0,
/// Kya ≈ −30·Fz (PKY2 huge makes sin(2·atan(u)) ≈ 2u), camber as a vertical shift.
fn hand_tyre() -> Tyre {
    let mut p = MfCoefficients::default();
    for (k, v) in [
        ("FITTYP", 61.0),
        ("FNOMIN", 2000.0),
        ("UNLOADED_RADIUS", 0.3),
        ("WIDTH", 0.2),
        ("VERTICAL_STIFFNESS", 200000.0),
        ("LONGVL", 20.0),
        ("FZMAX", 30000.0),
        ("FZMIN", 10.0),
        ("PCY1", 1.5),
        ("PDY1", 1.5),
        ("PDY2", -0.1),
        ("PDY3", 10.0),
        ("PEY1", 0.0),
        ("PKY1", -15000.0),
        ("PKY2", 1000.0),
        ("PKY6", -1.0),
        ("PVY3", -1.0),
        ("PCX1", 1.5),
        ("PDX1", 2.0),
        ("PDX2", -0.2),
        ("PDX3", 20.0),
        ("PKX1", 40.0),
        ("QDZ1", 0.1),
        ("QDZ2", 0.0),
        ("QBZ1", 10.0),
        ("QCZ1", 1.2),
    ] {
        assert!(p.set(k, v), "{k}");
    }
    Tyre::from_coefficients(p, "hand").unwrap()
}

#[test]
fn conversion_method_on_a_hand_computed_case() {
    let t = hand_tyre();
    let s = ConversionSettings {
        lat_peak_max_load_n: 10000.0,
        ..ConversionSettings::thesis(1500.0, 1000.0)
    };
    let c = mf_to_tbc(&t, &s, "hand").unwrap();
    // Hand: peak μy(F) = PDY1 + PDY2·(F − Fz0)/Fz0 (peak of D·sin(C·atan) is D for C > 1).
    let mu = |f: f64| 1.5 - 0.1 * (f - 2000.0) / 2000.0;
    let fm = mu(8000.0) / mu(100.0); // 1.2 / 1.595
    assert!(
        (c.load_sens_lat.1 - fm).abs() < 1e-6,
        "{:?}",
        c.load_sens_lat
    );
    assert!((c.load_sens_lat.0 - (fm - 1.0) / 8000.0).abs() < 1e-9);
    assert_eq!(c.load_sens_lat.2, 8000.0);
    // DryLat = μ(Fz0) / TLS(Fz0).
    assert!((c.dry_lat_long.0 - 1.5 / load_sens_multiplier(c.load_sens_lat, 2000.0)).abs() < 1e-6);
    // Peak slip: tan α = x_p/By, x_p = tan(π/3) = √3, By = |Kya|/(C·D) = 30/(1.5 μ) → sin α.
    let speak = |f: f64| (3f64.sqrt() * mu(f) / 20.0).atan().sin();
    // μ falls with load, so the lowest peak slip is at the highest load searched (10000 N) and
    // the highest at the lowest (100 N): the thesis's min/max rule applied literally.
    assert!(
        (c.lat_peak.0 - speak(10000.0)).abs() < 2e-5,
        "{:?} vs {}",
        c.lat_peak,
        speak(10000.0)
    );
    assert!((c.lat_peak.1 - speak(100.0)).abs() < 2e-5);
    assert_eq!(c.lat_peak.2, 100.0);
    // Camber at 1500 N (gamma* = sin γ): peak where d/dγ[(1 − 10 s²) + s/μ] = 0 → s = 1/(20 μ);
    // gain = 10 s².
    let sp = 1.0 / (20.0 * mu(1500.0));
    assert!(
        (c.camber_lat_long.0 - sp.asin().to_degrees()).abs() < 1e-3,
        "{:?}",
        c.camber_lat_long
    );
    assert!((c.camber_lat_long.1 - 10.0 * sp * sp).abs() < 1e-6);
    // Longitudinal loss (1 − PDX3 γ²) at γp, linearised through 0: L90 = 20 γp² / γp[deg] · 90.
    let gp = sp.asin();
    assert!((c.camber_lat_long.2 - 20.0 * gp * gp / gp.to_degrees() * 90.0).abs() < 1e-4);
    // Trail: t = QDZ1·R0·Fz/Fz0 → per unit load 0.1·0.3/2000.
    assert!((c.pneumatic_trail_m_per_n - 1.5e-5).abs() < 1e-12);
    // Normalised slip curve peaks at 1.
    assert!((c.lat_curve.data.iter().cloned().fold(0.0, f64::max) - 1.0).abs() < 1e-12);
}

#[test]
fn f3_conversion_beside_the_thesis_values() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../vehicles/f312/tyres");
    let front = Tyre::from_file(dir.join("front.tir")).unwrap();
    let c = mf_to_tbc(
        &front,
        &ConversionSettings::thesis(120.0 * 9.81, 980.7),
        "F3 front",
    )
    .unwrap();
    println!("F3 front (ours)  vs thesis App. B");
    println!(
        "  DryLatLong     ({:.4}, {:.4})   vs (not printed, 2.27307) [B.1–B.3]",
        c.dry_lat_long.0, c.dry_lat_long.1
    );
    println!(
        "  LoadSensLat    ({:.6}, {:.4}, {})  vs (-0.000022, 0.8160, 8000.0) [B.4]",
        c.load_sens_lat.0, c.load_sens_lat.1, c.load_sens_lat.2
    );
    println!(
        "  LoadSensLong   ({:.6}, {:.4}, {})  vs (-0.000035, 0.7228, 8000.0) [B.5]",
        c.load_sens_long.0, c.load_sens_long.1, c.load_sens_long.2
    );
    println!(
        "  LatPeak        ({:.4}, {:.4}, {})  vs (0.0781, 0.2944, 18700.0) [B.6]",
        c.lat_peak.0, c.lat_peak.1, c.lat_peak.2
    );
    println!(
        "  LongPeak       ({:.4}, {:.4}, {})  vs (0.2104, 0.0279, 6000.0) [B.7]",
        c.long_peak.0, c.long_peak.1, c.long_peak.2
    );
    println!(
        "  CamberLatLong  ({:.4}, {:.4}, {:.4})  vs (2.1745, 0.0169, 0.4862) [B.8]",
        c.camber_lat_long.0, c.camber_lat_long.1, c.camber_lat_long.2
    );
    println!(
        "  PneumaticTrail {:.4e}  vs 9.864e-6 [B.9]",
        c.pneumatic_trail_m_per_n
    );
    // The figures our file was fitted to come back out of the conversion (thesis values).
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(rel(c.load_sens_lat.1, 0.816) < 0.02);
    assert!(rel(c.camber_lat_long.0, 2.2) < 0.02 && rel(c.camber_lat_long.1, 0.017) < 0.02);
    assert!(rel(c.pneumatic_trail_m_per_n, 9.864e-6) < 0.02);
    let rear = Tyre::from_file(dir.join("rear.tir")).unwrap();
    let r = mf_to_tbc(
        &rear,
        &ConversionSettings::thesis(165.0 * 9.81, 1471.0),
        "F3 rear",
    )
    .unwrap();
    println!(
        "F3 rear PneumaticTrail {:.4e} vs 1.013e-5 [B.6 rear]",
        r.pneumatic_trail_m_per_n
    );
    assert!(rel(r.pneumatic_trail_m_per_n, 1.013e-5) < 0.02);
    println!(
        "{}",
        write_tbc(&c, "F3 front converted from vehicles/f312/tyres/front.tir")
    );
}
