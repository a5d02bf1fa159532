//! The loaded track and its run-time queries. Everything here is allocation-free and O(1)
//! with a hint, O(1)-ish (a uniform grid cell) without; nothing scans the whole track.

use crate::centreline::Centreline;
use crate::profile::Profile;
use crate::surface::{Kerb, Roughness};

/// The road under a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadSample {
    /// Road surface height, m, world z (up).
    pub height_m: f64,
    /// Unit surface normal in the world frame (x east, y north, z up), z component > 0.
    pub normal: [f64; 3],
    /// Within the asphalt: |lateral offset| ≤ half the local width.
    pub on_track: bool,
    /// On a kerb band (just outside the asphalt edge).
    pub on_kerb: bool,
}

/// Where a point is relative to the centreline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPosition {
    /// Lap distance, m, horizontal arc length from the start line; in [0, lap length).
    pub s_m: f64,
    /// Lateral offset from the centreline, m, positive to the left.
    pub lateral_offset_m: f64,
    /// Centreline heading at s, rad, counter-clockwise from +x (east), in (−π, π].
    pub heading_rad: f64,
    /// Centreline curvature at s, 1/m, positive = turning left.
    pub curvature_1pm: f64,
}

/// How a closed loop was closed at load time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closure {
    /// Gap, m, between the end of the file's segments and the start, before any correction.
    pub gap_m: f64,
    /// The same gap as a vector, m: end of the segments minus the start (x, y).
    pub gap_xy_m: [f64; 2],
    /// Heading mismatch, rad (wrapped), before any correction.
    pub heading_error_rad: f64,
    /// Length, m, of the closing biarc the loader appended (0 if none).
    pub added_length_m: f64,
    /// Remaining position / heading mismatch of the sampled line after closing.
    pub residual_m: f64,
    pub residual_heading_rad: f64,
}

/// A named segment's lap-distance range, for reference and for authoring.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentInfo {
    pub name: Option<String>,
    /// `straight`, `arc`, `clothoid`, or `closing arc` for the loader's biarc.
    pub kind: &'static str,
    pub s_start_m: f64,
    pub length_m: f64,
    pub curvature_start_1pm: f64,
    pub curvature_end_1pm: f64,
}

/// A loaded track. Build with [`Track::load`] or [`Track::from_toml_str`].
#[derive(Debug, Clone)]
pub struct Track {
    pub(crate) name: String,
    pub(crate) line: Centreline,
    pub(crate) elevation_m: Profile,
    pub(crate) bank_rad: Profile,
    pub(crate) width_m: Profile,
    pub(crate) kerbs: Vec<Kerb>,
    pub(crate) roughness: Option<Roughness>,
    pub(crate) closure: Option<Closure>,
    pub(crate) segments: Vec<SegmentInfo>,
    pub(crate) start_xy_heading: (f64, f64, f64),
}

impl Track {
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Lap length (closed) or strip length (open), m.
    pub fn length_m(&self) -> f64 {
        self.line.length_m
    }
    pub fn is_closed(&self) -> bool {
        self.line.closed
    }
    /// How the loop was closed (None for an open strip).
    pub fn closure(&self) -> Option<Closure> {
        self.closure
    }
    /// The segments in driving order, with the loader's closing arcs if any.
    pub fn segments(&self) -> &[SegmentInfo] {
        &self.segments
    }
    /// The kerbs, as the file gives them (lap-distance ranges, side, width and height).
    pub fn kerbs(&self) -> &[Kerb] {
        &self.kerbs
    }
    /// Start line: x m, y m, heading rad.
    pub fn start_pose(&self) -> (f64, f64, f64) {
        self.start_xy_heading
    }
    /// Lap distance folded into the track (wrapped on a circuit, clamped on a strip), m.
    pub fn wrap_s(&self, s_m: f64) -> f64 {
        self.line.wrap_s(s_m)
    }

