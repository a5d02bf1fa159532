//! `rigsim log export FILE --topic T --csv out.csv`: one topic as a flat table for spreadsheets
//! and MoTeC-style tools.
//!
//! Row 1 holds the column names: JSON fields flattened with `.` for nested objects and `[i]` for
//! array elements (`velocity_mps[0]`, `corners[2].fz_n`, `header.sent_mono_ns`), plus the
//! message's `log_time_ns` and `publish_time_ns` first. Row 2 holds each column's unit, taken
//! from the first `[unit]` in the field's JSON-Schema description (the doc comment in
//! rigsim-schemas), inherited by array elements; empty when the schema names none. A field
//! missing in a message (a `None`, a shorter list) is an empty cell.

use crate::scan::scan_records;
use crate::MESSAGE_ENCODING_JSON;
use anyhow::{bail, Context};
use mcap::records::Record;
use serde_json::Value;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// What was exported.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExportReport {
    /// Full topic key exported.
    pub topic: String,
    pub rows: u64,
    pub columns: usize,
}

/// The unit in a description: the first `[...]` with at most 16 characters, e.g. `[m/s]` → `m/s`.
pub fn unit_of(description: &str) -> Option<String> {
    let mut rest = description;
    while let Some(open) = rest.find('[') {
        let after = &rest[open + 1..];
        let close = after.find(']')?;
        let inner = &after[..close];
        if !inner.is_empty() && inner.chars().count() <= 16 {
            return Some(inner.to_string());
        }
        rest = &after[close + 1..];
    }
    None
}

/// Follows `$ref` (`#/$defs/Name`) within `root`.
fn resolve<'a>(root: &'a Value, node: &'a Value) -> &'a Value {
    let mut n = node;
    for _ in 0..16 {
        match n
            .get("$ref")
            .and_then(Value::as_str)
            .and_then(|r| r.strip_prefix("#/"))
        {
            Some(ptr) => match root.pointer(&format!("/{ptr}")) {
                Some(target) => n = target,
                None => break,
            },
            None => break,
        }
    }
    n
}

/// The schema variant of `node` that describes `value` (Options are `anyOf [T, null]`).
fn variant<'a>(root: &'a Value, node: &'a Value, value: &Value) -> &'a Value {
    let node = resolve(root, node);
    for key in ["anyOf", "oneOf"] {
        if let Some(vs) = node.get(key).and_then(Value::as_array) {
            let wants_object = value.is_object();
            let pick = vs
                .iter()
                .map(|v| resolve(root, v))
                .find(|v| {
                    v.get("properties").is_some() == wants_object
                        && v.get("type") != Some(&Value::from("null"))
                })
                .or_else(|| vs.first().map(|v| resolve(root, v)));
            if let Some(p) = pick {
                return p;
            }
        }
    }
    node
}

fn description_unit(root: &Value, node: &Value) -> Option<String> {
    node.get("description")
        .and_then(Value::as_str)
        .and_then(unit_of)
        .or_else(|| {
            resolve(root, node)
                .get("description")
                .and_then(Value::as_str)
                .and_then(unit_of)
        })
}

/// Flattens `value` into `(column, unit, cell)`.
fn flatten(
    root: &Value,
    node: &Value,
    value: &Value,
    name: String,
    unit: Option<String>,
    out: &mut Vec<(String, Option<String>, String)>,
) {
    let unit = description_unit(root, node).or(unit);
    let schema = variant(root, node, value);
    match value {
        Value::Object(map) => {
            let props = schema.get("properties");
            for (k, v) in map {
                let child = props.and_then(|p| p.get(k)).unwrap_or(&Value::Null);
                let col = if name.is_empty() {
                    k.clone()
                } else {
                    format!("{name}.{k}")
                };
                flatten(root, child, v, col, None, out);
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                let child = schema
                    .get("prefixItems")
                    .and_then(|p| p.get(i))
                    .or_else(|| schema.get("items"))
                    .unwrap_or(&Value::Null);
                flatten(root, child, v, format!("{name}[{i}]"), unit.clone(), out);
            }
        }
        Value::Null => out.push((name, unit, String::new())),
        Value::String(s) => out.push((name, unit, s.clone())),
        other => out.push((name, unit, other.to_string())),
    }
}

/// Called per message with log_time, publish_time and the flattened `(column, unit, cell)`s.
type RowFn<'a> = dyn FnMut(u64, u64, Vec<(String, Option<String>, String)>) + 'a;

