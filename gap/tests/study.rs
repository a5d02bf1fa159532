//! `rigsim study thesis` (issue 22 §1) on a small targets file (tests/data/study-short.toml):
//! two short cases with made-up "real car" and "thesis" values whose differences are computed
//! by hand, so the tables can be checked without the thesis's numbers or long runs.
mod common;

use rigsim_gap::cli::VehicleArgs;
use rigsim_gap::study::cli::{run, StudyCommand, ThesisArgs};
use rigsim_gap::study::{output, run_study, Study, Variant};
use rigsim_gap::targets::{Metric, TargetsFile};
use rigsim_physics::manoeuvre::run as run_manoeuvre;
use rigsim_physics::metrics::steering_metrics;
use rigsim_physics::{Inputs, Model, Setup};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The small targets file: its header says what it holds and the differences by hand.
fn targets_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/study-short.toml")
}

fn setup() -> Setup {
    Setup::load(&common::vehicle_dir()).unwrap()
}

/// The study of the small file, computed once for the tests of this binary.
fn study() -> &'static Study {
    static S: OnceLock<Study> = OnceLock::new();
    S.get_or_init(|| {
        let file = TargetsFile::load(&targets_path()).unwrap();
        run_study(&setup(), common::vehicle_dir(), &file).unwrap()
    })
}

fn row<'a>(s: &'a Study, case: usize, metric: Metric, model: &str) -> &'a rigsim_gap::study::Row {
    let t = s.cases[case]
        .tables
        .iter()
        .find(|t| t.metric == metric)
        .unwrap();
    t.rows.iter().find(|r| r.model == model).unwrap()
}

#[test]
fn tables_hold_the_files_values_and_hand_computed_differences() {
    let s = study();
    let ss = Metric::SteeringSensitivity;
    let tg = Metric::SteeringTorqueGradient;
    let real = row(s, 0, ss, "Real car");
    assert_eq!((real.value, real.difference_to_real_pct), (5.0, None));
    // by hand: (6 − 5) / 5 = +20 %, (6 − 8) / 8 = −25 %, (7.5 − 10) / 10 = −25 %
    let a = row(s, 0, ss, "thesis: model A");
    assert_eq!(a.value, 6.0);
    assert!((a.difference_to_real_pct.unwrap() - 20.0).abs() < 1e-9);
    let a = row(s, 0, tg, "thesis: model A");
    assert!((a.difference_to_real_pct.unwrap() + 25.0).abs() < 1e-9);
    let b = row(s, 1, ss, "thesis: model B");
    assert!((b.difference_to_real_pct.unwrap() + 25.0).abs() < 1e-9);
    // no real torque gradient in case 2: no real row, no differences
    let t2 = &s.cases[1].tables[1];
    assert_eq!(t2.metric, tg);
    assert!(t2.rows.iter().all(|r| r.model != "Real car"));
    assert!(t2.rows.iter().all(|r| r.difference_to_real_pct.is_none()));
    // rows in the thesis's order: real car, rigsim's three variants, the thesis's models
    let names: Vec<&str> = s.cases[0].tables[0]
        .rows
        .iter()
        .map(|r| r.model.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "Real car",
            "rigsim MF",
            "rigsim TBC",
            "rigsim lateral-only",
            "thesis: model A"
        ]
    );
    // rigsim's rows: their differences against the real car's value
    for r in &s.cases[0].tables[0].rows[1..4] {
        let d = (r.value - 5.0) / 5.0 * 100.0;
        assert!(
            (r.difference_to_real_pct.unwrap() - d).abs() < 1e-9,
            "{r:?}"
        );
    }
}

/// The study's MF row is what the physics crate's manoeuvre runner and metrics give for the
/// case, called here directly; the TBC tyre gives other values.
#[test]
fn the_mf_value_is_the_manoeuvres_metrics_and_tbc_differs() {
    let s = study();
    let file = TargetsFile::load(&targets_path()).unwrap();
    for (k, case) in file.cases.iter().enumerate() {
        let mut m = Model::new(setup()).unwrap();
        assert_eq!(
            m.setup().options.tyre.model,
            rigsim_physics::setup::TyreModelKind::MagicFormula,
            "the shipped options are MF"
        );
        let ch = run_manoeuvre(&mut m, &case.run);
        let c = |n: &str| ch.column(n).unwrap();
        let want = steering_metrics(
            c("t"),
            c("ay"),
            c("steer_angle"),
            c("steer_torque"),
            case.selection(),
            "test",
        )
        .unwrap();
        let runs = &s.cases[k].runs;
        assert_eq!(runs[0].variant, Variant::MagicFormula);
        assert_eq!(runs[0].metrics, want);
        // the least-squares check: Σ(x−x̄)(y−ȳ) / Σ(x−x̄)² of the selected samples
        let keep: Vec<usize> = (0..c("t").len())
            .filter(|&i| c("t")[i] >= case.metrics_from_s)
            .collect();
        let (x, y): (Vec<f64>, Vec<f64>) = keep
            .iter()
            .map(|&i| (c("ay")[i], c("steer_angle")[i]))
            .unzip();
        let (mx, my) = (
            x.iter().sum::<f64>() / x.len() as f64,
            y.iter().sum::<f64>() / y.len() as f64,
        );
        let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
        let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
        let ls = runs[0].least_squares_sensitivity;
        assert!(
            (ls - sxy / sxx).abs() < 1e-9 * ls.abs(),
            "{ls} {}",
            sxy / sxx
        );
        assert_eq!(
            row(s, k, Metric::SteeringSensitivity, "rigsim MF").value,
            want.steering_sensitivity.gradient
        );
        let (mf, tbc) = (&runs[0].metrics, &runs[1].metrics);
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!(
            rel(
                tbc.steering_torque_gradient.gradient,
                mf.steering_torque_gradient.gradient
            ) > 1e-3,
            "{case:?}: MF {mf:?}, TBC {tbc:?}"
        );
        // the corner reaches v²/R at its end: 120 km/h on 80 m is 1.42 g
        if k == 1 {
            let v = 120.0 / 3.6;
            let ay_end = v * v / 80.0 / 9.80665;
            assert!(
                (runs[0].ay_max_g - ay_end).abs() < 0.15 * ay_end,
                "{}",
                runs[0].ay_max_g
            );
        }
    }
}

