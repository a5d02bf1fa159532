//! A lap run: the vehicle's setup with the job's changes, driven round a track by the
//! autonomous driver (rigsim-physics `lap_drive`, the same stepping as the lockstep nodes),
//! from a rolling start on the grid, for the job's duration or until its timed laps are done.
//! Judged tick by tick: spin and divergence as a manoeuvre ([`Tracker`]), and off-track
//! ([`EdgeWatch`]). The driver plans at the job's fixed grip share with no variability, so a
//! job gives bit-identical results in any process.
//!
//! The driver follows the centreline (no racing line) and does not lap every car (it can spin
//! or run wide with a car it misjudges): a lap sweep with a fixed duration measures how far each
//! setup gets and whether it stays on the road in that time, and gives a lap time only where a
//! timed lap was completed.

use crate::digest::Fnv;
use crate::off_track::{margin_m, EdgeWatch, OFF_TRACK_HOLD_S};
use crate::outcome::{Sample, Tracker};
use crate::run::{apply, Base, JobError};
use rigsim_physics::channels::Channels;
use rigsim_physics::lap_drive::LapDrive;
use rigsim_physics::manoeuvre::fill_row;
use rigsim_schemas::{
    SweepJobSpec, SweepLapSummary, SweepManoeuvre, SweepOutcome, SweepRunSummary,
};
use rigsim_track::Track;
use std::path::{Path, PathBuf};

/// Every how many 1 ms ticks the state is folded into the run's digest (100 Hz, as a
/// manoeuvre's log).
const DIGEST_EVERY: u64 = 10;

/// A track as lap runs start from: loaded from the working directory's `tracks/`, with the
/// digest of its file.
#[derive(Debug, Clone)]
pub struct TrackBase {
    /// The path as the sweep file (and the job) names it, e.g. `tracks/default.toml`.
    pub path: String,
    pub file: PathBuf,
    pub track: Track,
    pub digest: u64,
}

/// FNV-1a of the track file's bytes.
pub fn track_digest(bytes: &[u8]) -> u64 {
    let mut h = Fnv::new();
    h.write(bytes);
    h.finish()
}

impl TrackBase {
    /// Loads `path` relative to `root` (the working directory), refusing any file that is not
    /// inside `root/tracks/` (after resolving `..` and links): a job names a track, it does not
    /// get to read arbitrary files on a worker.
    pub fn load(root: &Path, path: &str) -> Result<TrackBase, JobError> {
        let err = |message: String| JobError::Track {
            track: path.into(),
            message,
        };
        let tracks = root.join("tracks");
        let tracks = tracks.canonicalize().map_err(|e| {
            err(format!(
                "no tracks directory {}: {e} (lap runs take their track from the working directory's tracks/)",
                tracks.display()
            ))
        })?;
        let file = root
            .join(path)
            .canonicalize()
            .map_err(|e| err(format!("{}: {e}", root.join(path).display())))?;
        if !file.starts_with(&tracks) || !file.is_file() {
            return Err(err(format!(
                "{} is not a file inside {}: a lap's track must be a file under the working directory's tracks/ (e.g. tracks/default.toml)",
                file.display(),
                tracks.display()
            )));
        }
        let bytes = std::fs::read(&file).map_err(|e| err(format!("{}: {e}", file.display())))?;
        let text = String::from_utf8(bytes.clone())
            .map_err(|e| err(format!("{}: not UTF-8: {e}", file.display())))?;
        let track = Track::from_toml_str(&text, &file).map_err(|e| err(e.to_string()))?;
        Ok(TrackBase {
            path: path.into(),
            file,
            track,
            digest: track_digest(&bytes),
        })
    }
}

/// Distance along the centreline from lap-distance samples on a closed loop of `length_m`:
/// each step is the signed change of s wrapped to (−L/2, L/2], so crossing the line counts as
/// progress, not as a jump back of a lap.
#[derive(Debug, Clone)]
pub struct Progress {
    length_m: f64,
    last_s_m: f64,
    /// Distance covered so far [m].
    pub distance_m: f64,
}

impl Progress {
    /// Starting at lap distance `s0_m` [m] on a loop of `length_m` [m].
    pub fn new(length_m: f64, s0_m: f64) -> Progress {
        Progress {
            length_m,
            last_s_m: s0_m,
            distance_m: 0.0,
        }
    }

