//! Reads a `tracks/*.toml` file, checks every value (errors name the file, the place, the unit
//! and what was expected) and builds the sampled [`Track`].

use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::Path;

use crate::centreline::Centreline;
use crate::error::TrackError;
use crate::file_format::{RawKey, RawSegment, TrackFile};
use crate::geometry::{biarc, wrap_pi, Pose, Segment};
use crate::profile::Profile;
use crate::surface::{Kerb, Roughness};
use crate::track::{Closure, SegmentInfo, Track};

/// Loop closure tolerance the loader guarantees (and requires without `auto_close`).
pub const CLOSE_TOL_M: f64 = 1e-3;
pub const CLOSE_TOL_RAD: f64 = 1e-6;
/// Tightest arc the loader may add to close a loop, m.
pub const MIN_CLOSING_RADIUS_M: f64 = 50.0;

impl Track {
    /// Loads and checks a track file.
    pub fn load(path: impl AsRef<Path>) -> Result<Track, TrackError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| TrackError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Track::from_toml_str(&text, path)
    }

    /// Parses track TOML; `file` is only used to name the source in errors.
    pub fn from_toml_str(text: &str, file: impl AsRef<Path>) -> Result<Track, TrackError> {
        let file = file.as_ref();
        let raw: TrackFile = toml::from_str(text).map_err(|e| TrackError::Syntax {
            file: file.to_path_buf(),
            message: e.to_string(),
        })?;
        build(raw, file)
    }
}

fn positive(file: &Path, loc: &str, key: &str, unit: &str, v: f64) -> Result<f64, TrackError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(TrackError::invalid(
            file,
            loc,
            format!("`{key}` must be a positive number of {unit}; got {v}"),
        ))
    }
}

fn need(file: &Path, loc: &str, key: &str, unit: &str, v: Option<f64>) -> Result<f64, TrackError> {
    v.ok_or_else(|| TrackError::invalid(file, loc, format!("missing `{key}` ({unit})")))
}

fn forbid(file: &Path, loc: &str, key: &str, present: bool, why: &str) -> Result<(), TrackError> {
    if present {
        Err(TrackError::invalid(
            file,
            loc,
            format!("`{key}` does not apply here ({why})"),
        ))
    } else {
        Ok(())
    }
}

fn curvature_from_radius(
    file: &Path,
    loc: &str,
    key: &str,
    r: Option<f64>,
) -> Result<f64, TrackError> {
    match r {
        None => Ok(0.0),
        Some(r) if r.is_finite() && r != 0.0 => Ok(1.0 / r),
        Some(r) if r.is_infinite() => Ok(0.0),
        Some(r) => Err(TrackError::invalid(
            file,
            loc,
            format!("`{key}` must be a non-zero radius in m (signed, positive = left turn; omit for straight); got {r}"),
        )),
    }
}

