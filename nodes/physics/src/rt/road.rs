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
        Anchor {
            x_m,
            y_m,
            heading_rad,
            z_m: track.road_at(x_m, y_m).height_m,
        }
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
        Self {
            track,
            anchor,
            slots: Cell::new([None; SLOTS]),
            next_slot: Cell::new(0),
        }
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

impl TrackRoad<'_> {
    /// The track's sample under model (x, y), through the nearest remembered lap distance.
    fn sample_track(&self, x: f64, y: f64) -> rigsim_track::RoadSample {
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
        sample
    }
}

impl Road for TrackRoad<'_> {
    fn height(&self, x: f64, y: f64) -> f64 {
        self.sample_track(x, y).height_m - self.anchor.z_m
    }

    /// Height and the track crate's analytic normal (one query instead of the default's three),
    /// turned from the track's frame into the model's (rotation by −anchor heading).
    fn sample(&self, x: f64, y: f64) -> (f64, [f64; 3]) {
        let r = self.sample_track(x, y);
        let (s, c) = self.anchor.heading_rad.sin_cos();
        let n = r.normal;
        (
            r.height_m - self.anchor.z_m,
            [c * n[0] + s * n[1], -s * n[0] + c * n[1], n[2]],
        )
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

#[cfg(test)]
mod tests {
    use super::*;

    fn track() -> Track {
        let dir =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tracks/default.toml");
        Track::load(&dir).expect("default track")
    }

    #[test]
    fn anchor_rotates_and_translates() {
        let a = Anchor {
            x_m: 10.0,
            y_m: -2.0,
            heading_rad: std::f64::consts::FRAC_PI_2,
            z_m: 0.0,
        };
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
                assert!(
                    (h - cold).abs() < 1e-9,
                    "at model ({x}, {y}): hinted {h} vs cold {cold}"
                );
            }
        }
        // At the anchor itself the model's road is at z = 0 by construction.
        assert!(road.height(0.0, 0.0).abs() < 1e-9);
    }

    /// The track's analytic normal, turned into the model's frame, is the surface's normal: it
    /// agrees with central differences of the same road's heights (an independent estimate,
    /// error O(d²) on the smooth surface) and is a unit vector — checked all round the lap and for
    /// three anchor headings, so the model and track frames differ by every angle.
    #[test]
    fn analytic_normal_matches_the_heights_in_the_model_frame() {
        let t = track();
        for heading in [0.0, 1.0, -2.5] {
            let mut anchor = Anchor::grid(&t);
            anchor.heading_rad = heading;
            let road = TrackRoad::new(&t, anchor);
            let mut worst: f64 = 0.0;
            for k in 0..400 {
                let s = k as f64 / 400.0 * t.length_m();
                let (tx, ty, _) = t.point_at(s, 1.2);
                // The model point that the anchor maps onto this track point.
                let (dx, dy) = (tx - anchor.x_m, ty - anchor.y_m);
                let (sn, c) = heading.sin_cos();
                let (x, y) = (c * dx + sn * dy, -sn * dx + c * dy);
                let (h, n) = road.sample(x, y);
                assert!((h - road.height(x, y)).abs() < 1e-12);
                let norm = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                assert!((norm - 1.0).abs() < 1e-12, "unit normal, got |n| = {norm}");
                let d = 0.05;
                let gx = (road.height(x + d, y) - road.height(x - d, y)) / (2.0 * d);
                let gy = (road.height(x, y + d) - road.height(x, y - d)) / (2.0 * d);
                let k = 1.0 / (gx * gx + gy * gy + 1.0).sqrt();
                let fd = [-gx * k, -gy * k, k];
                let err = (0..3).map(|i| (n[i] - fd[i]).abs()).fold(0.0, f64::max);
                worst = worst.max(err);
            }
            // Seen: 5.6e-5 at worst (the differences' own O(d²) error). A normal turned the wrong
            // way round (by +heading instead of −heading) is off by about twice the road's slope,
            // ~1e-3 on this track, so 1e-4 catches it.
            assert!(
                worst < 1e-4,
                "heading {heading}: analytic vs differenced normal differ by {worst}"
            );
        }
    }
}
