//! Comparison of this crate's Magic Formula against MFeval 4.0 reference CSVs.
//!
//! For every `mfeval_<name>_mode<NNN>.csv` in a folder, `<name>.tir` from the same folder is
//! parsed, every row's six inputs (`Fz,kappa,alpha,gamma,phit,Vx`) are evaluated in mode NNN,
//! and every output column the crate produces is compared with MFeval's. Only the inputs are
//! read from the CSV; reference outputs are used for the comparison and nothing else (except
//! `Rl` to recognise the MF 6.2 rows MFeval solved onto its non-physical root, see below).
//!
//! Pass criterion per value: relative error ≤ 1e-6, or, where the value is near zero
//! (|ref| < 1e-3 · the column's largest |ref| in that file, its scale), absolute error
//! ≤ 1e-6 · scale.
//!
//! Excluded (MFeval 4.0 defects documented in the reference README, not copied):
//! * turn-slip modes (x x 2) with phit = 0: `Mz`, `Mzr` are NaN in MFeval (acos(0/0)); ours are
//!   the finite phit -> 0 limit (tests/mf_hand_checks.rs checks the continuity);
//! * FITTYP ≠ 61 rows whose MFeval `Rl` exceeds `UNLOADED_RADIUS` (second, non-physical root of
//!   its fminsearch): `rho`, `Rl`, `Cz`;
//! * files with `Q_FZ2 = 0` on the MF 6.1 path: MFeval divides 0 by 0 and reports rho = 0,
//!   Cz = Inf; we solve the then-linear deflection equation: `rho`, `Rl`, `Cz`.
//!
//! * `iKya` in every file: MFeval's forward difference of Fy over the alpha sweep of one call,
//!   not a model quantity (the README says so), so it is not compared. `rigsim tyre eval` still
//!   writes the column the same way (the same difference of our own Fy over consecutive rows
//!   with equal Fz, kappa, gamma, phit, Vx), so its output lines up with MFeval's.
//!
//! `rho`, `Rl`, `Cz` of FITTYP ≠ 61 files come from MFeval's fminsearch (TolX = 1e-6 m); they
//! are compared against a solver tolerance of 2e-6 m on `Rl`/`rho` (and the implied relative
//! tolerance on `Cz`), which the table states.

use crate::mf::{Mode, TyreInput, TyreOutput, OUTPUT_COLUMNS};
use crate::tir::{MfVersion, Tyre};
use anyhow::{bail, Context, Result};
use std::fmt;
use std::path::Path;

/// Relative tolerance of the comparison.
pub const REL_TOL: f64 = 1e-6;
/// A value is "near zero" below this fraction of its column's scale (largest |ref|).
pub const NEAR_ZERO: f64 = 1e-3;
/// Absolute tolerance on MFeval's fminsearch-solved loaded radius and deflection [m].
pub const SOLVER_TOL_M: f64 = 2e-6;

/// Error statistics of one output column in one reference file.
#[derive(Debug, Clone)]
pub struct ColumnStat {
    pub name: String,
    /// Rows compared.
    pub compared: usize,
    /// Rows excluded (documented MFeval defects).
    pub excluded: usize,
    /// Largest |ours − ref|.
    pub max_abs: f64,
    /// Largest |ours − ref| / |ref| over rows with |ref| ≥ 1e-3·scale.
    pub max_rel: f64,
    /// Largest |ref| (the column's scale).
    pub scale: f64,
    /// Rows outside the tolerance.
    pub failures: usize,
    /// How the column was judged (tolerance, exclusions).
    pub note: &'static str,
}

/// Comparison of one CSV file.
#[derive(Debug, Clone)]
pub struct FileReport {
    pub file: String,
    pub mode: u32,
    pub rows: usize,
    pub columns: Vec<ColumnStat>,
}

/// Comparison of a whole reference folder.
#[derive(Debug, Clone, Default)]
pub struct Report {
    pub files: Vec<FileReport>,
}

