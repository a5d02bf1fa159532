//! Issue 18 §2: segments and the track map from hand-made signals with known answers.

use rigsim_gap::segment::{segment, Direction, Kind, SegmentOptions};
use rigsim_gap::track_map::reconstruct;
use rigsim_physics::channels::Channels;
use std::f64::consts::PI;

const G: f64 = 9.80665;
const RATE: f64 = 100.0;

/// A session at 100 Hz from functions of time: speed [km/h], ay [g], brake [bar].
fn session(
    seconds: f64,
    speed: impl Fn(f64) -> f64,
    ay: impl Fn(f64) -> f64,
    brake: impl Fn(f64) -> f64,
) -> Channels {
    let mut c = Channels::new(&[
        ("t", "s"),
        ("speed", "km/h"),
        ("ay", "g"),
        ("brake_pressure", "bar"),
    ]);
    let n = (seconds * RATE) as usize;
    for k in 0..=n {
        let t = k as f64 / RATE;
        c.push_row(&[t, speed(t), ay(t), brake(t)]);
    }
    c
}

/// 0 before `a`, 1 after `b`, a cosine ramp between.
fn ramp(t: f64, a: f64, b: f64) -> f64 {
    if t <= a {
        0.0
    } else if t >= b {
        1.0
    } else {
        0.5 - 0.5 * (PI * (t - a) / (b - a)).cos()
    }
}

fn kinds(s: &[rigsim_gap::segment::Segment]) -> Vec<Kind> {
    s.iter().map(|s| s.kind).collect()
}

#[test]
fn a_constant_radius_corner_gives_its_radius() {
    // 100 km/h on R = 80 m: ay = V²/R = 27.78² / 80 = 9.645 m/s² = 0.9835 g (hand calculation).
    let (v, r) = (100.0, 80.0);
    let ay0 = (v / 3.6f64).powi(2) / r / G;
    let c = session(
        16.0,
        |_| v,
        |t| ay0 * (ramp(t, 2.0, 2.5) - ramp(t, 12.0, 12.5)),
        |_| 0.0,
    );
    let s = segment(&c, &SegmentOptions::default()).unwrap();
    assert_eq!(
        kinds(&s),
        vec![Kind::Straight, Kind::LowSpeedCorner, Kind::Straight]
    );
    let corner = &s[1];
    let radius = corner.radius_m.unwrap();
    assert!((radius - r).abs() < 0.01 * r, "radius {radius}");
    assert_eq!(corner.direction, Some(Direction::Left));
    assert!((corner.peak_abs_ay_g - ay0).abs() < 1e-9);
    assert!((corner.mean_speed_kmh - v).abs() < 1e-9);
    // The corner spans the time |ay| > 0.3 g: from the ramp-in to the ramp-out (±0.25 s).
    assert!(
        (corner.start_s - 2.2).abs() < 0.15 && (corner.end_s - 12.3).abs() < 0.15,
        "{corner:?}"
    );
    // Segments cover the session in order, numbered 1, 2, 3.
    assert_eq!((s[0].first, s[2].last), (0, c.len() - 1));
    assert!(s.windows(2).all(|w| w[1].first == w[0].last + 1));
    assert_eq!(
        s.iter().map(|s| s.number).collect::<Vec<_>>(),
        vec![1, 2, 3]
    );
}

#[test]
fn high_and_low_speed_follow_the_configurable_split() {
    // A right-hander at 220 km/h: high-speed by the default 160 km/h split, low-speed at 230.
    let c = session(
        10.0,
        |_| 220.0,
        |t| -2.0 * (ramp(t, 2.0, 3.0) - ramp(t, 7.0, 8.0)),
        |_| 0.0,
    );
    let s = segment(&c, &SegmentOptions::default()).unwrap();
    assert_eq!(
        kinds(&s),
        vec![Kind::Straight, Kind::HighSpeedCorner, Kind::Straight]
    );
    assert_eq!(s[1].direction, Some(Direction::Right));
    let o = SegmentOptions {
        high_speed_kmh: 230.0,
        ..SegmentOptions::default()
    };
    assert_eq!(segment(&c, &o).unwrap()[1].kind, Kind::LowSpeedCorner);
}

#[test]
fn a_weave_is_classified_as_such() {
    // 1.2 g, 0.5 Hz sine for 10 s at 210 km/h (the thesis's weave speed, §6.2): 10 lobes.
    let c = session(
        14.0,
        |_| 210.0,
        |t| {
            if (2.0..12.0).contains(&t) {
                1.2 * (PI * (t - 2.0)).sin()
            } else {
                0.0
            }
        },
        |_| 0.0,
    );
    let s = segment(&c, &SegmentOptions::default()).unwrap();
    assert_eq!(kinds(&s), vec![Kind::Straight, Kind::Weave, Kind::Straight]);
    assert_eq!(s[1].lobes, 10);
    assert_eq!(s[1].direction, Some(Direction::Left), "first lobe left");
}

