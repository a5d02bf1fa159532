//! The world the car drives in, built from the track file, in the track's world frame (x east,
//! y north, z up, m: the frame of `VehicleState::position_m`).
//!
//! Simple and correct rather than pretty: the road ribbon with its width, elevation and banking
//! (the surface `rigsim_track::Track::road_at` gives the physics, without the millimetres of
//! roughness), white edge lines, red/white kerbs where the file puts them, the start line, distance
//! boards before each braking zone, grass verges and embankments down to a large ground plane
//! whose far edge makes the horizon. The sky is the renderer's clear colour, [`SKY_LINEAR`].

use nalgebra::{Point3, Vector3};
use rigsim_track::Track;

use super::build::face;
use super::mesh::Mesh;

/// The sky, linear RGB: the renderer's clear colour (a pale blue, sRGB about 150, 190, 235).
pub const SKY_LINEAR: [f32; 3] = [0.30, 0.51, 0.83];
/// Asphalt, linear RGB (sRGB about 60).
pub const ASPHALT_LINEAR: [f32; 3] = [0.045, 0.045, 0.05];
/// Painted white: edge lines, start line, kerb stripes, boards.
pub const WHITE_LINEAR: [f32; 3] = [0.80, 0.80, 0.80];
/// Kerb red.
pub const KERB_RED_LINEAR: [f32; 3] = [0.60, 0.02, 0.02];
/// The board's black bars.
pub const BLACK_LINEAR: [f32; 3] = [0.01, 0.01, 0.01];
/// Grass, two shades alternating every [`STRIPE_M`] along the verge (a motion cue).
pub const GRASS_LINEAR: [[f32; 3]; 2] = [[0.04, 0.12, 0.025], [0.055, 0.15, 0.032]];
/// The ground plane's tiles, two grey-greens in a checkerboard of [`GROUND_TILE_M`].
pub const GROUND_LINEAR: [[f32; 3]; 2] = [[0.07, 0.10, 0.05], [0.085, 0.115, 0.06]];

/// Longest step along the track between cross-sections (m).
const MAX_STEP_M: f64 = 2.0;
/// Heading change per step where the track curves (rad): 1°, so a R 30 m hairpin is drawn in
/// 0.52 m steps and its chords stay within R(1 − cos 0.5°) = 1 mm of the arc.
const MAX_TURN_PER_STEP_RAD: f64 = 0.0175;
/// Shortest step (m).
const MIN_STEP_M: f64 = 0.25;
/// Kerb stripes and verge shading alternate every this much lap distance (m; assumed: real
/// kerb stripes are about 1 m).
const STRIPE_M: f64 = 1.0;
/// The start line's length along the track from s = 0 forward (m; assumed: a 0.6 m band).
const START_LINE_M: f64 = 0.6;
/// White edge lines, inside the asphalt edge (m; assumed: 0.15 m, a usual circuit line).
const EDGE_LINE_M: f64 = 0.15;
/// The flat grass verge outside the road or kerb (m), and how far below the road edge it lies
/// (m): a few centimetres, so verge and kerb do not fight for depth.
const VERGE_M: f64 = 6.0;
const VERGE_DROP_M: f64 = 0.03;
/// The embankment from the verge down to the ground plane: this long horizontally plus
/// `EMBANKMENT_PER_M` per metre of height (m).
const EMBANKMENT_M: f64 = 10.0;
const EMBANKMENT_PER_M: f64 = 2.0;
/// The ground plane lies this far below the lowest road edge (m) and reaches this far beyond
/// the track on every side (m): from an eye 0.7 m up its edge is then 0.008° below the true
/// horizon (atan(0.7 / 5000)). The renderer's far plane must reach it (≥ 8 km).
const GROUND_BELOW_M: f64 = 0.2;
const GROUND_MARGIN_M: f64 = 5000.0;
const GROUND_TILE_M: f64 = 100.0;

