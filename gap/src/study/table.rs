//! The tables of the study, laid out as the thesis's Tables 6.1–6.6: per case and metric, the
//! real car, rigsim's variants and the thesis's models, each value with its difference to the
//! real car in per cent.

use super::run::VariantRun;
use crate::targets::{Case, Metric};

/// One row: a model's value of the metric.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Row {
    pub model: String,
    /// In the metric's unit (deg/g or N·m/g).
    pub value: f64,
    /// `(value − real) / real · 100` [%]; `None` for the real car's row and when the file
    /// gives no real-car value.
    pub difference_to_real_pct: Option<f64>,
    /// Where the value comes from ("rigsim" for rigsim's runs).
    pub source: String,
}

/// One metric of one case.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MetricTable {
    pub metric: Metric,
    pub unit: &'static str,
    pub rows: Vec<Row>,
}

/// The difference of `value` to `real` [%], as the thesis's tables give it.
pub fn difference_pct(value: f64, real: f64) -> f64 {
    (value - real) / real * 100.0
}

/// The name of a metric in the tables' headings.
pub fn metric_title(m: Metric) -> &'static str {
    match m {
        Metric::SteeringSensitivity => "Steering sensitivity",
        Metric::SteeringTorqueGradient => "Steering torque gradient",
    }
}

/// Both tables of `case` with its `runs` (rows: real car, rigsim's variants, the thesis's
/// models in the file's order).
pub fn tables(case: &Case, runs: &[VariantRun]) -> Vec<MetricTable> {
    Metric::ALL
        .into_iter()
        .map(|metric| {
            let real = case.targets.iter().find(|t| t.metric == metric);
            let diff = |v: f64| real.map(|r| difference_pct(v, r.value));
            let mut rows: Vec<Row> = real
                .map(|r| Row {
                    model: "Real car".into(),
                    value: r.value,
                    difference_to_real_pct: None,
                    source: r.source.clone(),
                })
                .into_iter()
                .collect();
            for run in runs {
                let v = match metric {
                    Metric::SteeringSensitivity => run.metrics.steering_sensitivity.gradient,
                    Metric::SteeringTorqueGradient => run.metrics.steering_torque_gradient.gradient,
                };
                rows.push(Row {
                    model: run.label.into(),
                    value: v,
                    difference_to_real_pct: diff(v),
                    source: "rigsim".into(),
                });
            }
            for r in case.references.iter().filter(|r| r.metric == metric) {
                rows.push(Row {
                    model: format!("thesis: {}", r.model),
                    value: r.value,
                    difference_to_real_pct: diff(r.value),
                    source: r.source.clone(),
                });
            }
            MetricTable {
                metric,
                unit: metric.unit(),
                rows,
            }
        })
        .collect()
}

/// A table's cells: model, value, difference [%] ("" for the real car), source.
pub fn cells(t: &MetricTable) -> (Vec<String>, Vec<Vec<String>>) {
    let header = vec![
        "Model".to_string(),
        format!("{} [{}]", metric_title(t.metric), t.unit),
        "Difference to real car [%]".to_string(),
        "Source".to_string(),
    ];
    let rows = t
        .rows
        .iter()
        .map(|r| {
            vec![
                r.model.clone(),
                format!("{:.4}", r.value),
                r.difference_to_real_pct
                    .map(|d| format!("{d:+.1}"))
                    .unwrap_or_default(),
                r.source.clone(),
            ]
        })
        .collect();
    (header, rows)
}

/// A table as fixed-width text (stdout), without the source column.
pub fn text(title: &str, t: &MetricTable) -> String {
    let (header, rows) = cells(t);
    let mut s = format!("{title}\n");
    s.push_str(&format!(
        "  {:<52} {:>28} {:>12}\n",
        header[0], header[1], "diff [%]"
    ));
    for r in rows {
        s.push_str(&format!("  {:<52} {:>28} {:>12}\n", r[0], r[1], r[2]));
    }
    s
}
