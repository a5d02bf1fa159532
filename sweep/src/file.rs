//! The sweep file (TOML): what is run, on which vehicle, and which setup parameters take which
//! values. Every number carries its unit; units are converted to SI here and nowhere else
//! (factors from rigsim-vehicle's `units::Dim`, the one unit table of the vehicle data).
//!
//! ```toml
//! name = "thesis-table-6-7"
//! vehicle = "f312"                 # a directory under the vehicles directory
//! combine = "rows"                 # "rows": the i-th values form run i; "grid": every combination
//!
//! [run]
//! manoeuvre = "weave"              # weave | ramp-steer | step-steer | constant-radius | sine-sweep | lap
//! amplitude = { value = 12.0, unit = "deg", source = "..." }
//! frequency = { value = 0.5, unit = "Hz", source = "..." }
//! speed = { value = 210.0, unit = "km/h", source = "..." }
//! duration = { value = 10.0, unit = "s", source = "..." }
//! # a lap with the autonomous driver instead (see `lap.rs`):
//! # manoeuvre = "lap"
//! # track = "tracks/default.toml"  # under the working directory's tracks/
//! # laps = 1                       # optional: stop after this many timed laps
//! # grip_share = { value = 80, unit = "%", source = "..." }   # optional, default 80 %
//! # speed = rolling start speed, duration = the longest the run may take
//!
//! [outcome]                        # optional
//! spin_sideslip = { value = 10.0, unit = "deg", source = "..." }
//!
//! [[parameter]]
//! name = "front_downforce"         # see PARAMETERS
//! unit = "%"
//! values = [100, 50, 50, 60, 60, 100]
//! ```

use crate::outcome::DEFAULT_SPIN_SIDESLIP_RAD;
use rigsim_schemas::{SweepManoeuvre, SweepParam};
use rigsim_vehicle::units::{Dim, RawQuantity, SourceFile};
use rigsim_vehicle::LoadError;
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// The parameter names of a sweep file, what they set and the kind of quantity they take.
pub const PARAMETERS: &[(&str, SweepParam, ParamDim)] = &[
    (
        "front_downforce",
        SweepParam::FrontDownforceScale,
        ParamDim::Scale,
    ),
    (
        "rear_downforce",
        SweepParam::RearDownforceScale,
        ParamDim::Scale,
    ),
    (
        "front_spring",
        SweepParam::FrontSpringRate,
        ParamDim::Spring,
    ),
    ("rear_spring", SweepParam::RearSpringRate, ParamDim::Spring),
    ("front_arb", SweepParam::FrontArbScale, ParamDim::Scale),
    ("rear_arb", SweepParam::RearArbScale, ParamDim::Scale),
    (
        "steer_amplitude",
        SweepParam::SteerAmplitudeScale,
        ParamDim::Scale,
    ),
];

/// The kind of quantity a parameter takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamDim {
    /// A multiplier of the vehicle's own value: "1" or "%". Range 0..10, as options.toml's scales.
    Scale,
    /// A spring rate: N*m/rad, N*m/deg, kg*m/deg (rotational) or N/m, N/mm, lbf/in (linear);
    /// the unit must fit the vehicle's spring kind on that axle (checked when a run is built).
    Spring,
}

/// Accepted spring-rate ranges in SI, as rigsim-vehicle's springs.toml loader accepts them:
/// rotational 1..1e5 N*m/rad, linear 1e3..1e7 N/m.
const ROT_RANGE: (f64, f64) = (1.0, 1.0e5);
const LIN_RANGE: (f64, f64) = (1.0e3, 1.0e7);

/// One swept parameter: what it sets, the unit the file wrote it in (kept for the table) and
/// its factor to SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// The file's name of the parameter (e.g. `front_spring`).
    pub name: String,
    pub param: SweepParam,
    /// The file's unit, e.g. "lbf/in".
    pub unit: String,
    /// SI value = file value × factor.
    pub factor: f64,
    /// For a spring rate: whether the unit is a rotational one (N*m/rad family).
    pub rotational: bool,
}

