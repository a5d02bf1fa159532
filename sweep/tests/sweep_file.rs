//! Sweep files: the thesis's Table 6.7 file converts its units to SI as a hand calculation says,
//! and bad files are refused with the file, the key (and line), the unit and what was expected.

use rigsim_schemas::{SweepManoeuvre, SweepParam};
use rigsim_sweep::{plan, Base, Sweep};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A sweep file body with `params` as its [[parameter]] tables.
fn file_with(run: &str, params: &str) -> String {
    format!("name = \"t\"\nvehicle = \"f312\"\ncombine = \"rows\"\n\n[run]\n{run}\n\n{params}")
}

const WEAVE: &str = r#"manoeuvre = "weave"
amplitude = { value = 12.0, unit = "deg", source = "test" }
frequency = { value = 0.5, unit = "Hz", source = "test" }
speed = { value = 210.0, unit = "km/h", source = "test" }
duration = { value = 3.0, unit = "s", source = "test" }"#;

fn load(text: &str) -> Result<Sweep, String> {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("s.toml");
    std::fs::write(&p, text).unwrap();
    Sweep::load(&p).map_err(|e| e.to_string())
}

#[test]
fn thesis_table_file_converts_units_by_hand() {
    let s = Sweep::load(&root().join("sweeps/thesis-table-6-7.toml")).unwrap();
    assert_eq!(s.rows.len(), 6, "Table 6.7 has six rows");
    // 210 km/h = 210 / 3.6 = 58.333 m/s
    assert!((s.speed_mps - 58.333_333).abs() < 1e-5);
    let SweepManoeuvre::Weave {
        amplitude_rad,
        freq_hz,
    } = s.manoeuvre
    else {
        panic!("{:?}", s.manoeuvre)
    };
    // 12 deg = 12 π / 180 = 0.209440 rad
    assert!((amplitude_rad - 0.209_440).abs() < 1e-6 && freq_hz == 0.5);
    let col = |p: SweepParam| s.columns.iter().position(|c| c.param == p).unwrap();
    let (kf, kr) = (
        col(SweepParam::FrontSpringRate),
        col(SweepParam::RearSpringRate),
    );
    // 17.0 N*m/deg = 17 · 180 / π = 974.03 N*m/rad; 24.5 N*m/deg = 1403.75 N*m/rad
    assert!((s.rows[0][kf] - 974.028).abs() < 1e-3);
    assert!((s.rows[4][kf] - 1403.747).abs() < 1e-3);
    // 1 lbf = 0.45359237 kg · 9.80665 m/s² = 4.4482216 N: 800 lbf/in = 800 · 4.4482216 / 0.0254
    // = 140 101.5 N/m; 600 lbf/in = 105 076.1 N/m
    assert!((s.rows[0][kr] - 140_101.5).abs() < 0.1);
    assert!((s.rows[4][kr] - 105_076.1).abs() < 0.1);
    // percentages are scales: 45 % steering = 0.45, 150 % rear downforce = 1.5
    assert!((s.rows[5][col(SweepParam::SteerAmplitudeScale)] - 0.45).abs() < 1e-12);
    assert!((s.rows[2][col(SweepParam::RearDownforceScale)] - 1.5).abs() < 1e-12);
}

#[test]
fn grid_is_every_combination() {
    let s = load(&file_with(
        WEAVE,
        "[[parameter]]\nname = \"front_arb\"\nunit = \"1\"\nvalues = [0.5, 1, 2]\n\n[[parameter]]\nname = \"rear_arb\"\nunit = \"%\"\nvalues = [50, 100]\n",
    )
    .replace("combine = \"rows\"", "combine = \"grid\""))
    .unwrap();
    assert_eq!(s.rows.len(), 6);
    assert_eq!(s.rows[1], vec![0.5, 1.0]);
}

/// Each bad file, and a piece of the error every one must contain.
#[test]
fn bad_files_are_refused_with_file_key_unit_and_expectation() {
    let p = |name: &str, unit: &str, values: &str| {
        format!("[[parameter]]\nname = \"{name}\"\nunit = \"{unit}\"\nvalues = {values}\n")
    };
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            file_with(WEAVE, &p("tyre_pressure", "bar", "[1.5]")),
            vec!["s.toml", "parameter[0].name", "tyre_pressure", "front_downforce", "not modelled"],
        ),
        (
            file_with(WEAVE, &p("rear_spring", "lbs/inch", "[800]")),
            vec!["s.toml", "parameter[0].unit", "`lbs/inch`", "lbf/in"],
        ),
        (
            file_with(WEAVE, &p("front_downforce", "%", "[100, -5]")),
            vec!["parameter[0].values[1]", "-5 %", "value 2", "[0, 1000] %"],
        ),
        (
            file_with(
                WEAVE,
                &format!("{}\n{}", p("front_downforce", "%", "[100, 50]"), p("rear_downforce", "%", "[100]")),
            ),
            vec!["parameter[1].values", "rear_downforce has 1 values but front_downforce has 2"],
        ),
        (
            file_with(&WEAVE.replace("unit = \"km/h\"", "unit = \"mph\""), &p("front_arb", "1", "[1]")),
            vec!["run.speed", "`mph`", "km/h"],
        ),
        (
            file_with(
                "manoeuvre = \"weave\"\nspeed = { value = 200.0, unit = \"km/h\", source = \"t\" }\nduration = { value = 3.0, unit = \"s\", source = \"t\" }",
                &p("front_arb", "1", "[1]"),
            ),
            vec!["run.amplitude", "weave manoeuvre needs"],
        ),
        (
            file_with(&WEAVE.replace("\"weave\"", "\"slalom\""), &p("front_arb", "1", "[1]")),
            vec!["run.manoeuvre", "slalom", "constant-radius"],
        ),
        (
            file_with(WEAVE, &format!("{}\n{}", p("front_arb", "1", "[1]"), p("front_arb", "%", "[100]"))),
            vec!["parameter[1].name", "given twice"],
        ),
        (file_with(WEAVE, ""), vec!["parameter"]),
    ];
    for (text, wants) in cases {
        let e = load(&text).expect_err(&text);
        for w in wants {
            assert!(e.contains(w), "error {e:?} lacks {w:?}\nfile:\n{text}");
        }
    }
}

/// The F312's front spring is a torsion spring: a coil-spring unit for it is refused when the
/// job list is built against the vehicle, naming the spring kind and the units it takes.
#[test]
fn spring_unit_must_fit_the_vehicle_spring_kind() {
    let s = load(&file_with(
        WEAVE,
        "[[parameter]]\nname = \"front_spring\"\nunit = \"lbf/in\"\nvalues = [800]\n",
    ))
    .unwrap();
    let base = Base::load(&root().join("vehicles"), "f312").unwrap();
    let e = plan::jobs(&s, &base, None).unwrap_err();
    assert!(
        e.contains("front spring, which is rotational") && e.contains("N*m/deg"),
        "{e}"
    );
}

#[test]
fn a_vehicle_outside_the_vehicles_directory_is_refused() {
    let e = Base::load(&root().join("vehicles"), "../sweeps")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("not a setup under the vehicles directory"),
        "{e}"
    );
}
