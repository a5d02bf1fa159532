//! `rigsim tyre ...` commands (wired into the root CLI by the lead as `rigsim tyre`).
//! All output files are written to a temporary file next to the target and renamed, so a
//! failed run never leaves a half-written file.

use crate::mf::{Mode, TyreInput, TyreOutput, OUTPUT_COLUMNS};
use crate::tir::Tyre;
use anyhow::{bail, Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Tyre model commands.
#[derive(Debug, clap::Subcommand)]
pub enum TyreCommand {
    /// Write Fy–alpha, Fx–kappa and Mz–alpha curves of a .tir file at several loads as CSV
    /// (long format: curve, Fz [N], slip [rad or -], Fx, Fy [N], Mz [N·m]).
    Curves {
        /// TNO .tir file.
        file: PathBuf,
        /// Vertical loads [N], comma separated.
        #[arg(long, value_delimiter = ',', default_value = "1200,2200,3500")]
        fz: Vec<f64>,
        /// Output CSV.
        #[arg(long)]
        out: PathBuf,
        /// MFeval mode number (e.g. 121).
        #[arg(long, default_value_t = 121)]
        mode: u32,
        /// Camber [rad].
        #[arg(long, default_value_t = 0.0)]
        gamma: f64,
        /// Speed [m/s] (default: the file's LONGVL).
        #[arg(long)]
        vx: Option<f64>,
        /// SVG plot with axes, units and a legend per load (default: the CSV path with extension
        /// .svg; opens in any browser).
        #[arg(long)]
        svg: Option<PathBuf>,
    },
    /// Convert a Magic Formula .tir file into an rFactor TBC compound (thesis App. B method).
    ToTbc {
        /// TNO .tir file.
        file: PathBuf,
        /// Static wheel load for the camber analysis [N] (thesis: 120 kg front, 165 kg rear).
        #[arg(long)]
        static_load: f64,
        /// Load of the pneumatic-trail measurement [N] (thesis: 980.7 front, 1471.0 rear).
        #[arg(long)]
        trail_load: f64,
        /// Output TBC text file.
        #[arg(long)]
        out: PathBuf,
        /// Compound name.
        #[arg(long, default_value = "converted")]
        name: String,
    },
    /// Compare the Magic Formula against MFeval reference CSVs in DIR and print the error table.
    CheckReference {
        /// Folder with mfeval_<tir>_mode<NNN>.csv and the .tir files.
        dir: PathBuf,
    },
    /// Evaluate a list of operating points (CSV header `Fz,kappa,alpha,gamma,phit,Vx`, SI).
    Eval {
        /// TNO .tir file.
        file: PathBuf,
        /// Input CSV.
        #[arg(long)]
        input: PathBuf,
        /// MFeval mode number (111, 121, 122, 211, 221, 222, ...).
        #[arg(long, default_value_t = 121)]
        mode: u32,
        /// Output CSV: the six inputs, then MFeval's output columns in MFeval's order.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Run one command, printing a summary to stdout.
pub fn run(cmd: TyreCommand) -> Result<()> {
    match cmd {
        TyreCommand::Curves {
            file,
            fz,
            out,
            mode,
            gamma,
            vx,
            svg,
        } => {
            let tyre = load(&file)?;
            let mode_no = mode;
            let mode = parse_mode(mode)?;
            let vx = vx.unwrap_or(tyre.p.LONGVL);
            let csv = curves_csv(&tyre, &fz, mode, gamma, vx)?;
            write_atomic(&out, csv.as_bytes())?;
            println!(
                "wrote {} ({} loads × 3 curves) from {}",
                out.display(),
                fz.len(),
                file.display()
            );
            let svg = svg.unwrap_or_else(|| out.with_extension("svg"));
            let title = format!(
                "{}: MF mode {mode_no}, camber {gamma} rad, Vx {vx:.1} m/s",
                file.file_name().map_or(file.display().to_string(), |n| n
                    .to_string_lossy()
                    .into_owned())
            );
            write_svg(&svg, &title, &tyre, &fz, mode, gamma, vx)?;
            let colours: Vec<String> = fz
                .iter()
                .enumerate()
                .map(|(i, f)| {
                    format!(
                        "{} = {f} N",
                        crate::plot::LOAD_COLOURS[i % crate::plot::LOAD_COLOURS.len()].0
                    )
                })
                .collect();
            println!(
                "wrote {} (panels: Fy-alpha, Fx-kappa, Mz-alpha; {})",
                svg.display(),
                colours.join(", ")
            );
        }
        TyreCommand::ToTbc {
            file,
            static_load,
            trail_load,
            out,
            name,
        } => {
            let tyre = load(&file)?;
            let settings = crate::tbc::convert::ConversionSettings::thesis(static_load, trail_load);
            let c = crate::tbc::convert::mf_to_tbc(&tyre, &settings, &name)
                .map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?;
            let text = crate::tbc::write_tbc(
                &c,
                &format!(
                    "converted by rigsim-tyre from {} (thesis App. B method)",
                    file.display()
                ),
            );
            write_atomic(&out, text.as_bytes())?;
            println!("wrote {}", out.display());
            println!("DryLatLong=({:.4}, {:.4}) LoadSensLat=({:.6}, {:.4}, {}) LoadSensLong=({:.6}, {:.4}, {})",
                c.dry_lat_long.0, c.dry_lat_long.1, c.load_sens_lat.0, c.load_sens_lat.1, c.load_sens_lat.2,
                c.load_sens_long.0, c.load_sens_long.1, c.load_sens_long.2);
            println!("LatPeak=({:.4}, {:.4}, {}) LongPeak=({:.4}, {:.4}, {}) CamberLatLong=({:.4}, {:.4}, {:.4}) PneumaticTrail={:.4e}",
                c.lat_peak.0, c.lat_peak.1, c.lat_peak.2, c.long_peak.0, c.long_peak.1, c.long_peak.2,
                c.camber_lat_long.0, c.camber_lat_long.1, c.camber_lat_long.2, c.pneumatic_trail_m_per_n);
        }
        TyreCommand::CheckReference { dir } => {
            let report = crate::reference::check_reference(&dir)?;
            println!("{report}");
            if !report.all_pass() {
                bail!("{} values outside tolerance", report.failures());
            }
        }
        TyreCommand::Eval {
            file,
            input,
            mode,
            out,
        } => {
            let tyre = load(&file)?;
            let mode = parse_mode(mode)?;
            let rows = read_operating_points(&input)?;
            let csv = eval_csv(&tyre, &rows, mode)?;
            write_atomic(&out, csv.as_bytes())?;
            println!(
                "wrote {} ({} rows, mode {})",
                out.display(),
                rows.len(),
                mode.number()
            );
        }
    }
    Ok(())
}

/// Load a .tir file and say which keys took MFeval's readTIR defaults and which were unknown.
fn load(file: &Path) -> Result<Tyre> {
    let t = Tyre::from_file(file)?;
    if !t.defaulted_keys().is_empty() {
        println!(
            "{}: {} keys absent, readTIR defaults used: {}",
            file.display(),
            t.defaulted_keys().len(),
            t.defaulted_keys().join(" ")
        );
    }
    if !t.unknown_keys().is_empty() {
        let k: Vec<&str> = t.unknown_keys().iter().map(|u| u.key.as_str()).collect();
        println!(
            "{}: {} keys not used: {}",
            file.display(),
            k.len(),
            k.join(" ")
        );
    }
    Ok(t)
}

fn parse_mode(n: u32) -> Result<Mode> {
    Mode::from_mfeval(n).map_err(|e| anyhow::anyhow!("--mode: {e}"))
}

/// Curves as CSV text: per load, alpha and kappa sweeps of ±0.3 in 121 points.
pub fn curves_csv(tyre: &Tyre, loads_n: &[f64], mode: Mode, gamma: f64, vx: f64) -> Result<String> {
    if loads_n.is_empty() || loads_n.iter().any(|f| !f.is_finite() || *f <= 0.0) {
        bail!("--fz: expected positive loads in N, got {loads_n:?}");
    }
    let mut s = String::from("curve,Fz,slip,Fx,Fy,Mz\n");
    for &fz in loads_n {
        for i in 0..=120 {
            let a = -0.3 + 0.005 * i as f64;
            let o = tyre.evaluate(&TyreInput::new(fz, 0.0, a, gamma, 0.0, vx), mode);
            s.push_str(&format!("Fy-alpha,{fz},{a},{},{},{}\n", o.fx, o.fy, o.mz));
        }
        for i in 0..=120 {
            let k = -0.3 + 0.005 * i as f64;
            let o = tyre.evaluate(&TyreInput::new(fz, k, 0.0, gamma, 0.0, vx), mode);
            s.push_str(&format!("Fx-kappa,{fz},{k},{},{},{}\n", o.fx, o.fy, o.mz));
        }
        for i in 0..=120 {
            let a = -0.3 + 0.005 * i as f64;
            let o = tyre.evaluate(&TyreInput::new(fz, 0.0, a, gamma, 0.0, vx), mode);
            s.push_str(&format!("Mz-alpha,{fz},{a},{},{},{}\n", o.fx, o.fy, o.mz));
        }
    }
    Ok(s)
}

/// Draw the curves SVG via a temporary file in the same folder, then rename.
fn write_svg(
    path: &Path,
    title: &str,
    tyre: &Tyre,
    loads: &[f64],
    mode: Mode,
    gamma: f64,
    vx: f64,
) -> Result<()> {
    let mut panels: [crate::plot::Panel; 3] = Default::default();
    for (i, &fz) in loads.iter().enumerate() {
        let sweep = |f: &dyn Fn(f64) -> (f64, f64)| {
            (0..=120)
                .map(|j| f(-0.3 + 0.005 * j as f64))
                .collect::<Vec<_>>()
        };
        panels[0].push((
            i,
            sweep(&|a| {
                (
                    a,
                    tyre.evaluate(&TyreInput::new(fz, 0.0, a, gamma, 0.0, vx), mode)
                        .fy,
                )
            }),
        ));
        panels[1].push((
            i,
            sweep(&|k| {
                (
                    k,
                    tyre.evaluate(&TyreInput::new(fz, k, 0.0, gamma, 0.0, vx), mode)
                        .fx,
                )
            }),
        ));
        panels[2].push((
            i,
            sweep(&|a| {
                (
                    a,
                    tyre.evaluate(&TyreInput::new(fz, 0.0, a, gamma, 0.0, vx), mode)
                        .mz,
                )
            }),
        ));
    }
    let svg = crate::plot::curves_svg(title, &panels, loads)?;
    write_atomic(path, svg.as_bytes())
}

/// Read `Fz,kappa,alpha,gamma,phit,Vx` rows; errors name the file, line and column.
pub fn read_operating_points(path: &Path) -> Result<Vec<[f64; 6]>> {
    const COLS: [&str; 6] = ["Fz", "kappa", "alpha", "gamma", "phit", "Vx"];
    let mut rdr =
        csv::Reader::from_path(path).with_context(|| format!("opening {}", path.display()))?;
    let header: Vec<String> = rdr
        .headers()
        .with_context(|| format!("{}: header", path.display()))?
        .iter()
        .map(|h| h.trim().to_string())
        .collect();
    if header.len() < 6 || header[..6] != COLS {
        bail!("{}: header must start with Fz,kappa,alpha,gamma,phit,Vx (SI: N, -, rad, rad, 1/m, m/s); found {}",
            path.display(), header.join(","));
    }
    let mut rows = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let line = i + 2;
        let rec = rec.with_context(|| format!("{}: line {line}", path.display()))?;
        let mut r = [0.0; 6];
        for (j, name) in COLS.iter().enumerate() {
            let txt = rec.get(j).unwrap_or("").trim();
            r[j] = txt.parse::<f64>().with_context(|| {
                format!(
                    "{}: line {line}, column {name}: '{txt}' is not a number",
                    path.display()
                )
            })?;
        }
        rows.push(r);
    }
    Ok(rows)
}

/// Evaluate rows; output header = six inputs then MFeval's columns (with `iKya` computed as
/// MFeval does for one call: forward difference of Fy over the rows, last value repeated).
pub fn eval_csv(tyre: &Tyre, rows: &[[f64; 6]], mode: Mode) -> Result<String> {
    let outs: Vec<TyreOutput> = rows
        .iter()
        .map(|r| tyre.evaluate(&TyreInput::new(r[0], r[1], r[2], r[3], r[4], r[5]), mode))
        .collect();
    // MFeval differentiates against the processed alpha; without limit checks that is the input.
    let alpha: Vec<f64> = rows
        .iter()
        .map(|r| {
            let mut a = r[2];
            if mode.limit_checks {
                let speed_sum = r[5].abs() + (a.tan() * r[5]).abs();
                if speed_sum < tyre.p.VXLOW {
                    a *= speed_sum / tyre.p.VXLOW;
                }
                a = a.clamp(tyre.p.ALPMIN, tyre.p.ALPMAX);
            }
            a
        })
        .collect();
    let ikya: Vec<f64> = if outs.len() > 1 {
        let mut d: Vec<f64> = (0..outs.len() - 1)
            .map(|i| (outs[i + 1].fy - outs[i].fy) / (alpha[i + 1] - alpha[i]))
            .collect();
        d.push(*d.last().unwrap());
        d
    } else {
        vec![0.0; outs.len()]
    };
    let mut s = String::from("Fz,kappa,alpha,gamma,phit,Vx");
    let kxk_pos = OUTPUT_COLUMNS.len() - 1; // MFeval order: ..., sigmay, iKya, Kxk
    for (i, c) in OUTPUT_COLUMNS.iter().enumerate() {
        if i == kxk_pos {
            s.push_str(",iKya");
        }
        s.push(',');
        s.push_str(c);
    }
    s.push('\n');
    for (k, (r, o)) in rows.iter().zip(&outs).enumerate() {
        let mut line = r.iter().map(|v| fmt(*v)).collect::<Vec<_>>().join(",");
        for (i, v) in o.values().iter().enumerate() {
            if i == kxk_pos {
                line.push(',');
                line.push_str(&fmt(ikya[k]));
            }
            line.push(',');
            line.push_str(&fmt(*v));
        }
        s.push_str(&line);
        s.push('\n');
    }
    Ok(s)
}

/// Shortest round-trip decimal; NaN/Inf spelled as MFeval's CSVs do.
fn fmt(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 {
            "Inf".into()
        } else {
            "-Inf".into()
        }
    } else {
        format!("{v}")
    }
}

/// Write via a temporary file in the same folder, then rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut tmp = tempfile::NamedTempFile::new_in(dir)
        .with_context(|| format!("creating a temporary file in {}", dir.display()))?;
    tmp.write_all(bytes)
        .with_context(|| format!("writing {}", path.display()))?;
    tmp.persist(path)
        .with_context(|| format!("renaming into {}", path.display()))?;
    Ok(())
}
