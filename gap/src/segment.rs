//! A session split into segments: corners (high / low speed), chicanes, weaves, braking zones and
//! straights, each with start, end, mean speed, peak |ay|, radius V²/ay and direction.
//!
//! Corners: the lateral acceleration, smoothed by a centred moving average
//! ([`SegmentOptions::smooth_s`]), is above [`SegmentOptions::corner_on_g`] to start a lobe and
//! falls below [`SegmentOptions::corner_off_g`] to end it (hysteresis); lobes shorter than
//! [`SegmentOptions::min_lobe_s`] are dropped. Lobes closer than
//! [`SegmentOptions::merge_gap_s`] form one group: lobes of one direction merge (a double apex is
//! one corner); a group whose direction changes (sign changes of ay) is a chicane with up to
//! [`SegmentOptions::weave_min_lobes`] − 1 lobes and a weave from that many on. A single corner is
//! high-speed when its minimum (mid-corner) speed is at least [`SegmentOptions::high_speed_kmh`].
//!
//! Between corners: braking zones where the brake pressure is above
//! [`SegmentOptions::brake_on_bar`] (or, without a brake channel, ax below
//! [`SegmentOptions::brake_ax_g`]) for at least [`SegmentOptions::min_brake_s`]; the rest are
//! straights.
//!
//! Where the session has no `ay`, it is made from yaw rate × speed (steady-state cornering).

use crate::units::G0;
use rigsim_physics::channels::Channels;

/// Thresholds of the segmentation, in the units of the standard channels.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentOptions {
    /// |ay| that starts a corner lobe [g].
    pub corner_on_g: f64,
    /// |ay| below which a lobe ends [g].
    pub corner_off_g: f64,
    /// Shortest lobe kept [s].
    pub min_lobe_s: f64,
    /// Lobes closer than this are one corner group [s].
    pub merge_gap_s: f64,
    /// A group with this many alternating lobes or more is a weave, fewer a chicane.
    pub weave_min_lobes: usize,
    /// Mid-corner (minimum) speed from which a corner is high-speed [km/h].
    ///
    /// The thesis gives no single number: its high-speed corners run at "approximately 200 km/h or
    /// above" (§3.3.1; turn 3 enters at 170 km/h and accelerates to 210 km/h), its low-speed
    /// corners' mid-corner speeds "preferably do not exceed 100 km/h" (§3.3.2), and chapter 6
    /// takes turn 2 (150 km/h on average) as its low-speed corner (§6.4) against turn 3
    /// (230 km/h, §6.3). 160 km/h on the minimum speed puts every corner the thesis names in
    /// the thesis's class.
    pub high_speed_kmh: f64,
    /// Brake line pressure that makes a braking zone [bar].
    pub brake_on_bar: f64,
    /// Without a brake channel: deceleration that makes a braking zone [g] (negative).
    pub brake_ax_g: f64,
    /// Shortest braking zone kept [s].
    pub min_brake_s: f64,
    /// Width of the centred moving average applied to ay before thresholding [s].
    pub smooth_s: f64,
}

impl Default for SegmentOptions {
    fn default() -> Self {
        SegmentOptions {
            corner_on_g: 0.5,
            corner_off_g: 0.3,
            min_lobe_s: 0.3,
            merge_gap_s: 1.0,
            weave_min_lobes: 4,
            high_speed_kmh: 160.0,
            brake_on_bar: 5.0,
            brake_ax_g: -0.5,
            min_brake_s: 0.2,
            smooth_s: 0.2,
        }
    }
}

/// Which way the car turns (ISO 8855: ay > 0 is a left turn).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    Left,
    Right,
}

impl Direction {
    fn of(ay: f64) -> Direction {
        if ay >= 0.0 {
            Direction::Left
        } else {
            Direction::Right
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Direction::Left => "left",
            Direction::Right => "right",
        }
    }
}

