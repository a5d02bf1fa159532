//! The exported PM file reproduces the thesis's App. D within 1 mm (App. D prints 1 mm): BAR ends and
//! BODY positions transcribed in tests/data/app_d_bars.csv (mangled lines listed there as skipped),
//! BODY masses/inertias and the JOINT&HINGE axes in tests/data/app_d_bodies.csv.

use rigsim_vehicle::{rfactor_pm, Vehicle};
use std::collections::HashMap;
use std::path::Path;

fn vehicle() -> Vehicle {
    Vehicle::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../vehicles/f312")).unwrap()
}

fn parse_vec(s: &str) -> [f64; 3] {
    let inner = s.trim_start_matches('(').trim_end_matches(')');
    let v: Vec<f64> = inner
        .split(',')
        .map(|x| x.trim().parse().unwrap())
        .collect();
    [v[0], v[1], v[2]]
}

/// name -> (pos, neg) for BARs, name -> (pos, pos) for BODYs, parsed back from the PM text.
fn parse_pm(text: &str) -> HashMap<String, ([f64; 3], [f64; 3])> {
    let mut out = HashMap::new();
    let mut body_name: Option<String> = None;
    for line in text.lines() {
        let field = |key: &str| {
            line.split_whitespace()
                .find_map(|w| w.strip_prefix(key))
                .map(str::to_string)
        };
        if line.starts_with("name=") && line.contains("negbody=") {
            let name = field("name=").unwrap();
            out.insert(
                name,
                (
                    parse_vec(&field("pos=").unwrap()),
                    parse_vec(&field("neg=").unwrap()),
                ),
            );
        } else if line.starts_with("name=") {
            body_name = field("name=");
        } else if line.starts_with("pos=(") {
            if let Some(n) = body_name.take() {
                let p = parse_vec(&field("pos=").unwrap());
                out.insert(n, (p, p));
            }
        }
    }
    out
}

#[test]
fn bars_and_bodies_match_appendix_d_within_1_mm() {
    let text = rfactor_pm::export_pm(&vehicle()).unwrap();
    let pm = parse_pm(&text);
    let csv = include_str!("data/app_d_bars.csv");
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for line in csv
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("bar,"))
    {
        let f: Vec<&str> = line.split(',').collect();
        let want = [
            f[2].parse::<f64>().unwrap(),
            f[3].parse().unwrap(),
            f[4].parse().unwrap(),
        ];
        let (pos, neg) = pm
            .get(f[0])
            .unwrap_or_else(|| panic!("{} not in the exported file", f[0]));
        let (got, sign_lost) = match f[1] {
            "neg" => (*neg, false),
            // App. D printed this end without the minus sign of x: compare |x|.
            "neg_x_sign_lost" => (*neg, true),
            _ => (*pos, false),
        };
        for k in 0..3 {
            let g = if sign_lost && k == 0 {
                got[k].abs()
            } else {
                got[k]
            };
            let err = (g - want[k]).abs();
            worst = worst.max(err);
            assert!(
                err <= 1e-3 + 1e-9,
                "{} {} axis {k}: exported {} vs App. D {}",
                f[0],
                f[1],
                got[k],
                want[k]
            );
        }
        checked += 1;
    }
    // 35 BAR ends fully legible + 3 with the x sign lost (of 40; fl_fore_upper's two are skipped),
    // 10 BODY positions (4 spindles, 4 wheels, fuel tank, driver head).
    assert_eq!(checked, 48, "every transcribed App. D end is checked");
    println!(
        "{checked} App. D positions checked, worst axis error {:.2} mm",
        worst * 1e3
    );
}

/// `name=<n> mass=(m) inertia=(a,b,c)` BODY lines and `posbody=<c>_wheel ... axis=(x,y,z)` hinge
/// lines of the exported text: name -> [m, a, b, c] and "<c>" -> [x, y, z, 0].
fn parse_bodies_and_hinges(text: &str) -> HashMap<String, [f64; 4]> {
    let mut out = HashMap::new();
    for line in text.lines() {
        let field = |key: &str| {
            line.split_whitespace()
                .find_map(|w| w.strip_prefix(key))
                .map(str::to_string)
        };
        if let (Some(n), Some(m), Some(i)) = (field("name="), field("mass="), field("inertia=")) {
            let m: f64 = m.trim_matches(|c| c == '(' || c == ')').parse().unwrap();
            let i = parse_vec(&i);
            out.insert(n, [m, i[0], i[1], i[2]]);
        } else if let (Some(w), Some(a)) = (field("posbody="), field("axis=")) {
            let a = parse_vec(&a);
            let c = w.trim_end_matches("_wheel").to_string();
            out.insert(c, [a[0], a[1], a[2], 0.0]);
        }
    }
    out
}

#[test]
fn body_masses_inertias_and_hinge_axes_match_appendix_d() {
    let text = rfactor_pm::export_pm(&vehicle()).unwrap();
    let got = parse_bodies_and_hinges(&text);
    let mut checked = 0;
    for line in include_str!("data/app_d_bodies.csv")
        .lines()
        .filter(|l| !l.starts_with('#'))
    {
        let f: Vec<&str> = line.split(',').collect();
        let want: Vec<f64> = f[2..6].iter().map(|x| x.parse().unwrap()).collect();
        let g = got
            .get(f[1])
            .unwrap_or_else(|| panic!("{} {} not in the exported file", f[0], f[1]));
        // Masses and inertias are copied (App. D prints 4 decimals, the export too): equal to 1e-9.
        // Hinge axes are the wheel-centre offsets (App. D prints 1 mm): within 1 mm.
        let tol = if f[0] == "hinge" { 1e-3 + 1e-9 } else { 1e-9 };
        for k in 0..4 {
            assert!(
                (g[k] - want[k]).abs() <= tol,
                "{} {} [{k}]: exported {} vs App. D {}",
                f[0],
                f[1],
                g[k],
                want[k]
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 15, "11 bodies and 4 hinges");
}

#[test]
fn every_corner_has_five_bars_and_a_hinge() {
    let text = rfactor_pm::export_pm(&vehicle()).unwrap();
    assert_eq!(text.matches("[BAR]").count(), 20);
    assert_eq!(text.matches("[JOINT&HINGE]").count(), 4);
    // Bodies: chassis, 4 spindles, 4 wheels, fuel tank, driver head (as App. D).
    assert_eq!(text.matches("[BODY]").count(), 11);
    assert!(text.contains("name=fl_steering") && text.contains("name=fr_steering"));
}