fn segment_from_raw(file: &Path, i: usize, s: &RawSegment) -> Result<Segment, TrackError> {
    let loc = match &s.name {
        Some(n) => format!("segment[{i}] ({}, \"{n}\")", s.kind),
        None => format!("segment[{i}] ({})", s.kind),
    };
    let loc = loc.as_str();
    match s.kind.as_str() {
        "straight" => {
            let why = "a straight has only `length_m`";
            forbid(file, loc, "radius_m", s.radius_m.is_some(), why)?;
            forbid(file, loc, "angle_deg", s.angle_deg.is_some(), why)?;
            forbid(file, loc, "radius_start_m", s.radius_start_m.is_some(), why)?;
            forbid(file, loc, "radius_end_m", s.radius_end_m.is_some(), why)?;
            let l = need(file, loc, "length_m", "m", s.length_m)?;
            Ok(Segment {
                length_m: positive(file, loc, "length_m", "m", l)?,
                curvature_start_1pm: 0.0,
                curvature_end_1pm: 0.0,
            })
        }
        "arc" => {
            let why = "an arc has `radius_m` and one of `angle_deg` / `length_m`";
            forbid(file, loc, "radius_start_m", s.radius_start_m.is_some(), why)?;
            forbid(file, loc, "radius_end_m", s.radius_end_m.is_some(), why)?;
            let r = need(
                file,
                loc,
                "radius_m",
                "m, signed, positive = left turn",
                s.radius_m,
            )?;
            if !r.is_finite() || r == 0.0 {
                return Err(TrackError::invalid(
                    file,
                    loc,
                    format!("`radius_m` must be a finite non-zero radius in m (signed, positive = left turn); got {r}"),
                ));
            }
            let length = match (s.angle_deg, s.length_m) {
                (Some(a), None) => {
                    positive(
                        file,
                        loc,
                        "angle_deg",
                        "deg (direction comes from the sign of radius_m)",
                        a,
                    )?
                    .to_radians()
                        * r.abs()
                }
                (None, Some(l)) => positive(file, loc, "length_m", "m", l)?,
                _ => {
                    return Err(TrackError::invalid(
                        file,
                        loc,
                        "give exactly one of `angle_deg` (deg, positive) or `length_m` (m)",
                    ))
                }
            };
            Ok(Segment {
                length_m: length,
                curvature_start_1pm: 1.0 / r,
                curvature_end_1pm: 1.0 / r,
            })
        }
        "clothoid" => {
            let why = "a clothoid has `length_m`, `radius_start_m`, `radius_end_m`";
            forbid(file, loc, "radius_m", s.radius_m.is_some(), why)?;
            forbid(file, loc, "angle_deg", s.angle_deg.is_some(), why)?;
            let l = need(file, loc, "length_m", "m", s.length_m)?;
            let k0 = curvature_from_radius(file, loc, "radius_start_m", s.radius_start_m)?;
            let k1 = curvature_from_radius(file, loc, "radius_end_m", s.radius_end_m)?;
            if k0 == k1 {
                return Err(TrackError::invalid(
                    file,
                    loc,
                    "a clothoid needs different start and end radii (use a straight or an arc)",
                ));
            }
            Ok(Segment {
                length_m: positive(file, loc, "length_m", "m", l)?,
                curvature_start_1pm: k0,
                curvature_end_1pm: k1,
            })
        }
        other => Err(TrackError::invalid(
            file,
            loc,
            format!(
                "unknown segment type \"{other}\"; expected \"straight\", \"arc\" or \"clothoid\""
            ),
        )),
    }
}

/// Segments joining the points with biarcs; tangents from the neighbouring points.
fn segments_from_points(
    file: &Path,
    pts: &[[f64; 2]],
    closed: bool,
) -> Result<(Pose, Vec<Segment>), TrackError> {
    let n = pts.len();
    if n < if closed { 3 } else { 2 } {
        return Err(TrackError::invalid(
            file,
            "points_xy_m",
            "need at least 3 points (closed) or 2 (open), each [x_m, y_m]",
        ));
    }
    for (i, p) in pts.iter().enumerate() {
        let q = pts[(i + 1) % n];
        if (!closed && i + 1 == n) || !p[0].is_finite() || !p[1].is_finite() {
            if !p[0].is_finite() || !p[1].is_finite() {
                return Err(TrackError::invalid(
                    file,
                    format!("points_xy_m[{i}]"),
                    "coordinates must be finite numbers of m",
                ));
            }
            continue;
        }
        if ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt() < 1e-3 {
            return Err(TrackError::invalid(
                file,
                format!("points_xy_m[{i}]"),
                "repeats the next point (points must be at least 1 mm apart)",
            ));
        }
    }
    let tangent = |i: usize| -> f64 {
        let (a, b) = if closed {
            (pts[(i + n - 1) % n], pts[(i + 1) % n])
        } else if i == 0 {
            (pts[0], pts[1])
        } else if i == n - 1 {
            (pts[n - 2], pts[n - 1])
        } else {
            (pts[i - 1], pts[i + 1])
        };
        (b[1] - a[1]).atan2(b[0] - a[0])
    };
    let start = Pose {
        x_m: pts[0][0],
        y_m: pts[0][1],
        heading_rad: tangent(0),
    };
    let spans = if closed { n } else { n - 1 };
    let mut segs = Vec::new();
    for i in 0..spans {
        let j = (i + 1) % n;
        let a = Pose {
            x_m: pts[i][0],
            y_m: pts[i][1],
            heading_rad: tangent(i),
        };
        let b = Pose {
            x_m: pts[j][0],
            y_m: pts[j][1],
            heading_rad: tangent(j),
        };
        segs.extend(biarc(&a, &b).into_iter().filter(|s| s.length_m > 1e-9));
    }
    Ok((start, segs))
}