/// A corner needing braking: radius below this (m; assumed: at the F312's ~2 g of grip a 150 m
/// radius is taken at about 190 km/h, below the ~230 km/h it reaches on a straight of 400 m and
/// more, so every tighter corner after a straight is braked for).
pub const BRAKING_RADIUS_M: f64 = 150.0;
/// A braking zone needs at least this much lap distance before it with radius above
/// [`BRAKING_RADIUS_M`] (m): the second and third parts of a chicane get no boards.
pub const APPROACH_MIN_M: f64 = 100.0;
/// Distances of the boards before the corner's entry (m), nearest last; a board is placed
/// only where the approach is at least that long.
pub const BOARD_DISTANCES_M: [f64; 3] = [300.0, 200.0, 100.0];
/// Boards stand this far outside the road edge on the corner's outside (m), their face
/// `BOARD_WIDTH_M` wide from `BOARD_BOTTOM_M` to `BOARD_TOP_M` above the road (assumed sizes).
const BOARD_OFFSET_M: f64 = 3.0;
const BOARD_WIDTH_M: f64 = 1.0;
const BOARD_BOTTOM_M: f64 = 0.5;
const BOARD_TOP_M: f64 = 1.7;
const BOARD_POST_M: f64 = 0.1;

/// A braking zone: where a corner tighter than [`BRAKING_RADIUS_M`] begins after an approach
/// of at least [`APPROACH_MIN_M`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrakingZone {
    /// Lap distance where the radius first drops below `BRAKING_RADIUS_M` (m).
    pub entry_s_m: f64,
    /// Length of the approach before it with larger radii (m).
    pub approach_m: f64,
    /// The corner turns left (curvature > 0).
    pub left: bool,
}

/// The whole world, world frame.
pub fn world(track: &Track) -> Mesh {
    let samples = sample_s(track);
    let sections: Vec<Section> = samples.iter().map(|&s| Section::at(track, s)).collect();
    let z_ground = sections
        .iter()
        .map(|c| c.left.edge_z.min(c.right.edge_z))
        .fold(f64::INFINITY, f64::min)
        - GROUND_BELOW_M;
    let mut m = Mesh::default();
    road(&mut m, &sections);
    for side in [Side::Left, Side::Right] {
        roadside(&mut m, &sections, side, z_ground);
    }
    for zone in braking_zones(track) {
        for d in BOARD_DISTANCES_M {
            if d <= zone.approach_m {
                board(&mut m, track, zone.entry_s_m - d, zone.left, d);
            }
        }
    }
    ground(&mut m, &sections, z_ground);
    m
}

/// The braking zones of a track, in lap-distance order, found from its curvature.
pub fn braking_zones(track: &Track) -> Vec<BrakingZone> {
    let len = track.length_m();
    let step = 0.5;
    let n = (len / step).ceil() as usize;
    let tight = |s: f64| track.curvature_at(track.wrap_s(s)).abs() * BRAKING_RADIUS_M > 1.0;
    let mut zones = Vec::new();
    for i in 0..n {
        let s = i as f64 * step;
        let open_start = !track.is_closed() && i == 0;
        if open_start || !tight(s) || tight(s - step) {
            continue;
        }
        // An entry: the approach runs back to the previous tight stretch (or the strip's start).
        let mut approach = step;
        while approach < len && !tight(s - approach - step) {
            if !track.is_closed() && s - approach - step < 0.0 {
                break;
            }
            approach += step;
        }
        if approach >= APPROACH_MIN_M {
            zones.push(BrakingZone {
                entry_s_m: s,
                approach_m: approach,
                left: track.curvature_at(s) > 0.0,
            });
        }
    }
    zones
}

/// Lap distances of the cross-sections: steps of at most `MAX_STEP_M` and 1° of heading, plus
/// every kerb stripe boundary and the start line's edges, so that every strip between two
/// sections is wholly inside or outside each coloured band.
fn sample_s(track: &Track) -> Vec<f64> {
    let len = track.length_m();
    let mut s = vec![0.0, START_LINE_M];
    let mut x = 0.0;
    while x < len {
        s.push(x);
        let k = track.curvature_at(x).abs();
        x += (MAX_TURN_PER_STEP_RAD / k.max(1e-9)).clamp(MIN_STEP_M, MAX_STEP_M);
    }
    for k in track.kerbs() {
        let (a, b) = (k.s_start_m, k.s_end_m);
        let b = if b < a { b + len } else { b };
        s.push(a);
        s.push(b);
        let mut t = (a / STRIPE_M).ceil() * STRIPE_M;
        while t < b {
            s.push(t);
            t += STRIPE_M;
        }
    }
    let mut s: Vec<f64> = s
        .into_iter()
        .map(|v| if v >= len { v - len } else { v })
        .filter(|v| (0.0..len).contains(v))
        .collect();
    s.sort_by(f64::total_cmp);
    s.dedup_by(|a, b| (*a - *b).abs() < 0.02);
    // The last section closes the loop (s = length is s = 0) or ends the strip.
    s.push(len);
    s
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Left,
    Right,
}

