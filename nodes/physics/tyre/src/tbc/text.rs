//! Reading and writing rFactor TBC text, and reading the parameter table of thesis App. A.
//!
//! TBC syntax handled: `[SLIPCURVE]` / `[COMPOUND]` sections, `Key=value` lines, `//` comments,
//! tuples `(a, b, c)`, quoted names, and a slip curve's `Data:` followed by numbers (on the same
//! and/or following lines until the next key or section).

use super::{SlipCurve, TbcCompound, Triple};
use std::collections::BTreeMap;

fn nums(s: &str) -> Vec<f64> {
    s.trim()
        .trim_start_matches('(')
        .trim_end_matches(')')
        .split([',', ' ', '\t'])
        .filter(|t| !t.trim().is_empty())
        .filter_map(|t| t.trim().parse().ok())
        .collect()
}

fn triple(map: &BTreeMap<String, String>, key: &str, src: &str) -> Result<Triple, String> {
    let v = map
        .get(key)
        .ok_or_else(|| format!("{src}: {key} missing"))?;
    match nums(v)[..] {
        [a, b, c] => Ok((a, b, c)),
        _ => Err(format!("{src}: {key} = {v}: expected (a, b, c)")),
    }
}

fn compound_from_map(
    map: &BTreeMap<String, String>,
    curves: &[SlipCurve],
    src: &str,
) -> Result<TbcCompound, String> {
    let dll = map
        .get("DryLatLong")
        .ok_or_else(|| format!("{src}: DryLatLong missing"))?;
    let dry = match nums(dll)[..] {
        [a, b] => (a, b),
        _ => return Err(format!("{src}: DryLatLong = {dll}: expected (lat, long)")),
    };
    let ls = map
        .get("LoadSens")
        .map(|_| triple(map, "LoadSens", src))
        .transpose()?;
    let lat = map
        .get("LoadSensLat")
        .map(|_| triple(map, "LoadSensLat", src))
        .transpose()?
        .or(ls)
        .ok_or_else(|| format!("{src}: LoadSens or LoadSensLat missing"))?;
    let long = map
        .get("LoadSensLong")
        .map(|_| triple(map, "LoadSensLong", src))
        .transpose()?
        .or(ls)
        .ok_or_else(|| format!("{src}: LoadSens or LoadSensLong missing"))?;
    let pt = map
        .get("PneumaticTrail")
        .ok_or_else(|| format!("{src}: PneumaticTrail missing"))?;
    let pt: f64 = pt
        .trim()
        .parse()
        .map_err(|_| format!("{src}: PneumaticTrail = {pt}: not a number"))?;
    let find = |key: &str| -> Result<SlipCurve, String> {
        let want = map
            .get(key)
            .map(|s| s.trim_matches(['"', '\'', ' ']).to_string());
        match want {
            Some(n) => curves
                .iter()
                .find(|c| c.name == n)
                .cloned()
                .ok_or_else(|| format!("{src}: {key} = {n}: no such [SLIPCURVE]")),
            None => curves
                .first()
                .cloned()
                .ok_or_else(|| format!("{src}: no [SLIPCURVE] for {key}")),
        }
    };
    Ok(TbcCompound {
        name: map
            .get("Name")
            .map(|s| s.trim_matches('"').to_string())
            .unwrap_or_default(),
        dry_lat_long: dry,
        load_sens_lat: lat,
        load_sens_long: long,
        lat_peak: triple(map, "LatPeak", src)?,
        long_peak: triple(map, "LongPeak", src)?,
        camber_lat_long: triple(map, "CamberLatLong", src)?,
        pneumatic_trail_m_per_n: pt,
        lat_curve: find("LatCurve")?,
        long_curve: find("BrakingCurve")?,
    })
}

