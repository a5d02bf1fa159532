//! `rigsim gap --targets` (issue 22 §3) on targets whose truth is known: the steering metrics
//! of three short cases measured on the model with an effect hidden in its options (or made
//! by hand to contradict every effect), given to the workflow with the vehicle's own options.
//! The metrics are computed here with the physics crate's run and regression, not through the
//! workflow's own evaluation.

use rigsim_gap::identify::Verdict;
use rigsim_gap::targets::{
    identify_targets, Case, Metric, Target, TargetIdentification, TargetOptions,
};
use rigsim_physics::manoeuvre::{run, Manoeuvre, RunSpec};
use rigsim_physics::metrics::steering_metrics;
use rigsim_physics::{Model, Options, Setup};
use std::path::Path;

fn setup() -> Setup {
    Setup::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles/f312")).unwrap()
}

/// Three short cases (6 s, metrics from 1 s): a weave and a left and a right constant-radius
/// entry (the yaw-rate target ramps in over 4 s), 1.3–1.7 g at the end (v²/R).
fn cases() -> Vec<Case> {
    let case = |name: &str, manoeuvre, speed_kmh| Case {
        name: name.into(),
        title: name.into(),
        source: "test".into(),
        approximation: String::new(),
        run: RunSpec {
            manoeuvre,
            speed_kmh,
            duration_s: 6.0,
            log_hz: 100.0,
        },
        metrics_from_s: 1.0,
        targets: Vec::new(),
        references: Vec::new(),
    };
    vec![
        case(
            "weave",
            Manoeuvre::Weave {
                amplitude_deg: 10.0,
                freq_hz: 0.5,
            },
            150.0,
        ),
        case(
            "fast",
            Manoeuvre::ConstantRadius { radius_m: -120.0 },
            160.0,
        ),
        case("slow", Manoeuvre::ConstantRadius { radius_m: 60.0 }, 100.0),
    ]
}

/// The cases' metrics [deg/g, N·m/g] with `truth` applied to the vehicle's options.
fn measured(truth: impl Fn(&mut Options)) -> Vec<[f64; 2]> {
    let s = setup();
    cases()
        .iter()
        .map(|c| {
            let mut t = s.clone();
            truth(&mut t.options);
            let mut m = Model::new(t).unwrap();
            let ch = run(&mut m, &c.run);
            let col = |n: &str| ch.column(n).unwrap();
            let r = steering_metrics(
                col("t"),
                col("ay"),
                col("steer_angle"),
                col("steer_torque"),
                c.selection(),
                &c.name,
            )
            .unwrap();
            [
                r.steering_sensitivity.gradient,
                r.steering_torque_gradient.gradient,
            ]
        })
        .collect()
}

/// The cases with `values` as their targets, each with `uncertainty`.
fn with_targets(values: &[[f64; 2]], uncertainty: f64) -> Vec<Case> {
    cases()
        .into_iter()
        .zip(values)
        .map(|(mut c, v)| {
            c.targets = Metric::ALL
                .iter()
                .zip(v)
                .map(|(m, x)| Target {
                    metric: *m,
                    value: *x,
                    uncertainty,
                    source: "synthetic".into(),
                })
                .collect();
            c
        })
        .collect()
}

/// A few candidates that act on the steering metrics in different ways (keeps the test short).
const ONLY: [&str; 4] = [
    "steer_torque_gain",
    "caster_trail",
    "steering_ratio",
    "tyre_grip",
];

fn identify(cases: &[Case]) -> TargetIdentification {
    let o = TargetOptions {
        only: ONLY.map(String::from).to_vec(),
        progress: None,
    };
    identify_targets(cases, &setup(), &o).unwrap()
}

fn summary(id: &TargetIdentification) -> String {
    let mut s = format!(
        "verdict {:?} effect {:?} {:?} χ² before {:.2} (limit {:.2}) gap {:.4} -> {:.4}\n",
        id.verdict,
        id.effect,
        id.parameters,
        id.chi2_before,
        id.chi2_limit,
        id.gap_before,
        id.gap_after
    );
    for c in &id.candidates {
        s += &format!(
            "  {:<34} crit {:>9.2} left-out gap {:.4} {:?} folds {:?}\n",
            c.name, c.criterion, c.heldout_gap, c.parameters, c.fold_parameters
        );
    }
    s
}

