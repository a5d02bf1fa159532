//! The targets file (`targets/*.toml`, issue 22 §3): per case, the rigsim manoeuvre that
//! approximates a measured case, the measured steering metrics (the targets, each with its
//! uncertainty and source), and other models' values for the same case (references, for
//! `rigsim study`). Read whole and checked before anything runs; every error names the file,
//! the case, the entry and the field.
//!
//! Metric values stay in the thesis's units (deg/g, N·m/g): they are the edge, and
//! [`rigsim_physics::metrics`] computes the same units, so nothing is converted.

use rigsim_physics::manoeuvre::{Manoeuvre, RunSpec};
use rigsim_physics::metrics::Selection;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A steering metric of [`rigsim_physics::metrics::SteeringMetrics`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Steering-wheel angle per lateral acceleration [deg/g].
    SteeringSensitivity,
    /// Column torque per lateral acceleration [N·m/g].
    SteeringTorqueGradient,
}

impl Metric {
    pub const ALL: [Metric; 2] = [Metric::SteeringSensitivity, Metric::SteeringTorqueGradient];

    pub fn name(self) -> &'static str {
        match self {
            Metric::SteeringSensitivity => "steering_sensitivity",
            Metric::SteeringTorqueGradient => "steering_torque_gradient",
        }
    }

    /// The unit the file must give (the thesis's).
    pub fn unit(self) -> &'static str {
        match self {
            Metric::SteeringSensitivity => "deg/g",
            Metric::SteeringTorqueGradient => "N*m/g",
        }
    }

    fn parse(s: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.name() == s)
    }
}

/// One measured metric value.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Target {
    pub metric: Metric,
    /// In [`Metric::unit`].
    pub value: f64,
    /// Standard uncertainty as a share of `value` [-].
    pub uncertainty: f64,
    pub source: String,
}

/// Another model's value for a case (the thesis's rFactor and multibody models).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Reference {
    pub model: String,
    pub metric: Metric,
    pub value: f64,
    pub source: String,
}

/// One case: how rigsim runs it, and what was measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub name: String,
    pub title: String,
    pub source: String,
    /// How the rigsim manoeuvre approximates the measured case, in words.
    pub approximation: String,
    pub run: RunSpec,
    /// Samples from this time enter the metrics [s].
    pub metrics_from_s: f64,
    pub targets: Vec<Target>,
    pub references: Vec<Reference>,
}

impl Case {
    pub fn selection(&self) -> Selection {
        Selection {
            from_s: Some(self.metrics_from_s),
            ..Default::default()
        }
    }
}

/// A whole targets file.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetsFile {
    pub path: PathBuf,
    pub cases: Vec<Case>,
}

#[derive(Debug, thiserror::Error)]
pub enum TargetsError {
    #[error("{file}: {message}")]
    File { file: PathBuf, message: String },
    /// `place`: "case 2 ('t3_230')", "case 2 ('t3_230'), target 1", ….
    #[error("{file}: {place}: {field}: {message}")]
    Field {
        file: PathBuf,
        place: String,
        field: String,
        message: String,
    },
}

