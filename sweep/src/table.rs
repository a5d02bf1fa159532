//! The sweep's table, as the thesis's Table 6.7: one row per run, the swept parameters in the
//! units the sweep file used, "Solution" Yes/No (did the car complete the motion), then what the
//! run measured. Text for the terminal, CSV and JSON for tools.

use crate::file::Sweep;
use crate::pool::RunResult;
use rigsim_schemas::{SweepManoeuvre, SweepOutcome};
use serde::Serialize;
use std::fmt::Write;

/// Standard gravity [m/s²], for lateral accelerations shown in g.
const G: f64 = 9.80665;

/// A number as the file wrote it: at most 6 decimals, no trailing zeros (17.000000000000004
/// prints as 17).
pub fn num(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// One row of the table in display units.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// 1-based run number.
    pub run: usize,
    /// Parameter values in the file's units, column order.
    pub values: Vec<f64>,
    /// "Yes" when the motion was completed.
    pub solution: &'static str,
    /// "success", "spin at 2.41 s", "off track at 12.30 s", "diverged at ...", or "error: ...".
    pub outcome: String,
    pub max_abs_ay_g: Option<f64>,
    pub max_abs_sideslip_deg: Option<f64>,
    pub max_abs_yaw_rate_deg_s: Option<f64>,
    pub steering_sensitivity_deg_per_g: Option<f64>,
    pub steering_torque_gradient_nm_per_g: Option<f64>,
    /// A lap run's distance along the centreline [m].
    pub distance_m: Option<f64>,
    /// A lap run's timed laps and fastest of them [s].
    pub laps: Option<u32>,
    pub best_lap_s: Option<f64>,
    /// A lap run's largest |offset| of the CG from the centreline [m].
    pub max_abs_offset_m: Option<f64>,
    pub channels_digest: Option<String>,
}

/// The table of a finished sweep.
#[derive(Debug, Clone, Serialize)]
pub struct Table {
    pub sweep: String,
    pub vehicle: String,
    /// The run, in words (manoeuvre, speed, duration).
    pub run: String,
    pub spin_sideslip_deg: f64,
    /// A lap sweep (the lap columns replace the steering metrics).
    pub lap: bool,
    /// "name [unit]" of each parameter column.
    pub columns: Vec<String>,
    pub rows: Vec<Row>,
}

fn describe(s: &Sweep) -> String {
    let d = |r: f64| num(r.to_degrees());
    let m = match s.manoeuvre {
        SweepManoeuvre::Weave {
            amplitude_rad,
            freq_hz,
        } => format!("weave {} deg at {} Hz", d(amplitude_rad), num(freq_hz)),
        SweepManoeuvre::RampSteer {
            amplitude_rad,
            rate_rad_s,
        } => format!(
            "ramp steer to {} deg at {} deg/s",
            d(amplitude_rad),
            d(rate_rad_s)
        ),
        SweepManoeuvre::StepSteer { amplitude_rad } => {
            format!("step steer {} deg", d(amplitude_rad))
        }
        SweepManoeuvre::ConstantRadius { radius_m } => {
            format!("constant radius {} m", num(radius_m))
        }
        SweepManoeuvre::SineSweep {
            amplitude_rad,
            freq_hz,
        } => format!("sine sweep {} deg to {} Hz", d(amplitude_rad), num(freq_hz)),
        SweepManoeuvre::Lap { grip_share, laps } => {
            return format!(
                "laps of {} by the autonomous driver at {} % of the grip from a rolling start at {} km/h, {} s{}",
                s.track.as_deref().unwrap_or("?"),
                num(grip_share * 100.0),
                num((s.speed_mps * 3.6 * 1e6).round() / 1e6),
                num(s.duration_s),
                laps.map_or(String::new(), |n| format!(" or {n} timed lap(s)"))
            )
        }
    };
    format!(
        "{m}, {} km/h, {} s",
        num((s.speed_mps * 3.6 * 1e6).round() / 1e6),
        num(s.duration_s)
    )
}

