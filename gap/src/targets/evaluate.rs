//! Run a targets file's cases through the model and compare their steering metrics with the
//! targets: the one place where a case becomes metric values and the values residuals.

use super::file::{Case, Metric};
use rayon::prelude::*;
use rigsim_physics::manoeuvre::run;
use rigsim_physics::metrics::steering_metrics;
use rigsim_physics::{Model, Options, Setup};

/// One target of one case: which, so residuals and tables share an order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Row {
    pub case: usize,
    pub target: usize,
}

/// The rows of every target, case by case in file order.
pub fn rows(cases: &[Case]) -> Vec<Row> {
    cases
        .iter()
        .enumerate()
        .flat_map(|(c, k)| (0..k.targets.len()).map(move |t| Row { case: c, target: t }))
        .collect()
}

/// A case's metric values in its targets' order [deg/g, N·m/g]; NaN for every target when the
/// run's metrics cannot be computed (no lateral acceleration to regress on, a diverged run).
pub fn case_values(setup: &Setup, options: &Options, case: &Case) -> anyhow::Result<Vec<f64>> {
    let mut s = setup.clone();
    s.options = options.clone();
    let mut m = Model::new(s)?;
    let ch = run(&mut m, &case.run);
    let col = |n: &str| ch.column(n).expect("a run writes the standard channels");
    let metrics = steering_metrics(
        col("t"),
        col("ay"),
        col("steer_angle"),
        col("steer_torque"),
        case.selection(),
        &case.name,
    );
    Ok(case
        .targets
        .iter()
        .map(|t| match (&metrics, t.metric) {
            (Ok(r), Metric::SteeringSensitivity) => r.steering_sensitivity.gradient,
            (Ok(r), Metric::SteeringTorqueGradient) => r.steering_torque_gradient.gradient,
            (Err(_), _) => f64::NAN,
        })
        .collect())
}

/// Every case's values with `options` (cases in parallel): `[case][target]`.
pub fn values(setup: &Setup, options: &Options, cases: &[Case]) -> anyhow::Result<Vec<Vec<f64>>> {
    cases
        .par_iter()
        .map(|c| case_values(setup, options, c))
        .collect()
}

/// A failed metric counts as this relative error (100 %): far outside any target's
/// uncertainty, and finite, so that a fit can step away from it.
pub const FAILED_RELATIVE_ERROR: f64 = 1.0;

/// The relative error `(model − target) / target` of `row` [-].
pub fn relative_error(cases: &[Case], v: &[Vec<f64>], row: Row) -> f64 {
    let t = &cases[row.case].targets[row.target];
    let x = v[row.case][row.target];
    if x.is_finite() {
        (x - t.value) / t.value
    } else {
        FAILED_RELATIVE_ERROR
    }
}

/// The residual of `rows`: each relative error in units of its target's uncertainty, so its
/// sum of squares is a χ² when the model is right and the uncertainties are standard ones.
pub fn residual(cases: &[Case], v: &[Vec<f64>], rows: &[Row]) -> Vec<f64> {
    rows.iter()
        .map(|&r| relative_error(cases, v, r) / cases[r.case].targets[r.target].uncertainty)
        .collect()
}

/// The gap of `rows`: the root mean square of their relative errors [-].
pub fn gap(cases: &[Case], v: &[Vec<f64>], rows: &[Row]) -> f64 {
    let n = rows.len().max(1) as f64;
    (rows
        .iter()
        .map(|&r| relative_error(cases, v, r).powi(2))
        .sum::<f64>()
        / n)
        .sqrt()
}

/// The 99 % quantile of the χ² distribution with `n` degrees of freedom, by the
/// Wilson–Hilferty cube-root approximation `n·(1 − 2/(9n) + z·√(2/(9n)))³`, z = 2.3263 (the
/// normal distribution's 99 % point): within 0.3 % of the tabled values from n = 2 on.
pub fn chi2_99(n: usize) -> f64 {
    let n = n.max(1) as f64;
    let a = 2.0 / (9.0 * n);
    n * (1.0 - a + 2.326_347_874 * a.sqrt()).powi(3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chi2_quantile_matches_the_tables() {
        // 99 % points from standard χ² tables (e.g. NIST/SEMATECH e-Handbook, 1.3.6.7.4)
        for (n, table) in [
            (2, 9.210),
            (4, 13.277),
            (6, 16.812),
            (12, 26.217),
            (30, 50.892),
        ] {
            let q = chi2_99(n);
            assert!((q / table - 1.0).abs() < 0.003, "n {n}: {q} vs {table}");
        }
    }
}