/// Metrics are logged at this rate for the regressions [Hz] (as the fidelity runs).
pub const LOG_HZ: f64 = 100.0;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    case: Vec<RawCase>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCase {
    name: String,
    title: String,
    source: String,
    approximation: String,
    manoeuvre: toml::Table,
    speed_kmh: f64,
    duration_s: f64,
    metrics_from_s: f64,
    #[serde(default)]
    target: Vec<RawTarget>,
    #[serde(default)]
    reference: Vec<RawReference>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTarget {
    metric: String,
    value: f64,
    unit: String,
    uncertainty: f64,
    source: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawReference {
    model: String,
    metric: String,
    value: f64,
    unit: String,
    source: String,
}

impl TargetsFile {
    pub fn load(path: &Path) -> Result<TargetsFile, TargetsError> {
        let text = std::fs::read_to_string(path).map_err(|e| TargetsError::File {
            file: path.into(),
            message: e.to_string(),
        })?;
        TargetsFile::parse(&text, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<TargetsFile, TargetsError> {
        // toml's message gives the line and column, and the field
        let raw: RawFile = toml::from_str(text).map_err(|e| TargetsError::File {
            file: path.into(),
            message: format!("not a targets file: {e}"),
        })?;
        let mut cases = Vec::new();
        for (i, c) in raw.case.into_iter().enumerate() {
            let place = format!("case {} ('{}')", i + 1, c.name);
            let err = |place: &str, field: &str, message: String| TargetsError::Field {
                file: path.into(),
                place: place.into(),
                field: field.into(),
                message,
            };
            if cases.iter().any(|k: &Case| k.name == c.name) {
                return Err(err(
                    &place,
                    "name",
                    "the name of an earlier case too".into(),
                ));
            }
            for (field, v, lo, hi, unit) in [
                ("speed_kmh", c.speed_kmh, 5.0, 350.0, "km/h"),
                ("duration_s", c.duration_s, 2.0, 600.0, "s"),
                ("metrics_from_s", c.metrics_from_s, 0.0, 600.0, "s"),
            ] {
                if !(lo..=hi).contains(&v) {
                    return Err(err(
                        &place,
                        field,
                        format!("{v} {unit}: expected {lo} to {hi} {unit}"),
                    ));
                }
            }
            if c.metrics_from_s >= c.duration_s - 1.0 {
                return Err(err(
                    &place,
                    "metrics_from_s",
                    format!(
                        "{} s leaves less than 1 s of the {} s run for the metrics",
                        c.metrics_from_s, c.duration_s
                    ),
                ));
            }
            let manoeuvre =
                parse_manoeuvre(&c.manoeuvre).map_err(|m| err(&place, "manoeuvre", m))?;
            let metric = |place: &str, name: &str, unit: &str| -> Result<Metric, TargetsError> {
                let m = Metric::parse(name).ok_or_else(|| {
                    err(
                        place,
                        "metric",
                        format!(
                            "'{name}': expected one of {}",
                            Metric::ALL.map(|m| m.name()).join(", ")
                        ),
                    )
                })?;
                if unit != m.unit() {
                    return Err(err(
                        place,
                        "unit",
                        format!("'{unit}': expected '{}' for {}", m.unit(), m.name()),
                    ));
                }
                Ok(m)
            };
            let mut targets: Vec<Target> = Vec::new();
            for (k, t) in c.target.into_iter().enumerate() {
                let tp = format!("{place}, target {}", k + 1);
                let m = metric(&tp, &t.metric, &t.unit)?;
                if targets.iter().any(|x| x.metric == m) {
                    return Err(err(&tp, "metric", format!("{} given twice", m.name())));
                }
                if !t.value.is_finite() || t.value == 0.0 {
                    return Err(err(
                        &tp,
                        "value",
                        format!("{}: expected a finite, non-zero {}", t.value, m.unit()),
                    ));
                }
                if !(t.uncertainty > 0.0 && t.uncertainty <= 1.0) {
                    return Err(err(
                        &tp,
                        "uncertainty",
                        format!(
                            "{}: expected a share of the value, above 0 and at most 1",
                            t.uncertainty
                        ),
                    ));
                }
                if t.source.trim().is_empty() {
                    return Err(err(
                        &tp,
                        "source",
                        "empty: say where the value comes from".into(),
                    ));
                }
                targets.push(Target {
                    metric: m,
                    value: t.value,
                    uncertainty: t.uncertainty,
                    source: t.source,
                });
            }
            let mut references = Vec::new();
            for (k, r) in c.reference.into_iter().enumerate() {
                let rp = format!("{place}, reference {}", k + 1);
                let m = metric(&rp, &r.metric, &r.unit)?;
                if !r.value.is_finite() {
                    return Err(err(&rp, "value", format!("{}: expected a number", r.value)));
                }
                references.push(Reference {
                    model: r.model,
                    metric: m,
                    value: r.value,
                    source: r.source,
                });
            }
            cases.push(Case {
                run: RunSpec {
                    manoeuvre,
                    speed_kmh: c.speed_kmh,
                    duration_s: c.duration_s,
                    log_hz: LOG_HZ,
                },
                name: c.name,
                title: c.title,
                source: c.source,
                approximation: c
                    .approximation
                    .split_whitespace()
                    .collect::<Vec<_>>()
                    .join(" "),
                metrics_from_s: c.metrics_from_s,
                targets,
                references,
            });
        }
        if cases.is_empty() {
            return Err(TargetsError::File {
                file: path.into(),
                message: "no [[case]]".into(),
            });
        }
        Ok(TargetsFile {
            path: path.into(),
            cases,
        })
    }
}

/// `{ kind = "weave", amplitude_deg, freq_hz }`, `{ kind = "constant_radius", radius_m }`,
/// `{ kind = "ramp_steer", amplitude_deg, rate_deg_s }`, `{ kind = "step_steer", amplitude_deg }`,
/// `{ kind = "sine_sweep", amplitude_deg, freq_hz }`: the fields of [`Manoeuvre`].
fn parse_manoeuvre(t: &toml::Table) -> Result<Manoeuvre, String> {
    let kind = t
        .get("kind")
        .and_then(|v| v.as_str())
        .ok_or("no kind (a string: weave, constant_radius, ramp_steer, step_steer, sine_sweep)")?;
    let fields: &[&str] = match kind {
        "weave" | "sine_sweep" => &["amplitude_deg", "freq_hz"],
        "constant_radius" => &["radius_m"],
        "ramp_steer" => &["amplitude_deg", "rate_deg_s"],
        "step_steer" => &["amplitude_deg"],
        _ => {
            return Err(format!(
            "kind '{kind}': expected weave, constant_radius, ramp_steer, step_steer or sine_sweep"
        ))
        }
    };
    if let Some(k) = t
        .keys()
        .find(|k| *k != "kind" && !fields.contains(&k.as_str()))
    {
        return Err(format!(
            "{kind}: unknown field '{k}' (expected {})",
            fields.join(", ")
        ));
    }
    let mut v = Vec::new();
    for f in fields {
        let x = t
            .get(*f)
            .and_then(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
            .ok_or_else(|| format!("{kind}: '{f}' missing or not a number"))?;
        if !x.is_finite() || (*f != "amplitude_deg" && x == 0.0) {
            return Err(format!(
                "{kind}: '{f}' = {x}: expected a finite, non-zero value"
            ));
        }
        v.push(x);
    }
    Ok(match kind {
        "weave" => Manoeuvre::Weave {
            amplitude_deg: v[0],
            freq_hz: v[1],
        },
        "sine_sweep" => Manoeuvre::SineSweep {
            amplitude_deg: v[0],
            freq_hz: v[1],
        },
        "constant_radius" => Manoeuvre::ConstantRadius { radius_m: v[0] },
        "ramp_steer" => Manoeuvre::RampSteer {
            amplitude_deg: v[0],
            rate_deg_s: v[1],
        },
        _ => Manoeuvre::StepSteer {
            amplitude_deg: v[0],
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../targets/thesis-f312.toml")
    }

    #[test]
    fn the_shipped_thesis_file_holds_the_thesis_tables_real_car_values() {
        let f = TargetsFile::load(&shipped()).unwrap();
        let names: Vec<&str> = f.cases.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["weave_210", "t3_230", "t2_150"]);
        // thesis Tables 6.1–6.6, "Real car" rows
        let real: Vec<[f64; 2]> = f
            .cases
            .iter()
            .map(|c| [c.targets[0].value, c.targets[1].value])
            .collect();
        assert_eq!(
            real,
            [[5.0434, 8.0317], [7.8128, 7.5340], [12.5804, 4.3230]]
        );
        assert_eq!(f.cases[1].run.speed_kmh, 230.0);
        assert_eq!(
            f.cases[1].run.manoeuvre,
            Manoeuvre::ConstantRadius { radius_m: -185.0 }
        );
        // the updated rFactor's weave sensitivity, Table 6.1
        assert!(f.cases[0]
            .references
            .iter()
            .any(|r| r.model == "updated rFactor"
                && r.metric == Metric::SteeringSensitivity
                && r.value == 11.8501));
    }

    fn with(from: &str, to: &str) -> String {
        let s = std::fs::read_to_string(shipped()).unwrap();
        assert!(s.contains(from), "{from}");
        s.replacen(from, to, 1)
    }

    fn error(text: &str) -> String {
        TargetsFile::parse(text, Path::new("t.toml"))
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn a_wrong_unit_names_the_file_case_target_and_expected_unit() {
        let e = error(&with("unit = \"N*m/g\"", "unit = \"Nm/g\""));
        assert_eq!(
            e,
            "t.toml: case 1 ('weave_210'), target 2: unit: 'Nm/g': expected 'N*m/g' for \
             steering_torque_gradient"
        );
    }

    #[test]
    fn bad_entries_are_refused_with_their_field() {
        let e = error(&with("uncertainty = 0.10", "uncertainty = 10"));
        assert!(
            e.contains("target 1: uncertainty: 10: expected a share"),
            "{e}"
        );
        let e = error(&with("speed_kmh = 230.0", "speed_kmh = 2300.0"));
        assert!(e.contains("case 2 ('t3_230'): speed_kmh: 2300 km/h"), "{e}");
        let e = error(&with("kind = \"weave\"", "kind = \"slalom\""));
        assert!(e.contains("manoeuvre: kind 'slalom'"), "{e}");
        let e = error(&with("freq_hz = 0.5", "frequency = 0.5"));
        assert!(e.contains("unknown field 'frequency'"), "{e}");
        let e = error(&with(
            "metric = \"steering_sensitivity\"",
            "metric = \"understeer\"",
        ));
        assert!(e.contains("metric: 'understeer': expected one of"), "{e}");
        let e = error(&with(
            "source = \"thesis Table 6.1, real car\"",
            "source = \"\"",
        ));
        assert!(e.contains("target 1: source: empty"), "{e}");
        // a misspelt key is not silently ignored; toml's message gives its line
        let e = error(&with("speed_kmh = 210.0", "speed_kph = 210.0"));
        assert!(
            e.contains("t.toml: not a targets file") && e.contains("speed_kph"),
            "{e}"
        );
    }
}