/// Picks a profile key's value and flags the fields that do not belong in that table.
type KeyPicker = dyn Fn(&RawKey) -> (Option<f64>, [bool; 3]);

fn build(raw: TrackFile, file: &Path) -> Result<Track, TrackError> {
    positive(file, "top level", "width_m", "m", raw.width_m)?;
    let spacing = positive(
        file,
        "top level",
        "sample_spacing_m",
        "m",
        raw.sample_spacing_m,
    )?;
    if !(0.05..=5.0).contains(&spacing) {
        return Err(TrackError::invalid(
            file,
            "top level",
            format!("`sample_spacing_m` must be within 0.05..5 m; got {spacing}"),
        ));
    }
    positive(
        file,
        "top level",
        "max_closing_gap_m",
        "m",
        raw.max_closing_gap_m,
    )?;

    // --- centreline segments ---
    let mut infos = Vec::new();
    let (start, mut segs) = match (raw.segment.is_empty(), raw.points_xy_m.is_empty()) {
        (false, true) => {
            let mut segs = Vec::new();
            let mut s0 = 0.0;
            for (i, rs) in raw.segment.iter().enumerate() {
                let seg = segment_from_raw(file, i, rs)?;
                infos.push(SegmentInfo {
                    name: rs.name.clone(),
                    kind: match rs.kind.as_str() {
                        "straight" => "straight",
                        "arc" => "arc",
                        _ => "clothoid",
                    },
                    s_start_m: s0,
                    length_m: seg.length_m,
                    curvature_start_1pm: seg.curvature_start_1pm,
                    curvature_end_1pm: seg.curvature_end_1pm,
                });
                s0 += seg.length_m;
                segs.push(seg);
            }
            let start = Pose {
                x_m: raw.start_x_m,
                y_m: raw.start_y_m,
                heading_rad: raw.start_heading_deg.to_radians(),
            };
            (start, segs)
        }
        (true, false) => {
            let (start, segs) = segments_from_points(file, &raw.points_xy_m, raw.closed)?;
            let mut s0 = 0.0;
            for seg in &segs {
                infos.push(SegmentInfo {
                    name: None,
                    kind: "arc",
                    s_start_m: s0,
                    length_m: seg.length_m,
                    curvature_start_1pm: seg.curvature_start_1pm,
                    curvature_end_1pm: seg.curvature_end_1pm,
                });
                s0 += seg.length_m;
            }
            (start, segs)
        }
        (true, true) => {
            return Err(TrackError::invalid(
                file,
                "top level",
                "no centreline: give `[[segment]]` tables or `points_xy_m`",
            ))
        }
        (false, false) => {
            return Err(TrackError::invalid(
                file,
                "top level",
                "give either `[[segment]]` tables or `points_xy_m`, not both",
            ))
        }
    };

    // --- closure ---
    let mut closure = None;
    if raw.closed {
        let mut end = start;
        for seg in &segs {
            end = seg.end_pose(&end, spacing);
        }
        let gap = ((end.x_m - start.x_m).powi(2) + (end.y_m - start.y_m).powi(2)).sqrt();
        let herr = wrap_pi(end.heading_rad - start.heading_rad);
        let turns = ((end.heading_rad - start.heading_rad) / (2.0 * PI)).round();
        if turns.abs() != 1.0
            || ((end.heading_rad - start.heading_rad).abs() - 2.0 * PI).abs() > 10f64.to_radians()
        {
            return Err(TrackError::invalid(file, "segments", format!(
                "a closed circuit must turn through ±360° (within 10°) in total; the segments turn {:.3}°",
                (end.heading_rad - start.heading_rad).to_degrees())));
        }
        let mut added = 0.0;
        if gap > CLOSE_TOL_M || herr.abs() > CLOSE_TOL_RAD {
            if !raw.auto_close {
                return Err(TrackError::invalid(file, "segments", format!(
                    "the circuit does not close: end is {gap:.4} m (end − start = [{:.4}, {:.4}] m) and {:.6}° from the start (allowed {CLOSE_TOL_M} m, {CLOSE_TOL_RAD} rad); fix the lengths or set `auto_close = true`",
                    end.x_m - start.x_m, end.y_m - start.y_m, herr.to_degrees())));
            }
            if gap > raw.max_closing_gap_m {
                return Err(TrackError::invalid(file, "segments", format!(
                    "the circuit misses its start by {gap:.3} m (end − start = [{:.4}, {:.4}] m), more than `max_closing_gap_m` = {} m; fix the segment lengths",
                    end.x_m - start.x_m, end.y_m - start.y_m, raw.max_closing_gap_m)));
            }
            let target = Pose {
                heading_rad: start.heading_rad + turns * 2.0 * PI,
                ..start
            };
            let ahead = (start.x_m - end.x_m) * end.heading_rad.cos()
                + (start.y_m - end.y_m) * end.heading_rad.sin();
            if ahead <= 0.0 {
                return Err(TrackError::invalid(file, "segments", format!(
                    "the segments end {gap:.3} m past or beside the start (not ahead of it); a closing arc cannot fix that — shorten the last segments")));
            }
            let mut s0: f64 = segs.iter().map(|s| s.length_m).sum();
            let arcs = biarc(&end, &target);
            if let Some(k) = arcs
                .iter()
                .map(|a| a.curvature_start_1pm.abs())
                .reduce(f64::max)
            {
                if k > 1.0 / MIN_CLOSING_RADIUS_M {
                    return Err(TrackError::invalid(file, "segments", format!(
                        "the segments end {gap:.4} m from the start (end − start = [{:.4}, {:.4}] m); closing that needs a {:.2} m radius, under the {MIN_CLOSING_RADIUS_M} m allowed — fix the segment lengths",
                        end.x_m - start.x_m, end.y_m - start.y_m, 1.0 / k)));
                }
            }
            for seg in arcs {
                if seg.length_m > 1e-9 {
                    infos.push(SegmentInfo {
                        name: None,
                        kind: "closing arc",
                        s_start_m: s0,
                        length_m: seg.length_m,
                        curvature_start_1pm: seg.curvature_start_1pm,
                        curvature_end_1pm: seg.curvature_end_1pm,
                    });
                    s0 += seg.length_m;
                    added += seg.length_m;
                    segs.push(seg);
                }
            }
        }
        closure = Some(Closure {
            gap_m: gap,
            gap_xy_m: [end.x_m - start.x_m, end.y_m - start.y_m],
            heading_error_rad: herr,
            added_length_m: added,
            residual_m: 0.0,
            residual_heading_rad: 0.0,
        });
    }

    let mut line = Centreline::from_segments(&segs, start, spacing, raw.closed);
    if let Some(c) = closure.as_mut() {
        let e = line.end_pose();
        c.residual_m = ((e.x_m - start.x_m).powi(2) + (e.y_m - start.y_m).powi(2)).sqrt();
        c.residual_heading_rad = wrap_pi(e.heading_rad - start.heading_rad);
        if c.residual_m > CLOSE_TOL_M || c.residual_heading_rad.abs() > CLOSE_TOL_RAD {
            return Err(TrackError::invalid(
                file,
                "segments",
                format!(
                    "internal: closed loop still misses by {:.6} m / {:.3e} rad",
                    c.residual_m, c.residual_heading_rad
                ),
            ));
        }
        // Snap the last sample onto the first so the lap is seamless.
        let n = line.s.len() - 1;
        line.x[n] = start.x_m;
        line.y[n] = start.y_m;
        line.heading[n] -= c.residual_heading_rad;
    }
    let length = line.length_m;

    // --- named segment ranges ---
    let mut names: HashMap<&str, (f64, f64)> = HashMap::new();
    for (i, rs) in raw.segment.iter().enumerate() {
        if let Some(n) = &rs.name {
            if names
                .insert(n.as_str(), (infos[i].s_start_m, infos[i].length_m))
                .is_some()
            {
                return Err(TrackError::invalid(
                    file,
                    format!("segment[{i}]"),
                    format!("duplicate segment name \"{n}\""),
                ));
            }
        }
    }
    let resolve_s = |loc: &str,
                     s_m: Option<f64>,
                     seg: &Option<String>,
                     frac: Option<f64>|
     -> Result<f64, TrackError> {
        let s = match (s_m, seg) {
            (Some(s), None) => {
                if frac.is_some() {
                    return Err(TrackError::invalid(
                        file,
                        loc,
                        "`frac` only goes with `segment`",
                    ));
                }
                s
            }
            (None, Some(name)) => {
                let (s0, l) = names.get(name.as_str()).ok_or_else(|| {
                    TrackError::invalid(file, loc, format!("no segment named \"{name}\""))
                })?;
                let f = frac.unwrap_or(0.0);
                if !(0.0..=1.0).contains(&f) {
                    return Err(TrackError::invalid(
                        file,
                        loc,
                        format!(
                            "`frac` must be within 0..1 (fraction of the segment length); got {f}"
                        ),
                    ));
                }
                s0 + f * l
            }
            _ => {
                return Err(TrackError::invalid(
                    file,
                    loc,
                    "give exactly one of `s_m` (m) or `segment` (name, with optional `frac`)",
                ))
            }
        };
        let top = if raw.closed { length } else { length + 1e-9 };
        if !(s.is_finite() && s >= 0.0 && (s < top || (raw.closed && (s - length).abs() < 1e-9))) {
            return Err(TrackError::invalid(
                file,
                loc,
                format!("lap distance {s} m is outside the track (0..{length:.3} m)"),
            ));
        }
        Ok(if raw.closed && s >= length { 0.0 } else { s })
    };

    let profile = |table: &str,
                   keys: &[RawKey],
                   pick: &KeyPicker,
                   unit: &str,
                   key: &str,
                   default: f64,
                   conv: f64|
     -> Result<Profile, TrackError> {
        if keys.is_empty() {
            return Ok(Profile::constant(default * conv));
        }
        let mut pts = Vec::new();
        for (i, k) in keys.iter().enumerate() {
            let loc = format!("{table}[{i}]");
            let (v, others) = pick(k);
            if others.iter().any(|&b| b) {
                return Err(TrackError::invalid(
                    file,
                    &loc,
                    format!("only `{key}` ({unit}) belongs in [[{table}]]"),
                ));
            }
            let v = need(file, &loc, key, unit, v)?;
            if !v.is_finite() {
                return Err(TrackError::invalid(
                    file,
                    &loc,
                    format!("`{key}` must be a finite number of {unit}"),
                ));
            }
            pts.push((resolve_s(&loc, k.s_m, &k.segment, k.frac)?, v * conv));
        }
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        for w in pts.windows(2) {
            if (w[1].0 - w[0].0).abs() < 1e-6 {
                return Err(TrackError::invalid(
                    file,
                    format!("[[{table}]]"),
                    format!("two keys at the same lap distance {:.3} m", w[0].0),
                ));
            }
        }
        Ok(Profile::new(&pts, raw.closed.then_some(length)))
    };
    let elevation = profile(
        "elevation",
        &raw.elevation,
        &|k| (k.z_m, [k.bank_deg.is_some(), k.width_m.is_some(), false]),
        "m",
        "z_m",
        0.0,
        1.0,
    )?;
    let banking = profile(
        "banking",
        &raw.banking,
        &|k| (k.bank_deg, [k.z_m.is_some(), k.width_m.is_some(), false]),
        "deg, positive raises the left edge",
        "bank_deg",
        0.0,
        PI / 180.0,
    )?;
    for (i, k) in raw.banking.iter().enumerate() {
        if k.bank_deg.is_some_and(|b| b.abs() > 45.0) {
            return Err(TrackError::invalid(
                file,
                format!("banking[{i}]"),
                "`bank_deg` must be within ±45 deg",
            ));
        }
    }
    let width = profile(
        "width",
        &raw.width,
        &|k| (k.width_m, [k.z_m.is_some(), k.bank_deg.is_some(), false]),
        "m",
        "width_m",
        raw.width_m,
        1.0,
    )?;
    for (i, k) in raw.width.iter().enumerate() {
        if k.width_m.is_some_and(|w| w <= 1.0) {
            return Err(TrackError::invalid(
                file,
                format!("width[{i}]"),
                "`width_m` must be more than 1 m",
            ));
        }
    }

    // --- kerbs ---
    let mut kerbs = Vec::new();
    for (i, k) in raw.kerb.iter().enumerate() {
        let loc = format!("kerb[{i}]");
        let (a, b) = match (&k.segment, k.s_start_m, k.s_end_m) {
            (Some(name), None, None) => {
                let (s0, l) = names.get(name.as_str()).ok_or_else(|| {
                    TrackError::invalid(file, &loc, format!("no segment named \"{name}\""))
                })?;
                (*s0, s0 + l)
            }
            (None, Some(a), Some(b)) => (
                resolve_s(&loc, Some(a), &None, None)?,
                resolve_s(&loc, Some(b), &None, None)?,
            ),
            _ => {
                return Err(TrackError::invalid(
                    file,
                    &loc,
                    "give either `segment` (name) or both `s_start_m` and `s_end_m` (m)",
                ))
            }
        };
        let (left, right) = match k.side.as_str() {
            "left" => (true, false),
            "right" => (false, true),
            "both" => (true, true),
            o => {
                return Err(TrackError::invalid(
                    file,
                    &loc,
                    format!("`side` must be \"left\", \"right\" or \"both\"; got \"{o}\""),
                ))
            }
        };
        positive(file, &loc, "width_m", "m", k.width_m)?;
        if !(k.height_m.is_finite() && (0.0..=0.3).contains(&k.height_m)) {
            return Err(TrackError::invalid(
                file,
                &loc,
                format!("`height_m` must be within 0..0.3 m; got {}", k.height_m),
            ));
        }
        kerbs.push(Kerb {
            s_start_m: a,
            s_end_m: b.min(length),
            left,
            right,
            width_m: k.width_m,
            height_m: k.height_m,
        });
    }

    // --- roughness ---
    let roughness = match &raw.roughness {
        None => None,
        Some(r) => {
            let loc = "roughness";
            positive(file, loc, "rms_height_m", "m", r.rms_height_m)?;
            positive(file, loc, "wavelength_min_m", "m", r.wavelength_min_m)?;
            positive(file, loc, "wavelength_max_m", "m", r.wavelength_max_m)?;
            if r.wavelength_min_m < 0.1 || r.wavelength_max_m < r.wavelength_min_m {
                return Err(TrackError::invalid(file, loc, "need 0.1 m ≤ `wavelength_min_m` ≤ `wavelength_max_m` (shorter waves alias at 1 kHz and road speed)"));
            }
            if r.rms_height_m > 0.05 {
                return Err(TrackError::invalid(
                    file,
                    loc,
                    format!(
                        "`rms_height_m` = {} m is not a road (expected ≤ 0.05 m)",
                        r.rms_height_m
                    ),
                ));
            }
            if r.components == 0 || r.components > 256 {
                return Err(TrackError::invalid(
                    file,
                    loc,
                    "`components` must be within 1..256",
                ));
            }
            Some(Roughness::new(
                r.seed,
                r.rms_height_m,
                r.wavelength_min_m,
                r.wavelength_max_m,
                r.components,
                raw.closed.then_some(length),
            ))
        }
    };

    // A hinted projection is trusted out to the widest edge + kerb + 5 m.
    let max_half_width = raw
        .width
        .iter()
        .filter_map(|k| k.width_m)
        .fold(raw.width_m, f64::max)
        / 2.0;
    let max_kerb = raw.kerb.iter().map(|k| k.width_m).fold(0.0, f64::max);
    line.accept_radius_m = max_half_width + max_kerb + 5.0;
    line.build_index();

    let (sx, sy, sh) = line.point_at(0.0, 0.0);
    Ok(Track {
        name: raw.name,
        line,
        elevation_m: elevation,
        bank_rad: banking,
        width_m: width,
        kerbs,
        roughness,
        closure,
        segments: infos,
        start_xy_heading: (sx, sy, sh),
    })
}