/// What a segment is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    HighSpeedCorner,
    LowSpeedCorner,
    /// Two or three alternating lobes (left-right, right-left-right…).
    Chicane,
    /// Many alternating lobes (slalom, tyre-warming weave).
    Weave,
    Braking,
    Straight,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::HighSpeedCorner => "high-speed corner",
            Kind::LowSpeedCorner => "low-speed corner",
            Kind::Chicane => "chicane",
            Kind::Weave => "weave",
            Kind::Braking => "braking",
            Kind::Straight => "straight",
        }
    }
    pub fn is_cornering(self) -> bool {
        matches!(
            self,
            Kind::HighSpeedCorner | Kind::LowSpeedCorner | Kind::Chicane | Kind::Weave
        )
    }
}

/// One segment: samples `first..=last` of the session.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// 1-based number in session order (as on the track map).
    pub number: usize,
    pub kind: Kind,
    pub first: usize,
    pub last: usize,
    pub start_s: f64,
    pub end_s: f64,
    pub mean_speed_kmh: f64,
    pub min_speed_kmh: f64,
    pub peak_abs_ay_g: f64,
    /// Median of V²/|ay| over the samples with |ay| above the corner-off threshold [m]; `None`
    /// on a straight or a braking zone.
    pub radius_m: Option<f64>,
    /// Direction of a corner; of the first lobe of a chicane or weave; `None` off corners.
    pub direction: Option<Direction>,
    /// Lobes (for chicanes and weaves: direction changes + 1); 0 off corners.
    pub lobes: usize,
}

/// Why a session cannot be segmented.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SegmentError {
    #[error("segmenting needs 't', 'speed' and 'ay' or 'yaw_rate'; the session has: {0}")]
    Missing(String),
}