    /// The car is now at lap distance `s_m` [m].
    pub fn update(&mut self, s_m: f64) {
        let l = self.length_m;
        let mut ds = (s_m - self.last_s_m).rem_euclid(l);
        if ds > 0.5 * l {
            ds -= l;
        }
        self.distance_m += ds;
        self.last_s_m = s_m;
    }
}

/// Runs a lap job (`spec.manoeuvre` must be [`SweepManoeuvre::Lap`]) on `base` and `track`,
/// both already checked against the job's digests by the caller (`run::run_job`).
pub fn run_lap(
    base: &Base,
    track: &TrackBase,
    spec: &SweepJobSpec,
) -> Result<SweepRunSummary, JobError> {
    let SweepManoeuvre::Lap { grip_share, laps } = spec.manoeuvre else {
        return Err(JobError::Setting(format!(
            "not a lap job: {:?}",
            spec.manoeuvre
        )));
    };
    let setup = apply(&base.setup, &spec.settings)?;
    let summary = rigsim_vehicle::summary::Summary::compute(&setup.vehicle)
        .map_err(|e| JobError::Model(format!("static kinematics: {e}")))?;
    let mut edge = EdgeWatch::new(
        margin_m(summary.front_track_m, summary.rear_track_m),
        OFF_TRACK_HOLD_S,
    );
    let t = &track.track;
    let mut drive = LapDrive::new(setup, t, grip_share, spec.speed_mps)
        .map_err(|e| JobError::Model(e.to_string()))?;
    let mut tracker = Tracker::new(spec.spin_sideslip_rad);
    let mut progress = Progress::new(t.length_m(), drive.sim().track_position().0);
    let mut row = vec![0.0; Channels::standard().names().len()];
    let mut h = Fnv::new();
    let mut off = None;
    for k in 0..(spec.duration_s * 1000.0).round() as u64 {
        drive.step();
        let sim = drive.sim();
        let s = sim.model().state();
        let (lap_s, offset) = sim.track_position();
        progress.update(lap_s);
        if k % DIGEST_EVERY == 0 {
            fill_row(&mut row, s);
            for v in &row {
                h.write(&v.to_bits().to_le_bytes());
            }
        }
        let going = tracker.observe(&Sample {
            t: s.t,
            vx: s.velocity[0],
            vy: s.velocity[1],
            ay: s.acceleration[1],
            yaw_rate: s.angular_velocity[2],
        });
        if !going {
            break;
        }
        if let Some(o) = edge.observe(s.t, offset, t.width_at(lap_s)) {
            off = Some(o);
            break;
        }
        if laps.is_some_and(|n| sim.laps() >= n) {
            break;
        }
    }
    let sim = drive.sim();
    let outcome = match (tracker.outcome(), off) {
        (SweepOutcome::Success, Some(o)) => SweepOutcome::OffTrack {
            t_s: o.t_s,
            lateral_offset_m: o.lateral_offset_m,
        },
        (other, _) => other,
    };
    // Steering metrics are fitted on a manoeuvre at one speed, not over a lap's mix of speeds,
    // braking and traction.
    Ok(tracker.summary(
        outcome,
        None,
        h.finish(),
        Some(SweepLapSummary {
            distance_m: progress.distance_m,
            laps: sim.laps(),
            best_lap_s: sim.best_lap_s(),
            max_abs_offset_m: edge.max_abs_offset_m,
        }),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1000 m loop: 900 → 990 → 10 (across the line) → 40 is 90 + 20 + 30 = 140 m by hand;
    /// then back to 30 is −10 m.
    #[test]
    fn progress_counts_across_the_line() {
        let mut p = Progress::new(1000.0, 900.0);
        for s in [990.0, 10.0, 40.0] {
            p.update(s);
        }
        assert!((p.distance_m - 140.0).abs() < 1e-9, "{}", p.distance_m);
        p.update(30.0);
        assert!((p.distance_m - 130.0).abs() < 1e-9, "{}", p.distance_m);
    }

    /// FNV-1a of "a" is the published test vector 0xaf63dc4c8601ec8c.
    #[test]
    fn track_digest_is_fnv1a_of_the_bytes() {
        assert_eq!(track_digest(b"a"), 0xaf63dc4c8601ec8c);
    }
}