/// A loaded, validated sweep file.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub name: String,
    /// Vehicle directory name under the vehicles directory.
    pub vehicle: String,
    pub manoeuvre: SweepManoeuvre,
    /// A lap's track file, as the file wrote it (relative to the working directory, inside its
    /// `tracks/`; resolved and checked by `lap::TrackBase::load`); `None` for a manoeuvre.
    pub track: Option<String>,
    /// The manoeuvre's target speed, or a lap's rolling start speed [m/s].
    pub speed_mps: f64,
    /// [s].
    pub duration_s: f64,
    /// [rad].
    pub spin_sideslip_rad: f64,
    pub columns: Vec<Column>,
    /// One row per run, SI values in column order.
    pub rows: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    name: Spanned<String>,
    vehicle: Spanned<String>,
    combine: Spanned<String>,
    run: RawRun,
    outcome: Option<RawOutcome>,
    parameter: Vec<RawParam>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRun {
    manoeuvre: Spanned<String>,
    amplitude: Option<RawQuantity>,
    frequency: Option<RawQuantity>,
    rate: Option<RawQuantity>,
    radius: Option<RawQuantity>,
    track: Option<Spanned<String>>,
    laps: Option<Spanned<i64>>,
    grip_share: Option<RawQuantity>,
    speed: RawQuantity,
    duration: RawQuantity,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutcome {
    spin_sideslip: Option<RawQuantity>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParam {
    name: Spanned<String>,
    unit: Spanned<String>,
    values: Spanned<Vec<f64>>,
}

/// Units of the run's quantities that `Dim` does not cover: speed and time, with SI factors.
const SPEED_UNITS: &[(&str, f64)] = &[("m/s", 1.0), ("km/h", 1.0 / 3.6)];
const TIME_UNITS: &[(&str, f64)] = &[("s", 1.0)];
const FREQ_UNITS: &[(&str, f64)] = &[("Hz", 1.0)];
const RATE_UNITS: &[(&str, f64)] = &[("rad/s", 1.0), ("deg/s", std::f64::consts::PI / 180.0)];

/// A quantity in one of `units`, in SI, checked to lie in `range_si` (inclusive).
fn quantity(
    f: &SourceFile,
    key: &str,
    q: &RawQuantity,
    units: &[(&str, f64)],
    range_si: (f64, f64),
) -> Result<f64, LoadError> {
    let unit = q.unit.get_ref().as_str();
    let Some(&(_, factor)) = units.iter().find(|(u, _)| *u == unit) else {
        let accepted: Vec<&str> = units.iter().map(|(u, _)| *u).collect();
        return Err(f.error(
            key,
            Some(q.unit.span()),
            format!("unit `{unit}` is not accepted here; expected one of {accepted:?}"),
        ));
    };
    if q.source.trim().is_empty() {
        return Err(f.error(
            key,
            Some(q.value.span()),
            "empty `source`: say where the value comes from",
        ));
    }
    let v = *q.value.get_ref() * factor;
    if !v.is_finite() || v < range_si.0 || v > range_si.1 {
        return Err(f.error(
            key,
            Some(q.value.span()),
            format!(
                "value {} {unit} is outside the accepted range [{}, {}] {unit}",
                q.value.get_ref(),
                range_si.0 / factor,
                range_si.1 / factor
            ),
        ));
    }
    Ok(v)
}

fn required<'a>(
    f: &SourceFile,
    key: &str,
    q: &'a Option<RawQuantity>,
    manoeuvre: &str,
) -> Result<&'a RawQuantity, LoadError> {
    q.as_ref().ok_or_else(|| {
        f.error(
            key,
            None,
            format!("the {manoeuvre} manoeuvre needs `{key}`"),
        )
    })
}

