//! Issue 18 §1 / §6: the same session as a 50 Hz CSV, a 1 kHz CSV, a MoTeC-style CSV through the
//! shipped example map and a logger MCAP gives the same standard channels within rounding; and
//! one test per bad-input error.

mod common;

use common::{every_nth, lockstep_weave};
use rigsim_gap::{import, import_to_file, ImportOptions};
use rigsim_logger::{FileOptions, LogFile, LogRecord, SessionInfo};
use rigsim_physics::channels::Channels;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
}

fn at50() -> ImportOptions {
    ImportOptions {
        rate_hz: Some(50.0),
    }
}

/// The run's channels as a MoTeC i2 CSV export in the layout and units of
/// `examples/motec_i2.toml`: metadata block, names row, units row, two blank rows, quoted cells.
/// Units as a UK team might set them: mph, G, psi; values with 6 decimals.
fn motec_csv(c: &Channels) -> String {
    const MPH_KMH: f64 = 1.609_344; // 1 mile = 1609.344 m
    const BAR_PSI: f64 = 14.503_773_800_721_813; // 1 bar = 1e5 Pa / 6894.757293168 Pa
    let cols: &[(&str, &str, &str, f64)] = &[
        ("Time", "s", "t", 1.0),
        ("Ground Speed", "mph", "speed", 1.0 / MPH_KMH),
        ("Steering Angle", "deg", "steer_angle", 1.0),
        ("Steering Torque", "Nm", "steer_torque", 1.0),
        ("G Force Lat", "G", "ay", 1.0),
        ("G Force Long", "G", "ax", 1.0),
        ("Yaw Rate", "deg/s", "yaw_rate", 1.0),
        ("Throttle Pos", "%", "throttle", 1.0),
        ("Brake Pres Front", "psi", "brake_pressure", BAR_PSI),
        ("Gear", "", "gear", 1.0),
        ("Engine RPM", "rpm", "rpm", 1.0),
    ];
    let mut s = String::from(
        "\"Format\",\"MoTeC CSV File\",,,\"Workbook\",\"rigsim test\"\n\"Venue\",\"rigsim\",,,\"Worksheet\",\"Lap\"\n\"Vehicle\",\"F312\"\n\"Driver\",\"lockstep\"\n\"Sample Rate\",\"100.000\",\"Hz\"\n\n",
    );
    let q = |v: &[String]| {
        v.iter()
            .map(|x| format!("\"{x}\""))
            .collect::<Vec<_>>()
            .join(",")
    };
    s += &q(&cols.iter().map(|c| c.0.to_string()).collect::<Vec<_>>());
    s += "\n";
    s += &q(&cols.iter().map(|c| c.1.to_string()).collect::<Vec<_>>());
    s += "\n\n\n";
    for r in 0..c.len() {
        let cells: Vec<String> = cols
            .iter()
            .map(|(_, _, std, f)| format!("{:.6}", c.column(std).unwrap()[r] * f))
            .collect();
        s += &q(&cells);
        s += "\n";
    }
    s
}

fn write_mcap(path: &Path, run: &common::LockstepRun, every: usize) {
    let session = SessionInfo {
        rig: "test".into(),
        ..SessionInfo::default()
    };
    let mut f = LogFile::create(
        path,
        &FileOptions::default(),
        &session,
        &[],
        0,
        std::time::SystemTime::now(),
    )
    .unwrap();
    // Publish times on another clock (monotonic, 5 s ahead of simulation time).
    let mono0: i64 = 5_000_000_000;
    for (k, (vs, st)) in run
        .vehicle_states
        .iter()
        .zip(&run.steering_torques)
        .enumerate()
        .step_by(every)
    {
        let mut vs = vs.clone();
        let mut st = st.clone();
        vs.header.seq = k as u64;
        st.header.seq = k as u64;
        vs.header.sent_mono_ns = mono0 + vs.header.sim_time_ns;
        st.header.sent_mono_ns = mono0 + st.header.sim_time_ns;
        for (key, payload, sent) in [
            (
                "rigsim/test/vehicle/state",
                rigsim_schemas::encode(&vs),
                vs.header.sent_mono_ns,
            ),
            (
                "rigsim/test/steering/torque",
                rigsim_schemas::encode(&st),
                st.header.sent_mono_ns,
            ),
        ] {
            f.write(&LogRecord {
                key: key.into(),
                payload,
                received_mono_ns: sent + 200_000,
            })
            .unwrap();
        }
    }
    f.finish(&BTreeMap::new()).unwrap();
}