impl Side {
    fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// One side of a cross-section.
#[derive(Debug, Clone, Copy)]
struct Edge {
    /// Road surface height at the asphalt edge (m).
    edge_z: f64,
    /// The kerb there: (width m, height m), if any.
    kerb: Option<(f64, f64)>,
    /// How far out the roadside may reach before it would cross the centre of curvature (m).
    reach_m: f64,
}

/// A cross-section of the road at one lap distance.
#[derive(Debug, Clone, Copy)]
struct Section {
    s_m: f64,
    half_width_m: f64,
    left: Edge,
    right: Edge,
    /// For the surface points: centreline elevation (m) and tan(bank).
    z_m: f64,
    tan_bank: f64,
    /// Centreline point (x, y) and the unit normal to the left (x, y).
    centre: (f64, f64),
    normal: (f64, f64),
}

impl Section {
    fn at(track: &Track, s: f64) -> Section {
        let (x, y, heading) = track.point_at(s, 0.0);
        let half = 0.5 * track.width_at(s);
        let z = track.elevation_at(s);
        let tb = track.bank_at(s).tan();
        let k = track.curvature_at(s);
        let wrapped = track.wrap_s(s);
        let edge = |side: Side| {
            let kerb = track
                .kerbs()
                .iter()
                .find(|kb| {
                    kb.covers(wrapped)
                        && match side {
                            Side::Left => kb.left,
                            Side::Right => kb.right,
                        }
                })
                .map(|kb| (kb.width_m, kb.height_m));
            // Turning towards this side: the centre of curvature is 1/|κ| away.
            let reach = if k * side.sign() > 0.0 {
                0.9 / k.abs()
            } else {
                f64::INFINITY
            };
            Edge {
                edge_z: z + side.sign() * half * tb,
                kerb,
                reach_m: reach,
            }
        };
        Section {
            s_m: s,
            half_width_m: half,
            left: edge(Side::Left),
            right: edge(Side::Right),
            z_m: z,
            tan_bank: tb,
            centre: (x, y),
            normal: (-heading.sin(), heading.cos()),
        }
    }

    fn edge(&self, side: Side) -> &Edge {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }

    /// The point `d` m left of the centreline (horizontally), `dz` m above the banked road
    /// plane there.
    fn point(&self, d: f64, dz: f64) -> Point3<f64> {
        Point3::new(
            self.centre.0 + d * self.normal.0,
            self.centre.1 + d * self.normal.1,
            self.z_m + d * self.tan_bank + dz,
        )
    }

    /// The point `d` m left of the centreline at absolute height `z` (m).
    fn point_z(&self, d: f64, z: f64) -> Point3<f64> {
        Point3::new(
            self.centre.0 + d * self.normal.0,
            self.centre.1 + d * self.normal.1,
            z,
        )
    }
}

fn in_band(s: f64, len: f64) -> bool {
    (0.0..len).contains(&s)
}

fn stripe(s: f64) -> usize {
    (s / STRIPE_M).floor().rem_euclid(2.0) as usize
}

/// The asphalt between the edge lines, the two lines, the start line across the whole width.
fn road(m: &mut Mesh, sec: &[Section]) {
    let up = Vector3::z();
    for w in sec.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let mid = 0.5 * (a.s_m + b.s_m);
        let start = in_band(mid, START_LINE_M);
        // Offsets across the road, right to left: edge, line, line, edge; bands between them.
        let d = |s: &Section| {
            let h = s.half_width_m;
            [-h, -h + EDGE_LINE_M, h - EDGE_LINE_M, h]
        };
        let (da, db) = (d(a), d(b));
        for (k, colour) in [WHITE_LINEAR, ASPHALT_LINEAR, WHITE_LINEAR]
            .into_iter()
            .enumerate()
        {
            let colour = if start { WHITE_LINEAR } else { colour };
            face(
                m,
                &[
                    a.point(da[k], 0.0),
                    a.point(da[k + 1], 0.0),
                    b.point(db[k + 1], 0.0),
                    b.point(db[k], 0.0),
                ],
                &up,
                colour,
            );
        }
    }
}