fn manoeuvre(f: &SourceFile, r: &RawRun) -> Result<SweepManoeuvre, LoadError> {
    let angle = Dim::Angle.units();
    let kind = r.manoeuvre.get_ref().as_str();
    // Steering-wheel amplitudes up to a full turn either way; frequencies 0.01..20 Hz.
    let amp = |k: &str| {
        quantity(
            f,
            &format!("run.{k}"),
            required(f, &format!("run.{k}"), &r.amplitude, kind)?,
            angle,
            (-std::f64::consts::TAU, std::f64::consts::TAU),
        )
    };
    let freq = || {
        quantity(
            f,
            "run.frequency",
            required(f, "run.frequency", &r.frequency, kind)?,
            FREQ_UNITS,
            (0.01, 20.0),
        )
    };
    Ok(match kind {
        "weave" => SweepManoeuvre::Weave {
            amplitude_rad: amp("amplitude")?,
            freq_hz: freq()?,
        },
        "sine-sweep" => SweepManoeuvre::SineSweep {
            amplitude_rad: amp("amplitude")?,
            freq_hz: freq()?,
        },
        "step-steer" => SweepManoeuvre::StepSteer {
            amplitude_rad: amp("amplitude")?,
        },
        "ramp-steer" => SweepManoeuvre::RampSteer {
            amplitude_rad: amp("amplitude")?,
            rate_rad_s: quantity(
                f,
                "run.rate",
                required(f, "run.rate", &r.rate, kind)?,
                RATE_UNITS,
                (1e-3, 100.0),
            )?,
        },
        "lap" => lap_manoeuvre(f, r)?,
        "constant-radius" => SweepManoeuvre::ConstantRadius {
            radius_m: {
                let q = required(f, "run.radius", &r.radius, kind)?;
                let v = quantity(f, "run.radius", q, Dim::Length.units(), (-1e4, 1e4))?;
                if v.abs() < 5.0 {
                    return Err(f.error(
                        "run.radius",
                        Some(q.value.span()),
                        "radius must be at least 5 m either way (+ left, - right)",
                    ));
                }
                v
            },
        },
        other => {
            return Err(f.error(
                "run.manoeuvre",
                Some(r.manoeuvre.span()),
                format!("manoeuvre `{other}` unknown; expected weave, ramp-steer, step-steer, constant-radius, sine-sweep or lap"),
            ))
        }
    })
}

/// The driver's default grip share: the driver node's `--grip-share` default (0.8).
pub const DEFAULT_GRIP_SHARE: f64 = 0.8;
/// Most timed laps a lap run may ask for.
pub const MAX_LAPS: i64 = 1000;

fn lap_manoeuvre(f: &SourceFile, r: &RawRun) -> Result<SweepManoeuvre, LoadError> {
    if r.track.is_none() {
        return Err(f.error(
            "run.track",
            None,
            "the lap manoeuvre needs `track`, a track file under the working directory's tracks/ (e.g. \"tracks/default.toml\")",
        ));
    }
    let laps = match &r.laps {
        None => None,
        Some(n) => {
            let v = *n.get_ref();
            if !(1..=MAX_LAPS).contains(&v) {
                return Err(f.error(
                    "run.laps",
                    Some(n.span()),
                    format!("laps = {v}: expected a whole number of timed laps, 1..={MAX_LAPS}"),
                ));
            }
            Some(v as u32)
        }
    };
    // A share of the grip the driver plans with: above 0 and at most the whole of it.
    let grip_share = match &r.grip_share {
        None => DEFAULT_GRIP_SHARE,
        Some(q) => quantity(f, "run.grip_share", q, Dim::Fraction.units(), (0.05, 1.0))?,
    };
    Ok(SweepManoeuvre::Lap { grip_share, laps })
}