/// Channels both have, compared value by value: within `tol` (absolute, in the standard unit).
fn assert_same(a: &Channels, b: &Channels, what: &str, tol: f64) -> usize {
    assert_eq!(a.len(), b.len(), "{what}: sample count");
    let mut compared = 0;
    for name in a.names() {
        let (Some(x), Some(y)) = (a.column(name), b.column(name)) else {
            continue;
        };
        assert_eq!(a.unit(name), b.unit(name), "{what}: unit of {name}");
        let worst = x
            .iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(worst <= tol, "{what}: {name} differs by up to {worst}");
        compared += 1;
    }
    compared
}

#[test]
fn four_sources_of_one_session_give_the_same_standard_channels() {
    let run = lockstep_weave(8.0);
    let dir = tempfile::tempdir().unwrap();
    let c1k = &run.channels_1khz;
    let p1k = dir.path().join("s1k.csv");
    c1k.write(&p1k).unwrap();
    let p50 = dir.path().join("s50.csv");
    every_nth(c1k, 20).write(&p50).unwrap();
    let pmotec = dir.path().join("motec.csv");
    std::fs::write(&pmotec, motec_csv(&every_nth(c1k, 10))).unwrap();
    let pmcap = dir.path().join("run.mcap");
    write_mcap(&pmcap, &run, 1);

    // The 50 Hz file at its own median rate: the reference.
    let reference = import(&p50, None, &ImportOptions::default()).unwrap();
    assert_eq!(reference.len(), 400);
    let from_1k = import(&p1k, None, &at50()).unwrap();
    let from_motec = import(&pmotec, Some(&examples().join("motec_i2.toml")), &at50()).unwrap();
    let from_mcap = import(&pmcap, None, &at50()).unwrap();

    // Rounding: each CSV holds 6 decimals (±5e-7); mph and psi cells add up to 5e-7 × 1.61.
    let tol = 2e-6;
    assert_eq!(assert_same(&reference, &from_1k, "1 kHz CSV", tol), 24);
    assert_eq!(assert_same(&reference, &from_motec, "MoTeC CSV", tol), 11);
    // The MCAP holds everything but the wheel speeds (no rolling radius in the log).
    assert_eq!(assert_same(&reference, &from_mcap, "logger MCAP", tol), 20);
    // The session moves: the comparison is not of constants.
    let ay = reference.column("ay").unwrap();
    assert!(
        ay.iter().cloned().fold(0.0, f64::max) > 0.5,
        "weave reaches 0.5 g"
    );
}

#[test]
fn uneven_time_stamps_are_resampled_by_linear_interpolation() {
    // ay = 0.1 t [g] sampled at uneven times around 100 Hz; the grid gets exact line values.
    let mut s = String::from("t,speed,steer_angle,ay\ns,km/h,deg,g\n");
    let mut t = 0.0;
    for k in 0..200 {
        let _ = writeln!(s, "{t:.6},100,{:.6},{:.6}", 2.0 * t, 0.1 * t);
        t += if k % 3 == 0 { 0.013 } else { 0.0085 };
    }
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("uneven.csv");
    std::fs::write(&p, s).unwrap();
    let c = import(&p, None, &ImportOptions::default()).unwrap();
    let tt = c.column("t").unwrap();
    // median step 8.5 ms
    assert!(((tt[1] - tt[0]) - 0.0085).abs() < 1e-9);
    for (t, ay) in tt.iter().zip(c.column("ay").unwrap()) {
        assert!((ay - 0.1 * t).abs() < 1e-6, "t {t}: {ay}");
    }
}

#[test]
fn the_windarab_example_reads_through_its_map() {
    let c = import(
        &examples().join("windarab_export.txt"),
        Some(&examples().join("windarab.toml")),
        &ImportOptions::default(),
    )
    .unwrap();
    // First data row of the example: vCar 30,0 m/s = 108 km/h; gLat 9,80665 m/s² = 1 g;
    // aSteerWheel 0,1745329 rad = 10.0000 deg; pBrakeF 250 kPa = 2.5 bar (hand conversions).
    assert!((c.column("speed").unwrap()[0] - 108.0).abs() < 1e-9);
    assert!((c.column("ay").unwrap()[0] - 1.0).abs() < 1e-9);
    assert!((c.column("steer_angle").unwrap()[0] - 10.0).abs() < 1e-4);
    assert!((c.column("brake_pressure").unwrap()[0] - 2.5).abs() < 1e-9);
    assert!(
        (c.column("t").unwrap()[1] - 0.05).abs() < 1e-12,
        "20 Hz file"
    );
}

