//! Lap sweeps: the sweep file's `manoeuvre = "lap"` (and its refusals), the track's place
//! (only the working directory's tracks/), and real lap runs of the F312 with the autonomous
//! driver: deterministic, a plausible distance on the start straight, and a car launched far
//! too fast into the skidpad that cannot stay on the road.

use rigsim_schemas::{SweepManoeuvre, SweepOutcome};
use rigsim_sweep::{plan, run_job, Base, Sweep, Table, TrackBase};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn load(text: &str) -> Result<Sweep, String> {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("s.toml");
    std::fs::write(&p, text).unwrap();
    Sweep::load(&p).map_err(|e| e.to_string())
}

/// A lap sweep of two rear-downforce values on `track`, `seconds` long, from `kmh`.
fn lap_file(track: &str, kmh: f64, seconds: f64, extra: &str) -> String {
    format!(
        r#"name = "lap"
vehicle = "f312"
combine = "rows"
[run]
manoeuvre = "lap"
track = "{track}"
speed = {{ value = {kmh}, unit = "km/h", source = "test" }}
duration = {{ value = {seconds}, unit = "s", source = "test" }}
{extra}
[[parameter]]
name = "rear_downforce"
unit = "%"
values = [100, 50]
"#
    )
}

#[test]
fn lap_file_reads_its_track_laps_and_grip_share() {
    let s = load(&lap_file(
        "tracks/default.toml",
        100.0,
        60.0,
        "laps = 2\ngrip_share = { value = 75, unit = \"%\", source = \"test\" }",
    ))
    .unwrap();
    // 75 % = 0.75; 100 km/h = 100 / 3.6 = 27.778 m/s
    assert_eq!(
        s.manoeuvre,
        SweepManoeuvre::Lap {
            grip_share: 0.75,
            laps: Some(2)
        }
    );
    assert_eq!(s.track.as_deref(), Some("tracks/default.toml"));
    assert!((s.speed_mps - 27.777_778).abs() < 1e-5);
    // without grip_share: the driver node's default 80 %
    let d = load(&lap_file("tracks/default.toml", 100.0, 60.0, "")).unwrap();
    assert_eq!(
        d.manoeuvre,
        SweepManoeuvre::Lap {
            grip_share: 0.8,
            laps: None
        }
    );
}

#[test]
fn bad_lap_files_are_refused_with_the_key() {
    let no_track = lap_file("x", 100.0, 10.0, "").replace("track = \"x\"\n", "");
    let e = load(&no_track).unwrap_err();
    assert!(e.contains("run.track") && e.contains("tracks/"), "{e}");
    let e = load(&lap_file("tracks/default.toml", 100.0, 10.0, "laps = 0")).unwrap_err();
    assert!(e.contains("run.laps") && e.contains("1..="), "{e}");
    let e = load(&lap_file(
        "tracks/default.toml",
        100.0,
        10.0,
        "grip_share = { value = 150, unit = \"%\", source = \"t\" }",
    ))
    .unwrap_err();
    assert!(e.contains("run.grip_share") && e.contains("range"), "{e}");
    let steer = lap_file("tracks/default.toml", 100.0, 10.0, "")
        .replace("name = \"rear_downforce\"", "name = \"steer_amplitude\"");
    let e = load(&steer).unwrap_err();
    assert!(
        e.contains("parameter[0].name") && e.contains("steers itself"),
        "{e}"
    );
    // a track on a scripted manoeuvre
    let weave = lap_file("tracks/default.toml", 100.0, 10.0, "").replace(
        "manoeuvre = \"lap\"",
        "manoeuvre = \"weave\"\namplitude = { value = 12.0, unit = \"deg\", source = \"t\" }\nfrequency = { value = 0.5, unit = \"Hz\", source = \"t\" }",
    );
    let e = load(&weave).unwrap_err();
    assert!(e.contains("run.track") && e.contains("only for"), "{e}");
}