    /// Projects world (x, y), m, onto the centreline. `hint_s_m`: the previous lap distance
    /// of the same point (O(1) tracking); `None` for a cold query (grid lookup).
    pub fn project(&self, x_m: f64, y_m: f64, hint_s_m: Option<f64>) -> TrackPosition {
        let f = self.line.project(x_m, y_m, hint_s_m);
        TrackPosition {
            s_m: f.s_m,
            lateral_offset_m: f.offset_m,
            heading_rad: f.heading_rad,
            curvature_1pm: f.curvature_1pm,
        }
    }

    /// World (x, y), m, and heading, rad, of the point `offset_m` left of the centreline at `s_m`.
    pub fn point_at(&self, s_m: f64, offset_m: f64) -> (f64, f64, f64) {
        self.line.point_at(s_m, offset_m)
    }

    /// Centreline curvature at `s_m`, 1/m.
    pub fn curvature_at(&self, s_m: f64) -> f64 {
        self.line.curvature_at(s_m)
    }

    /// Track width at `s_m`, m.
    pub fn width_at(&self, s_m: f64) -> f64 {
        self.width_m.eval(s_m).0
    }

    /// Centreline elevation, m, at `s_m`.
    pub fn elevation_at(&self, s_m: f64) -> f64 {
        self.elevation_m.eval(s_m).0
    }

    /// Bank angle, rad (positive raises the left edge), at `s_m`.
    pub fn bank_at(&self, s_m: f64) -> f64 {
        self.bank_rad.eval(s_m).0
    }

    /// The road under world (x, y), m (cold query, grid lookup).
    pub fn road_at(&self, x_m: f64, y_m: f64) -> RoadSample {
        self.road_at_hinted(x_m, y_m, None).0
    }

    /// The road under world (x, y), m, with the previous lap distance of the same contact
    /// point as hint; also returns where the point is. Use this per wheel, per tick.
    pub fn road_at_hinted(
        &self,
        x_m: f64,
        y_m: f64,
        hint_s_m: Option<f64>,
    ) -> (RoadSample, TrackPosition) {
        let pos = self.project(x_m, y_m, hint_s_m);
        (self.road_at_position(&pos), pos)
    }

    /// The road at a known track position.
    pub fn road_at_position(&self, pos: &TrackPosition) -> RoadSample {
        let (s, d) = (pos.s_m, pos.lateral_offset_m);
        let (z, dz) = self.elevation_m.eval(s);
        let (bank, dbank) = self.bank_rad.eval(s);
        let half_width = 0.5 * self.width_m.eval(s).0;
        let tb = bank.tan();
        // h(s, d) = z(s) + d·tan φ(s) [+ kerb + roughness]; d is measured horizontally.
        let mut h = z + d * tb;
        let mut h_s = dz + d * dbank / (bank.cos() * bank.cos());
        let mut h_d = tb;
        let mut on_kerb = false;
        for k in &self.kerbs {
            if let Some((kh, kd)) = k.eval(s, d, half_width) {
                h += kh;
                h_d += kd;
                on_kerb = true;
                break;
            }
        }
        if let Some(r) = &self.roughness {
            let (rh, rs, rd) = r.eval(s, d);
            h += rh;
            h_s += rs;
            h_d += rd;
        }
        // World gradient: ∂(x,y)/∂s = t̂·(1 − κd), ∂(x,y)/∂d = n̂ ⇒ ∇h = h_s/(1 − κd)·t̂ + h_d·n̂.
        let metric = (1.0 - pos.curvature_1pm * d).max(0.1);
        let (sn, cs) = pos.heading_rad.sin_cos();
        let gs = h_s / metric;
        let gx = gs * cs - h_d * sn;
        let gy = gs * sn + h_d * cs;
        let inv = 1.0 / (1.0 + gx * gx + gy * gy).sqrt();
        RoadSample {
            height_m: h,
            normal: [-gx * inv, -gy * inv, inv],
            on_track: d.abs() <= half_width,
            on_kerb,
        }
    }
}
