//! Road queries: projection round trip and the grid against a dense brute-force search,
//! road height / normal / kerbs against hand values, roughness determinism and RMS.

use rigsim_track::Track;

fn default_track() -> Track {
    Track::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../tracks/default.toml"
    ))
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn projection_round_trip_on_the_default_circuit() {
    let t = default_track();
    let l = t.length_m();
    let mut worst = (0.0f64, 0.0f64);
    for k in 0..2000 {
        let s = l * (k as f64 + 0.37) / 2000.0;
        for d in [-8.0, -3.5, 0.0, 2.0, 7.9] {
            let (x, y, heading) = t.point_at(s, d);
            for hint in [None, Some(s - 0.7), Some(s + 2.0)] {
                let p = t.project(x, y, hint);
                let mut ds = (p.s_m - s).rem_euclid(l);
                if ds > l / 2.0 {
                    ds -= l;
                }
                worst.0 = worst.0.max(ds.abs());
                worst.1 = worst.1.max((p.lateral_offset_m - d).abs());
                let dh = (p.heading_rad - heading + std::f64::consts::PI)
                    .rem_euclid(2.0 * std::f64::consts::PI)
                    - std::f64::consts::PI;
                assert!(dh.abs() < 1e-9);
            }
        }
    }
    assert!(
        worst.0 < 1e-6 && worst.1 < 1e-6,
        "worst ds {} m, dd {} m",
        worst.0,
        worst.1
    );
}

