//! Off-track detection for lap runs: the car is **off** when its centre of gravity is further
//! from the centreline than the track's half-width plus a margin, and a run is classified
//! **off-track** when that lasts [`OFF_TRACK_HOLD_S`] without a break.
//!
//! * **Margin** ([`margin_m`]): half the car's wider axle track. For a car running parallel to
//!   the centreline with its CG at |offset| d, the inner wheels of an axle of track t are at
//!   d − t/2 from the centreline, so d > w/2 + t/2 for the wider axle means every wheel centre
//!   is beyond the edge — "all four wheels off", the motor-sport track-limits rule. A yawed car
//!   (a spin) has its wheels elsewhere, but a spin is caught by the sideslip test first. The
//!   tyres' half-width (about 0.12 m) is not added: a wheel centre just past the edge may still
//!   have the inside of its contact patch on the line.
//! * **Hold** [`OFF_TRACK_HOLD_S`] = 0.5 s: at 50 m/s that is 25 m with every wheel off, far
//!   more than a run over a kerb or the apex of a cut corner, while a car that has left the
//!   road in a corner stays off for seconds. It also keeps a single tick of projection noise
//!   at a track's seams from deciding the verdict.
//!
//! The model's road does not end at the edge (the track surface is extended, no grass or
//! gravel is modelled), so a car can come back: the excursion is judged, not the landing.

/// How long the car must stay beyond the edge to be off-track [s] (see the module doc).
pub const OFF_TRACK_HOLD_S: f64 = 0.5;

/// Tolerance on the hold time [s]: time stamps are floats (k ms), so a difference that is
/// exactly the hold on paper may come out a few ulp short of it.
const HOLD_TOLERANCE_S: f64 = 1e-9;

/// Margin beyond the track's half-width [m]: half the wider of the two axle tracks `front_m`
/// and `rear_m` [m] (wheel-centre distances; see the module doc).
pub fn margin_m(front_track_m: f64, rear_track_m: f64) -> f64 {
    0.5 * front_track_m.max(rear_track_m)
}

/// An off-track verdict: when the excursion began and the offset when it was judged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OffTrack {
    /// Start of the excursion [s].
    pub t_s: f64,
    /// Lateral offset of the CG when the hold time was reached [m, + left].
    pub lateral_offset_m: f64,
}

/// Follows the CG's offset from the centreline tick by tick.
#[derive(Debug, Clone)]
pub struct EdgeWatch {
    margin_m: f64,
    hold_s: f64,
    /// Start of the current excursion beyond the limit [s], if the car is beyond it.
    since: Option<f64>,
    /// Largest |offset| seen [m].
    pub max_abs_offset_m: f64,
}

impl EdgeWatch {
    /// `margin_m` beyond the half-width [m], sustained for `hold_s` [s].
    pub fn new(margin_m: f64, hold_s: f64) -> EdgeWatch {
        EdgeWatch {
            margin_m,
            hold_s,
            since: None,
            max_abs_offset_m: 0.0,
        }
    }

    /// The CG at time `t_s` [s] is `lateral_offset_m` [m] from the centreline where the track
    /// is `width_m` [m] wide. Returns the verdict once the car has been beyond
    /// `width_m / 2 + margin` for the hold time without coming back inside.
    pub fn observe(&mut self, t_s: f64, lateral_offset_m: f64, width_m: f64) -> Option<OffTrack> {
        self.max_abs_offset_m = self.max_abs_offset_m.max(lateral_offset_m.abs());
        if lateral_offset_m.abs() <= 0.5 * width_m + self.margin_m {
            self.since = None;
            return None;
        }
        let since = *self.since.get_or_insert(t_s);
        (t_s - since >= self.hold_s - HOLD_TOLERANCE_S).then_some(OffTrack {
            t_s: since,
            lateral_offset_m,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A car with 1.55 m / 1.50 m axle tracks: margin 1.55 / 2 = 0.775 m (by hand).
    #[test]
    fn margin_is_half_the_wider_track() {
        assert_eq!(margin_m(1.55, 1.50), 0.775);
        assert_eq!(margin_m(1.40, 1.60), 0.8);
    }

    /// 12 m wide, margin 0.75 m (1.5 m axle tracks): the limit is 6 + 0.75 = 6.75 m. A car
    /// 6.7 m left (its inner wheels 0.75 m inboard, at 5.95 m, still on the road) is never off,
    /// however long.
    #[test]
    fn inside_the_limit_is_never_off() {
        let mut w = EdgeWatch::new(0.75, OFF_TRACK_HOLD_S);
        for k in 0..5000 {
            assert_eq!(w.observe(k as f64 / 1000.0, 6.7, 12.0), None);
        }
        assert_eq!(w.max_abs_offset_m, 6.7);
    }

    /// Drifting right at 1 m/s from the centreline: offset −t m, limit 6.75 m. At t = 6.75 s it
    /// is on the limit (not beyond), so the first 1 ms sample beyond it is t = 6.751 s and the
    /// hold of 0.5 s is reached at t = 7.251 s, when the offset is −7.251 m (by hand).
    #[test]
    fn a_sustained_excursion_is_off_track_from_when_it_began() {
        let mut w = EdgeWatch::new(0.75, OFF_TRACK_HOLD_S);
        let mut verdict = None;
        for k in 0..10_000u32 {
            let t = f64::from(k) / 1000.0;
            if let Some(v) = w.observe(t, -t, 12.0) {
                verdict = Some((t, v));
                break;
            }
        }
        let (t_judged, v) = verdict.expect("never off-track");
        assert!((v.t_s - 6.751).abs() < 1e-9, "began at {}", v.t_s);
        assert!((t_judged - 7.251).abs() < 1e-9, "judged at {t_judged}");
        assert!((v.lateral_offset_m + 7.251).abs() < 1e-9);
    }

    /// Beyond the limit for 0.4 s, back on for one tick, beyond again for 0.4 s: two short
    /// excursions of less than the 0.5 s hold each, so not off-track; the third, held 0.5 s,
    /// is judged from its own start (t = 1.0 s).
    #[test]
    fn coming_back_restarts_the_hold() {
        let mut w = EdgeWatch::new(0.75, OFF_TRACK_HOLD_S);
        let trace = |t: f64| {
            if (0.0..0.4).contains(&t) || (0.401..0.801).contains(&t) || t >= 1.0 {
                7.0 // beyond 6.75 m
            } else {
                5.0
            }
        };
        let mut judged = None;
        for k in 0..2000u32 {
            let t = f64::from(k) / 1000.0;
            if let Some(v) = w.observe(t, trace(t), 12.0) {
                judged = Some((t, v));
                break;
            }
        }
        let (t, v) = judged.expect("the third excursion is off-track");
        assert!((v.t_s - 1.0).abs() < 1e-9, "began at {}", v.t_s);
        assert!((t - 1.5).abs() < 1e-9, "judged at {t}");
    }

    /// The width is taken where the car is: at 6.9 m left a 12 m section is beyond the limit
    /// (6.75 m), a 14 m section is not (7.75 m).
    #[test]
    fn the_local_width_counts() {
        let mut narrow = EdgeWatch::new(0.75, 0.0);
        assert!(narrow.observe(0.0, 6.9, 12.0).is_some());
        let mut wide = EdgeWatch::new(0.75, 0.0);
        assert!(wide.observe(0.0, 6.9, 14.0).is_none());
    }
}
