//! The exported PM file reproduces the thesis's App. D (transcribed in tests/data/app_d_bars.csv,
//! mangled lines listed there as skipped) within 1 mm.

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
        let got = if f[1] == "neg" { neg } else { pos };
        for k in 0..3 {
            assert!(
                (got[k] - want[k]).abs() <= 1e-3 + 1e-9,
                "{} {} axis {k}: exported {} vs App. D {}",
                f[0],
                f[1],
                got[k],
                want[k]
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 43, "every transcribed App. D end is checked");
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