impl Report {
    /// True when no compared value is outside its tolerance.
    pub fn all_pass(&self) -> bool {
        self.files
            .iter()
            .all(|f| f.columns.iter().all(|c| c.failures == 0))
    }
    /// Total failing values.
    pub fn failures(&self) -> usize {
        self.files
            .iter()
            .flat_map(|f| f.columns.iter())
            .map(|c| c.failures)
            .sum()
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for file in &self.files {
            writeln!(f, "{} (mode {}, {} rows)", file.file, file.mode, file.rows)?;
            writeln!(
                f,
                "  {:<8} {:>6} {:>5} {:>12} {:>12} {:>12} {:>5}  note",
                "column", "rows", "excl", "max_abs", "max_rel", "scale", "fail"
            )?;
            for c in &file.columns {
                writeln!(
                    f,
                    "  {:<8} {:>6} {:>5} {:>12.3e} {:>12.3e} {:>12.3e} {:>5}  {}",
                    c.name,
                    c.compared,
                    c.excluded,
                    c.max_abs,
                    c.max_rel,
                    c.scale,
                    c.failures,
                    c.note
                )?;
            }
        }
        write!(f, "total failing values: {}", self.failures())
    }
}

/// Compare every `mfeval_*_mode*.csv` in `dir` (see module docs).
pub fn check_reference(dir: impl AsRef<Path>) -> Result<Report> {
    let dir = dir.as_ref();
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .with_context(|| format!("reading reference folder {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.starts_with("mfeval_") && n.ends_with(".csv"))
        .collect();
    names.sort();
    if names.is_empty() {
        bail!(
            "{}: no mfeval_<tir>_mode<NNN>.csv files found",
            dir.display()
        );
    }
    let mut report = Report::default();
    for name in names {
        report.files.push(check_file(dir, &name)?);
    }
    Ok(report)
}

struct Row {
    input: [f64; 6],
    reference: Vec<f64>,
}

fn check_file(dir: &Path, name: &str) -> Result<FileReport> {
    let stem = name.trim_start_matches("mfeval_").trim_end_matches(".csv");
    let Some(pos) = stem.rfind("_mode") else {
        bail!("{name}: file name lacks _mode<NNN>")
    };
    let (tir_name, mode_str) = (&stem[..pos], &stem[pos + 5..]);
    let mode_no: u32 = mode_str
        .parse()
        .with_context(|| format!("{name}: mode '{mode_str}' is not a number"))?;
    let mode = Mode::from_mfeval(mode_no).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    let tyre = Tyre::from_file(dir.join(format!("{tir_name}.tir")))?;

    let path = dir.join(name);
    let mut rdr =
        csv::Reader::from_path(&path).with_context(|| format!("opening {}", path.display()))?;
    let header: Vec<String> = rdr.headers()?.iter().map(|s| s.to_string()).collect();
    let inputs = ["Fz", "kappa", "alpha", "gamma", "phit", "Vx"];
    for (i, want) in inputs.iter().enumerate() {
        if header.get(i).map(String::as_str) != Some(*want) {
            bail!(
                "{}: column {} must be {want}, found {:?}",
                path.display(),
                i + 1,
                header.get(i)
            );
        }
    }
    let mut rows = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.with_context(|| format!("{}: row {}", path.display(), i + 2))?;
        let vals: Vec<f64> = rec
            .iter()
            .enumerate()
            .map(|(j, v)| {
                parse_val(v).with_context(|| {
                    format!(
                        "{}: line {}, column {}: '{v}' is not a number",
                        path.display(),
                        i + 2,
                        header[j]
                    )
                })
            })
            .collect::<Result<_>>()?;
        let mut input = [0.0; 6];
        input.copy_from_slice(&vals[..6]);
        rows.push(Row {
            input,
            reference: vals,
        });
    }

    let outs: Vec<TyreOutput> = rows
        .iter()
        .map(|r| {
            let [fz, kappa, alpha, gamma, phit, vx] = r.input;
            tyre.evaluate(&TyreInput::new(fz, kappa, alpha, gamma, phit, vx), mode)
        })
        .collect();

    let col = |n: &str| header.iter().position(|h| h == n);
    let rl_col = col("Rl");
    let mut columns = Vec::new();
    let mut names: Vec<&str> = OUTPUT_COLUMNS.to_vec();
    names.push("iKya");
    for cname in names {
        let Some(ci) = col(cname) else { continue };
        let radius_col = matches!(cname, "rho" | "Rl" | "Cz");
        let solver = radius_col && tyre.version != MfVersion::Mf61;
        let qfz2_zero = radius_col && tyre.version == MfVersion::Mf61 && tyre.p.Q_FZ2 == 0.0;
        let note: &'static str = if qfz2_zero {
            "excluded: Q_FZ2 = 0, MFeval 0/0 (rho = 0, Cz = Inf)"
        } else if solver {
            if cname == "Cz" {
                "MFeval fminsearch: tol rel 2e-6 m/rho"
            } else {
                "MFeval fminsearch: tol 2e-6 m"
            }
        } else if mode.turn_slip && matches!(cname, "Mz" | "Mzr") {
            "phit = 0 rows excluded (MFeval NaN; ours = limit)"
        } else if cname == "iKya" {
            "excluded: not a model quantity (MFeval's diff(Fy)./diff(alpha))"
        } else {
            "rel 1e-6 / abs 1e-6*scale"
        };
        let mut st = ColumnStat {
            name: cname.to_string(),
            compared: 0,
            excluded: 0,
            max_abs: 0.0,
            max_rel: 0.0,
            scale: 0.0,
            failures: 0,
            note,
        };
        let excluded = |ri: usize| -> bool {
            let r = &rows[ri];
            if qfz2_zero || cname == "iKya" {
                return true;
            }
            if mode.turn_slip && matches!(cname, "Mz" | "Mzr") && r.input[4] == 0.0 {
                return true;
            }
            if solver
                && rl_col
                    .map(|c| r.reference[c] > tyre.p.UNLOADED_RADIUS)
                    .unwrap_or(false)
            {
                return true;
            }
            false
        };
        for (ri, r) in rows.iter().enumerate() {
            if !excluded(ri) && r.reference[ci].is_finite() {
                st.scale = st.scale.max(r.reference[ci].abs());
            }
        }
        let oi = OUTPUT_COLUMNS.iter().position(|c| *c == cname);
        for (ri, r) in rows.iter().enumerate() {
            if excluded(ri) {
                st.excluded += 1;
                continue;
            }
            // Only model columns get here: iKya rows are all excluded above.
            let ours = outs[ri].values()[oi.expect("a model output column")];
            let refv = r.reference[ci];
            st.compared += 1;
            if refv.is_nan() && ours.is_nan() || (refv.is_infinite() && ours == refv) {
                continue;
            }
            let d = (ours - refv).abs();
            if !d.is_finite() {
                st.failures += 1;
                st.max_abs = f64::INFINITY;
                continue;
            }
            st.max_abs = st.max_abs.max(d);
            if refv.abs() >= NEAR_ZERO * st.scale && refv != 0.0 {
                st.max_rel = st.max_rel.max(d / refv.abs());
            }
            let tol = if solver {
                if cname == "Cz" {
                    SOLVER_TOL_M / outs[ri].rho_m.abs().max(1e-12) * refv.abs()
                } else {
                    SOLVER_TOL_M
                }
            } else {
                // Relative where the value is not near zero (|ref| ≥ 1e-3·scale, the same
                // rows `max_rel` is taken over), absolute 1e-6·scale near zero.
                if refv.abs() >= NEAR_ZERO * st.scale {
                    REL_TOL * refv.abs()
                } else {
                    REL_TOL * st.scale
                }
            };
            if d > tol {
                st.failures += 1;
            }
        }
        columns.push(st);
    }
    Ok(FileReport {
        file: name.to_string(),
        mode: mode_no,
        rows: rows.len(),
        columns,
    })
}

fn parse_val(s: &str) -> Result<f64> {
    match s.trim() {
        "NaN" => Ok(f64::NAN),
        "Inf" => Ok(f64::INFINITY),
        "-Inf" => Ok(f64::NEG_INFINITY),
        t => Ok(t.parse::<f64>()?),
    }
}