#[test]
fn cold_projection_agrees_with_a_dense_brute_force_search() {
    // Brute force: the nearest of centreline points every 5 cm (distance error ≤ ~0.3 mm).
    let t = default_track();
    let l = t.length_m();
    let dense: Vec<(f64, f64)> = (0..(l / 0.05) as usize)
        .map(|k| {
            let (x, y, _) = t.point_at(k as f64 * 0.05, 0.0);
            (x, y)
        })
        .collect();
    // Deterministic scatter over the infield and run-off: a fixed lattice.
    let (x0, y0) = (-200.0, -250.0);
    let mut checked = 0;
    for i in 0..40 {
        for j in 0..40 {
            let (px, py) = (x0 + i as f64 * 37.3, y0 + j as f64 * 31.1);
            let best = dense
                .iter()
                .map(|(x, y)| ((x - px).powi(2) + (y - py).powi(2)).sqrt())
                .fold(f64::INFINITY, f64::min);
            let p = t.project(px, py, None);
            assert!(
                (p.lateral_offset_m.abs() - best).abs() < 2e-3,
                "at ({px}, {py}): grid {} m vs brute force {best} m",
                p.lateral_offset_m.abs()
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 1600);
}

fn strip(extra: &str) -> Track {
    let text = format!(
        "name = \"plane\"\nclosed = false\nwidth_m = 10.0\n\
         [[segment]]\ntype = \"straight\"\nlength_m = 200.0\n{extra}"
    );
    Track::from_toml_str(&text, "plane.toml").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn height_and_normal_of_a_graded_banked_straight() {
    // z = 0.05·s (keys 0 m → 0, 200 m → 10 m: linear, reproduced exactly), bank +5° (left up).
    let t = strip(
        "[[elevation]]\ns_m = 0.0\nz_m = 0.0\n[[elevation]]\ns_m = 200.0\nz_m = 10.0\n\
         [[banking]]\ns_m = 0.0\nbank_deg = 5.0\n",
    );
    let r = t.road_at(100.0, 3.0);
    // Hand: h = 0.05·100 + 3·tan 5° = 5.262465 m; ∇h = (0.05, tan 5°); n = (−∇h, 1)/|·|.
    let tb = 5f64.to_radians().tan();
    assert!(
        (r.height_m - (5.0 + 3.0 * tb)).abs() < 1e-9,
        "{}",
        r.height_m
    );
    let norm = (1.0 + 0.05f64.powi(2) + tb * tb).sqrt();
    let want = [-0.05 / norm, -tb / norm, 1.0 / norm];
    for k in 0..3 {
        assert!(
            (r.normal[k] - want[k]).abs() < 1e-9,
            "normal {:?} vs {want:?}",
            r.normal
        );
    }
    assert!(r.on_track && !r.on_kerb);
    // 6 m right of the centreline is off the 10 m wide track.
    assert!(!t.road_at(50.0, -6.0).on_track);
}

#[test]
fn kerb_rises_linearly_across_its_band() {
    let t = strip("[[kerb]]\ns_start_m = 50.0\ns_end_m = 80.0\nside = \"left\"\nwidth_m = 1.0\nheight_m = 0.04\n");
    // Hand: band from d = 5 m (edge) to 6 m; at d = 5.5 m the kerb is 0.02 m up, slope 0.04.
    let r = t.road_at(60.0, 5.5);
    assert!(r.on_kerb && !r.on_track);
    assert!((r.height_m - 0.02).abs() < 1e-12);
    let want_ny = -0.04 / (1.0f64 + 0.04 * 0.04).sqrt();
    assert!((r.normal[1] - want_ny).abs() < 1e-12);
    // Outside its s range, on the other side, and beyond the band: no kerb.
    assert!(!t.road_at(90.0, 5.5).on_kerb);
    assert!(!t.road_at(60.0, -5.5).on_kerb);
    let beyond = t.road_at(60.0, 6.5);
    assert!(!beyond.on_kerb && beyond.height_m == 0.0);
}

#[test]
fn roughness_is_seeded_and_has_the_requested_rms() {
    let rough = |seed: u64| {
        strip(&format!(
            "[roughness]\nseed = {seed}\nrms_height_m = 0.002\nwavelength_min_m = 0.5\nwavelength_max_m = 10.0\ncomponents = 32\n"
        ))
    };
    let (a, b, c) = (rough(7), rough(7), rough(8));
    let mut sum2 = 0.0;
    let n = 20_000;
    let mut differs = false;
    for k in 0..n {
        let x = 200.0 * k as f64 / n as f64;
        let (ha, hb, hc) = (
            a.road_at(x, 1.0).height_m,
            b.road_at(x, 1.0).height_m,
            c.road_at(x, 1.0).height_m,
        );
        assert_eq!(
            ha.to_bits(),
            hb.to_bits(),
            "same seed must give the same road"
        );
        differs |= ha != hc;
        sum2 += ha * ha;
    }
    assert!(differs, "another seed must give another road");
    // Sample RMS over 200 m (20 to 400 wavelengths per component) within 15 % of 2 mm.
    let rms = (sum2 / n as f64).sqrt();
    assert!((rms - 0.002).abs() < 0.0003, "rms {rms}");
}

#[test]
fn default_circuit_road_is_continuous_along_a_wheel_path() {
    // A wheel 4 m left of the centreline (inside the asphalt, never on a kerb) every 37 mm over
    // a lap, tracked with the hint like the physics would. Grade here is < 4 % and the roughness
    // slope < 5 %, so a 37 mm step changes the height by < 4 mm; a seam in the sampled line
    // (a jump in s or offset) would show as a larger step.
    let t = default_track();
    let l = t.length_m();
    let mut hint = None;
    let mut prev: Option<f64> = None;
    let mut k = 0.0;
    while k < l {
        let (x, y, _) = t.point_at(k, 4.0);
        let (r, p) = t.road_at_hinted(x, y, hint);
        hint = Some(p.s_m);
        if let Some(h0) = prev {
            assert!(
                (r.height_m - h0).abs() < 4e-3,
                "step {} m at s = {k}",
                r.height_m - h0
            );
        }
        prev = Some(r.height_m);
        k += 0.037;
    }
}

#[test]
fn default_circuit_road_meets_itself_at_the_start_line() {
    // 1 mm either side of s = 0, at several lateral offsets. Grade (< 4 %) plus roughness slope
    // (< 5 %) change the height by < 0.2 mm over those 2 mm, and the normal by far less than
    // 1e-3; a texture that does not repeat with the lap left a step of ~3 mm here.
    let t = default_track();
    let l = t.length_m();
    for d in [-4.0, -1.0, 0.0, 2.5, 4.0] {
        let (xa, ya, _) = t.point_at(l - 1e-3, d);
        let (xb, yb, _) = t.point_at(1e-3, d);
        let (a, b) = (t.road_at(xa, ya), t.road_at(xb, yb));
        assert!(
            (a.height_m - b.height_m).abs() < 2e-4,
            "offset {d} m: height {} m before the line, {} m after",
            a.height_m,
            b.height_m
        );
        for i in 0..3 {
            assert!(
                (a.normal[i] - b.normal[i]).abs() < 1e-3,
                "offset {d} m: normal {:?} before the line, {:?} after",
                a.normal,
                b.normal
            );
        }
    }
}
