//! Blend maps: over every overlap pixel the projectors' weights sum to one, after encoding.

mod common;

use rigsim_render::blend::{self, decode, encode};
use rigsim_render::warp::ScreenPoints;
use rigsim_render::Room;

struct Maps {
    points: Vec<ScreenPoints>,
    linear: Vec<Vec<f64>>,
}

fn maps(room: &Room) -> Maps {
    let points: Vec<_> = (0..room.projectors.len())
        .map(|k| ScreenPoints::trace(room, k))
        .collect();
    let linear = (0..room.projectors.len())
        .map(|k| blend::linear_weights(room, k, &points[k]))
        .collect();
    Maps { points, linear }
}

/// Projector `m`'s value at continuous pixel coordinates (x, y): bilinear between its four
/// nearest pixel centres. `None` when one of them is off the screen: along the screen's top
/// and bottom edges and the arc's ends a pixel straddles the edge, it is dark (alpha 0) though
/// part of its footprint lies on the screen, and interpolating across it says nothing about
/// the blend.
fn interpolate(room: &Room, maps: &Maps, values: &[f64], m: usize, x: f64, y: f64) -> Option<f64> {
    let p = &room.projectors[m];
    let (fx, fy) = (x - 0.5, y - 0.5);
    let i0 = fx.floor().clamp(0.0, f64::from(p.width - 2)) as u32;
    let j0 = fy.floor().clamp(0.0, f64::from(p.height - 2)) as u32;
    let (tx, ty) = (
        (fx - f64::from(i0)).clamp(0.0, 1.0),
        (fy - f64::from(j0)).clamp(0.0, 1.0),
    );
    let mut sum = 0.0;
    for (di, dj, w) in [
        (0, 0, (1.0 - tx) * (1.0 - ty)),
        (1, 0, tx * (1.0 - ty)),
        (0, 1, (1.0 - tx) * ty),
        (1, 1, tx * ty),
    ] {
        let (i, j) = (i0 + di, j0 + dj);
        maps.points[m].at(i, j)?;
        sum += w * values[(j * p.width + i) as usize];
    }
    Some(sum)
}

/// Over every pixel of every projector whose screen point another projector also lights:
/// (number of such pixels, number of them next to the screen's edge in another projector,
/// largest |own + others − 1| over the rest), others looked up by inverse mapping (the screen
/// point projected into their pixels) and interpolated.
fn worst_sum(room: &Room, maps: &Maps, values: &[Vec<f64>]) -> (usize, usize, f64) {
    let (mut n, mut edge, mut worst) = (0, 0, 0.0f64);
    for (k, pts) in maps.points.iter().enumerate() {
        for j in 0..pts.height {
            for i in 0..pts.width {
                let Some(p) = pts.at(i, j) else { continue };
                let cov = room.covering(&p);
                if cov.len() < 2 {
                    continue;
                }
                n += 1;
                let mut s = Some(values[k][(j * pts.width + i) as usize]);
                for (m, x, y) in cov {
                    if m != k {
                        s = s.and_then(|s| Some(s + interpolate(room, maps, &values[m], m, x, y)?));
                    }
                }
                match s {
                    Some(s) => worst = worst.max((s - 1.0).abs()),
                    None => edge += 1,
                }
            }
        }
    }
    (n, edge, worst)
}

fn decoded(room: &Room, maps: &Maps) -> Vec<Vec<f64>> {
    let (g, b) = (room.blend.gamma, room.blend.bit_depth);
    maps.linear
        .iter()
        .map(|v| v.iter().map(|&a| decode(encode(a, g, b), g, b)).collect())
        .collect()
}

#[test]
fn weights_sum_to_one_over_every_overlap_pixel() {
    let room = common::room();
    assert_eq!(room.blend.bit_depth, 16);
    let m = maps(&room);
    let (n, edge, lin) = worst_sum(&room, &m, &m.linear);
    // Two 5° overlaps of ~128 columns by ~800 rows, seen from both sides: ~4·10⁵ pixels; the
    // ones next to the screen's top or bottom edge in the other projector are about one row
    // in 730 per image.
    assert!(n > 300_000, "{n}");
    assert!(edge < n / 200, "{edge} of {n}");
    // Linear light: exact but for the bilinear look-up of a smooth ramp (curvature · px² / 8).
    assert!(lin < 0.05 / 255.0, "linear: {}/255", lin * 255.0);
    // Encoded with gamma 2.2 at 16 bits and decoded again: within ±1/255 (issue 20).
    let (_, _, enc) = worst_sum(&room, &m, &decoded(&room, &m));
    println!("overlap pixels {n} ({edge} at the screen's edge, not checked); worst |sum − 1|: linear {:.4}/255, 16-bit {:.4}/255", lin * 255.0, enc * 255.0);
    assert!(enc <= 1.0 / 255.0, "encoded: {}/255", enc * 255.0);
}