fn column(f: &SourceFile, i: usize, p: &RawParam) -> Result<Column, LoadError> {
    let key = format!("parameter[{i}]");
    let name = p.name.get_ref();
    let Some(&(_, param, dim)) = PARAMETERS.iter().find(|(n, _, _)| n == name) else {
        let known: Vec<&str> = PARAMETERS.iter().map(|(n, _, _)| *n).collect();
        return Err(f.error(
            &format!("{key}.name"),
            Some(p.name.span()),
            format!("parameter `{name}` unknown; expected one of {known:?} (tyre pressures are not modelled)"),
        ));
    };
    let unit = p.unit.get_ref().as_str();
    let candidates: Vec<(&str, f64, bool)> = match dim {
        ParamDim::Scale => Dim::Fraction
            .units()
            .iter()
            .map(|&(u, k)| (u, k, false))
            .collect(),
        ParamDim::Spring => Dim::RotStiffness
            .units()
            .iter()
            .map(|&(u, k)| (u, k, true))
            .chain(
                Dim::LinStiffness
                    .units()
                    .iter()
                    .map(|&(u, k)| (u, k, false)),
            )
            .collect(),
    };
    let Some(&(_, factor, rotational)) = candidates.iter().find(|(u, _, _)| *u == unit) else {
        let accepted: Vec<&str> = candidates.iter().map(|(u, _, _)| *u).collect();
        return Err(f.error(
            &format!("{key}.unit"),
            Some(p.unit.span()),
            format!("unit `{unit}` is not accepted for {name}; expected one of {accepted:?}"),
        ));
    };
    let range = match (dim, rotational) {
        (ParamDim::Scale, _) => (0.0, 10.0),
        (ParamDim::Spring, true) => ROT_RANGE,
        (ParamDim::Spring, false) => LIN_RANGE,
    };
    if p.values.get_ref().is_empty() {
        return Err(f.error(
            &format!("{key}.values"),
            Some(p.values.span()),
            format!("{name}: no values"),
        ));
    }
    for (j, v) in p.values.get_ref().iter().enumerate() {
        let si = v * factor;
        if !si.is_finite() || si < range.0 || si > range.1 {
            return Err(f.error(
                &format!("{key}.values[{j}]"),
                Some(p.values.span()),
                format!(
                    "{name} value {v} {unit} (value {}) is outside the accepted range [{}, {}] {unit}",
                    j + 1,
                    range.0 / factor,
                    range.1 / factor
                ),
            ));
        }
    }
    Ok(Column {
        name: name.clone(),
        param,
        unit: unit.to_string(),
        factor,
        rotational,
    })
}

