//! Steering metrics (thesis §3.3, Katzourakis 2012) from a standard-channels run.
//!
//! * Steering sensitivity, as the thesis uses it (§3.3, "actually the inverse steering
//!   sensitivity"): steering-wheel angle against lateral acceleration, gradient in deg/g.
//! * Steering torque gradient: column torque against lateral acceleration, gradient in Nm/g.
//!
//! Both are robust bisquare fits ([`crate::robustfit`], MATLAB `robustfit` defaults), each a
//! gradient and an offset. Samples are selected by time (`from`/`to`, s) and by a minimum |ay| (g).

use crate::channels::{Channels, ChannelsError};
use crate::robustfit::{robustfit, FitError, RobustFit};
use serde::Serialize;
use std::path::Path;

/// Which samples enter the fits.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Selection {
    /// Keep samples with `t ≥ from_s` [s].
    pub from_s: Option<f64>,
    /// Keep samples with `t ≤ to_s` [s].
    pub to_s: Option<f64>,
    /// Keep samples with `|ay| ≥ min_ay_g` [g].
    pub min_ay_g: Option<f64>,
}

impl Selection {
    /// The indices of the samples `(t [s], ay [g])` the selection keeps, in order.
    pub fn indices(&self, t: &[f64], ay_g: &[f64]) -> Vec<usize> {
        (0..t.len().min(ay_g.len()))
            .filter(|&i| self.from_s.is_none_or(|f| t[i] >= f))
            .filter(|&i| self.to_s.is_none_or(|f| t[i] <= f))
            .filter(|&i| self.min_ay_g.is_none_or(|m| ay_g[i].abs() >= m))
            .collect()
    }
}

/// One metric: `y = offset + gradient · ay`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Line {
    /// deg/g for the steering sensitivity, Nm/g for the torque gradient.
    pub gradient: f64,
    /// deg, resp. Nm, at ay = 0.
    pub offset: f64,
}

/// Both steering metrics of a run. Serialises to the JSON of `rigsim metrics --json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteeringMetrics {
    /// Steering-wheel angle vs lateral acceleration [deg/g], [deg].
    pub steering_sensitivity: Line,
    /// Column torque vs lateral acceleration [Nm/g], [Nm].
    pub steering_torque_gradient: Line,
    /// Number of samples used.
    pub samples: usize,
}

#[derive(Debug, thiserror::Error)]
pub enum MetricsError {
    #[error(transparent)]
    Channels(#[from] ChannelsError),
    #[error("{file}: no samples left after the selection (from {from:?} s, to {to:?} s, min |ay| {min_ay:?} g)")]
    NoSamples {
        file: String,
        from: Option<f64>,
        to: Option<f64>,
        min_ay: Option<f64>,
    },
    #[error("{file}: {what}: {source}")]
    Fit {
        file: String,
        what: &'static str,
        source: FitError,
    },
}

fn line(f: RobustFit) -> Line {
    Line {
        gradient: f.gradient,
        offset: f.offset,
    }
}

/// Steering metrics of the samples `(t [s], ay [g], steer_angle [deg], steer_torque [Nm])`.
pub fn steering_metrics(
    t: &[f64],
    ay_g: &[f64],
    steer_deg: &[f64],
    torque_nm: &[f64],
    sel: Selection,
    file: &str,
) -> Result<SteeringMetrics, MetricsError> {
    let keep = sel.indices(t, ay_g);
    if keep.is_empty() {
        return Err(MetricsError::NoSamples {
            file: file.into(),
            from: sel.from_s,
            to: sel.to_s,
            min_ay: sel.min_ay_g,
        });
    }
    let ay: Vec<f64> = keep.iter().map(|&i| ay_g[i]).collect();
    let sa: Vec<f64> = keep.iter().map(|&i| steer_deg[i]).collect();
    let tq: Vec<f64> = keep.iter().map(|&i| torque_nm[i]).collect();
    let ss = robustfit(&ay, &sa).map_err(|e| MetricsError::Fit {
        file: file.into(),
        what: "steering sensitivity",
        source: e,
    })?;
    let tg = robustfit(&ay, &tq).map_err(|e| MetricsError::Fit {
        file: file.into(),
        what: "steering torque gradient",
        source: e,
    })?;
    Ok(SteeringMetrics {
        steering_sensitivity: line(ss),
        steering_torque_gradient: line(tg),
        samples: keep.len(),
    })
}

/// Steering metrics of a standard-channels file (needs `t` [s], `ay` [g], `steer_angle` [deg],
/// `steer_torque` [Nm]).
pub fn steering_metrics_of_file(
    path: &Path,
    sel: Selection,
) -> Result<SteeringMetrics, MetricsError> {
    let c = Channels::read(path)?;
    let t = c.require(path, "t", "s")?;
    let ay = c.require(path, "ay", "g")?;
    let sa = c.require(path, "steer_angle", "deg")?;
    let tq = c.require(path, "steer_torque", "Nm")?;
    steering_metrics(t, ay, sa, tq, sel, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Synthetic run: steer = 5·ay + 0.2 deg, torque = 8·ay − 0.1 Nm (exact lines), with a spike
    /// in the torque. The metrics recover the lines; the selection drops samples outside it.
    #[test]
    fn metrics_of_exact_lines_with_selection() {
        let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
        let ay: Vec<f64> = t.iter().map(|t| 1.5 * (t * 2.0).sin()).collect();
        let sa: Vec<f64> = ay.iter().map(|a| 5.0 * a + 0.2).collect();
        let mut tq: Vec<f64> = ay.iter().map(|a| 8.0 * a - 0.1).collect();
        tq[500] += 40.0;
        let m = steering_metrics(&t, &ay, &sa, &tq, Selection::default(), "mem").unwrap();
        assert!((m.steering_sensitivity.gradient - 5.0).abs() < 1e-9);
        assert!((m.steering_torque_gradient.gradient - 8.0).abs() < 1e-9);
        assert!((m.steering_torque_gradient.offset + 0.1).abs() < 1e-9);
        let sel = Selection {
            from_s: Some(2.0),
            to_s: Some(4.0),
            min_ay_g: Some(0.5),
        };
        let m2 = steering_metrics(&t, &ay, &sa, &tq, sel, "mem").unwrap();
        let expect = (0..1000)
            .filter(|&i| t[i] >= 2.0 && t[i] <= 4.0 && ay[i].abs() >= 0.5)
            .count();
        assert_eq!(m2.samples, expect);
        let json = serde_json::to_value(m2).unwrap();
        assert!(json["steering_sensitivity"]["gradient"].is_f64() && json["samples"].is_u64());
    }

    #[test]
    fn empty_selection_is_an_error() {
        let e = steering_metrics(
            &[0.0, 1.0],
            &[0.1, 0.2],
            &[1.0, 2.0],
            &[1.0, 2.0],
            Selection {
                min_ay_g: Some(3.0),
                ..Default::default()
            },
            "r.csv",
        )
        .unwrap_err();
        assert!(e.to_string().starts_with("r.csv: no samples left"));
    }
}
