//! The standard-channels CSV that `rigsim sim` writes (and any file in that format): read by the
//! physics crate's own reader, which already refuses a wrong unit on a standard channel and any
//! cell that is not a finite number, naming row and column.

use super::assemble::{Series, Source, TimeColumn, Timeline};
use crate::error::ImportError;
use rigsim_physics::channels::Channels;
use std::path::Path;

/// Row of the first sample (row 1 = names, row 2 = units).
const FIRST_DATA_ROW: usize = 3;

pub fn read(file: &Path) -> Result<Source, ImportError> {
    let ch = Channels::read(file)?;
    let hint = format!("; the file has: {}", ch.names().join(", "));
    let t = ch
        .require(file, "t", "s")
        .map_err(|_| ImportError::Missing {
            file: file.to_path_buf(),
            wanted: "'t' [s]".into(),
            hint: hint.clone(),
        })?;
    let tc = ch.index("t").expect("required above");
    let timeline = Timeline {
        name: "t".into(),
        unit: "s".into(),
        at: TimeColumn::Csv(tc + 1),
        rows: (0..t.len()).map(|i| i + FIRST_DATA_ROW).collect(),
        t: t.to_vec(),
    };
    let series = ch
        .names()
        .iter()
        .zip(ch.units())
        .filter(|(n, _)| n.as_str() != "t")
        .map(|(n, u)| Series {
            name: n.clone(),
            unit: u.clone(),
            timeline: 0,
            y: ch.column(n).expect("listed").to_vec(),
        })
        .collect();
    Ok(Source {
        timelines: vec![timeline],
        series,
    })
}