impl Sweep {
    /// Reads and validates a sweep file; every error names the file, the key (and where the
    /// parser gives it, the line), the unit and what was expected.
    pub fn load(path: &Path) -> Result<Sweep, LoadError> {
        let f = SourceFile::read(path)?;
        let raw: Raw = f.parse()?;
        let name = raw.name.get_ref().clone();
        rigsim_schemas::topics::validate_name("sweep name", &name)
            .map_err(|e| f.error("name", Some(raw.name.span()), e.to_string()))?;
        let vehicle = raw.vehicle.get_ref().clone();
        rigsim_schemas::topics::validate_name("vehicle directory name", &vehicle).map_err(|e| {
            f.error(
                "vehicle",
                Some(raw.vehicle.span()),
                format!("{e} (a directory directly under the vehicles directory)"),
            )
        })?;
        let manoeuvre = manoeuvre(&f, &raw.run)?;
        let lap = matches!(manoeuvre, SweepManoeuvre::Lap { .. });
        for (key, given) in [
            ("run.track", raw.run.track.is_some()),
            ("run.laps", raw.run.laps.is_some()),
            ("run.grip_share", raw.run.grip_share.is_some()),
        ] {
            if given && !lap {
                return Err(f.error_at_key(
                    key,
                    format!("`{}` is only for manoeuvre = \"lap\"", &key[4..]),
                ));
            }
        }
        let track = raw.run.track.as_ref().map(|t| t.get_ref().clone());
        let speed_mps = quantity(&f, "run.speed", &raw.run.speed, SPEED_UNITS, (1.0, 120.0))?;
        let duration_s = quantity(
            &f,
            "run.duration",
            &raw.run.duration,
            TIME_UNITS,
            (0.5, 3600.0),
        )?;
        let spin_sideslip_rad = match raw.outcome.as_ref().and_then(|o| o.spin_sideslip.as_ref()) {
            Some(q) => quantity(
                &f,
                "outcome.spin_sideslip",
                q,
                Dim::Angle.units(),
                (0.5f64.to_radians(), 90f64.to_radians()),
            )?,
            None => DEFAULT_SPIN_SIDESLIP_RAD,
        };
        if raw.parameter.is_empty() {
            return Err(f.error("parameter", None, "no [[parameter]]: nothing to sweep"));
        }
        let mut columns = Vec::new();
        for (i, p) in raw.parameter.iter().enumerate() {
            let c = column(&f, i, p)?;
            if columns.iter().any(|o: &Column| o.param == c.param) {
                return Err(f.error(
                    &format!("parameter[{i}].name"),
                    Some(p.name.span()),
                    format!("parameter `{}` is given twice", c.name),
                ));
            }
            if lap && c.param == SweepParam::SteerAmplitudeScale {
                return Err(f.error(
                    &format!("parameter[{i}].name"),
                    Some(p.name.span()),
                    "steer_amplitude scales a scripted manoeuvre's steering; a lap's driver steers itself",
                ));
            }
            columns.push(c);
        }
        let values: Vec<Vec<f64>> = raw
            .parameter
            .iter()
            .zip(&columns)
            .map(|(p, c)| p.values.get_ref().iter().map(|v| v * c.factor).collect())
            .collect();
        let rows = match raw.combine.get_ref().as_str() {
            "rows" => {
                let n = values[0].len();
                if let Some((i, p)) = raw
                    .parameter
                    .iter()
                    .enumerate()
                    .find(|(_, p)| p.values.get_ref().len() != n)
                {
                    return Err(f.error(
                        &format!("parameter[{i}].values"),
                        Some(p.values.span()),
                        format!(
                            "combine = \"rows\": {} has {} values but {} has {n}; every parameter needs one value per row",
                            p.name.get_ref(),
                            p.values.get_ref().len(),
                            raw.parameter[0].name.get_ref()
                        ),
                    ));
                }
                (0..n)
                    .map(|r| values.iter().map(|v| v[r]).collect())
                    .collect()
            }
            "grid" => grid(&values),
            other => {
                return Err(f.error(
                    "combine",
                    Some(raw.combine.span()),
                    format!("combine `{other}` unknown; expected \"rows\" (the i-th values of every parameter form run i) or \"grid\" (every combination)"),
                ))
            }
        };
        const MAX_RUNS: usize = 100_000;
        if rows.len() > MAX_RUNS {
            return Err(f.error(
                "parameter",
                None,
                format!("{} runs: more than {MAX_RUNS}", rows.len()),
            ));
        }
        Ok(Sweep {
            name,
            vehicle,
            manoeuvre,
            track,
            speed_mps,
            duration_s,
            spin_sideslip_rad,
            columns,
            rows,
        })
    }
}

/// Every combination of the columns' values, the last column varying fastest.
fn grid(values: &[Vec<f64>]) -> Vec<Vec<f64>> {
    values.iter().fold(vec![Vec::new()], |acc, col| {
        acc.iter()
            .flat_map(|prefix| {
                col.iter().map(move |v| {
                    let mut r = prefix.clone();
                    r.push(*v);
                    r
                })
            })
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::grid;

    #[test]
    fn grid_is_every_combination_last_fastest() {
        let g = grid(&[vec![1.0, 2.0], vec![10.0, 20.0, 30.0]]);
        assert_eq!(g.len(), 6);
        assert_eq!(g[0], vec![1.0, 10.0]);
        assert_eq!(g[2], vec![1.0, 30.0]);
        assert_eq!(g[3], vec![2.0, 10.0]);
    }
}