/// Kerb (where the file has one), grass verge and embankment on one side.
fn roadside(m: &mut Mesh, sec: &[Section], side: Side, z_ground: f64) {
    let sg = side.sign();
    let up = Vector3::z();
    for w in sec.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let (ea, eb) = (a.edge(side), b.edge(side));
        let mid = 0.5 * (a.s_m + b.s_m);
        let out = |s: &Section| Vector3::new(sg * s.normal.0, sg * s.normal.1, 0.0);
        // The kerb lies on this strip only if both ends have it (a strip's colour is uniform).
        let kerb = ea.kerb.zip(eb.kerb);
        let (wa, wb) = match kerb {
            Some(((wa, _), (wb, _))) => (wa, wb),
            None => (0.0, 0.0),
        };
        if let Some(((_, ha), (_, hb))) = kerb {
            let colour = [KERB_RED_LINEAR, WHITE_LINEAR][stripe(mid)];
            let (ra, rb) = (sg * a.half_width_m, sg * b.half_width_m);
            let (oa, ob) = (sg * (a.half_width_m + wa), sg * (b.half_width_m + wb));
            // The sloped top, from the asphalt edge up to the kerb height.
            face(
                m,
                &[
                    a.point(ra, 0.0),
                    a.point(oa, ha),
                    b.point(ob, hb),
                    b.point(rb, 0.0),
                ],
                &up,
                colour,
            );
            // The step down on its outer side, to the verge.
            face(
                m,
                &[
                    a.point(oa, ha),
                    a.point(oa, -VERGE_DROP_M),
                    b.point(ob, -VERGE_DROP_M),
                    b.point(ob, hb),
                ],
                &(out(a) + out(b)),
                colour,
            );
        }
        // Verge: flat (level across, at the road edge's height less the drop).
        let start = |s: &Section, w: f64| s.half_width_m + w;
        let reach = |s: &Section, e: &Edge, w: f64| e.reach_m.max(start(s, w) + 0.5);
        let verge_end = |s: &Section, e: &Edge, w: f64| (start(s, w) + VERGE_M).min(reach(s, e, w));
        let grass = GRASS_LINEAR[stripe(mid)];
        let za = ea.edge_z - VERGE_DROP_M;
        let zb = eb.edge_z - VERGE_DROP_M;
        let (va, vb) = (verge_end(a, ea, wa), verge_end(b, eb, wb));
        face(
            m,
            &[
                a.point(sg * start(a, wa), -VERGE_DROP_M),
                a.point_z(sg * va, za),
                b.point_z(sg * vb, zb),
                b.point(sg * start(b, wb), -VERGE_DROP_M),
            ],
            &up,
            grass,
        );
        // Embankment down to the ground plane.
        let bank_end = |s: &Section, e: &Edge, v: f64, w: f64| {
            (v + EMBANKMENT_M + EMBANKMENT_PER_M * (e.edge_z - z_ground)).min(reach(s, e, w) + 0.5)
        };
        let (ga, gb) = (bank_end(a, ea, va, wa), bank_end(b, eb, vb, wb));
        face(
            m,
            &[
                a.point_z(sg * va, za),
                a.point_z(sg * ga, z_ground),
                b.point_z(sg * gb, z_ground),
                b.point_z(sg * vb, zb),
            ],
            &up,
            grass,
        );
    }
}