#[test]
fn the_motec_example_reads_through_its_map() {
    let c = import(
        &examples().join("motec_i2_export.csv"),
        Some(&examples().join("motec_i2.toml")),
        &ImportOptions::default(),
    )
    .unwrap();
    // First data row: 62.137119 mph = 100.0000 km/h (× 1.609344); 1.450377 psi = 0.1 bar.
    assert!((c.column("speed").unwrap()[0] - 100.0).abs() < 1e-5);
    assert!((c.column("brake_pressure").unwrap()[0] - 0.1).abs() < 1e-6);
    assert_eq!(c.unit("ay"), Some("g"));
}

// ---- bad input: one test per error, each also checks that nothing was written ----

/// Import `text` (as a file named `name`) with an optional map; the error text, and the output
/// file must not exist.
fn refused(name: &str, text: &str, map: Option<&str>) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    let mp = map.map(|m| {
        let mp = dir.path().join("map.toml");
        std::fs::write(&mp, m).unwrap();
        mp
    });
    let out = dir.path().join("out.csv");
    let e = import_to_file(&p, mp.as_deref(), &ImportOptions::default(), &out).unwrap_err();
    assert!(!out.exists(), "nothing written on error");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1 + map.is_some() as usize,
        "no temp file left"
    );
    e.to_string()
        .replace(&format!("{}/", dir.path().display()), "")
}

fn rows(n: usize, f: impl Fn(usize) -> String) -> String {
    (0..n).map(|k| f(k) + "\n").collect()
}

const HEAD: &str = "t,speed,steer_angle,ay\ns,km/h,deg,g\n";

#[test]
fn time_not_increasing_is_refused() {
    let text = HEAD.to_string()
        + &rows(50, |k| {
            let t = if k == 30 { 0.28 } else { k as f64 * 0.01 };
            format!("{t},100,1,0.1")
        });
    assert_eq!(
        refused("a.csv", &text, None),
        "a.csv: row 33, column 1 ('t' [s]): time 0.28 s is not after the previous sample's 0.29 s"
    );
}

#[test]
fn a_gap_in_time_is_refused() {
    let text = HEAD.to_string()
        + &rows(50, |k| {
            let t = k as f64 * 0.01 + if k >= 20 { 0.5 } else { 0.0 };
            format!("{t:.2},100,1,0.1")
        });
    let e = refused("a.csv", &text, None);
    assert!(
        e.starts_with("a.csv: row 23, column 1 ('t' [s]): a gap of 0.5100 s in time after 0.19 s (row 22, column 1 ('t' [s])), more than the 0.0500 s allowed"),
        "{e}"
    );
}

#[test]
fn nan_is_refused_with_row_column_and_unit() {
    let text = HEAD.to_string()
        + &rows(50, |k| {
            let ay = if k == 10 {
                "NaN".to_string()
            } else {
                "0.1".into()
            };
            format!("{},100,1,{ay}", k as f64 * 0.01)
        });
    assert_eq!(
        refused("a.csv", &text, None),
        "a.csv: row 13, column 4 ('ay' [g]): 'NaN' is not a number"
    );
}

#[test]
fn a_missing_required_channel_is_refused() {
    let text = "t,speed,ay\ns,km/h,g\n".to_string()
        + &rows(50, |k| format!("{},100,0.1", k as f64 * 0.01));
    assert_eq!(
        refused("a.csv", &text, None),
        "a.csv: required channel 'steer_angle' [deg] is missing; the file has: t, speed, ay (a foreign export needs --channel-map)"
    );
    let text = "t,speed,steer_angle\ns,km/h,deg\n".to_string()
        + &rows(50, |k| format!("{},100,1", k as f64 * 0.01));
    let e = refused("b.csv", &text, None);
    assert!(
        e.starts_with("b.csv: required channel (at least one of 'steer_torque' [Nm], 'ay' [g], 'yaw_rate' [deg/s]) is missing"),
        "{e}"
    );
}