impl Table {
    pub fn new(sweep: &Sweep, results: &[RunResult]) -> Table {
        let rows = sweep
            .rows
            .iter()
            .zip(results)
            .enumerate()
            .map(|(i, (row, r))| {
                let values = row
                    .iter()
                    .zip(&sweep.columns)
                    .map(|(v, c)| v / c.factor)
                    .collect();
                match r {
                    Ok(s) => Row {
                        run: i + 1,
                        values,
                        solution: if s.outcome == SweepOutcome::Success {
                            "Yes"
                        } else {
                            "No"
                        },
                        outcome: match s.outcome {
                            SweepOutcome::Success => "success".into(),
                            SweepOutcome::Spin { t_s, .. } => format!("spin at {t_s:.2} s"),
                            SweepOutcome::Diverged { t_s } => format!("diverged at {t_s:.3} s"),
                            SweepOutcome::OffTrack { t_s, .. } => {
                                format!("off track at {t_s:.2} s")
                            }
                        },
                        max_abs_ay_g: Some(s.max_abs_ay_mps2 / G),
                        max_abs_sideslip_deg: Some(s.max_abs_sideslip_rad.to_degrees()),
                        max_abs_yaw_rate_deg_s: Some(s.max_abs_yaw_rate_rad_s.to_degrees()),
                        steering_sensitivity_deg_per_g: s.steering_sensitivity_deg_per_g,
                        steering_torque_gradient_nm_per_g: s.steering_torque_gradient_nm_per_g,
                        distance_m: s.lap.map(|l| l.distance_m),
                        laps: s.lap.map(|l| l.laps),
                        best_lap_s: s.lap.and_then(|l| l.best_lap_s),
                        max_abs_offset_m: s.lap.map(|l| l.max_abs_offset_m),
                        channels_digest: Some(format!("{:016x}", s.channels_digest)),
                    },
                    Err(e) => Row {
                        run: i + 1,
                        values,
                        solution: "-",
                        outcome: format!("error: {e}"),
                        max_abs_ay_g: None,
                        max_abs_sideslip_deg: None,
                        max_abs_yaw_rate_deg_s: None,
                        steering_sensitivity_deg_per_g: None,
                        steering_torque_gradient_nm_per_g: None,
                        distance_m: None,
                        laps: None,
                        best_lap_s: None,
                        max_abs_offset_m: None,
                        channels_digest: None,
                    },
                }
            })
            .collect();
        Table {
            sweep: sweep.name.clone(),
            vehicle: sweep.vehicle.clone(),
            run: describe(sweep),
            spin_sideslip_deg: sweep.spin_sideslip_rad.to_degrees(),
            lap: matches!(sweep.manoeuvre, SweepManoeuvre::Lap { .. }),
            columns: sweep
                .columns
                .iter()
                .map(|c| format!("{} [{}]", c.name, c.unit))
                .collect(),
            rows,
        }
    }

    const METRIC_HEADERS: [&'static str; 5] = [
        "max|ay| [g]",
        "max|beta| [deg]",
        "max|r| [deg/s]",
        "SS [deg/g]",
        "TG [Nm/g]",
    ];
    /// A lap sweep's columns after max|r| (no steering metrics over a lap).
    const LAP_HEADERS: [&'static str; 4] =
        ["max|offset| [m]", "distance [m]", "laps", "best lap [s]"];

    fn headers(&self) -> Vec<&'static str> {
        let mut h = Self::METRIC_HEADERS[..3].to_vec();
        if self.lap {
            h.extend(Self::LAP_HEADERS);
        } else {
            h.extend(&Self::METRIC_HEADERS[3..]);
        }
        h
    }

    fn metric_cells(&self, r: &Row) -> Vec<String> {
        let f = |v: Option<f64>, d: usize| v.map_or("-".into(), |v| format!("{v:.d$}"));
        let mut c = vec![
            f(r.max_abs_ay_g, 2),
            f(r.max_abs_sideslip_deg, 2),
            f(r.max_abs_yaw_rate_deg_s, 1),
        ];
        if self.lap {
            c.extend([
                f(r.max_abs_offset_m, 2),
                f(r.distance_m, 0),
                r.laps.map_or("-".into(), |n| n.to_string()),
                f(r.best_lap_s, 3),
            ]);
        } else {
            c.extend([
                f(r.steering_sensitivity_deg_per_g, 3),
                f(r.steering_torque_gradient_nm_per_g, 3),
            ]);
        }
        c
    }

