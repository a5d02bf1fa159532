//! The common back end of every importer: checks the time bases (increasing, no gaps, a sample
//! rate the importer reads), checks the required channels and resamples everything onto one
//! regular grid as standard channels.

use super::{ImportOptions, REQUIRED, RESPONSE_ONE_OF};
use crate::error::ImportError;
use crate::resample::{self, Hold};
use rigsim_physics::channels::{standard_unit, Channels, ChannelsError, STANDARD_CHANNELS};
use std::path::Path;

/// One time base of a source: the CSV's time column, or the messages of one MCAP topic.
#[derive(Debug, Clone)]
pub struct Timeline {
    /// What errors call the time column (`Time`, `header.sim_time_ns`).
    pub name: String,
    /// Its unit in the source.
    pub unit: String,
    /// Where it is: a CSV column or an MCAP topic.
    pub at: TimeColumn,
    /// Row (CSV line, or message number on the topic) of each sample, for errors.
    pub rows: Vec<usize>,
    /// Sample times [s].
    pub t: Vec<f64>,
}

/// Where a time base is in its source.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TimeColumn {
    /// 1-based column of a CSV file.
    Csv(usize),
    /// An MCAP topic.
    Topic(String),
}

impl Timeline {
    /// Sample `i` as errors name it.
    pub fn place(&self, i: usize) -> String {
        match &self.at {
            TimeColumn::Csv(c) => format!(
                "row {}, column {c} ('{}' [{}])",
                self.rows[i], self.name, self.unit
            ),
            TimeColumn::Topic(t) => format!(
                "message {} of {t} ({} [{}])",
                self.rows[i], self.name, self.unit
            ),
        }
    }
}

/// One channel of a source, already in the standard unit of its name.
#[derive(Debug, Clone)]
pub struct Series {
    pub name: String,
    pub unit: String,
    /// Index into the timelines.
    pub timeline: usize,
    pub y: Vec<f64>,
}

/// A source read into memory: timelines and channels. Timeline 0 is the main one: its rate and
/// span make the grid.
#[derive(Debug, Clone, Default)]
pub struct Source {
    pub timelines: Vec<Timeline>,
    pub series: Vec<Series>,
}

/// A step larger than this is a gap: 5 median steps, but at least 50 ms so that a few dropped
/// 1 kHz messages are interpolated over.
fn gap_limit(median_step: f64) -> f64 {
    (5.0 * median_step).max(0.05)
}

fn check_timeline(file: &Path, tl: &Timeline) -> Result<f64, ImportError> {
    for i in 1..tl.t.len() {
        if tl.t[i].partial_cmp(&tl.t[i - 1]) != Some(std::cmp::Ordering::Greater) {
            return Err(ImportError::TimeNotIncreasing {
                file: file.to_path_buf(),
                place: tl.place(i),
                t: tl.t[i],
                previous: tl.t[i - 1],
            });
        }
    }
    let rate = resample::median_rate(&tl.t).ok_or_else(|| {
        ImportError::Channels(ChannelsError::Format {
            file: file.to_path_buf(),
            row: tl.rows.first().copied().unwrap_or(0),
            message: format!(
                "'{}' has {} sample(s): at least two are needed",
                tl.name,
                tl.t.len()
            ),
        })
    })?;
    let limit = gap_limit(1.0 / rate);
    for i in 1..tl.t.len() {
        let gap = tl.t[i] - tl.t[i - 1];
        if gap > limit {
            return Err(ImportError::Gap {
                file: file.to_path_buf(),
                place_before: tl.place(i - 1),
                place: tl.place(i),
                t_before: tl.t[i - 1],
                gap_s: gap,
                limit_s: limit,
            });
        }
    }
    Ok(rate)
}

/// The required channels of every gap command, or an error naming the first one missing.
pub fn check_required(file: &Path, names: &[&str], hint: &str) -> Result<(), ImportError> {
    for want in REQUIRED {
        if !names.contains(want) {
            return Err(ImportError::Missing {
                file: file.to_path_buf(),
                wanted: format!("'{want}' [{}]", standard_unit(want).unwrap_or("")),
                hint: hint.to_string(),
            });
        }
    }
    if !RESPONSE_ONE_OF.iter().any(|w| names.contains(w)) {
        return Err(ImportError::Missing {
            file: file.to_path_buf(),
            wanted: format!(
                "(at least one of {})",
                RESPONSE_ONE_OF
                    .iter()
                    .map(|w| format!("'{w}' [{}]", standard_unit(w).unwrap_or("")))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            hint: hint.to_string(),
        });
    }
    Ok(())
}

/// Checks `src` and resamples it onto the regular grid: standard channels first (in the order of
/// `STANDARD_CHANNELS`), then any others in source order. `t` is the grid itself.
pub fn assemble(
    file: &Path,
    src: &Source,
    opts: &ImportOptions,
    hint: &str,
) -> Result<Channels, ImportError> {
    let mut names: Vec<&str> = vec!["t"];
    names.extend(src.series.iter().map(|s| s.name.as_str()));
    check_required(file, &names, hint)?;
    let mut rates = Vec::with_capacity(src.timelines.len());
    for tl in &src.timelines {
        rates.push(check_timeline(file, tl)?);
    }
    let main = &src.timelines[0];
    let rate = opts.rate_hz.unwrap_or(rates[0]);
    if !(19.5..=1000.5).contains(&rates[0]) {
        return Err(ImportError::Rate {
            file: file.to_path_buf(),
            rate_hz: rates[0],
        });
    }
    if !(rate.is_finite() && rate > 0.0) {
        return Err(ImportError::Rate {
            file: file.to_path_buf(),
            rate_hz: rate,
        });
    }
    let t0 = main.t[0];
    let t1 = *main.t.last().expect("checked: two samples or more");
    let at = resample::grid(t0, t1, rate);

    let mut order: Vec<usize> = Vec::with_capacity(src.series.len());
    for (name, _) in STANDARD_CHANNELS.iter().skip(1) {
        if let Some(i) = src.series.iter().position(|s| s.name == *name) {
            order.push(i);
        }
    }
    for (i, s) in src.series.iter().enumerate() {
        if standard_unit(&s.name).is_none() {
            order.push(i);
        }
    }
    let mut header: Vec<(&str, &str)> = vec![("t", "s")];
    header.extend(
        order
            .iter()
            .map(|&i| (src.series[i].name.as_str(), src.series[i].unit.as_str())),
    );
    let columns: Vec<Vec<f64>> = order
        .iter()
        .map(|&i| {
            let s = &src.series[i];
            let hold = if s.name == "gear" {
                Hold::Previous
            } else {
                Hold::Linear
            };
            resample::resample(&src.timelines[s.timeline].t, &s.y, &at, hold)
        })
        .collect();
    let mut out = Channels::new(&header);
    let mut row = vec![0.0; header.len()];
    for (k, &t) in at.iter().enumerate() {
        row[0] = t;
        for (c, col) in columns.iter().enumerate() {
            row[c + 1] = col[k];
        }
        out.push_row(&row);
    }
    Ok(out)
}
