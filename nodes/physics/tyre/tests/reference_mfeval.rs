//! Every row of every MFeval 4.0 reference CSV (tests/data/reference, copied byte-for-byte from
//! /work/shared/reference/tyre) evaluated from its six inputs and compared column by column.
//! Tolerances and the excluded MFeval defects are documented in `rigsim_tyre::reference`.

use rigsim_tyre::reference::check_reference;
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference")
}

#[test]
fn all_reference_columns_match_mfeval() {
    let report = check_reference(dir()).expect("reference check runs");
    println!("{report}");
    // 4 files × modes 111/121 + 3 turn-slip files.
    assert_eq!(report.files.len(), 11);
    for f in &report.files {
        // Every MFeval output column is listed: 29 model outputs, compared, and iKya, excluded.
        assert_eq!(f.columns.len(), 30, "{}: columns compared", f.file);
        assert!(
            f.rows == 2475 || f.rows == 945,
            "{}: {} rows",
            f.file,
            f.rows
        );
    }
    assert!(
        report.all_pass(),
        "{} values outside tolerance",
        report.failures()
    );
}

#[test]
fn exclusions_are_exactly_the_documented_mfeval_defects() {
    let report = check_reference(dir()).unwrap();
    for f in &report.files {
        for c in &f.columns {
            let expected = match (f.file.as_str(), c.name.as_str()) {
                // README: phit = 0 gives NaN Mz/Mzr in 315 rows of each turn-slip file.
                (n, "Mz" | "Mzr") if n.ends_with("mode122.csv") || n.ends_with("mode222.csv") => {
                    315
                }
                // README: 218 MF6.2 rows per mode converge to Rl > UNLOADED_RADIUS.
                (n, "rho" | "Rl" | "Cz") if n.contains("MagicFormula62") => 218,
                // README: Q_FZ2 = 0 (FSAE) gives MFeval's 0/0 deflection in every row.
                (n, "rho" | "Rl" | "Cz") if n.contains("FSAE") => 2475,
                // README: iKya is a finite difference over MFeval's batch, not a model quantity.
                (_, "iKya") => f.rows,
                _ => 0,
            };
            assert_eq!(c.excluded, expected, "{} {}", f.file, c.name);
        }
    }
}

#[test]
fn the_check_detects_a_one_in_ten_thousand_coefficient_change() {
    // The comparison is not vacuous: PDY1 of the MF 6.1 file changed by 1e-4 relative
    // (1.0184 -> 1.0185) must make Fy fail in both of that file's non-turn-slip modes.
    let tmp = tempfile::tempdir().unwrap();
    for name in [
        "MagicFormula61_Paramerters.tir",
        "mfeval_MagicFormula61_Paramerters_mode111.csv",
        "mfeval_MagicFormula61_Paramerters_mode121.csv",
    ] {
        std::fs::copy(dir().join(name), tmp.path().join(name)).unwrap();
    }
    let tir = tmp.path().join("MagicFormula61_Paramerters.tir");
    let text = std::fs::read_to_string(&tir).unwrap();
    assert!(text.contains("= 1.0184 "));
    std::fs::write(&tir, text.replace("= 1.0184 ", "= 1.0185 ")).unwrap();
    let report = check_reference(tmp.path()).unwrap();
    assert_eq!(report.files.len(), 2);
    for f in &report.files {
        let fy = f.columns.iter().find(|c| c.name == "Fy").unwrap();
        assert!(fy.failures > 0, "{}: Fy max_rel {}", f.file, fy.max_rel);
    }
}
