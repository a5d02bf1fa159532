//! .tir parser behaviour: CRLF/LF, defaults, unknown keys, and error messages.

use rigsim_tyre::{MfVersion, TirError, Tyre};
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/reference")
        .join(name)
}

fn text(name: &str) -> String {
    String::from_utf8(std::fs::read(data(name)).unwrap()).unwrap()
}

#[test]
fn crlf_and_lf_give_identical_coefficients() {
    let crlf = text("MagicFormula61_Paramerters.tir");
    assert!(crlf.contains("\r\n"), "reference file is CRLF");
    let lf = crlf.replace("\r\n", "\n");
    let a = Tyre::parse(&crlf, "crlf").unwrap();
    let b = Tyre::parse(&lf, "lf").unwrap();
    assert_eq!(a.p, b.p);
    assert_eq!(a.version, MfVersion::Mf61);
    // Values straight from the file text.
    assert_eq!(a.p.FNOMIN, 6752.0);
    assert_eq!(a.p.PDY1, 1.0184);
    assert_eq!(a.p.MASS1, 10.0); // [INERTIA] MASS, not the [UNITS] MASS = 'kg'
    assert_eq!(a.string_value("TYRESIDE"), Some("RIGHT"));
}

#[test]
fn fittyp_selects_versions_and_missing_keys_take_readtir_defaults() {
    let t52 = Tyre::from_file(data("MagicFormula52_Paramerters.tir")).unwrap();
    assert_eq!(t52.version, MfVersion::Mf52);
    assert!(
        t52.shape_rows() > 0,
        "[SHAPE] table kept, not parsed as keys"
    );
    // The MF5.2 file has no pressure keys: readTIR's 220000 Pa applies (reference README).
    assert!(t52.defaulted_keys().contains(&"NOMPRES"));
    assert_eq!(t52.p.NOMPRES, 220000.0);
    assert_eq!(
        Tyre::from_file(data("MagicFormula62_Paramerters.tir"))
            .unwrap()
            .version,
        MfVersion::Mf62
    );
    // FITTYP 52 is accepted as MF5.2 too.
    let s = text("MagicFormula52_Paramerters.tir").replace(
        "FITTYP                   = 6 ",
        "FITTYP                   = 52",
    );
    assert_eq!(Tyre::parse(&s, "x").unwrap().version, MfVersion::Mf52);
}

#[test]
fn unknown_keys_are_kept_with_their_line() {
    // MF5.2 files carry keys MFeval ignores (e.g. QTZ1, MBELT, LGAX per the reference README).
    let t = Tyre::from_file(data("MagicFormula52_Paramerters.tir")).unwrap();
    let keys: Vec<&str> = t.unknown_keys().iter().map(|u| u.key.as_str()).collect();
    assert!(keys.contains(&"QTZ1") && keys.contains(&"LGAX"), "{keys:?}");
    assert!(t.unknown_keys().iter().all(|u| u.line > 0));
}

#[test]
fn malformed_value_names_file_line_and_key() {
    let s = text("MagicFormula61_Paramerters.tir").replace("= 1.0184 ", "= 1.0x84 ");
    let err = Tyre::parse(&s, "bad.tir").unwrap_err();
    let line = s.lines().position(|l| l.starts_with("PDY1")).unwrap() + 1;
    match &err {
        TirError::Bad {
            file, line: l, key, ..
        } => {
            assert_eq!((file.as_str(), *l, key.as_str()), ("bad.tir", line, "PDY1"));
        }
        other => panic!("unexpected {other:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("bad.tir") && msg.contains("PDY1") && msg.contains("1.0x84"),
        "{msg}"
    );
}

#[test]
fn missing_required_key_is_an_error() {
    let s: String = text("MagicFormula61_Paramerters.tir")
        .lines()
        .filter(|l| !l.starts_with("FNOMIN"))
        .map(|l| format!("{l}\n"))
        .collect();
    let err = Tyre::parse(&s, "nofz.tir").unwrap_err().to_string();
    assert!(err.contains("nofz.tir") && err.contains("FNOMIN"), "{err}");
}

#[test]
fn non_si_units_and_bad_lines_are_rejected() {
    let s = text("MagicFormula61_Paramerters.tir").replace("'meter'", "'mm'");
    let err = Tyre::parse(&s, "mm.tir").unwrap_err().to_string();
    assert!(err.contains("LENGTH") && err.contains("mm"), "{err}");
    let s = text("MagicFormula61_Paramerters.tir").replace("[MODEL]", "[MODEL]\r\nJUNK LINE");
    let err = Tyre::parse(&s, "junk.tir").unwrap_err().to_string();
    assert!(
        err.contains("junk.tir:") && err.contains("KEY = value"),
        "{err}"
    );
}

#[test]
fn checks_after_parsing_name_the_line_of_the_key() {
    // FITTYP and positivity are checked once the whole file is read; the error still points
    // at the line holding the offending value.
    let base = text("MagicFormula61_Paramerters.tir");
    let line_of = |s: &str, key: &str| s.lines().position(|l| l.starts_with(key)).unwrap() + 1;
    let s = base.replacen("= 61 ", "= 63 ", 1);
    assert!(
        s.lines()
            .any(|l| l.starts_with("FITTYP") && l.contains("= 63")),
        "edit applied"
    );
    match Tyre::parse(&s, "f63.tir").unwrap_err() {
        TirError::Bad {
            file,
            line,
            key,
            msg,
        } => {
            assert_eq!(
                (file.as_str(), line, key.as_str()),
                ("f63.tir", line_of(&s, "FITTYP"), "FITTYP")
            );
            assert!(msg.contains("63") && msg.contains("61 = MF6.1"), "{msg}");
        }
        other => panic!("unexpected {other:?}"),
    }
    let s = base.replacen("= 61 ", "= 61.5 ", 1);
    assert!(Tyre::parse(&s, "x")
        .unwrap_err()
        .to_string()
        .contains("FITTYP 61.5"));
    let vs = base
        .lines()
        .find(|l| l.starts_with("VERTICAL_STIFFNESS"))
        .unwrap();
    let s = base.replace(vs, "VERTICAL_STIFFNESS = -1 $bad");
    match Tyre::parse(&s, "neg.tir").unwrap_err() {
        TirError::Bad { line, key, msg, .. } => {
            assert_eq!(
                (line, key.as_str()),
                (line_of(&s, "VERTICAL_STIFFNESS"), "VERTICAL_STIFFNESS")
            );
            assert!(msg.contains("> 0"), "{msg}");
        }
        other => panic!("unexpected {other:?}"),
    }
}
