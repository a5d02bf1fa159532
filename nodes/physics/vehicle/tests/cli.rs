//! The `vehicle` commands: `info --json` keys and `export-pm` writing a file.

use rigsim_vehicle::cli::{run, VehicleCommand};
use rigsim_vehicle::summary::Summary;
use rigsim_vehicle::Vehicle;
use std::path::{Path, PathBuf};

fn f312() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../vehicles/f312")
}

#[test]
fn info_json_has_the_required_keys() {
    let v = Vehicle::load(&f312()).unwrap();
    let j = serde_json::to_value(Summary::compute(&v).unwrap()).unwrap();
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
    run(VehicleCommand::Info {
        dir: f312(),
        json: true,
    })
    .unwrap();
    run(VehicleCommand::Info {
        dir: f312(),
        json: false,
    })
    .unwrap();
}

#[test]
fn export_pm_writes_the_file_and_reports_bad_directories() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("F312.pm");
    run(VehicleCommand::ExportPm {
        dir: f312(),
        out: out.clone(),
    })
    .unwrap();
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