#[test]
fn a_longer_steering_ratio_is_named_with_its_scale() {
    // the hidden effect: 10 % more steering-wheel angle per road-wheel angle. It moves both
    // metrics (more wheel angle per g, and the rack's torque through a longer ratio), which no
    // other single candidate here does
    let truth = 1.10;
    let v = measured(|o| o.steering.steering_ratio_scale = truth);
    let id = identify(&with_targets(&v, 0.02));
    let s = summary(&id);
    assert_eq!(id.verdict, Verdict::Effect, "{s}");
    assert_eq!(id.effect.as_deref(), Some("steering_ratio"), "{s}");
    assert!((id.parameters[0].1 - truth).abs() < 0.01, "{s}");
    // the table: before, the gap; after, each case predicted without it within 1 %
    for r in &id.table {
        assert!(
            (r.before - r.real).abs() > 0.03 * r.real.abs(),
            "{s}\n{r:?}"
        );
        let after = r.after_heldout.unwrap();
        assert!((after - r.real).abs() < 0.01 * r.real.abs(), "{s}\n{r:?}");
    }
}

#[test]
fn a_torque_sensor_gain_and_a_caster_trail_are_ambiguous_on_these_cases() {
    // the hidden effect: the column torque sensor reads 80 % of the torque, so every torque
    // gradient is 0.8 of the vehicle's (a linear sensor) and the sensitivities are unchanged.
    // Less caster trail lowers the torque gradients too, by nearly one factor in these three
    // cases: the metrics cannot tell the two apart, and the workflow must say so
    let truth = 0.8;
    let v = measured(|o| o.measurement.get_mut("steer_torque").gain = truth);
    let id = identify(&with_targets(&v, 0.02));
    let s = summary(&id);
    assert_eq!(id.verdict, Verdict::Ambiguous, "{s}");
    assert!(id.effect.is_none(), "{s}");
    for name in ["steer_torque_gain", "caster_trail"] {
        assert!(id.alternatives.iter().any(|a| a == name), "{s}");
    }
    let gain = id
        .candidates
        .iter()
        .find(|c| c.name == "steer_torque_gain")
        .unwrap();
    assert!((gain.parameters[0].1 - truth).abs() < 0.01, "{s}");
    let sep = id.separate_by.as_deref().unwrap();
    assert!(sep.contains("steering_torque_gradient"), "{sep}");
}

#[test]
fn the_vehicles_own_metrics_within_their_uncertainty_are_none() {
    // targets 1 % beside the model's own values, in alternating directions, each with a 2 %
    // uncertainty: χ² = 6 · 0.5² = 1.5, far below the 99 % point for 6 targets (16.8)
    let v = measured(|_| {});
    let nudged: Vec<[f64; 2]> = v
        .iter()
        .enumerate()
        .map(|(k, [a, b])| {
            let s = if k % 2 == 0 { 1.0 } else { -1.0 };
            [a * (1.0 + 0.01 * s), b * (1.0 - 0.01 * s)]
        })
        .collect();
    let id = identify(&with_targets(&nudged, 0.02));
    let s = summary(&id);
    assert!((id.chi2_before - 1.5).abs() < 0.1, "{s}");
    assert_eq!(id.verdict, Verdict::None, "{s}");
    assert!(id.effect.is_none() && id.missed.is_empty(), "{s}");
}