/// A distance board `metres` before a braking zone at lap distance `s`, on the corner's
/// outside (the right for a left-hander), facing the approaching car: white with one black bar
/// per 100 m (three at 300 m), grey at the back, on a post.
fn board(m: &mut Mesh, track: &Track, s: f64, corner_left: bool, metres: f64) {
    let s = if track.is_closed() {
        s.rem_euclid(track.length_m())
    } else if s < 0.0 {
        return;
    } else {
        s
    };
    let sec = Section::at(track, s);
    let sg = if corner_left { -1.0 } else { 1.0 };
    let d = sg * (sec.half_width_m + BOARD_OFFSET_M);
    // On the verge, which is level across at the road edge's height less its drop.
    let edge = if corner_left { &sec.right } else { &sec.left };
    let base = sec.point_z(d, edge.edge_z - VERGE_DROP_M);
    let (_, _, heading) = track.point_at(s, 0.0);
    let fwd = Vector3::new(heading.cos(), heading.sin(), 0.0);
    let across = Vector3::new(sec.normal.0, sec.normal.1, 0.0) * (0.5 * BOARD_WIDTH_M);
    let bars = (metres / 100.0).round().max(1.0) as usize;
    let n = 2 * bars + 1;
    let h = (BOARD_TOP_M - BOARD_BOTTOM_M) / n as f64;
    for k in 0..n {
        let (z0, z1) = (
            BOARD_BOTTOM_M + h * k as f64,
            BOARD_BOTTOM_M + h * (k + 1) as f64,
        );
        let p = |sgn: f64, z: f64| base + across * sgn + Vector3::z() * z;
        let colour = if k % 2 == 1 {
            BLACK_LINEAR
        } else {
            WHITE_LINEAR
        };
        let quad = [p(-1.0, z0), p(1.0, z0), p(1.0, z1), p(-1.0, z1)];
        face(m, &quad, &(-fwd), colour);
        face(m, &quad, &fwd, [0.2, 0.2, 0.2]);
    }
    // The post: a thin square column from the ground to the board.
    let r = BOARD_POST_M / 2.0;
    let side = across.normalize() * r;
    let front = fwd * r;
    for (o, n) in [(front, fwd), (-front, -fwd), (side, side), (-side, -side)] {
        let t = if n == fwd || n == -fwd { side } else { front };
        let q = [
            base + o - t,
            base + o + t,
            base + o + t + Vector3::z() * BOARD_BOTTOM_M,
            base + o - t + Vector3::z() * BOARD_BOTTOM_M,
        ];
        face(m, &q, &n, [0.2, 0.2, 0.2]);
    }
}

