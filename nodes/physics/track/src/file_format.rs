//! The `tracks/*.toml` file as written by a person: every field optional where a default is
//! sensible, unknown fields rejected. Checked and turned into geometry by [`crate::loader`].
//!
//! Conventions (the same everywhere in the crate):
//! - world frame ISO 8855 style: x east, y north, z up; headings in the file in degrees,
//!   counter-clockwise from +x;
//! - radii and curvatures signed: positive = left turn (counter-clockwise);
//! - lap distance `s` is horizontal arc length along the centreline, in metres;
//! - lateral offset positive to the left of the centreline.

use serde::Deserialize;

/// Top level of a track file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackFile {
    /// Human-readable name (say whether the layout is fictional).
    pub name: String,
    /// Closed circuit (s wraps at the lap length) or an open strip.
    #[serde(default = "default_true")]
    pub closed: bool,
    /// For a closed circuit whose segments do not end exactly at the start pose: append a
    /// closing biarc computed by the loader (reported in `Track::closure`). If false, a gap
    /// above 1 mm or 1e-6 rad is an error.
    #[serde(default)]
    pub auto_close: bool,
    /// Largest position gap, m, the loader may close automatically (a bigger gap is a mistake
    /// in the file, not something to paper over).
    #[serde(default = "default_max_closing_gap")]
    pub max_closing_gap_m: f64,
    /// Spacing, m, of the pre-sampled centreline.
    #[serde(default = "default_spacing")]
    pub sample_spacing_m: f64,
    /// Track width, m, used where no `[[width]]` profile is given.
    pub width_m: f64,
    /// Start pose: position of s = 0 and the heading there (segments only; with
    /// `points_xy_m` the first point and its tangent are the start).
    #[serde(default)]
    pub start_x_m: f64,
    #[serde(default)]
    pub start_y_m: f64,
    #[serde(default)]
    pub start_heading_deg: f64,
    /// Centreline as segments, in driving order from s = 0.
    #[serde(default)]
    pub segment: Vec<RawSegment>,
    /// Centreline as points (x, y in m), in driving order; a tangent-continuous curve of
    /// biarcs (tangents from the neighbouring points) passes
    /// through them. Use either `segment` or `points_xy_m`, not both.
    #[serde(default)]
    pub points_xy_m: Vec<[f64; 2]>,
    /// Elevation of the centreline, m (key points, monotone C¹ interpolation).
    #[serde(default)]
    pub elevation: Vec<RawKey>,
    /// Banking (road roll about the centreline tangent), deg; positive raises the LEFT edge
    /// (ISO right-hand roll), so a left-hand corner banked into the turn has a negative value.
    #[serde(default)]
    pub banking: Vec<RawKey>,
    /// Width profile, m (key points); overrides `width_m` where given.
    #[serde(default)]
    pub width: Vec<RawKey>,
    /// Kerbs just outside the track edge.
    #[serde(default)]
    pub kerb: Vec<RawKerb>,
    /// Optional deterministic road-surface roughness.
    pub roughness: Option<RawRoughness>,
}

/// One centreline segment. Which fields apply depends on `type`; the loader says which is
/// missing or extra.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSegment {
    /// `straight`, `arc` or `clothoid`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Optional name, so kerbs and profile keys can refer to the segment.
    pub name: Option<String>,
    /// Length along the centreline, m (straight, clothoid; arc if `angle_deg` not given).
    pub length_m: Option<f64>,
    /// Arc radius, m, signed (positive = left).
    pub radius_m: Option<f64>,
    /// Arc turning angle, deg, positive (direction from the sign of `radius_m`).
    pub angle_deg: Option<f64>,
    /// Clothoid radius at its start and end, m, signed; omitted = straight (infinite radius).
    pub radius_start_m: Option<f64>,
    pub radius_end_m: Option<f64>,
}

/// A profile key point: at `s_m`, or at fraction `frac` (0..1) along the named `segment`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawKey {
    pub s_m: Option<f64>,
    pub segment: Option<String>,
    pub frac: Option<f64>,
    /// Elevation, m (only in `[[elevation]]`).
    pub z_m: Option<f64>,
    /// Bank angle, deg (only in `[[banking]]`).
    pub bank_deg: Option<f64>,
    /// Width, m (only in `[[width]]`).
    pub width_m: Option<f64>,
}

/// A kerb: over the whole named `segment` or from `s_start_m` to `s_end_m`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawKerb {
    pub segment: Option<String>,
    pub s_start_m: Option<f64>,
    pub s_end_m: Option<f64>,
    /// `left`, `right` or `both`.
    pub side: String,
    /// Width of the kerb band outside the track edge, m.
    pub width_m: f64,
    /// Height of the kerb at its outer edge, m (it rises linearly from the track edge).
    pub height_m: f64,
}

/// Road roughness: a sum of `components` sinusoids with wavelengths spread log-uniformly
/// between the limits, amplitudes proportional to wavelength (a road-like spectrum, PSD ∝ n⁻²),
/// directions within ±30° of the centreline, phases from `seed`; scaled to `rms_height_m`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRoughness {
    pub seed: u64,
    pub rms_height_m: f64,
    pub wavelength_min_m: f64,
    pub wavelength_max_m: f64,
    #[serde(default = "default_components")]
    pub components: u32,
}

fn default_true() -> bool {
    true
}
fn default_spacing() -> f64 {
    0.5
}
fn default_max_closing_gap() -> f64 {
    5.0
}
fn default_components() -> u32 {
    24
}