#[test]
fn sensitivities_moved_apart_by_hand_are_unexplained_and_the_misses_listed() {
    // no effect of the library makes one case need 30 % more steering per g and another 25 %
    // less while the torques stay: targets made so by hand
    let v = measured(|_| {});
    let made = vec![
        [v[0][0] * 1.30, v[0][1]],
        [v[1][0] * 0.75, v[1][1]],
        [v[2][0], v[2][1]],
    ];
    let id = identify(&with_targets(&made, 0.05));
    let s = summary(&id);
    assert_eq!(id.verdict, Verdict::Unexplained, "{s}");
    assert!(id.effect.is_none(), "{s}");
    // the misses name the steering sensitivity of at least one of the two cases moved
    assert!(
        id.missed
            .iter()
            .any(|m| m.metric == Metric::SteeringSensitivity
                && (m.case == "weave" || m.case == "fast")),
        "{s}\n{:?}",
        id.missed
    );
}

/// `rigsim gap --targets FILE --out DIR` as the root CLI parses it.
#[derive(clap::Parser)]
struct Cli {
    #[command(flatten)]
    gap: rigsim_gap::cli::GapArgs,
}

#[test]
fn the_command_writes_the_fitted_options_and_the_table_from_a_targets_file() {
    use clap::Parser;
    let truth = 1.10;
    let v = measured(|o| o.steering.steering_ratio_scale = truth);
    let mut text = String::new();
    for (c, [ss, tg]) in cases().iter().zip(&v) {
        let m = match c.run.manoeuvre {
            Manoeuvre::Weave {
                amplitude_deg,
                freq_hz,
            } => format!(
                "{{ kind = \"weave\", amplitude_deg = {amplitude_deg}, freq_hz = {freq_hz} }}"
            ),
            Manoeuvre::ConstantRadius { radius_m } => {
                format!("{{ kind = \"constant_radius\", radius_m = {radius_m} }}")
            }
            _ => unreachable!("the test's cases"),
        };
        text += &format!(
            "[[case]]\nname = \"{}\"\ntitle = \"t\"\nsource = \"test\"\napproximation = \"-\"\n\
             manoeuvre = {m}\nspeed_kmh = {}\nduration_s = {}\nmetrics_from_s = 1.0\n\
             [[case.target]]\nmetric = \"steering_sensitivity\"\nvalue = {ss}\nunit = \"deg/g\"\n\
             uncertainty = 0.02\nsource = \"synthetic\"\n\
             [[case.target]]\nmetric = \"steering_torque_gradient\"\nvalue = {tg}\nunit = \"N*m/g\"\n\
             uncertainty = 0.02\nsource = \"synthetic\"\n",
            c.name, c.run.speed_kmh, c.run.duration_s
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("targets.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("out");
    let vehicle = Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles/f312");
    let cli = Cli::try_parse_from([
        "gap".as_ref(),
        "--targets".as_ref(),
        file.as_os_str(),
        "--vehicle".as_ref(),
        vehicle.as_os_str(),
        "--only".as_ref(),
        "steering_ratio,steer_torque_gain".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ] as [&std::ffi::OsStr; 9])
    .unwrap();
    rigsim_gap::cli::run_gap(cli.gap).unwrap();
    // the written options load, with the ratio fitted and its provenance
    let opts = Options::load(&out.join("options.toml")).unwrap();
    assert!((opts.steering.steering_ratio_scale - truth).abs() < 0.01);
    let written = std::fs::read_to_string(out.join("options.toml")).unwrap();
    assert!(
        written.contains("fitted by rigsim gap --targets"),
        "{written}"
    );
    let table = std::fs::read_to_string(out.join("table.md")).unwrap();
    assert!(
        table.starts_with("Verdict: **effect** — steering_ratio"),
        "{table}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("targets.json")).unwrap()).unwrap();
    assert_eq!(json["verdict"], "effect");
    // a bad targets file: a clear error, and nothing written
    std::fs::write(&file, "[[case]]\nname = 1\n").unwrap();
    let out2 = dir.path().join("out2");
    let cli = Cli::try_parse_from([
        "gap".as_ref(),
        "--targets".as_ref(),
        file.as_os_str(),
        "--out".as_ref(),
        out2.as_os_str(),
    ] as [&std::ffi::OsStr; 5])
    .unwrap();
    let e = rigsim_gap::cli::run_gap(cli.gap).unwrap_err().to_string();
    assert!(e.contains("targets.toml: not a targets file"), "{e}");
    assert!(!out2.exists());
}