    /// Plain-text table, columns aligned.
    pub fn text(&self) -> String {
        let mut head = vec!["#".to_string()];
        head.extend(self.columns.iter().cloned());
        head.push("Solution".into());
        head.push("outcome".into());
        head.extend(self.headers().iter().map(|s| s.to_string()));
        let mut cells: Vec<Vec<String>> = vec![head];
        for r in &self.rows {
            let mut c = vec![r.run.to_string()];
            c.extend(r.values.iter().map(|v| num(*v)));
            c.push(r.solution.into());
            c.push(r.outcome.clone());
            c.extend(self.metric_cells(r));
            cells.push(c);
        }
        let n = cells[0].len();
        let widths: Vec<usize> = (0..n)
            .map(|j| {
                cells
                    .iter()
                    .map(|r| r[j].chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = String::new();
        let _ = writeln!(
            out,
            "sweep {} on {}: {}; spin when |body sideslip| > {} deg{}",
            self.sweep,
            self.vehicle,
            self.run,
            num(self.spin_sideslip_deg),
            if self.lap {
                format!(
                    "; off track when the CG is beyond the edge by half the wider axle track for {} s",
                    num(crate::off_track::OFF_TRACK_HOLD_S)
                )
            } else {
                String::new()
            }
        );
        for r in &cells {
            let line: Vec<String> = r
                .iter()
                .zip(&widths)
                .map(|(c, w)| format!("{c:<w$}"))
                .collect();
            let _ = writeln!(out, "{}", line.join("  ").trim_end());
        }
        let yes = self.rows.iter().filter(|r| r.solution == "Yes").count();
        let _ = writeln!(
            out,
            "{} runs: {yes} completed the motion, {} did not",
            self.rows.len(),
            self.rows.len() - yes
        );
        out
    }

    /// CSV: one header line (names with units), one line per run.
    pub fn csv(&self) -> String {
        let mut head = vec!["run".to_string()];
        head.extend(self.columns.iter().cloned());
        head.extend(
            [
                "solution",
                "outcome",
                "max_abs_ay [g]",
                "max_abs_sideslip [deg]",
                "max_abs_yaw_rate [deg/s]",
                "steering_sensitivity [deg/g]",
                "steering_torque_gradient [Nm/g]",
                "max_abs_offset [m]",
                "distance [m]",
                "laps",
                "best_lap [s]",
                "channels_digest",
            ]
            .map(String::from),
        );
        let quote = |s: &str| {
            if s.contains([',', '"', '\n']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s.to_string()
            }
        };
        let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:?}"));
        let mut out = head.iter().map(|h| quote(h)).collect::<Vec<_>>().join(",");
        out.push('\n');
        for r in &self.rows {
            let mut c = vec![r.run.to_string()];
            c.extend(r.values.iter().map(|v| num(*v)));
            c.push(r.solution.into());
            c.push(quote(&r.outcome));
            c.push(opt(r.max_abs_ay_g));
            c.push(opt(r.max_abs_sideslip_deg));
            c.push(opt(r.max_abs_yaw_rate_deg_s));
            c.push(opt(r.steering_sensitivity_deg_per_g));
            c.push(opt(r.steering_torque_gradient_nm_per_g));
            c.push(opt(r.max_abs_offset_m));
            c.push(opt(r.distance_m));
            c.push(r.laps.map_or(String::new(), |n| n.to_string()));
            c.push(opt(r.best_lap_s));
            c.push(r.channels_digest.clone().unwrap_or_default());
            out.push_str(&c.join(","));
            out.push('\n');
        }
        out
    }

    pub fn json(&self) -> String {
        serde_json::to_string_pretty(self).expect("the table serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_print_as_written() {
        assert_eq!(num(17.000000000000004), "17");
        assert_eq!(num(24.5), "24.5");
        assert_eq!(num(-0.0000001), "0");
        assert_eq!(num(0.45), "0.45");
    }
}
