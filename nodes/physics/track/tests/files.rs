//! The shipped track files, and the loader's errors on bad ones.

use rigsim_track::{Track, TrackError, CLOSE_TOL_M, CLOSE_TOL_RAD};

fn track_path(name: &str) -> String {
    format!("{}/../../../tracks/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn default_circuit_closes_and_has_the_required_corners() {
    let t = Track::load(track_path("default.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert!(t.is_closed());
    let l = t.length_m();
    assert!((3000.0..=5000.0).contains(&l), "lap length {l} m");
    // Closes by design (no loader segment) within 1 mm / 1e-6 rad.
    let c = t.closure().unwrap();
    assert_eq!(c.added_length_m, 0.0);
    assert!(
        c.gap_m < CLOSE_TOL_M && c.heading_error_rad.abs() < CLOSE_TOL_RAD,
        "{c:?}"
    );
    // The sampled line ends where it starts: the point at s → L equals the point at s = 0.
    let (x0, y0, h0) = t.point_at(0.0, 0.0);
    let (x1, y1, h1) = t.point_at(l - 1e-9, 0.0);
    assert!(((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt() < 1e-3);
    assert!((h1 - h0).abs() < 1e-6);
    // Corners: a high-speed one (R 250..400 m), a low-speed one (R 25..40 m), a chicane
    // (left and right arcs within 100 m of each other), total turning +360°.
    let arcs: Vec<_> = t.segments().iter().filter(|s| s.kind == "arc").collect();
    let radii: Vec<f64> = arcs.iter().map(|s| 1.0 / s.curvature_start_1pm).collect();
    assert!(
        radii.iter().any(|r| (250.0..=400.0).contains(&r.abs())),
        "{radii:?}"
    );
    assert!(
        radii.iter().any(|r| (25.0..=40.0).contains(&r.abs())),
        "{radii:?}"
    );
    assert!(arcs.windows(2).any(
        |w| w[0].curvature_start_1pm * w[1].curvature_start_1pm < 0.0
            && w[1].s_start_m - (w[0].s_start_m + w[0].length_m) < 100.0
    ));
    let turning: f64 = t
        .segments()
        .iter()
        .map(|s| 0.5 * (s.curvature_start_1pm + s.curvature_end_1pm) * s.length_m)
        .sum();
    assert!((turning - 2.0 * std::f64::consts::PI).abs() < 1e-6);
    // Elevation and banking vary, kerbs exist.
    let zs: Vec<f64> = (0..100)
        .map(|k| t.elevation_at(l * k as f64 / 100.0))
        .collect();
    assert!(
        zs.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - zs.iter().cloned().fold(f64::INFINITY, f64::min)
            > 5.0
    );
    assert!((0..1000).any(|k| t.bank_at(l * k as f64 / 1000.0).abs() > 2f64.to_radians()));
    // Profiles stay within their keys (monotone interpolation, no overshoot): width 12..15 m,
    // bank −4..0 deg, elevation 0..14 m as written in the file.
    for k in 0..(l as usize) {
        let s = k as f64;
        assert!(
            (12.0 - 1e-9..=15.0 + 1e-9).contains(&t.width_at(s)),
            "width at {s}"
        );
        assert!(
            (-4.0 - 1e-9..=1e-9).contains(&t.bank_at(s).to_degrees()),
            "bank at {s}"
        );
        assert!(
            (-1e-9..=14.0 + 1e-9).contains(&t.elevation_at(s)),
            "elevation at {s}"
        );
    }
    let hairpin = t
        .segments()
        .iter()
        .find(|s| s.name.as_deref() == Some("T2"))
        .unwrap();
    let s_apex = hairpin.s_start_m + 0.5 * hairpin.length_m;
    let half_w = 0.5 * t.width_at(s_apex);
    let (x, y, _) = t.point_at(s_apex, half_w + 0.5);
    assert!(t.road_at(x, y).on_kerb);
}

#[test]
fn test_tracks_load() {
    let sk = Track::load(track_path("skidpad.toml")).unwrap_or_else(|e| panic!("{e}"));
    // Hand: circumference 2π·50 m; curvature 1/50.
    assert!((sk.length_m() - 2.0 * std::f64::consts::PI * 50.0).abs() < 1e-6);
    assert!((sk.curvature_at(77.0) - 0.02).abs() < 1e-12);
    let st = Track::load(track_path("straight.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert!(!st.is_closed() && (st.length_m() - 2000.0).abs() < 1e-9);
    // Open strip: s clamps at the ends.
    assert_eq!(st.project(-50.0, 0.0, None).s_m, 0.0);
}

fn err(body: &str) -> String {
    match Track::from_toml_str(body, "bad.toml") {
        Ok(_) => panic!("expected an error for:\n{body}"),
        Err(e) => e.to_string(),
    }
}

const HEAD: &str = "name = \"t\"\nclosed = false\nwidth_m = 10.0\n";

#[test]
fn loader_errors_name_the_place_the_unit_and_the_expectation() {
    let e = err(&format!("{HEAD}[[segment]]\ntype = \"straight\"\nlength_m = 10.0\n[[segment]]\nname = \"T9\"\ntype = \"arc\"\nangle_deg = 30.0\n"));
    assert!(e.starts_with("bad.toml: segment[1] (arc, \"T9\"): missing `radius_m` (m, signed, positive = left turn)"), "{e}");

    let e = err(&format!(
        "{HEAD}[[segment]]\ntype = \"spiral\"\nlength_m = 10.0\n"
    ));
    assert!(
        e.contains("segment[0] (spiral)")
            && e.contains("expected \"straight\", \"arc\" or \"clothoid\""),
        "{e}"
    );

    let e = err(&format!(
        "{HEAD}[[segment]]\ntype = \"straight\"\nlength_m = -3.0\n"
    ));
    assert!(
        e.contains("segment[0] (straight)")
            && e.contains("`length_m` must be a positive number of m; got -3"),
        "{e}"
    );

    let e = err(&format!(
        "{HEAD}[[segment]]\ntype = \"straight\"\nlength_m = 10.0\nradius_m = 5.0\n"
    ));
    assert!(e.contains("`radius_m` does not apply here"), "{e}");

    // A wrong type / unknown key: the TOML parser names the line.
    let e = err(&format!(
        "{HEAD}[[segment]]\ntype = \"straight\"\nlength_m = \"ten\"\n"
    ));
    assert!(e.starts_with("bad.toml:") && e.contains("line 6"), "{e}");
    let e = err(&format!(
        "{HEAD}wdith_m = 3.0\n[[segment]]\ntype = \"straight\"\nlength_m = 10.0\n"
    ));
    assert!(e.contains("wdith_m"), "{e}");

    // Kerb on an unknown segment; profile key off the track.
    let e = err(&format!("{HEAD}[[segment]]\ntype = \"straight\"\nlength_m = 10.0\n[[kerb]]\nsegment = \"T1\"\nside = \"left\"\nwidth_m = 1.0\nheight_m = 0.03\n"));
    assert!(e.contains("kerb[0]: no segment named \"T1\""), "{e}");
    let e = err(&format!("{HEAD}[[segment]]\ntype = \"straight\"\nlength_m = 10.0\n[[elevation]]\ns_m = 20.0\nz_m = 1.0\n"));
    assert!(
        e.contains("elevation[0]: lap distance 20 m is outside the track"),
        "{e}"
    );

    // A closed loop that does not close.
    let open_square = "name = \"sq\"\nclosed = true\nwidth_m = 8.0\n[[segment]]\ntype = \"straight\"\nlength_m = 100.0\n[[segment]]\ntype = \"arc\"\nradius_m = 20.0\nangle_deg = 360.0\n";
    let e = err(open_square);
    assert!(
        e.contains("does not close") && e.contains("auto_close"),
        "{e}"
    );
    // ... nor turns through 360°.
    let e = err("name = \"u\"\nclosed = true\nwidth_m = 8.0\n[[segment]]\ntype = \"arc\"\nradius_m = 20.0\nangle_deg = 180.0\n");
    assert!(e.contains("must turn through ±360°"), "{e}");
    // A sideways gap cannot be closed by a gentle arc: refused, not papered over.
    let sideways = "name = \"s\"\nclosed = true\nauto_close = true\nwidth_m = 8.0\n[[segment]]\ntype = \"arc\"\nradius_m = 20.0\nangle_deg = 180.0\n[[segment]]\ntype = \"straight\"\nlength_m = 10.0\n[[segment]]\ntype = \"arc\"\nradius_m = 20.3\nangle_deg = 180.0\n[[segment]]\ntype = \"straight\"\nlength_m = 10.0\n";
    let e = err(sideways);
    assert!(
        e.contains("radius") && e.contains("fix the segment lengths"),
        "{e}"
    );

    // Missing file.
    let e = Track::load("/nonexistent/x.toml").unwrap_err();
    assert!(
        matches!(e, TrackError::Io { .. })
            && e.to_string()
                .starts_with("/nonexistent/x.toml: cannot read")
    );
}