/// Picks the JSON channel whose topic is `wanted` or ends with `/wanted`.
fn pick_topic(channels: &BTreeMap<u16, (String, String)>, wanted: &str) -> anyhow::Result<String> {
    let wanted = wanted.trim_matches('/');
    let mut topics: Vec<&String> = channels
        .values()
        .filter(|(_, enc)| enc == MESSAGE_ENCODING_JSON)
        .map(|(t, _)| t)
        .filter(|t| t.as_str() == wanted || t.ends_with(&format!("/{wanted}")))
        .collect();
    topics.sort();
    topics.dedup();
    match topics.as_slice() {
        [one] => Ok((*one).clone()),
        [] => {
            let mut all: Vec<&String> = channels
                .values()
                .filter(|(_, e)| e == MESSAGE_ENCODING_JSON)
                .map(|(t, _)| t)
                .collect();
            all.sort();
            all.dedup();
            bail!(
                "no JSON topic matches {wanted:?}; the file has: {}",
                all.iter()
                    .map(|s| s.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
        many => bail!(
            "{wanted:?} matches several topics: {}; give the full key",
            many.iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Writes one topic of `file` as CSV to `out` (via a temporary file and rename).
pub fn export_csv(file: &Path, topic: &str, out: &Path) -> anyhow::Result<ExportReport> {
    // Pass 1: channels and schemas, then the column set (union over all messages, in order of
    // first appearance, so a field that is `None` at first still gets its column).
    let mut channels: BTreeMap<u16, (String, String)> = BTreeMap::new();
    let mut channel_schema: HashMap<u16, u16> = HashMap::new();
    let mut schemas: HashMap<u16, Value> = HashMap::new();
    scan_records(file, |rec| {
        match rec {
            Record::Schema { header, data } => {
                if let Ok(v) = serde_json::from_slice(&data) {
                    schemas.insert(header.id, v);
                }
            }
            Record::Channel(c) => {
                channel_schema.insert(c.id, c.schema_id);
                channels.insert(c.id, (c.topic, c.message_encoding));
            }
            _ => {}
        }
        Ok(())
    })?;
    let key = pick_topic(&channels, topic)?;
    let ids: Vec<u16> = channels
        .iter()
        .filter(|(_, (t, e))| *t == key && e == MESSAGE_ENCODING_JSON)
        .map(|(id, _)| *id)
        .collect();
    let null = Value::Null;
    let mut columns: Vec<String> = vec!["log_time_ns".into(), "publish_time_ns".into()];
    let mut units: Vec<String> = vec!["ns".into(), "ns".into()];
    let mut index: HashMap<String, usize> = columns
        .iter()
        .cloned()
        .enumerate()
        .map(|(i, c)| (c, i))
        .collect();
    let for_each_row = |f: &mut RowFn| -> anyhow::Result<()> {
        scan_records(file, |rec| {
            if let Record::Message { header, data } = rec {
                if ids.contains(&header.channel_id) {
                    let v: Value = serde_json::from_slice(&data).with_context(|| {
                        format!(
                            "message at log_time {} on {key} is not JSON",
                            header.log_time
                        )
                    })?;
                    let schema = channel_schema
                        .get(&header.channel_id)
                        .and_then(|s| schemas.get(s))
                        .unwrap_or(&null);
                    let mut cells = Vec::new();
                    flatten(schema, schema, &v, String::new(), None, &mut cells);
                    f(header.log_time, header.publish_time, cells);
                }
            }
            Ok(())
        })?;
        Ok(())
    };
    for_each_row(&mut |_, _, cells| {
        for (name, unit, _) in cells {
            if !index.contains_key(&name) {
                index.insert(name.clone(), columns.len());
                columns.push(name);
                units.push(unit.unwrap_or_default());
            }
        }
    })?;
    // Pass 2: rows.
    let dir = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let tmp = tempfile::Builder::new()
        .prefix(".export-")
        .suffix(".csv")
        .tempfile_in(dir)
        .with_context(|| format!("cannot create a temporary file in {}", dir.display()))?;
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(tmp.reopen()?));
    w.write_record(&columns)?;
    w.write_record(&units)?;
    let mut rows = 0u64;
    let mut err = None;
    for_each_row(&mut |log, publish, cells| {
        let mut row = vec![String::new(); columns.len()];
        row[0] = log.to_string();
        row[1] = publish.to_string();
        for (name, _, cell) in cells {
            if let Some(&i) = index.get(&name) {
                row[i] = cell;
            }
        }
        if let Err(e) = w.write_record(&row) {
            err.get_or_insert(e);
        }
        rows += 1;
    })?;
    if let Some(e) = err {
        return Err(e).with_context(|| format!("writing {}", out.display()));
    }
    w.flush()?;
    drop(w);
    tmp.persist(out)
        .with_context(|| format!("cannot write {}", out.display()))?;
    Ok(ExportReport {
        topic: key,
        rows,
        columns: columns.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_come_from_the_first_short_bracket() {
        assert_eq!(
            unit_of("Velocity of the CG in body axes (vx forward) [m/s]."),
            Some("m/s".into())
        );
        assert_eq!(unit_of("Throttle, 0 to 1 [-]."), Some("-".into()));
        assert_eq!(
            unit_of("Hydraulic brake line pressure [bar], 0 to about 110."),
            Some("bar".into())
        );
        assert_eq!(unit_of("Completed laps."), None);
    }

    #[test]
    fn nested_fields_and_arrays_flatten_with_inherited_units() {
        let schema = schemars::schema_for!(rigsim_schemas::VehicleState);
        let root = serde_json::to_value(&schema).unwrap();
        let v = serde_json::to_value(rigsim_schemas::VehicleState::default()).unwrap();
        let mut cells = Vec::new();
        flatten(&root, &root, &v, String::new(), None, &mut cells);
        let unit = |n: &str| {
            cells
                .iter()
                .find(|c| c.0 == n)
                .unwrap_or_else(|| panic!("no column {n}"))
                .1
                .clone()
        };
        assert_eq!(unit("velocity_mps[0]"), Some("m/s".into()));
        assert_eq!(unit("corners[3].fz_n"), Some("N".into()));
        assert_eq!(unit("header.sent_mono_ns"), Some("ns".into()));
        assert_eq!(unit("lap"), None);
    }
}
