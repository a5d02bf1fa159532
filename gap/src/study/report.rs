//! `report.html` of the study: per case the approximation, what rigsim reached, the two
//! tables and the two scatter plots (as the thesis's Figs 6.3, 6.7, 6.11), with the gap
//! report's HTML and plot helpers.

use super::run::{CaseResult, Study, VariantRun};
use super::table::{cells, metric_title};
use super::variant::Variant;
use crate::report::html::{escape, page, table};
use crate::report::plots::{steering_scatter_series, PlotError, ScatterSide, SIMULATED};
use plotters::style::RGBColor;

/// Colour of a variant's points and line.
fn colour(v: Variant) -> RGBColor {
    match v {
        Variant::MagicFormula => SIMULATED,
        Variant::Tbc => RGBColor(44, 160, 44),
        Variant::LateralOnly => RGBColor(148, 103, 189),
    }
}

/// The whole page.
pub fn render(study: &Study) -> Result<String, PlotError> {
    let mut sections = vec![("What this is".to_string(), intro(study))];
    for c in &study.cases {
        sections.push((c.title.clone(), case_section(c)?));
    }
    Ok(page(
        "rigsim study thesis: steering metrics of the F312",
        &sections,
    ))
}

fn intro(study: &Study) -> String {
    let mut h = format!(
        "<p>The thesis's three comparison cases (chapter 6) run with rigsim's model \
         (vehicle <code>{}</code>, cases and thesis values from <code>{}</code>). Steering \
         sensitivity is the steering-wheel angle per lateral acceleration, the torque gradient \
         the column torque per lateral acceleration, both robust bisquare fits (thesis §3.3), \
         as the thesis's tables. The thesis's measured traces are not available, so each case \
         is a rigsim manoeuvre that approximates it; how, is said per case.</p>\n<ul>\n",
        escape(&study.vehicle.display().to_string()),
        escape(&study.targets.display().to_string())
    );
    for v in Variant::ALL {
        h.push_str(&format!(
            "<li><b>{}</b>: {}.</li>\n",
            escape(v.label()),
            escape(v.description())
        ));
    }
    h.push_str(
        "</ul>\n<p class=\"note\">Rows \"thesis: …\" are the thesis's own models for the same \
         case (its updated rFactor with the converted tyre, its SimMechanics multibody model, \
         the baseline rFactor where the thesis gives it). Differences are (model − real car) / \
         real car. The least-squares check beside what each run reached is the ordinary \
         least-squares gradient of the same samples: where it is far from the table's robust \
         gradient, the bisquare weights have set part of the samples aside (in a corner case, \
         typically the build-up of lateral acceleration against a long steady state whose \
         small scatter sets the robust scale); the plots show which.</p>\n",
    );
    h
}

fn reached(runs: &[VariantRun]) -> String {
    let header = [
        "Variant",
        "ay min [g]",
        "ay max [g]",
        "speed min [km/h]",
        "speed max [km/h]",
        "samples",
        "least-squares check [deg/g]",
        "least-squares check [N·m/g]",
    ]
    .map(String::from);
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|r| {
            vec![
                r.label.to_string(),
                format!("{:.2}", r.ay_min_g),
                format!("{:.2}", r.ay_max_g),
                format!("{:.1}", r.speed_min_kmh),
                format!("{:.1}", r.speed_max_kmh),
                r.metrics.samples.to_string(),
                format!("{:.4}", r.least_squares_sensitivity),
                format!("{:.4}", r.least_squares_torque_gradient),
            ]
        })
        .collect();
    let mut h = table("reached", &header, &rows);
    for r in runs {
        for (what, robust, ls, unit) in [
            (
                "steering sensitivity",
                r.metrics.steering_sensitivity.gradient,
                r.least_squares_sensitivity,
                "deg/g",
            ),
            (
                "torque gradient",
                r.metrics.steering_torque_gradient.gradient,
                r.least_squares_torque_gradient,
                "N·m/g",
            ),
        ] {
            if ((robust - ls) / ls).abs() > FIT_CHECK_SHARE {
                h.push_str(&format!(
                    "<p class=\"note\"><b>Fit check:</b> {}'s robust {what}, {robust:.2} {unit}, \
                     is more than {:.0} % from the least-squares gradient of the same samples, \
                     {ls:.2} {unit}: the bisquare weights have set part of the samples aside \
                     (see the plot).</p>\n",
                    escape(r.label),
                    FIT_CHECK_SHARE * 100.0
                ));
            }
        }
    }
    h
}

/// A robust gradient further than this share from the least-squares one is pointed out [-].
const FIT_CHECK_SHARE: f64 = 0.2;

fn case_section(c: &CaseResult) -> Result<String, PlotError> {
    let mut h = format!(
        "<p class=\"note\">{} — rigsim: {} at {} km/h, {} s, metrics from t = {} s.</p>\n\
         <p><b>How rigsim approximates the case.</b> {}</p>\n\
         <p><b>What rigsim reached</b> (the samples of the metrics):</p>\n{}",
        escape(&c.source),
        escape(&c.manoeuvre),
        c.speed_kmh,
        c.duration_s,
        c.metrics_from_s,
        escape(&c.approximation),
        reached(&c.runs)
    );
    for t in &c.tables {
        let (header, rows) = cells(t);
        h.push_str(&format!(
            "<h3>{} [{}]</h3>\n",
            metric_title(t.metric),
            escape(t.unit)
        ));
        h.push_str(&table("metric", &header, &rows));
    }
    let sides = |y: fn(&VariantRun) -> &[f64],
                 fit: fn(&VariantRun) -> rigsim_physics::metrics::Line| {
        c.runs
            .iter()
            .map(|r| ScatterSide {
                ay_g: &r.samples.ay_g,
                y: y(r),
                fit: Some(fit(r)),
            })
            .collect::<Vec<_>>()
    };
    let angle = sides(|r| &r.samples.steer_deg, |r| r.metrics.steering_sensitivity);
    let torque = sides(
        |r| &r.samples.torque_nm,
        |r| r.metrics.steering_torque_gradient,
    );
    for (what, y_label, unit, s) in [
        (
            "steering-wheel angle",
            "steering-wheel angle [deg]",
            "deg/g",
            &angle,
        ),
        ("column torque", "column torque [N·m]", "N·m/g", &torque),
    ] {
        let series: Vec<(&str, RGBColor, &ScatterSide)> = c
            .runs
            .iter()
            .zip(s)
            .map(|(r, side)| (r.label, colour(r.variant), side))
            .collect();
        let svg = steering_scatter_series(
            &format!("{}: {what} vs ay", c.title),
            y_label,
            unit,
            &series,
        )?;
        h.push_str(&format!("<figure>{svg}</figure>\n"));
    }
    Ok(h)
}
