//! The `rigsim tyre` commands, run through `rigsim_tyre::cli::run` on temporary files.

use rigsim_tyre::cli::{run, TyreCommand};
use std::path::PathBuf;

fn data(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

#[test]
fn eval_reproduces_mfeval_rows_and_writes_its_columns() {
    // The first alpha sweep (11 rows) of an MFeval reference file: its six inputs in, every
    // output column compared with MFeval's (same header, same order).
    let refcsv = std::fs::read_to_string(data(
        "tests/data/reference/mfeval_MagicFormula61_Paramerters_mode111.csv",
    ))
    .unwrap();
    let lines: Vec<&str> = refcsv.lines().take(12).collect(); // header + one 11-row alpha sweep
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.csv");
    let mut inp = String::from("Fz,kappa,alpha,gamma,phit,Vx\n");
    for l in &lines[1..] {
        inp.push_str(&l.split(',').take(6).collect::<Vec<_>>().join(","));
        inp.push('\n');
    }
    std::fs::write(&input, inp).unwrap();
    let out = dir.path().join("out.csv");
    run(TyreCommand::Eval {
        file: data("tests/data/reference/MagicFormula61_Paramerters.tir"),
        input,
        mode: 111,
        out: out.clone(),
    })
    .unwrap();
    let got = std::fs::read_to_string(&out).unwrap();
    let got: Vec<&str> = got.lines().collect();
    assert_eq!(got[0], lines[0], "same header as MFeval's CSVs");
    for (g, r) in got[1..].iter().zip(&lines[1..]) {
        let g: Vec<f64> = g.split(',').map(|v| v.parse().unwrap()).collect();
        let r: Vec<f64> = r.split(',').map(|v| v.parse().unwrap()).collect();
        for (i, (a, b)) in g.iter().zip(&r).enumerate() {
            assert!(
                (a - b).abs() <= 1e-6 * b.abs().max(1.0),
                "column {i}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn eval_rejects_bad_input_with_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.csv");
    std::fs::write(
        &input,
        "Fz,kappa,alpha,gamma,phit,Vx\n1000,0,0.1,0,0,10\n1000,x,0,0,0,10\n",
    )
    .unwrap();
    let out = dir.path().join("out.csv");
    let err = run(TyreCommand::Eval {
        file: data("tests/data/reference/FSAE_Defaults.tir"),
        input,
        mode: 121,
        out: out.clone(),
    })
    .unwrap_err();
    let msg = format!("{err:#}");
    assert!(msg.contains("line 3") && msg.contains("kappa"), "{msg}");
    assert!(!out.exists(), "nothing half-written");
}

#[test]
fn curves_writes_csv_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("curves.csv");
    run(TyreCommand::Curves {
        file: data("../../../vehicles/f312/tyres/front.tir"),
        fz: vec![1200.0, 2200.0, 3500.0],
        out: out.clone(),
        mode: 121,
        gamma: 0.0,
        vx: None,
        svg: None,
    })
    .unwrap();
    let csv = std::fs::read_to_string(&out).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3 * 3 * 121);
    assert!(csv.starts_with("curve,Fz,slip,Fx,Fy,Mz\n"));
    let svg = std::fs::read_to_string(dir.path().join("curves.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    // axes with units, panel titles, and a legend entry per load
    for text in [
        "Fy [N]",
        "Fx [N]",
        "Mz [N·m]",
        "slip angle alpha [rad]",
        "Lateral force",
    ] {
        assert!(svg.contains(text), "no '{text}' in the plot");
    }
    for load in ["Fz = 1200 N", "Fz = 2200 N", "Fz = 3500 N"] {
        assert_eq!(
            svg.matches(load).count(),
            3,
            "legend '{load}' in each panel"
        );
    }
}

#[test]
fn check_reference_and_to_tbc_run() {
    run(TyreCommand::CheckReference {
        dir: data("tests/data/reference"),
    })
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("front.tbc");
    run(TyreCommand::ToTbc {
        file: data("../../../vehicles/f312/tyres/front.tir"),
        static_load: 1177.2,
        trail_load: 980.7,
        out: out.clone(),
        name: "F3 front".into(),
    })
    .unwrap();
    let c =
        rigsim_tyre::tbc::parse_tbc(&std::fs::read_to_string(&out).unwrap(), "front.tbc").unwrap();
    assert_eq!(c.name, "F3 front");
}
