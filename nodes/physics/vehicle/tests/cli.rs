//! The `vehicle` commands: `info --json` keys and `export-pm` writing a file.

use rigsim_vehicle::cli::{run, run_to, VehicleCommand};
use rigsim_vehicle::summary::Summary;
use rigsim_vehicle::Vehicle;
use std::path::{Path, PathBuf};

fn f312() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../vehicles/f312")
}

/// The command's real output.
fn info(json: bool) -> String {
    let mut out = Vec::new();
    run_to(VehicleCommand::Info { dir: f312(), json }, &mut out).unwrap();
    String::from_utf8(out).unwrap()
}

#[test]
fn info_json_has_the_required_keys() {
    // Parsed from what `rigsim vehicle info vehicles/f312 --json` prints.
    let j: serde_json::Value = serde_json::from_str(&info(true)).unwrap();
    for k in ["steering_ratio", "front_weight_fraction", "cg_height_m"] {
        assert!(j[k].is_number(), "{k}");
    }
    for c in ["fl", "fr", "rl", "rr"] {
        for k in [
            "camber_deg",
            "toe_deg",
            "caster_deg",
            "kpi_deg",
            "mechanical_trail_mm",
            "scrub_radius_mm",
            "static_load_n",
        ] {
            assert!(j[c][k].is_number(), "{c}.{k}");
        }
    }
    // Static loads add up to the weight (565 kg x g0).
    let total: f64 = ["fl", "fr", "rl", "rr"]
        .iter()
        .map(|c| j[c]["static_load_n"].as_f64().unwrap())
        .sum();
    assert!((total - 565.0 * 9.80665).abs() < 1e-9);
    // K&C grid (setup.toml / steering.toml ranges, table.rs steps): front 41 travel nodes (-40..40 mm
    // by 2) x 21 rack nodes (-25..25 mm by 2.5), rear 41 x 1; two corners each.
    assert_eq!(j["kc_table"]["nodes"], 2 * 41 * 21 + 2 * 41);
    assert!(j["kc_table"]["build_time_s"].as_f64().unwrap() > 0.0);
    // Aero loads at the two speeds the issue asks for.
    let speeds: Vec<f64> = j["aero"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["speed_kmh"].as_f64().unwrap())
        .collect();
    assert_eq!(speeds, [150.0, 230.0]);
    // The library's summary is what the command printed.
    let v = Vehicle::load(&f312()).unwrap();
    let s = Summary::compute(&v).unwrap();
    assert_eq!(j["steering_ratio"].as_f64().unwrap(), s.steering_ratio);
}

#[test]
fn info_text_prints_every_section() {
    let text = info(false);
    let v = Vehicle::load(&f312()).unwrap();
    let s = Summary::compute(&v).unwrap();
    for want in [
        "front weight 42.2 %".to_string(),
        "CG height 270 mm".to_string(),
        format!("steering ratio {:.2}:1", s.steering_ratio),
        "roll stiffness front".to_string(),
        "aero at 150 km/h".to_string(),
        "aero at 230 km/h".to_string(),
        "K&C tables: 1804 grid nodes".to_string(),
    ] {
        assert!(text.contains(&want), "`{want}` missing from:\n{text}");
    }
    for c in ["fl", "fr", "rl", "rr"] {
        assert!(
            text.lines().any(|l| l.starts_with(&format!("{c} "))),
            "no {c} row in:\n{text}"
        );
    }
}

#[test]
fn export_pm_writes_the_file_and_reports_bad_directories() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("F312.pm");
    let mut msg = Vec::new();
    run_to(
        VehicleCommand::ExportPm {
            dir: f312(),
            out: out.clone(),
        },
        &mut msg,
    )
    .unwrap();
    assert!(String::from_utf8(msg).unwrap().starts_with("wrote "));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("name=fl_steering"));
    assert!(!dir.path().join("F312.pm.tmp").exists());
    let e = run(VehicleCommand::ExportPm {
        dir: dir.path().to_path_buf(),
        out,
    })
    .unwrap_err();
    assert!(e.to_string().contains("setup.toml"), "{e}");
}