/// Only files inside the working directory's tracks/ are tracks: not another directory's file,
/// not a way out with `..`, not a missing file.
#[test]
fn tracks_outside_tracks_dir_are_refused() {
    let r = root();
    for bad in [
        "sweeps/aero-balance.toml",
        "tracks/../vehicles/f312/setup.toml",
        "Cargo.toml",
    ] {
        let e = TrackBase::load(&r, bad).unwrap_err().to_string();
        assert!(
            e.contains("is not a file inside") && e.contains("tracks"),
            "{bad}: {e}"
        );
    }
    let e = TrackBase::load(&r, "tracks/none.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("tracks/none.toml"), "{e}");
    let t = TrackBase::load(&r, "tracks/default.toml").unwrap();
    assert_eq!(t.path, "tracks/default.toml");
}

fn jobs_for(text: &str, track: &str) -> (Base, TrackBase, Vec<rigsim_schemas::SweepJobSpec>) {
    let s = load(text).unwrap();
    let b = Base::load(&root().join("vehicles"), "f312").unwrap();
    let t = TrackBase::load(&root(), track).unwrap();
    let j = plan::jobs(&s, &b, Some(&t)).unwrap();
    (b, t, j)
}

/// 4 s of the default circuit from the grid at 100 km/h (27.78 m/s): the grid is 25 m before
/// the line and the first corner 450 m after it, so the whole run is on the start straight,
/// where the driver has no reason to brake. By hand: at least 27.78 · 4 = 111 m less a margin
/// for lifting (> 100 m), and under 4 s at 300 km/h (83.3 m/s, beyond an F3's top speed) =
/// 333 m; no timed lap (a lap of ~3.9 km takes more than 45 s even at 300 km/h). The same job
/// twice gives the same bits; the table shows the lap columns.
#[test]
fn a_lap_run_is_deterministic_and_covers_the_straight() {
    let (b, t, jobs) = jobs_for(
        &lap_file("tracks/default.toml", 100.0, 4.0, ""),
        "tracks/default.toml",
    );
    let one = run_job(&b, Some(&t), &jobs[0]).unwrap();
    let again = run_job(&b, Some(&t), &jobs[0]).unwrap();
    assert_eq!(one, again, "the same lap job gave different results");
    println!("4 s from the grid: {one:?}");
    assert_eq!(one.outcome, SweepOutcome::Success, "{one:?}");
    let lap = one.lap.expect("a lap run reports its distance");
    assert!(
        lap.distance_m > 100.0 && lap.distance_m < 333.0,
        "{} m in 4 s from 100 km/h",
        lap.distance_m
    );
    assert_eq!(lap.laps, 0);
    assert_eq!(lap.best_lap_s, None);
    // the driver follows the centreline of a 12 m road: well inside its 6 m half-width
    assert!(lap.max_abs_offset_m < 6.0, "{}", lap.max_abs_offset_m);
    assert!(one.steering_sensitivity_deg_per_g.is_none());
    let s = load(&lap_file("tracks/default.toml", 100.0, 4.0, "")).unwrap();
    let table = Table::new(&s, &[Ok(one.clone()), Ok(one)]);
    let text = table.text();
    assert!(
        text.contains("distance [m]") && text.contains("best lap [s]"),
        "{text}"
    );
    assert!(text.contains("laps of tracks/default.toml"), "{text}");
}

/// A job for another copy of the track (digest differs) or without the track loaded is refused.
#[test]
fn other_track_data_is_refused() {
    let (b, t, mut jobs) = jobs_for(
        &lap_file("tracks/default.toml", 100.0, 1.0, ""),
        "tracks/default.toml",
    );
    let e = run_job(&b, None, &jobs[0]).unwrap_err().to_string();
    assert!(e.contains("not loaded here"), "{e}");
    jobs[0].track.as_mut().unwrap().digest ^= 1;
    let e = run_job(&b, Some(&t), &jobs[0]).unwrap_err().to_string();
    assert!(e.contains("differs from the caller's"), "{e}");
}

/// The skidpad is a 50 m radius circle, 10 m wide. Rolling onto it at 288 km/h (80 m/s) needs
/// v²/R = 6400 / 50 = 128 m/s² (13 g) to follow it: several times what any racing tyre gives,
/// even with the F312's downforce (its runs peak under 4 g). At, say, 3.5 g (34 m/s²) the car's
/// path has radius 6400 / 34 = 188 m, which departs from the circle by x²/2 · (1/50 − 1/188):
/// 5.75 m (half-width plus about half the axle track) after x ≈ 28 m, a third of a second, in
/// which braking takes off no more than ~12 m/s. So the car must leave the road or spin (by
/// hand); either way the run does not succeed, and it ends well inside its 3 s.
#[test]
fn far_too_fast_into_the_skidpad_does_not_stay_on() {
    let (b, t, jobs) = jobs_for(
        &lap_file("tracks/skidpad.toml", 288.0, 3.0, ""),
        "tracks/skidpad.toml",
    );
    let r = run_job(&b, Some(&t), &jobs[0]).unwrap();
    println!("skidpad at 288 km/h: {r:?}");
    match r.outcome {
        SweepOutcome::OffTrack {
            t_s,
            lateral_offset_m,
        } => {
            // beyond 5 m half-width + margin, judged 0.5 s after it began
            assert!(lateral_offset_m.abs() > 5.0, "{r:?}");
            assert!(
                t_s + 0.5 <= r.simulated_s + 1e-6 && r.simulated_s < 3.0,
                "{r:?}"
            );
        }
        SweepOutcome::Spin { .. } => assert!(r.simulated_s < 3.0, "{r:?}"),
        other => panic!("stayed on the skidpad at 288 km/h: {other:?} ({r:?})"),
    }
}
