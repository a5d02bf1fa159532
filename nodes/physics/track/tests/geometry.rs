//! Centreline geometry against hand formulas: arcs (circle), clothoids (Fresnel integrals,
//! curvature linear in s), biarc closure, point lists.

use rigsim_track::Track;
use std::f64::consts::PI;

fn strip(body: &str) -> Track {
    let text = format!("name = \"test\"\nclosed = false\nwidth_m = 10.0\n{body}");
    Track::from_toml_str(&text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn arc_follows_the_circle() {
    // Hand: a left arc of radius R from the origin heading east is (R sin(s/R), R(1 − cos(s/R))).
    let r = 100.0;
    let t = strip("[[segment]]\ntype = \"arc\"\nradius_m = 100.0\nangle_deg = 90.0\n");
    assert!((t.length_m() - PI / 2.0 * r).abs() < 1e-9);
    for k in 0..=20 {
        let s = t.length_m() * k as f64 / 20.0;
        let (x, y, h) = t.point_at(s, 0.0);
        assert!((x - r * (s / r).sin()).abs() < 1e-6, "x at s={s}");
        assert!((y - r * (1.0 - (s / r).cos())).abs() < 1e-6, "y at s={s}");
        assert!((h - s / r).abs() < 1e-6, "heading at s={s}");
        assert!((t.curvature_at(s) - 1.0 / r).abs() < 1e-12);
    }
    // A right arc (negative radius) mirrors it.
    let t = strip("[[segment]]\ntype = \"arc\"\nradius_m = -100.0\nlength_m = 50.0\n");
    let (x, y, _) = t.point_at(50.0, 0.0);
    assert!((x - r * 0.5f64.sin()).abs() < 1e-6 && (y + r * (1.0 - 0.5f64.cos())).abs() < 1e-6);
}

/// Fresnel integrals C(z) = ∫₀ᶻ cos(πt²/2) dt, S(z) = ∫₀ᶻ sin(πt²/2) dt by their power series
/// (converges quickly for z ≲ 2).
fn fresnel(z: f64) -> (f64, f64) {
    let a = PI / 2.0;
    let (mut c, mut s) = (0.0, 0.0);
    let mut fact = 1.0; // (2n)! then (2n+1)!
    for n in 0..30i32 {
        let n2 = 2 * n;
        if n > 0 {
            fact *= (n2 - 1) as f64 * n2 as f64;
        }
        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
        c += sign * a.powi(n2) * z.powi(4 * n + 1) / (fact * (4 * n + 1) as f64);
        let fact1 = fact * (n2 + 1) as f64;
        s += sign * a.powi(n2 + 1) * z.powi(4 * n + 3) / (fact1 * (4 * n + 3) as f64);
    }
    (c, s)
}

#[test]
fn clothoid_matches_fresnel_integrals_and_has_linear_curvature() {
    // Clothoid from straight to R = 50 m over L = 80 m: θ(s) = s²/(2A²), A² = R·L;
    // x = A√π·C(s/(A√π)), y = A√π·S(s/(A√π)).
    let (r, l) = (50.0, 80.0);
    let t = strip("[[segment]]\ntype = \"clothoid\"\nlength_m = 80.0\nradius_end_m = 50.0\n");
    let scale = (r * l * PI).sqrt();
    for k in 0..=16 {
        let s = l * k as f64 / 16.0;
        let (c, sn) = fresnel(s / scale);
        let (x, y, h) = t.point_at(s, 0.0);
        assert!(
            (x - scale * c).abs() < 1e-6,
            "x at s={s}: {x} vs {}",
            scale * c
        );
        assert!(
            (y - scale * sn).abs() < 1e-6,
            "y at s={s}: {y} vs {}",
            scale * sn
        );
        assert!((h - s * s / (2.0 * r * l)).abs() < 1e-7, "heading at s={s}");
        assert!(
            (t.curvature_at(s) - s / (r * l)).abs() < 1e-12,
            "curvature at s={s}"
        );
    }
}

#[test]
fn closed_segments_that_miss_get_a_biarc_and_close() {
    // A rounded rectangle (straights 60/100 m, corners R 20 m) whose last straight is 0.3 m
    // short along its own direction, closed by the loader.
    let mut body = String::from(
        "name = \"rect\"\nclosed = true\nauto_close = true\nmax_closing_gap_m = 1.0\nwidth_m = 8.0\n",
    );
    for (k, l) in [60.0, 100.0, 60.0, 99.7].iter().enumerate() {
        body += "[[segment]]\ntype = \"arc\"\nradius_m = 20.0\nangle_deg = 90.0\n";
        body += &format!("[[segment]]\nname = \"s{k}\"\ntype = \"straight\"\nlength_m = {l}\n");
    }
    let t = Track::from_toml_str(&body, "rect.toml").unwrap_or_else(|e| panic!("{e}"));
    let c = t.closure().unwrap();
    assert!((c.gap_m - 0.3).abs() < 1e-6, "gap {}", c.gap_m);
    assert!(c.heading_error_rad.abs() < 1e-9);
    // The closing biarc of a 0.3 m colinear gap is a 0.3 m straight.
    assert!(
        (c.added_length_m - 0.3).abs() < 1e-6,
        "added {}",
        c.added_length_m
    );
    assert!(c.residual_m < 1e-3 && c.residual_heading_rad.abs() < 1e-6);
    // Hand: perimeter = 2·100 + 2·60 + 2πR.
    assert!((t.length_m() - (320.0 + 2.0 * PI * 20.0)).abs() < 1e-6);
}

#[test]
fn points_circle_has_the_circle_curvature() {
    // 36 points on a circle of R = 50 m: the biarc curve through them has curvature 1/R
    // (each biarc of two points on a circle with circle tangents is that circle).
    let pts: Vec<String> = (0..36)
        .map(|k| {
            let a = 2.0 * PI * k as f64 / 36.0;
            format!("[{}, {}]", 50.0 * a.cos(), 50.0 * a.sin())
        })
        .collect();
    let body = format!(
        "name = \"ring\"\nclosed = true\nwidth_m = 8.0\npoints_xy_m = [{}]\n",
        pts.join(", ")
    );
    let t = Track::from_toml_str(&body, "ring.toml").unwrap_or_else(|e| panic!("{e}"));
    // Circumference 2π·50; tangent from neighbours is the exact circle tangent by symmetry.
    assert!(
        (t.length_m() - 2.0 * PI * 50.0).abs() < 1e-6,
        "{}",
        t.length_m()
    );
    for k in 0..10 {
        let s = t.length_m() * k as f64 / 10.0 + 1.3;
        assert!((t.curvature_at(s) - 0.02).abs() < 1e-9);
    }
}