/// The lateral-only variant's tyres give no longitudinal force and see no slip ratio at any
/// step, while the same weave with the normal tyre and driver has both; its speed is held.
#[test]
fn lateral_only_has_no_longitudinal_tyre_force() {
    let weave = |lateral_only: bool| {
        let mut setup = setup();
        setup.options.tyre.lateral_only = lateral_only;
        let mut m = Model::new(setup).unwrap();
        let v = 150.0 / 3.6;
        m.reset_at(v, m.start_gear(v));
        let mut max_fx = 0.0f64;
        let mut max_kappa = 0.0f64;
        for k in 0..3000 {
            let sw = (10f64).to_radians() * (std::f64::consts::PI * k as f64 * 1e-3).sin();
            let inp = if lateral_only {
                Inputs::prescribed(sw, v)
            } else {
                Inputs::closed(sw, 0.3, 0.0)
            };
            m.step(&inp);
            for c in &m.state().corners {
                max_fx = max_fx.max(c.fx.abs());
                max_kappa = max_kappa.max(c.kappa.abs());
            }
        }
        (max_fx, max_kappa, m.state().velocity[0])
    };
    let (fx, kappa, vx) = weave(true);
    assert_eq!((fx, kappa), (0.0, 0.0));
    assert!((vx - 150.0 / 3.6).abs() < 1e-9, "{vx}");
    let (fx, kappa, _) = weave(false);
    assert!(
        fx > 10.0 && kappa > 1e-4,
        "the normal tyre: {fx} N, {kappa}"
    );
    // the study's lateral-only runs hold the case's speed (prescribed; speed includes vy)
    for c in &study().cases {
        let r = &c.runs[2];
        assert_eq!(r.variant, Variant::LateralOnly);
        assert!(
            r.speed_min_kmh >= c.speed_kmh - 1e-6 && r.speed_max_kmh < c.speed_kmh + 0.5,
            "{r:?}"
        );
    }
}

#[test]
fn the_study_is_deterministic() {
    let file = TargetsFile::load(&targets_path()).unwrap();
    let again = run_study(&setup(), common::vehicle_dir(), &file).unwrap();
    assert_eq!(&again, study());
    assert_eq!(
        serde_json::to_string(&again).unwrap(),
        serde_json::to_string(study()).unwrap()
    );
}

#[test]
fn the_report_and_json_hold_the_tables_plots_and_approximations() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let written = output::write(study(), &out).unwrap();
    assert_eq!(written, [out.join("study.json"), out.join("report.html")]);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&written[0]).unwrap()).unwrap();
    let rows = &json["cases"][0]["tables"][0]["rows"];
    assert_eq!(rows[0]["model"], "Real car");
    assert_eq!(
        rows[4]["difference_to_real_pct"].as_f64().unwrap().round(),
        20.0
    );
    let html = std::fs::read_to_string(&written[1]).unwrap();
    for s in [
        "A test weave.",
        "A test corner.",
        "thesis: model A",
        "rigsim lateral-only",
    ] {
        assert!(html.contains(s), "{s}");
    }
    // two scatter plots per case
    assert_eq!(html.matches("<svg").count(), 4);
    // a fit-check note for each robust gradient more than 20 % from its least-squares one
    let far = study()
        .cases
        .iter()
        .flat_map(|c| &c.runs)
        .flat_map(|r| {
            [
                (
                    r.metrics.steering_sensitivity.gradient,
                    r.least_squares_sensitivity,
                ),
                (
                    r.metrics.steering_torque_gradient.gradient,
                    r.least_squares_torque_gradient,
                ),
            ]
        })
        .filter(|(robust, ls)| ((robust - ls) / ls).abs() > 0.2)
        .count();
    assert_eq!(html.matches("Fit check:").count(), far);
    // nothing else left in the directory (no temporary files)
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 2);
    let text = output::text(study());
    assert!(
        text.contains("Short weave") && text.contains("+20.0"),
        "{text}"
    );
}

fn args(vehicle: &Path, targets: &Path, out: &Path) -> StudyCommand {
    StudyCommand::Thesis(ThesisArgs {
        model: VehicleArgs {
            vehicle: vehicle.into(),
            options: None,
        },
        targets: targets.into(),
        out: out.into(),
    })
}

#[test]
fn a_bad_vehicle_or_targets_file_is_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let e = run(args(&dir.path().join("nope"), &targets_path(), &out)).unwrap_err();
    assert!(format!("{e:#}").contains("nope"), "{e:#}");
    let bad = dir.path().join("bad.toml");
    let text = std::fs::read_to_string(targets_path()).unwrap();
    std::fs::write(
        &bad,
        text.replace("speed_kmh = 150.0", "speed_kmh = 1500.0"),
    )
    .unwrap();
    let e = run(args(&common::vehicle_dir(), &bad, &out)).unwrap_err();
    let e = format!("{e:#}");
    assert!(e.contains("bad.toml") && e.contains("speed_kmh"), "{e}");
    assert!(!out.exists());
}