fn moving_average(y: &[f64], half: usize) -> Vec<f64> {
    let mut prefix = Vec::with_capacity(y.len() + 1);
    prefix.push(0.0);
    for v in y {
        prefix.push(prefix.last().unwrap() + v);
    }
    (0..y.len())
        .map(|i| {
            let a = i.saturating_sub(half);
            let b = (i + half + 1).min(y.len());
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

/// Lateral acceleration [g]: the `ay` channel, or yaw rate × speed / g.
pub fn lateral_g(ch: &Channels) -> Option<Vec<f64>> {
    if let Some(ay) = ch.column("ay") {
        return Some(ay.to_vec());
    }
    let r = ch.column("yaw_rate")?;
    let v = ch.column("speed")?;
    Some(
        r.iter()
            .zip(v)
            .map(|(r, v)| r.to_radians() * v / 3.6 / G0)
            .collect(),
    )
}

/// Intervals (first, last) where `on` holds for at least `min_len` samples.
fn runs(on: impl Iterator<Item = bool>, min_len: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    let mut n = 0;
    for (i, b) in on.enumerate() {
        n = i + 1;
        match (b, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                if i - s >= min_len {
                    out.push((s, i - 1));
                }
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        if n - s >= min_len {
            out.push((s, n - 1));
        }
    }
    out
}

/// Split `ch` (regular grid) into segments that cover it in order.
pub fn segment(ch: &Channels, o: &SegmentOptions) -> Result<Vec<Segment>, SegmentError> {
    let missing = || SegmentError::Missing(ch.names().join(", "));
    let t = ch.column("t").ok_or_else(missing)?;
    let v = ch.column("speed").ok_or_else(missing)?;
    let ay = lateral_g(ch).ok_or_else(missing)?;
    let n = t.len();
    if n < 2 {
        return Ok(Vec::new());
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    let samples = |s: f64| (s / dt).round().max(1.0) as usize;
    let ay_f = moving_average(&ay, samples(o.smooth_s) / 2);

    // Lobes with hysteresis, each with its direction.
    let mut lobes: Vec<(usize, usize, Direction)> = Vec::new();
    let mut start: Option<usize> = None;
    for i in 0..=n {
        let a = if i < n { ay_f[i].abs() } else { 0.0 };
        match start {
            None if i < n && a > o.corner_on_g => {
                // Back to where |ay| rose through the off threshold (the lobe's true start).
                let mut s = i;
                while s > 0
                    && ay_f[s - 1].abs() > o.corner_off_g
                    && lobes.last().is_none_or(|l| s - 1 > l.1)
                {
                    s -= 1;
                }
                start = Some(s);
            }
            Some(s) if a < o.corner_off_g || i == n => {
                let e = i - 1;
                if e + 1 - s >= samples(o.min_lobe_s) {
                    let mean = ay_f[s..=e].iter().sum::<f64>() / (e + 1 - s) as f64;
                    lobes.push((s, e, Direction::of(mean)));
                }
                start = None;
            }
            _ => {}
        }
    }
    // Groups of lobes closer than merge_gap; lobes of one direction in a row merge.
    let gap = samples(o.merge_gap_s);
    let mut groups: Vec<Vec<(usize, usize, Direction)>> = Vec::new();
    for l in lobes {
        match groups.last_mut() {
            Some(g) if l.0 - g.last().unwrap().1 <= gap => {
                let last = g.last_mut().unwrap();
                if last.2 == l.2 {
                    last.1 = l.1;
                } else {
                    g.push(l);
                }
            }
            _ => groups.push(vec![l]),
        }
    }

    let mut spans: Vec<(usize, usize, Kind, Option<Direction>, usize)> = Vec::new();
    for g in &groups {
        let (s, e) = (g[0].0, g.last().unwrap().1);
        let kind = match g.len() {
            1 => {
                let vmin = v[s..=e].iter().cloned().fold(f64::INFINITY, f64::min);
                if vmin >= o.high_speed_kmh {
                    Kind::HighSpeedCorner
                } else {
                    Kind::LowSpeedCorner
                }
            }
            k if k >= o.weave_min_lobes => Kind::Weave,
            _ => Kind::Chicane,
        };
        spans.push((s, e, kind, Some(g[0].2), g.len()));
    }

    // Between cornering spans: braking zones, then straights.
    let braking: Vec<bool> = match ch.column("brake_pressure") {
        Some(p) => p.iter().map(|p| *p > o.brake_on_bar).collect(),
        None => match ch.column("ax") {
            Some(ax) => ax.iter().map(|a| *a < o.brake_ax_g).collect(),
            None => vec![false; n],
        },
    };
    let mut all: Vec<(usize, usize, Kind, Option<Direction>, usize)> = Vec::new();
    let mut cursor = 0;
    let fill = |from: usize, to_excl: usize, all: &mut Vec<_>| {
        if from >= to_excl {
            return;
        }
        let mut c = from;
        for (bs, be) in runs(
            braking[from..to_excl].iter().copied(),
            samples(o.min_brake_s),
        ) {
            let (bs, be) = (bs + from, be + from);
            if bs > c {
                all.push((c, bs - 1, Kind::Straight, None, 0));
            }
            all.push((bs, be, Kind::Braking, None, 0));
            c = be + 1;
        }
        if c < to_excl {
            all.push((c, to_excl - 1, Kind::Straight, None, 0));
        }
    };
    for sp in spans {
        fill(cursor, sp.0, &mut all);
        all.push(sp);
        cursor = sp.1 + 1;
    }
    fill(cursor, n, &mut all);

    Ok(all
        .into_iter()
        .enumerate()
        .map(|(k, (s, e, kind, direction, lobes))| {
            let m = (e + 1 - s) as f64;
            let mut radii: Vec<f64> = (s..=e)
                .filter(|&i| ay[i].abs() > o.corner_off_g)
                .map(|i| (v[i] / 3.6).powi(2) / (ay[i].abs() * G0))
                .collect();
            let radius_m = if kind.is_cornering() && !radii.is_empty() {
                let mid = radii.len() / 2;
                Some(*radii.select_nth_unstable_by(mid, f64::total_cmp).1)
            } else {
                None
            };
            Segment {
                number: k + 1,
                kind,
                first: s,
                last: e,
                start_s: t[s],
                end_s: t[e],
                mean_speed_kmh: v[s..=e].iter().sum::<f64>() / m,
                min_speed_kmh: v[s..=e].iter().cloned().fold(f64::INFINITY, f64::min),
                peak_abs_ay_g: ay[s..=e].iter().fold(0.0, |a: f64, b| a.max(b.abs())),
                radius_m,
                direction,
                lobes,
            }
        })
        .collect())
}