#[test]
fn eight_bit_maps_miss_by_at_most_the_quantisation_bound() {
    // At 8 bits a code step is γ·(c/255)^(γ−1)/255 of linear light: each map's rounding error
    // is at most half of that, ½·γ·α^((γ−1)/γ)/255. With α_A + α_B = 1 the sum of the two
    // bounds peaks at α = ½: γ·0.5^((γ−1)/γ)/255 = 2.2·0.5^0.5455/255 = 1.51/255. So ±1/255
    // cannot be promised at 8 bits (why the room file uses 16); the worst is within the bound.
    let mut room = common::room();
    room.blend.bit_depth = 8;
    let m = maps(&room);
    let (_, _, enc) = worst_sum(&room, &m, &decoded(&room, &m));
    let bound = 2.2 * 0.5f64.powf(1.2 / 2.2) / 255.0 + 0.05 / 255.0;
    println!(
        "8-bit worst |sum − 1|: {:.4}/255 (bound {:.4}/255)",
        enc * 255.0,
        bound * 255.0
    );
    assert!(enc <= bound, "{}/255", enc * 255.0);
}

#[test]
fn weights_are_one_alone_zero_off_screen_and_fade_at_the_edges() {
    let room = common::room();
    let m = maps(&room);
    let k = common::index(&room, "centre");
    let pts = &m.points[k];
    for j in 0..pts.height {
        for i in 0..pts.width {
            let a = m.linear[k][(j * pts.width + i) as usize];
            match pts.at(i, j) {
                None => assert_eq!(a, 0.0),
                Some(p) if room.covering(&p).len() == 1 => assert_eq!(a, 1.0),
                Some(_) => assert!(a > 0.0 && a < 1.0),
            }
        }
    }
    // The outermost column's centre is 0.5 px from the edge, 0.5/128 of the ramp: smoothstep
    // gives 3·(1/256)² − 2·(1/256)³ = 4.6e-5 of raw weight, and the neighbour's is ~1 there.
    let a = m.linear[k][(400 * pts.width) as usize];
    assert!(a > 0.0 && a < 1e-4, "{a}");
    // Half-way through the overlap (eye azimuth 22.5°, by symmetry of the two images) both
    // give one half.
    let p = room.field_point(22.5f64.to_radians(), 0.68).unwrap();
    let cov = room.covering(&p);
    assert_eq!(cov.len(), 2);
    for (mm, x, y) in cov {
        let v = interpolate(&room, &m, &m.linear[mm], mm, x, y).unwrap();
        assert!((v - 0.5).abs() < 1e-3, "{}: {v}", room.projectors[mm].name);
    }
}

#[test]
fn black_level_lift_evens_the_black() {
    // With lift, every screen point's black is the overlaps' black: each lighting projector's
    // own black b plus its lift adds up to n_max · b = 2b.
    let mut room = common::room();
    room.blend.black_level_lift = true;
    let m = maps(&room);
    let b = room.blend.black_level_fraction;
    let counts: Vec<Vec<u8>> = m
        .points
        .iter()
        .map(|p| blend::coverage_counts(&room, p))
        .collect();
    let lifts: Vec<Vec<f64>> = (0..3)
        .map(|k| blend::black_lift(&room, &m.linear[k], &counts[k], 2))
        .collect();
    for (k, pts) in m.points.iter().enumerate() {
        for j in (0..pts.height).step_by(7) {
            for i in (0..pts.width).step_by(7) {
                let Some(p) = pts.at(i, j) else { continue };
                let cov = room.covering(&p);
                let mut black = Some(0.0);
                for (mm, x, y) in &cov {
                    let lift = if *mm == k {
                        Some(lifts[k][(j * pts.width + i) as usize])
                    } else {
                        interpolate(&room, &m, &lifts[*mm], *mm, *x, *y)
                    };
                    black = black.zip(lift).map(|(s, l)| s + b + l);
                }
                // Next to the screen's edge in another projector: see `interpolate`.
                let Some(black) = black else { continue };
                assert!((black - 2.0 * b).abs() < 1e-9, "{k} ({i}, {j}): {black}");
            }
        }
    }
}