#[test]
fn a_unit_that_contradicts_a_standard_channel_is_refused() {
    // In a standard-channels CSV: the physics crate's reader.
    let text = "t,speed,steer_angle,ay\ns,bar,deg,g\n0,1,1,1\n";
    assert_eq!(
        refused("a.csv", text, None),
        "a.csv: column 2 'speed': unit 'bar', expected 'km/h' for this standard channel"
    );
    // Through a map: a pressure cannot feed speed.
    let map = "[channels]\nt = { source = \"Time\" }\nspeed = { source = \"Speed\" }\nsteer_angle = { source = \"Steer\" }\nay = { source = \"Lat\" }\n";
    let text = "Time,Speed,Steer,Lat\ns,psi,deg,G\n".to_string()
        + &rows(50, |k| format!("{},1,1,1", k as f64 * 0.01));
    assert_eq!(
        refused("m.csv", &text, Some(map)),
        "m.csv: column 2 ('Speed' [psi]): unit 'psi' is a pressure, but the channel is a speed [km/h]: it cannot feed 'speed'"
    );
    // The map and the file disagree.
    let map2 = map.replace("source = \"Steer\"", "source = \"Steer\", unit = \"rad\"");
    let text = "Time,Speed,Steer,Lat\ns,kph,deg,G\n".to_string()
        + &rows(50, |k| format!("{},1,1,1", k as f64 * 0.01));
    let e = refused("m.csv", &text, Some(&map2));
    assert!(
        e.starts_with("m.csv: column 3 ('Steer' [deg]): the map ("),
        "{e}"
    );
    assert!(e.ends_with("says 'rad' but the file says 'deg'"), "{e}");
}

#[test]
fn an_unknown_unit_is_refused() {
    let map = "[channels]\nt = { source = \"Time\" }\nspeed = { source = \"Speed\" }\nsteer_angle = { source = \"Steer\" }\nay = { source = \"Lat\" }\n";
    let text = "Time,Speed,Steer,Lat\ns,furlong/fortnight,deg,G\n".to_string()
        + &rows(50, |k| format!("{},1,1,1", k as f64 * 0.01));
    let e = refused("m.csv", &text, Some(map));
    assert!(
        e.starts_with(
            "m.csv: column 2 ('Speed'): unknown unit 'furlong/fortnight' (known: s sec ms km/h"
        ),
        "{e}"
    );
}

#[test]
fn a_sample_rate_outside_20_hz_to_1_khz_is_refused() {
    let text = HEAD.to_string() + &rows(50, |k| format!("{},100,1,0.1", k as f64 * 0.1));
    assert_eq!(
        refused("a.csv", &text, None),
        "a.csv: median sample rate 10.000 Hz is outside the 20 Hz – 1 kHz the importer reads"
    );
}

#[test]
fn invert_flips_the_sign_of_a_mapped_channel() {
    let map = "[channels]\nt = { source = \"Time\", unit = \"s\" }\nspeed = { source = \"Speed\", unit = \"m/s\" }\nsteer_angle = { source = \"Steer\", unit = \"deg\", invert = true }\nay = { source = \"Lat\", unit = \"G\", invert = true }\n";
    let dir = tempfile::tempdir().unwrap();
    let (p, mp) = (dir.path().join("x.csv"), dir.path().join("m.toml"));
    std::fs::write(&mp, map).unwrap();
    std::fs::write(
        &p,
        "Time,Speed,Steer,Lat\n".to_string()
            + &rows(30, |k| format!("{},10,5,0.5", k as f64 * 0.02)),
    )
    .unwrap();
    // No units row in this file: [file] units defaults to "row", so the map must say "map".
    std::fs::write(&mp, format!("[file]\nunits = \"map\"\n{map}")).unwrap();
    let c = import(&p, Some(&mp), &ImportOptions::default()).unwrap();
    assert_eq!(c.column("speed").unwrap()[0], 36.0); // 10 m/s × 3.6
    assert_eq!(c.column("steer_angle").unwrap()[0], -5.0);
    assert_eq!(c.column("ay").unwrap()[0], -0.5);
}

#[test]
fn a_bad_mcap_message_is_refused_naming_topic_and_message() {
    // A vehicle state time going backwards in a logger file.
    let mut run = lockstep_weave(0.2);
    run.vehicle_states[100].header.sim_time_ns = 1_000_000;
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.mcap");
    write_mcap(&p, &run, 1);
    let e = import(&p, None, &ImportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("bad.mcap: message 101 of rigsim/test/vehicle/state (header.sim_time_ns [ns]): time 0.001 s is not after the previous sample's 0.1 s"),
        "{e}"
    );
}
