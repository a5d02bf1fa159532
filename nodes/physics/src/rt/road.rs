//! The track as the model's road.
//!
//! The model always starts at its own origin heading +x (`Model::reset_at`), so the node keeps
//! an [`Anchor`]: where that model origin sits on the track (x, y, heading and the road height
//! there). The road adapter maps each contact point from model to track coordinates and returns
//! the height relative to the anchor's height; [`Anchor::to_track`] maps the state back for
//! `VehicleState`. After a reset to grid the anchor is the track's start pose; after a setup
//! change (the model restarts straight at its origin) it is the car's pose at that moment.

use crate::road::Road;
use rigsim_track::Track;
use std::cell::Cell;

/// Where the model's origin (x forward, y left at reset) lies in the track's world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anchor {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
    /// Road height at the anchor [m] (the model's z = 0).
    pub z_m: f64,
}

impl Anchor {
    /// The track's start line, at rest on the grid.
    pub fn grid(track: &Track) -> Anchor {
        let (x, y, h) = grid_pose(track);
        Anchor::at(track, x, y, h)
    }

    /// An anchor at track (x, y) [m] heading `heading_rad`, with the road height there.
    pub fn at(track: &Track, x_m: f64, y_m: f64, heading_rad: f64) -> Anchor {
        Anchor { x_m, y_m, heading_rad, z_m: track.road_at(x_m, y_m).height_m }
    }

    /// Model (x, y) → track (x, y) [m].
    pub fn to_track(&self, x: f64, y: f64) -> (f64, f64) {
        let (s, c) = self.heading_rad.sin_cos();
        (self.x_m + c * x - s * y, self.y_m + s * x + c * y)
    }
}

/// Number of remembered contact points (4 wheels, with room for spare queries).
const SLOTS: usize = 4;
/// A query within this distance of a remembered point reuses its lap distance as hint [m].
const HINT_RADIUS_M: f64 = 5.0;

/// The track's road surface in the model's frame, implementing [`Road`]. It remembers the lap
/// distance of the last few contact points, so each wheel's query is an O(1) hinted
/// projection. The hints depend only on the sequence of queries, so the results are
/// deterministic (same run, same bits).
pub struct TrackRoad<'a> {
    track: &'a Track,
    anchor: Anchor,
    slots: Cell<[Option<(f64, f64, f64)>; SLOTS]>,
    next_slot: Cell<usize>,
}

impl<'a> TrackRoad<'a> {
    pub fn new(track: &'a Track, anchor: Anchor) -> Self {
        Self { track, anchor, slots: Cell::new([None; SLOTS]), next_slot: Cell::new(0) }
    }

    pub fn anchor(&self) -> Anchor {
        self.anchor
    }

    /// New anchor (reset, setup change); forgets the hints.
    pub fn set_anchor(&mut self, anchor: Anchor) {
        self.anchor = anchor;
        self.slots.set([None; SLOTS]);
        self.next_slot.set(0);
    }
}

impl Road for TrackRoad<'_> {
    fn height(&self, x: f64, y: f64) -> f64 {
        let (tx, ty) = self.anchor.to_track(x, y);
        let mut slots = self.slots.get();
        let nearest = slots
            .iter()
            .enumerate()
            .filter_map(|(i, s)| s.map(|(sx, sy, ss)| (i, (sx - tx).hypot(sy - ty), ss)))
            .filter(|&(_, d, _)| d < HINT_RADIUS_M)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let (slot, hint) = match nearest {
            Some((i, _, s)) => (i, Some(s)),
            None => {
                let i = self.next_slot.get();
                self.next_slot.set((i + 1) % SLOTS);
                (i, None)
            }
        };
        let (sample, pos) = self.track.road_at_hinted(tx, ty, hint);
        slots[slot] = Some((tx, ty, pos.s_m));
        self.slots.set(slots);
        sample.height_m - self.anchor.z_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track() -> Track {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tracks/default.toml");
        Track::load(&dir).expect("default track")
    }

    #[test]
    fn anchor_rotates_and_translates() {
        let a = Anchor { x_m: 10.0, y_m: -2.0, heading_rad: std::f64::consts::FRAC_PI_2, z_m: 0.0 };
        // Model +x (forward) is track +y when heading north; model +y (left) is track −x.
        let (x, y) = a.to_track(1.0, 0.0);
        assert!((x - 10.0).abs() < 1e-12 && (y - -1.0).abs() < 1e-12);
        let (x, y) = a.to_track(0.0, 1.0);
        assert!((x - 9.0).abs() < 1e-12 && (y - -2.0).abs() < 1e-12);
    }

    #[test]
    fn hinted_heights_match_cold_queries() {
        let t = track();
        let road = TrackRoad::new(&t, Anchor::grid(&t));
        let a = road.anchor();
        // Walk the four contact points of a car 300 m down the track, 1 m at a time: the
        // hinted answers must equal the cold grid-lookup answers of the track crate.
        for k in 0..300 {
            for (dx, dy) in [(1.5, 0.7), (1.5, -0.7), (-1.3, 0.7), (-1.3, -0.7)] {
                let (x, y) = (k as f64 + dx, dy);
                let h = road.height(x, y);
                let (tx, ty) = a.to_track(x, y);
                let cold = t.road_at(tx, ty).height_m - a.z_m;
                assert!((h - cold).abs() < 1e-9, "at model ({x}, {y}): hinted {h} vs cold {cold}");
            }
        }
        // At the anchor itself the model's road is at z = 0 by construction.
        assert!(road.height(0.0, 0.0).abs() < 1e-9);
    }
}

/// Distance of the grid before the start/finish line on a circuit [m]. As on a real grid, the
/// car starts behind the line, so its first crossing (which starts lap timing) comes at once and
/// the first full lap is timed.
pub const GRID_BEHIND_LINE_M: f64 = 25.0;

/// Where the car starts: [`GRID_BEHIND_LINE_M`] before the line on a circuit, the track's start
/// pose on an open strip. (x, y, heading) in track coordinates [m, m, rad].
pub fn grid_pose(track: &Track) -> (f64, f64, f64) {
    if track.is_closed() {
        track.point_at(track.length_m() - GRID_BEHIND_LINE_M, 0.0)
    } else {
        track.start_pose()
    }
}
