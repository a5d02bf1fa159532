//! Loading the F312 directory, and errors that name the file, key and line for bad data.

use rigsim_vehicle::{LoadError, Spring, Vehicle};
use std::path::{Path, PathBuf};

fn f312() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../vehicles/f312")
}

/// A copy of the F312 TOML files in a temp dir, with `file` edited by replacing `from` by `to`.
fn edited(file: &str, from: &str, to: &str) -> (tempfile::TempDir, Result<Vehicle, LoadError>) {
    let dir = tempfile::tempdir().unwrap();
    for e in std::fs::read_dir(f312()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            std::fs::copy(&p, dir.path().join(p.file_name().unwrap())).unwrap();
        }
    }
    let target = dir.path().join(file);
    let text = std::fs::read_to_string(&target).unwrap();
    assert!(text.contains(from), "test setup: `{from}` not in {file}");
    std::fs::write(&target, text.replacen(from, to, 1)).unwrap();
    let r = Vehicle::load(dir.path());
    (dir, r)
}

fn line_of(file: &Path, needle: &str) -> usize {
    std::fs::read_to_string(file)
        .unwrap()
        .lines()
        .position(|l| l.contains(needle))
        .unwrap()
        + 1
}

#[test]
fn f312_loads_with_the_thesis_values_in_si() {
    let v = Vehicle::load(&f312()).unwrap();
    // 17.0 N*m/deg = 974.03 N*m/rad; 800 lbf/in = 140 101 N/m (exact lbf and inch).
    assert!(
        matches!(v.springs.front, Spring::Rotational { rate_n_m_per_rad } if (rate_n_m_per_rad - 17.0 * 180.0 / std::f64::consts::PI).abs() < 1e-9)
    );
    assert!(
        matches!(v.springs.rear, Spring::Linear { rate_n_per_m } if (rate_n_per_m - 800.0 * 4.448_221_615_260_5 / 0.0254).abs() < 1e-6)
    );
    // 184.6 kgf*m/deg = 184.6 x 9.80665 x 180/pi N*m/rad.
    assert!(
        (v.anti_roll_bars.front_n_m_per_rad - 184.6 * 9.80665 * 180.0 / std::f64::consts::PI).abs()
            < 1e-6
    );
    assert!((v.steering.pinion_radius_m() - 0.0078).abs() < 1e-12);
    assert!(
        (v.masses.cg_height_m - 0.27).abs() < 1e-12
            && (v.masses.front_weight_fraction - 0.422).abs() < 1e-12
    );
    // Table 5.1 parts add up to the 565 kg total within 0.1 % (the chassis mass was derived that way).
    assert!((v.masses.parts_sum_kg() - 565.0).abs() < 0.6);
    assert!(v.setup.files.tyre_front.ends_with("tyres/front.tir"));
    // Other crates' files named in setup.toml [files] are resolved, not read.
    assert!(v.setup.files.other["brakes"].ends_with("brakes.toml"));
    // Aero: Cz*A 0.8384 / 1.3657 m^2 at 10 / 20 mm; q at 230 km/h = 0.5 x 1.225 x (230/3.6)^2.
    let l = v.aero.loads(230.0 / 3.6, 0.010, 0.020);
    let q = 0.5 * 1.225 * (230.0f64 / 3.6).powi(2);
    assert!(
        (l.front_downforce_n - 0.8384 * q).abs() < 1e-9
            && (l.rear_downforce_n - 1.3657 * q).abs() < 1e-9
    );
}

/// The F312's ride-height map (issue 17 §6) in its working range: lower ride height gives more
/// downforce, and a nose-down pitch (front 10 → 5 mm, rear 20 → 25 mm, as under braking) moves the
/// balance forward. By hand from aero.toml's sensitivities (−1 %/mm front on front height,
/// −0.5 %/mm rear on rear height): front 0.8384 × 1.05 = 0.88032, rear 1.3657 × 0.975 =
/// 1.33156 m²; front share 0.38038 → 0.39800.
#[test]
fn f312_aero_map_rises_as_the_car_drops_and_balance_moves_forward_in_pitch() {
    let v = Vehicle::load(&f312()).unwrap();
    let cz = |f: f64, r: f64| v.aero.cz_area_m2(f * 1e-3, r * 1e-3);
    let (f0, r0) = cz(10.0, 20.0);
    for (hf, hr) in [(5.0, 20.0), (10.0, 12.0), (6.0, 14.0)] {
        let (f, r) = cz(hf, hr);
        assert!(f + r > f0 + r0, "{hf}/{hr} mm: {f} + {r} vs {f0} + {r0}");
    }
    let (fp, rp) = cz(5.0, 25.0);
    assert!(
        (fp - 0.88032).abs() < 1e-5 && (rp - 1.331_557_5).abs() < 1e-6,
        "{fp} {rp}"
    );
    let share = |f: f64, r: f64| f / (f + r);
    assert!((share(f0, r0) - 0.38038).abs() < 1e-5);
    assert!((share(fp, rp) - 0.39800).abs() < 1e-4, "{}", share(fp, rp));
    // held outside the working range (3..30 mm front, 5..50 mm rear)
    assert_eq!(cz(-5.0, 20.0), cz(3.0, 20.0));
    assert_eq!(cz(10.0, 90.0), cz(10.0, 50.0));
}

