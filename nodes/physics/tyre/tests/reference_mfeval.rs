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
        // Every MFeval output column is claimed (29 model outputs + iKya).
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
                _ => 0,
            };
            assert_eq!(c.excluded, expected, "{} {}", f.file, c.name);
        }
    }
}
