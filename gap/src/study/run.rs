//! The study's runs: every case of the targets file with every [`Variant`], the steering
//! metrics of each, and what each run reached (lateral-acceleration and speed range).

use super::table::{tables, MetricTable};
use super::variant::Variant;
use crate::compare::slope;
use crate::targets::{Case, TargetsFile};
use anyhow::Context;
use rayon::prelude::*;
use rigsim_physics::metrics::{steering_metrics, SteeringMetrics};
use rigsim_physics::{Model, Setup};
use std::path::PathBuf;

/// The samples that entered a run's metrics (the report's scatter plots; not in the JSON).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Samples {
    /// Lateral acceleration [g].
    pub ay_g: Vec<f64>,
    /// Steering-wheel angle [deg].
    pub steer_deg: Vec<f64>,
    /// Column torque at the hands [N·m].
    pub torque_nm: Vec<f64>,
}

/// One case run with one variant.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct VariantRun {
    pub variant: Variant,
    pub label: &'static str,
    /// Steering sensitivity [deg/g, deg] and torque gradient [N·m/g, N·m] of the selection.
    pub metrics: SteeringMetrics,
    /// Lateral acceleration range of the selected samples [g].
    pub ay_min_g: f64,
    pub ay_max_g: f64,
    /// Speed range of the selected samples [km/h].
    pub speed_min_kmh: f64,
    pub speed_max_kmh: f64,
    /// Ordinary least-squares gradients of the same samples [deg/g], [N·m/g]: a check of the
    /// robust fits. Far from them, the bisquare weights have set part of the samples aside
    /// (e.g. a long steady state, whose small scatter sets the robust scale, against the
    /// build-up of lateral acceleration).
    pub least_squares_sensitivity: f64,
    pub least_squares_torque_gradient: f64,
    #[serde(skip)]
    pub samples: Samples,
}

/// One case: what it is, how rigsim approximates it, its runs and its two tables.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CaseResult {
    pub name: String,
    pub title: String,
    pub source: String,
    pub approximation: String,
    /// The rigsim manoeuvre, as the targets file gives it (Rust debug form).
    pub manoeuvre: String,
    pub speed_kmh: f64,
    pub duration_s: f64,
    pub metrics_from_s: f64,
    pub runs: Vec<VariantRun>,
    /// Steering sensitivity, then torque gradient (thesis Tables 6.1/6.2, 6.3/6.4, 6.5/6.6).
    pub tables: Vec<MetricTable>,
}

/// The whole study.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Study {
    pub vehicle: PathBuf,
    pub targets: PathBuf,
    pub cases: Vec<CaseResult>,
}

/// Run every case of `file` with every variant on `setup` (from the vehicle directory
/// `vehicle`, kept for the report). The runs are independent and run in parallel; the result
/// does not depend on their order.
pub fn run_study(setup: &Setup, vehicle: PathBuf, file: &TargetsFile) -> anyhow::Result<Study> {
    let jobs: Vec<(&Case, Variant)> = file
        .cases
        .iter()
        .flat_map(|c| Variant::ALL.map(|v| (c, v)))
        .collect();
    let runs: Vec<VariantRun> = jobs
        .par_iter()
        .map(|&(c, v)| {
            run_one(setup, c, v).with_context(|| format!("case '{}', {}", c.name, v.label()))
        })
        .collect::<anyhow::Result<_>>()?;
    let mut runs = runs.into_iter();
    let cases = file
        .cases
        .iter()
        .map(|c| {
            let runs: Vec<VariantRun> = runs.by_ref().take(Variant::ALL.len()).collect();
            CaseResult {
                name: c.name.clone(),
                title: c.title.clone(),
                source: c.source.clone(),
                approximation: c.approximation.clone(),
                manoeuvre: format!("{:?}", c.run.manoeuvre),
                speed_kmh: c.run.speed_kmh,
                duration_s: c.run.duration_s,
                metrics_from_s: c.metrics_from_s,
                tables: tables(c, &runs),
                runs,
            }
        })
        .collect();
    Ok(Study {
        vehicle,
        targets: file.path.clone(),
        cases,
    })
}

/// One case with one variant: the run, its metrics on the case's selection, its ranges.
pub fn run_one(setup: &Setup, case: &Case, variant: Variant) -> anyhow::Result<VariantRun> {
    let mut model = Model::new(variant.setup(setup))?;
    let ch = variant.run(&mut model, &case.run);
    let col = |n: &str| {
        ch.column(n)
            .with_context(|| format!("the run has no channel '{n}'"))
    };
    let (t, ay, sa, tq, v) = (
        col("t")?,
        col("ay")?,
        col("steer_angle")?,
        col("steer_torque")?,
        col("speed")?,
    );
    let sel = case.selection();
    let metrics = steering_metrics(t, ay, sa, tq, sel, &case.name)?;
    // the samples the metrics used
    let keep = sel.indices(t, ay);
    let pick = |x: &[f64]| keep.iter().map(|&i| x[i]).collect::<Vec<f64>>();
    let samples = Samples {
        ay_g: pick(ay),
        steer_deg: pick(sa),
        torque_nm: pick(tq),
    };
    let range = |x: &[f64]| {
        x.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            })
    };
    let (ay_min_g, ay_max_g) = range(&samples.ay_g);
    let (speed_min_kmh, speed_max_kmh) = range(&pick(v));
    Ok(VariantRun {
        variant,
        label: variant.label(),
        metrics,
        ay_min_g,
        ay_max_g,
        speed_min_kmh,
        speed_max_kmh,
        least_squares_sensitivity: slope(&samples.ay_g, &samples.steer_deg),
        least_squares_torque_gradient: slope(&samples.ay_g, &samples.torque_nm),
        samples,
    })
}