#[test]
fn an_aero_map_that_turns_negative_in_its_range_is_refused() {
    let (_dir, r) = edited(
        "aero.toml",
        "value = -1.0, unit = \"%/mm\"",
        "value = -9.0, unit = \"%/mm\"",
    );
    let e = r.unwrap_err();
    assert!(e.file.ends_with("aero.toml"), "{e}");
    assert!(e.message.contains("must stay positive"), "{e}");
}

#[test]
fn wrong_unit_names_file_key_line_and_accepted_units() {
    let (dir, r) = edited("springs.toml", "unit = \"lbf/in\"", "unit = \"lb/in\"");
    let e = r.unwrap_err();
    assert!(e.file.ends_with("springs.toml"));
    assert_eq!(e.key.as_deref(), Some("rear.rate"));
    assert_eq!(
        e.line,
        Some(line_of(&dir.path().join("springs.toml"), "lb/in"))
    );
    assert!(
        e.message.contains("lbf/in") && e.message.contains("N/mm"),
        "{e}"
    );
}

#[test]
fn out_of_range_value_is_refused_with_its_range() {
    let (dir, r) = edited(
        "setup.toml",
        "ride_height_front = { value = 10.0",
        "ride_height_front = { value = 500.0",
    );
    let e = r.unwrap_err();
    assert_eq!(e.key.as_deref(), Some("static.ride_height_front"));
    assert_eq!(
        e.line,
        Some(line_of(
            &dir.path().join("setup.toml"),
            "ride_height_front = { value = 500.0"
        ))
    );
    assert!(e.message.contains("500") && e.message.contains("mm"), "{e}");
    assert!(e.to_string().contains("setup.toml:"), "{e}");
}

#[test]
fn spring_that_does_not_exist_is_refused() {
    let (_d, r) = edited("springs.toml", "value = 17.0", "value = 18.0");
    let e = r.unwrap_err();
    assert_eq!(e.key.as_deref(), Some("front.rate"));
    assert!(e.message.contains("rate_step"), "{e}");
}

#[test]
fn missing_role_missing_file_and_unknown_key_are_errors() {
    let (_d, r) = edited(
        "hardpoints.toml",
        "role = \"rocker_pivot\", source = \"thesis App. C; role: fig. 5.2",
        "role = \"unassigned\", source = \"thesis App. C; role: fig. 5.2",
    );
    let e = r.unwrap_err();
    assert!(
        e.file.ends_with("hardpoints.toml") && e.message.contains("RockerPivot"),
        "{e}"
    );

    let (_d, r) = edited(
        "setup.toml",
        "aero = \"aero.toml\"",
        "aero = \"no-such-aero.toml\"",
    );
    let e = r.unwrap_err();
    assert!(
        e.file.ends_with("no-such-aero.toml") && e.message.contains("cannot read"),
        "{e}"
    );

    let (dir, r) = edited("dampers.toml", "[rear]", "[rear]\nstiffness = 3.0");
    let e = r.unwrap_err();
    assert!(
        e.file.ends_with("dampers.toml") && e.message.contains("stiffness"),
        "{e}"
    );
    assert_eq!(
        e.line,
        Some(line_of(&dir.path().join("dampers.toml"), "stiffness"))
    );

    let (_d, r) = edited("setup.toml", "value = -3.50", "value = -2.00");
    let e = r.unwrap_err();
    assert_eq!(e.key.as_deref(), Some("static.camber_front"));
    assert!(e.message.contains("-3.495") && e.line.is_some(), "{e}");
}
