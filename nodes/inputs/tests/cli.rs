//! The `rigsim inputs` commands, through the same enum the root CLI will use.

use clap::Parser;
use rigsim_inputs::cli::{run, InputsCommand};

#[derive(Parser)]
struct Cli {
    #[command(subcommand)]
    cmd: InputsCommand,
}

fn parse(args: &[&str]) -> Result<InputsCommand, clap::Error> {
    Cli::try_parse_from(std::iter::once("inputs").chain(args.iter().copied())).map(|c| c.cmd)
}

#[test]
fn monitor_runs_with_mock_pedals_and_stops() {
    let cmd = parse(&[
        "monitor",
        "--mock",
        "braking-zone",
        "--seconds",
        "0.05",
        "--rate-hz",
        "100",
    ])
    .unwrap();
    run(cmd).unwrap();
}

#[test]
fn bad_arguments_are_refused_with_reasons() {
    let e = run(parse(&["monitor", "--mock", "wobble", "--seconds", "0.01"]).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown mock profile `wobble`"), "{e}");
    let e = run(parse(&["monitor", "--mock", "constant", "--rate-hz", "0"]).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("--rate-hz"), "{e}");
    assert!(
        parse(&["monitor", "--mock", "constant", "--replay", "x.csv"]).is_err(),
        "mock and replay conflict"
    );
    assert!(parse(&["calibrate", "--vid", "0xzz"]).is_err());
    let e = run(parse(&[
        "monitor",
        "--replay",
        "/nonexistent/run.csv",
        "--seconds",
        "0.01",
    ])
    .unwrap())
    .unwrap_err()
    .to_string();
    assert!(e.contains("/nonexistent/run.csv: cannot read"), "{e}");
}

#[test]
fn monitor_replays_a_csv() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("run.csv");
    std::fs::write(
        &p,
        "t,throttle,brake_pressure,gear\ns,%,bar,\n0,0,50,3\n0.02,100,0,4\n",
    )
    .unwrap();
    run(parse(&[
        "monitor",
        "--replay",
        p.to_str().unwrap(),
        "--seconds",
        "0.03",
    ])
    .unwrap())
    .unwrap();
}

/// Issue 16, item 7: `--mock` with no value runs the default profile (the braking zone).
#[test]
fn a_bare_mock_runs_the_braking_zone() {
    let cmd = parse(&["monitor", "--mock", "--seconds", "0.05", "--rate-hz", "100"]).unwrap();
    let InputsCommand::Monitor(m) = &cmd else {
        panic!("not monitor")
    };
    assert_eq!(m.source.mock.as_deref(), Some("braking-zone"));
    run(cmd).unwrap();
}

/// The node itself with a bare `--mock` (a process of its own, on a bus of its own).
#[test]
fn the_node_runs_with_a_bare_mock() {
    let rig = format!("bare-mock-{}", std::process::id());
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rigsim-inputs"))
        .args(["--mock", "--seconds", "0.2", "--rig", &rig])
        .args(["--connect", "none", "--listen", "tcp/127.0.0.1:0"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("mock pedals braking-zone:"), "{err}");
}