#[test]
fn a_left_right_pair_is_a_chicane() {
    let lobe = |t: f64, a: f64| {
        if (a..a + 1.5).contains(&t) {
            (PI * (t - a) / 1.5).sin()
        } else {
            0.0
        }
    };
    let c = session(
        10.0,
        |_| 120.0,
        |t| 1.5 * (lobe(t, 3.0) - lobe(t, 4.6)),
        |_| 0.0,
    );
    let s = segment(&c, &SegmentOptions::default()).unwrap();
    assert_eq!(
        kinds(&s),
        vec![Kind::Straight, Kind::Chicane, Kind::Straight]
    );
    assert_eq!((s[1].lobes, s[1].direction), (2, Some(Direction::Left)));
}

#[test]
fn hysteresis_keeps_one_corner_through_a_dip_and_drops_short_spikes() {
    // 0.55 g ± 0.15 g at 3 Hz: dips to 0.40 g (< on 0.5, > off 0.3) stay one corner.
    let c = session(
        10.0,
        |_| 100.0,
        |t| {
            let corner = if (2.0..7.0).contains(&t) {
                0.55 + 0.15 * (6.0 * PI * t).sin()
            } else {
                0.0
            };
            let spike = if (8.0..8.1).contains(&t) { 1.0 } else { 0.0 }; // 0.1 s: below the minimum
            corner + spike
        },
        |_| 0.0,
    );
    let o = SegmentOptions {
        smooth_s: 0.01, // no smoothing: the hysteresis alone must hold
        ..SegmentOptions::default()
    };
    let s = segment(&c, &o).unwrap();
    assert_eq!(
        kinds(&s),
        vec![Kind::Straight, Kind::LowSpeedCorner, Kind::Straight]
    );
}

#[test]
fn braking_zones_lie_between_straights_and_corners() {
    // Straight at 200 km/h, 50 bar for 2 s (6–8 s), then a 90 km/h corner (8.5–12.5 s).
    let c = session(
        16.0,
        |t| 200.0 - 110.0 * ramp(t, 6.0, 8.0),
        |t| 1.2 * (ramp(t, 8.0, 8.5) - ramp(t, 12.5, 13.0)),
        |t| if (6.0..8.0).contains(&t) { 50.0 } else { 0.0 },
    );
    let s = segment(&c, &SegmentOptions::default()).unwrap();
    assert_eq!(
        kinds(&s),
        vec![
            Kind::Straight,
            Kind::Braking,
            Kind::Straight,
            Kind::LowSpeedCorner,
            Kind::Straight
        ]
    );
    assert!(
        (s[1].start_s - 6.0).abs() < 0.02 && (s[1].end_s - 7.99).abs() < 0.02,
        "{:?}",
        s[1]
    );
    assert!(s[1].radius_m.is_none() && s[1].direction.is_none());
}

/// A circle: V = 20 m/s, R = 50 m, yaw rate V/R; one lap takes 2πR/V = 15.708 s.
fn circle(with_yaw: bool) -> Channels {
    let (v, r) = (20.0, 50.0);
    let lap = 2.0 * PI * r / v;
    let names: &[(&str, &str)] = if with_yaw {
        &[("t", "s"), ("speed", "km/h"), ("yaw_rate", "deg/s")]
    } else {
        &[("t", "s"), ("speed", "km/h"), ("ay", "g")]
    };
    let mut c = Channels::new(names);
    let n = (lap * RATE).round() as usize;
    for k in 0..=n {
        let t = k as f64 * lap / n as f64;
        let turn = if with_yaw {
            (v / r).to_degrees()
        } else {
            v * v / r / G
        };
        c.push_row(&[t, v * 3.6, turn]);
    }
    c
}

#[test]
fn the_map_of_a_circle_closes_and_has_its_radius() {
    for with_yaw in [true, false] {
        let m = reconstruct(&circle(with_yaw)).unwrap();
        assert_eq!(m.from, if with_yaw { "yaw_rate" } else { "ay/V" });
        // Trapezoidal rule on a 100 Hz grid: the chord error is ~(V dt)²/R ≈ 1e-4 m per step.
        assert!(m.closure_m() < 0.05, "closure {} m", m.closure_m());
        let length = m.length_m();
        assert!((length - 2.0 * PI * 50.0).abs() < 0.05, "length {length}");
        assert!((m.heading.last().unwrap() - 2.0 * PI).abs() < 1e-9);
        // Left turn from the origin heading +x: the centre is at (0, R); every point is R from it.
        for (x, y) in m.x.iter().zip(&m.y) {
            assert!((x.hypot(y - 50.0) - 50.0).abs() < 0.05, "({x}, {y})");
        }
    }
}

#[test]
fn segment_numbers_are_placed_on_the_map() {
    let c = circle(false);
    let s = segment(&c, &SegmentOptions::default()).unwrap();
    // 20 m/s on 50 m: 0.8157 g, one left corner over the whole lap.
    assert_eq!(kinds(&s), vec![Kind::LowSpeedCorner]);
    let m = reconstruct(&c).unwrap();
    let labels = m.labels(&s);
    // The middle of the lap is the far side of the circle: (0, 2R).
    assert_eq!(labels.len(), 1);
    assert!(
        (labels[0].1).abs() < 0.5 && (labels[0].2 - 100.0).abs() < 0.5,
        "{labels:?}"
    );
}