/// Parse TBC text: every `[SLIPCURVE]` and the first `[COMPOUND]`.
pub fn parse_tbc(text: &str, src: &str) -> Result<TbcCompound, String> {
    let mut curves = Vec::new();
    let mut compound: Option<BTreeMap<String, String>> = None;
    let mut section = String::new();
    let mut cur: BTreeMap<String, String> = BTreeMap::new();
    let mut data: Vec<f64> = Vec::new();
    let mut in_data = false;
    let flush = |section: &str,
                 cur: &mut BTreeMap<String, String>,
                 data: &mut Vec<f64>,
                 curves: &mut Vec<SlipCurve>,
                 compound: &mut Option<BTreeMap<String, String>>|
     -> Result<(), String> {
        match section {
            "SLIPCURVE" => {
                let name = cur
                    .get("Name")
                    .map(|s| s.trim_matches('"').to_string())
                    .unwrap_or_default();
                let step = cur
                    .get("Step")
                    .and_then(|s| s.trim().parse().ok())
                    .ok_or_else(|| format!("{src}: slip curve {name}: Step missing"))?;
                let drop = cur
                    .get("DropoffFunction")
                    .and_then(|s| s.trim().parse().ok())
                    .unwrap_or(1.0);
                curves.push(
                    SlipCurve::new(&name, step, drop, std::mem::take(data))
                        .map_err(|e| format!("{src}: {e}"))?,
                );
            }
            "COMPOUND" if compound.is_none() => *compound = Some(cur.clone()),
            _ => {}
        }
        cur.clear();
        data.clear();
        Ok(())
    };
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split("//").next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with('[') {
            flush(&section, &mut cur, &mut data, &mut curves, &mut compound)?;
            section = line.trim_matches(['[', ']']).trim().to_ascii_uppercase();
            in_data = false;
            continue;
        }
        if let Some(rest) = line.strip_prefix("Data:") {
            in_data = true;
            data.extend(nums(rest));
            continue;
        }
        if let Some((k, v)) = line.split_once('=') {
            in_data = false;
            cur.insert(k.trim().to_string(), v.trim().to_string());
        } else if in_data {
            let n = nums(line);
            if n.is_empty() {
                return Err(format!(
                    "{src}:{}: expected slip-curve numbers, found '{line}'",
                    i + 1
                ));
            }
            data.extend(n);
        } else {
            return Err(format!(
                "{src}:{}: expected Key=value, found '{line}'",
                i + 1
            ));
        }
    }
    flush(&section, &mut cur, &mut data, &mut curves, &mut compound)?;
    let map = compound.ok_or_else(|| format!("{src}: no [COMPOUND] section"))?;
    compound_from_map(&map, &curves, src)
}

/// Parse the parameter table of thesis App. A (`Parameter<TAB>Value<TAB>Description` rows,
/// description continuation lines ignored). The thesis gives no slip-curve data, so `curve`
/// supplies it (state where it came from).
pub fn parse_thesis_table(text: &str, curve: SlipCurve) -> Result<TbcCompound, String> {
    let start = text
        .find("Parameter\tValue\tDescription")
        .ok_or("thesis App. A table header not found")?;
    let end = text[start..]
        .find("Figure A.1")
        .map(|e| start + e)
        .unwrap_or(text.len());
    let mut map = BTreeMap::new();
    for line in text[start..end].lines() {
        let mut cols = line.split('\t');
        let (Some(key), Some(val)) = (cols.next(), cols.next()) else {
            continue;
        };
        let key = key.trim();
        if key.is_empty() || key == "Parameter" || !key.chars().all(|c| c.is_ascii_alphanumeric()) {
            continue;
        }
        let val = val.trim();
        if !val.is_empty() {
            map.entry(key.to_string())
                .or_insert_with(|| val.replace(' ', "").replace(",", ", "));
        }
    }
    // The table assigns curve 'Default' by name; the supplied curve stands in for it.
    for k in ["LatCurve", "BrakingCurve", "TractiveCurve"] {
        map.remove(k);
    }
    let mut c = compound_from_map(&map, std::slice::from_ref(&curve), "thesis App. A")?;
    c.name = "rFactor baseline F3 (thesis App. A)".into();
    Ok(c)
}

/// Render a compound as TBC text (both slip curves and one `[COMPOUND]`).
pub fn write_tbc(c: &TbcCompound, header: &str) -> String {
    let mut s = String::new();
    for l in header.lines() {
        s.push_str(&format!("// {l}\n"));
    }
    let mut curves = vec![&c.lat_curve];
    if c.long_curve.name != c.lat_curve.name {
        curves.push(&c.long_curve);
    }
    for cv in curves {
        s.push_str(&format!(
            "[SLIPCURVE]\nName=\"{}\"\nStep={:.6}\nDropoffFunction={:.1}\nData:\n",
            cv.name, cv.step, cv.dropoff_function
        ));
        for chunk in cv.data.chunks(10) {
            s.push_str(
                &chunk
                    .iter()
                    .map(|v| format!("{v:.6}"))
                    .collect::<Vec<_>>()
                    .join(" "),
            );
            s.push('\n');
        }
    }
    let t = |x: Triple| format!("({}, {}, {})", x.0, x.1, x.2);
    s.push_str(&format!("[COMPOUND]\nName=\"{}\"\nDryLatLong=({}, {})\nLoadSensLat={}\nLoadSensLong={}\nLatPeak={}\nLongPeak={}\nCamberLatLong={}\nPneumaticTrail={:e}\nLatCurve=\"{}\"\nBrakingCurve=\"{}\"\nTractiveCurve=\"{}\"\n",
        c.name, c.dry_lat_long.0, c.dry_lat_long.1, t(c.load_sens_lat), t(c.load_sens_long), t(c.lat_peak), t(c.long_peak),
        t(c.camber_lat_long), c.pneumatic_trail_m_per_n, c.lat_curve.name, c.long_curve.name, c.long_curve.name));
    s
}