/// The ground plane: a checkerboard of `GROUND_TILE_M` tiles reaching `GROUND_MARGIN_M` beyond
/// the track's extent.
fn ground(m: &mut Mesh, sec: &[Section], z: f64) {
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for c in sec {
        x0 = x0.min(c.centre.0);
        y0 = y0.min(c.centre.1);
        x1 = x1.max(c.centre.0);
        y1 = y1.max(c.centre.1);
    }
    let snap_lo = |v: f64| ((v - GROUND_MARGIN_M) / GROUND_TILE_M).floor() as i64;
    let snap_hi = |v: f64| ((v + GROUND_MARGIN_M) / GROUND_TILE_M).ceil() as i64;
    let (i0, i1, j0, j1) = (snap_lo(x0), snap_hi(x1), snap_lo(y0), snap_hi(y1));
    let t = GROUND_TILE_M;
    for i in i0..i1 {
        for j in j0..j1 {
            let (x, y) = (i as f64 * t, j as f64 * t);
            let colour = GROUND_LINEAR[(i + j).rem_euclid(2) as usize];
            face(
                m,
                &[
                    Point3::new(x, y, z),
                    Point3::new(x + t, y, z),
                    Point3::new(x + t, y + t, z),
                    Point3::new(x, y + t, z),
                ],
                &Vector3::z(),
                colour,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn default_track() -> Track {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tracks/default.toml");
        Track::load(p).unwrap_or_else(|e| panic!("{e}"))
    }

    fn points(m: &Mesh, colour_is: impl Fn([f32; 3]) -> bool) -> Vec<Point3<f64>> {
        m.indices
            .iter()
            .map(|&i| &m.vertices[i as usize])
            .filter(|v| colour_is(v.colour))
            .map(|v| Point3::from(Vector3::from(v.position).cast::<f64>()))
            .collect()
    }

    /// Vertex colour `c` is `base` as lit by `build::lit` at some normal.
    fn shade_of(c: [f32; 3], base: [f32; 3]) -> bool {
        let k = c[0] / base[0];
        (0.5..=1.0001).contains(&k) && (0..3).all(|i| (c[i] - base[i] * k).abs() < 1e-6)
    }

    #[test]
    fn straight_flat_road_by_hand() {
        // Hand: a 100 m straight east from (0, 0), 10 m wide, at 2 m elevation, unbanked: the
        // asphalt lies at z = 2 with y in [−5, 5] (edge lines 0.15 m inside), x in [0, 100];
        // the start line is white over x ∈ [0, 0.6]; the ground is 0.2 m below, at z = 1.8.
        let t = Track::from_toml_str(
            "name = \"t\"\nclosed = false\nwidth_m = 10.0\n[[segment]]\ntype = \"straight\"\n\
             length_m = 100.0\n[[elevation]]\ns_m = 0.0\nz_m = 2.0\n",
            "t.toml",
        )
        .unwrap();
        let m = world(&t);
        let asphalt = points(&m, |c| shade_of(c, ASPHALT_LINEAR));
        assert!(!asphalt.is_empty());
        for p in &asphalt {
            assert!((p.z - 2.0).abs() < 1e-5, "{p}");
            assert!(p.y.abs() <= 5.0 - EDGE_LINE_M + 1e-4 && (0.0..=100.0 + 1e-4).contains(&p.x));
            // No asphalt across the start line's band.
            assert!(p.x >= START_LINE_M - 1e-4, "{p}");
        }
        let white = points(&m, |c| shade_of(c, WHITE_LINEAR));
        assert!(white.iter().all(|p| (p.z - 2.0).abs() < 1e-5));
        // White triangles across the middle of the road are the start line's: x ∈ [0, 0.6].
        let across: Vec<Point3<f64>> = white
            .chunks(3)
            .map(|t| Point3::from((t[0].coords + t[1].coords + t[2].coords) / 3.0))
            .filter(|c| c.y.abs() < 4.0)
            .collect();
        assert_eq!(across.len(), 2, "one quad across the road");
        assert!(across.iter().all(|c| (0.0..START_LINE_M).contains(&c.x)));
        let ground = points(&m, |c| GROUND_LINEAR.iter().any(|&g| shade_of(c, g)));
        assert!(ground.iter().all(|p| (p.z - 1.8).abs() < 1e-5));
        // It reaches 5 km beyond the track on every side.
        let max_x = ground.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max);
        let min_y = ground.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
        assert!(max_x >= 100.0 + GROUND_MARGIN_M && min_y <= -GROUND_MARGIN_M);
        // No corner, no boards.
        assert!(braking_zones(&t).is_empty());
        assert!(points(&m, |c| shade_of(c, BLACK_LINEAR)).is_empty());
    }

    #[test]
    fn banking_raises_the_left_edge() {
        // Hand: a 10 m wide R 50 m circle banked at −5° (file convention: positive raises the
        // left edge, so the inside, left, edge is 5 × tan 5° = 0.437 m *below* the centre).
        let t = Track::from_toml_str(
            "name = \"c\"\nclosed = true\nwidth_m = 10.0\n[[segment]]\ntype = \"arc\"\n\
             radius_m = 50.0\nangle_deg = 360.0\n[[banking]]\ns_m = 0.0\nbank_deg = -5.0\n",
            "c.toml",
        )
        .unwrap();
        let m = world(&t);
        let want = -5.0 * 5f64.to_radians().tan();
        let road: Vec<_> = points(&m, |c| {
            shade_of(c, ASPHALT_LINEAR) || shade_of(c, WHITE_LINEAR)
        });
        let mut seen_edge = false;
        for p in road {
            // Each point's height is its lateral offset × tan(bank): inside (left) is lower.
            let pos = t.project(p.x, p.y, None);
            let h = pos.lateral_offset_m * (-5f64).to_radians().tan();
            assert!((p.z - h).abs() < 2e-3, "{p}: {h}");
            if pos.lateral_offset_m > 4.99 {
                seen_edge = true;
                assert!((p.z - want).abs() < 2e-3);
            }
        }
        assert!(seen_edge);
    }

    #[test]
    fn road_and_kerbs_lie_where_the_physics_puts_them() {
        // The renderer's road must be the physics' road: every asphalt and kerb vertex of the
        // default track within 1 cm of `Track::road_at` (its 1.5 mm RMS roughness aside), the
        // asphalt within the width, the kerbs in their band and only on their s-ranges.
        let t = default_track();
        let m = world(&t);
        let road = points(&m, |c| shade_of(c, ASPHALT_LINEAR));
        for p in road.iter().step_by(7) {
            let pos = t.project(p.x, p.y, None);
            let half = 0.5 * t.width_at(pos.s_m);
            assert!(pos.lateral_offset_m.abs() <= half + 1e-3, "{p}");
            let h = t.road_at_position(&pos).height_m;
            assert!((p.z - h).abs() < 0.01, "{p}: road {h}");
        }
        let kerb = points(&m, |c| shade_of(c, KERB_RED_LINEAR));
        assert!(kerb.len() > 100);
        for p in kerb.iter().step_by(3) {
            let pos = t.project(p.x, p.y, None);
            let half = 0.5 * t.width_at(pos.s_m);
            let k = t
                .kerbs()
                .iter()
                .find(|k| k.covers(pos.s_m) || k.covers(t.wrap_s(pos.s_m + 0.05)))
                .unwrap_or_else(|| panic!("red at s = {} m, off every kerb", pos.s_m));
            let out = pos.lateral_offset_m.abs() - half;
            assert!((-1e-3..=k.width_m + 1e-3).contains(&out), "{p}: {out}");
            // The kerb's top rises from the road edge to its height, then steps down 3 cm
            // below the road plane to the verge.
            let plane = t.elevation_at(pos.s_m) + pos.lateral_offset_m * t.bank_at(pos.s_m).tan();
            assert!(p.z - plane <= k.height_m + 1e-3 && p.z - plane >= -VERGE_DROP_M - 1e-3);
        }
        let n = m.triangles();
        println!("default.toml: {n} triangles, {} vertices", m.vertices.len());
        assert!(n < 200_000, "{n} triangles");
    }

    #[test]
    fn braking_zones_of_the_default_track() {
        // Hand, from tracks/default.toml: a clothoid's curvature grows linearly from 0 to 1/R
        // over its length L, so it passes 1/150 m at L·R/150 into it: T2 entry (25 m to
        // R 30) at 5 m, T3 entry (20 m to R 60) at 8 m, the chicane (10 m to R 50) at 3.3 m,
        // T4 (30 m to R 80) at 16 m, T5 (40 m to R 120) at 32 m. T1 (R 250) is no braking
        // zone, nor the chicane's second and third parts (no 100 m approach).
        let t = default_track();
        let seg = |name: &str| {
            t.segments()
                .iter()
                .find(|g| g.name.as_deref() == Some(name))
                .unwrap()
                .s_start_m
        };
        let want = [
            (seg("T2 entry") + 5.0, true),
            (seg("T3 entry") + 8.0, false),
            (seg("chicane in") + 10.0 / 3.0, false),
            (seg("T4 entry") + 16.0, true),
            (seg("T5 entry") + 32.0, true),
        ];
        let zones = braking_zones(&t);
        assert_eq!(zones.len(), want.len(), "{zones:?}");
        for (z, (s, left)) in zones.iter().zip(want) {
            assert!((z.entry_s_m - s).abs() <= 0.5, "{z:?} vs {s}");
            assert_eq!(z.left, left);
            assert!(z.approach_m >= APPROACH_MIN_M);
        }
        // The hill straight (550 m) gives T2 all three boards: 3 + 2 + 1 black bars, each
        // bar a quad of 2 triangles, 3 × 2 = 6 black vertices per bar in `points`.
        let m = world(&t);
        let bars = points(&m, |c| shade_of(c, BLACK_LINEAR)).len() / 6;
        let expected: usize = zones
            .iter()
            .map(|z| {
                BOARD_DISTANCES_M
                    .iter()
                    .filter(|&&d| d <= z.approach_m)
                    .map(|d| (d / 100.0) as usize)
                    .sum::<usize>()
            })
            .sum();
        assert_eq!(bars, expected);
        assert!(expected >= 6 * 3, "{expected}");
    }
}
