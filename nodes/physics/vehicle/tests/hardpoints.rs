//! `vehicles/f312/hardpoints.toml` holds thesis Appendix C exactly. Reference: `tests/data/app_c.txt`, the
//! thesis's App. C text copied verbatim from the seed text extraction (tab-separated, comma decimals).
//!
//! * Every legible row (three numbers) equals the loaded point exactly (both tables, every point,
//!   including the unassigned ones), and the two files list the same points.
//! * The extraction mangled the FRONT rows P1-P4 (their numbers run into each other: 2, 1, 5 and 4
//!   numbers instead of 3 each). The reconstruction in `hardpoints.toml` must use exactly those 12
//!   numbers (a permutation of them); which permutation is right is fixed by App. D, whose BAR ends
//!   `tests/rfactor_pm.rs` compares with the export within 1 mm.

use rigsim_vehicle::data::hardpoints::AxleHardpoints;
use rigsim_vehicle::Vehicle;
use std::path::Path;

struct Row {
    axle: &'static str,
    name: String,
    numbers: Vec<f64>,
}

/// Parses the verbatim App. C text: a `FRONT`/`REAR` header starts a table, a line `P<n>...<tab>` is a
/// row. Names as in hardpoints.toml: `P17 (int)` -> `P17_int`, `(ext)` -> `_ext`, `(ext +40)` -> `_ext40`.
fn app_c_rows() -> Vec<Row> {
    let mut rows = Vec::new();
    let mut axle = None;
    for line in include_str!("data/app_c.txt").lines() {
        if line.starts_with('#') {
            continue;
        }
        if line.starts_with("FRONT") {
            axle = Some("front");
            continue;
        }
        if line.starts_with("REAR") {
            axle = Some("rear");
            continue;
        }
        let (Some(axle), Some((label, rest))) = (axle, line.split_once('\t')) else {
            continue;
        };
        if !label.starts_with('P') {
            continue;
        }
        let name = label
            .replace(" (int)", "_int")
            .replace(" (ext +40)", "_ext40")
            .replace(" (ext)", "_ext");
        let numbers = rest
            .split(['\t', ' '])
            .filter(|s| !s.is_empty())
            .map(|s| s.replace(',', ".").parse::<f64>().unwrap())
            .collect();
        rows.push(Row {
            axle,
            name,
            numbers,
        });
    }
    rows
}

fn vehicle() -> Vehicle {
    Vehicle::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../vehicles/f312")).unwrap()
}

fn table<'a>(v: &'a Vehicle, axle: &str) -> &'a AxleHardpoints {
    match axle {
        "front" => &v.hardpoints.front,
        _ => &v.hardpoints.rear,
    }
}

#[test]
fn every_legible_app_c_row_is_in_hardpoints_toml_exactly() {
    let v = vehicle();
    let rows = app_c_rows();
    // App. C: 25 front rows (P1-P21 with int/ext/ext+40 variants of P17 and P19) and 22 rear rows.
    assert_eq!(rows.iter().filter(|r| r.axle == "front").count(), 25);
    assert_eq!(rows.iter().filter(|r| r.axle == "rear").count(), 22);
    let mut legible = 0;
    for r in rows.iter().filter(|r| r.numbers.len() == 3) {
        let p = table(&v, r.axle)
            .by_name(&r.name)
            .unwrap_or_else(|| panic!("{} {} missing from hardpoints.toml", r.axle, r.name));
        assert_eq!(
            [p.x_mm, p.y_mm, p.z_mm],
            [r.numbers[0], r.numbers[1], r.numbers[2]],
            "{} {}",
            r.axle,
            r.name
        );
        legible += 1;
    }
    assert_eq!(
        legible, 43,
        "47 rows, of which the 4 mangled ones are checked below"
    );
    for axle in ["front", "rear"] {
        let in_app_c = rows.iter().filter(|r| r.axle == axle).count();
        assert_eq!(
            table(&v, axle).points.len(),
            in_app_c,
            "{axle}: hardpoints.toml has points App. C does not list"
        );
    }
}

#[test]
fn mangled_front_rows_are_reconstructed_from_exactly_their_numbers() {
    let v = vehicle();
    let mangled: Vec<Row> = app_c_rows()
        .into_iter()
        .filter(|r| r.numbers.len() != 3)
        .collect();
    let names: Vec<(&str, &str)> = mangled.iter().map(|r| (r.axle, r.name.as_str())).collect();
    assert_eq!(
        names,
        [
            ("front", "P1"),
            ("front", "P2"),
            ("front", "P3"),
            ("front", "P4")
        ]
    );
    let mut extracted: Vec<f64> = mangled.iter().flat_map(|r| r.numbers.clone()).collect();
    let mut reconstructed: Vec<f64> = ["P1", "P2", "P3", "P4"]
        .iter()
        .flat_map(|n| {
            let p = v.hardpoints.front.by_name(n).unwrap();
            [p.x_mm, p.y_mm, p.z_mm]
        })
        .collect();
    extracted.sort_by(f64::total_cmp);
    reconstructed.sort_by(f64::total_cmp);
    assert_eq!(reconstructed, extracted);
}
