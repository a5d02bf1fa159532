//! One run of a sweep: the vehicle's setup with the job's changes, driven through the job's
//! manoeuvre by the speed-holding driver (rigsim-physics `manoeuvre.rs`), followed tick by tick
//! by the [`Tracker`] — or, for a lap job, round the job's track by the autonomous driver
//! ([`crate::lap`]). Deterministic: the same job on the same vehicle data gives a bit-identical
//! [`SweepRunSummary`] in any process on any thread (no clock, no shared state, no noise: the
//! measurement chain's noise is seeded with 0 and the F312's options have none).

use crate::digest::{vehicle_digest, Fnv};
use crate::lap::{run_lap, TrackBase};
use crate::outcome::{Sample, Tracker};
use rigsim_physics::manoeuvre::{run_observed, Manoeuvre, RunSpec};
use rigsim_physics::metrics::{steering_metrics, Selection};
use rigsim_physics::rt::setup_request::resolve_setup_request;
use rigsim_physics::{Model, ModelState, Setup};
use rigsim_schemas::{
    SweepJobSpec, SweepManoeuvre, SweepOutcome, SweepParam, SweepRunSummary, SweepSetting,
};
use rigsim_vehicle::Spring;
use std::path::{Path, PathBuf};

/// Logging rate of a run's channels [Hz]: what the steering metrics are fitted on (as
/// `rigsim sim`'s default).
pub const LOG_HZ: f64 = 100.0;
/// The steering metrics use the samples from this time on [s]: the manoeuvres start steering at
/// t = 1 s (manoeuvre.rs).
pub const METRICS_FROM_S: f64 = 1.0;

/// Why a job could not be run.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    #[error("vehicle {vehicle}: {message}")]
    Vehicle { vehicle: String, message: String },
    #[error("vehicle {vehicle}: this copy's data differs from the caller's (digest {ours:016x}, the job's {theirs:016x}); copy the same vehicle directory to every PC")]
    OtherData {
        vehicle: String,
        ours: u64,
        theirs: u64,
    },
    #[error("track {track}: {message}")]
    Track { track: String, message: String },
    #[error("track {track}: this copy's file differs from the caller's (digest {ours:016x}, the job's {theirs:016x}); copy the same tracks/ to every PC")]
    OtherTrack {
        track: String,
        ours: u64,
        theirs: u64,
    },
    #[error("{0}")]
    Setting(String),
    #[error("model: {0}")]
    Model(String),
}

/// A vehicle as a run starts from: its setup as loaded from disk and the digest of its files.
#[derive(Debug, Clone)]
pub struct Base {
    pub name: String,
    pub dir: PathBuf,
    pub setup: Setup,
    pub digest: u64,
}

impl Base {
    /// Loads vehicle `name` from under `vehicles_dir` (refusing any path that leads out of it,
    /// as the physics node's load-setup requests: `rt::setup_request`).
    pub fn load(vehicles_dir: &Path, name: &str) -> Result<Base, JobError> {
        let err = |message: String| JobError::Vehicle {
            vehicle: name.into(),
            message,
        };
        let dir = resolve_setup_request(name, vehicles_dir).map_err(err)?;
        let setup = Setup::load(&dir).map_err(|e| err(e.to_string()))?;
        let digest = vehicle_digest(&dir, &setup).map_err(err)?;
        Ok(Base {
            name: name.into(),
            dir,
            setup,
            digest,
        })
    }
}

/// The base setup with the job's settings applied. A spring rate is in the SI unit of the
/// vehicle's own spring on that axle (N*m/rad rotational, N/m linear).
pub fn apply(base: &Setup, settings: &[SweepSetting]) -> Result<Setup, JobError> {
    let mut s = base.clone();
    for (i, a) in settings.iter().enumerate() {
        if settings[..i].iter().any(|b| b.param == a.param) {
            return Err(JobError::Setting(format!("{:?} is set twice", a.param)));
        }
        if !a.value.is_finite() || a.value < 0.0 {
            return Err(JobError::Setting(format!(
                "{:?} = {}: expected a finite, non-negative value",
                a.param, a.value
            )));
        }
        let o = &mut s.options;
        match a.param {
            SweepParam::FrontDownforceScale => o.front_downforce_scale = a.value,
            SweepParam::RearDownforceScale => o.rear_downforce_scale = a.value,
            SweepParam::FrontArbScale => o.arb_front_scale = a.value,
            SweepParam::RearArbScale => o.arb_rear_scale = a.value,
            SweepParam::FrontSpringRate => {
                s.vehicle.springs.front = with_rate(s.vehicle.springs.front, a.value)
            }
            SweepParam::RearSpringRate => {
                s.vehicle.springs.rear = with_rate(s.vehicle.springs.rear, a.value)
            }
            // acts on the manoeuvre, not the setup (see `run_spec`)
            SweepParam::SteerAmplitudeScale => {}
        }
    }
    Ok(s)
}

fn with_rate(spring: Spring, si: f64) -> Spring {
    match spring {
        Spring::Rotational { .. } => Spring::Rotational {
            rate_n_m_per_rad: si,
        },
        Spring::Linear { .. } => Spring::Linear { rate_n_per_m: si },
    }
}

/// The physics crate's run of a job: its manoeuvre (amplitude scaled by the job's
/// `SteerAmplitudeScale`, degrees at this edge as manoeuvre.rs takes them), speed and duration;
/// `None` for a lap job, which has no scripted steering ([`crate::lap`] runs it).
pub fn run_spec(spec: &SweepJobSpec) -> Option<RunSpec> {
    let k = spec
        .settings
        .iter()
        .find(|s| s.param == SweepParam::SteerAmplitudeScale)
        .map_or(1.0, |s| s.value);
    let deg = |rad: f64| (k * rad).to_degrees();
    let manoeuvre = match spec.manoeuvre {
        SweepManoeuvre::Weave {
            amplitude_rad,
            freq_hz,
        } => Manoeuvre::Weave {
            amplitude_deg: deg(amplitude_rad),
            freq_hz,
        },
        SweepManoeuvre::RampSteer {
            amplitude_rad,
            rate_rad_s,
        } => Manoeuvre::RampSteer {
            amplitude_deg: deg(amplitude_rad),
            rate_deg_s: rate_rad_s.to_degrees(),
        },
        SweepManoeuvre::StepSteer { amplitude_rad } => Manoeuvre::StepSteer {
            amplitude_deg: deg(amplitude_rad),
        },
        // a yaw-rate controller steers it: there is no amplitude to scale
        SweepManoeuvre::ConstantRadius { radius_m } => Manoeuvre::ConstantRadius { radius_m },
        SweepManoeuvre::SineSweep {
            amplitude_rad,
            freq_hz,
        } => Manoeuvre::SineSweep {
            amplitude_deg: deg(amplitude_rad),
            freq_hz,
        },
        // a lap has no scripted steering: crate::lap runs it
        SweepManoeuvre::Lap { .. } => return None,
    };
    Some(RunSpec {
        manoeuvre,
        speed_kmh: spec.speed_mps * 3.6,
        duration_s: spec.duration_s,
        log_hz: LOG_HZ,
    })
}

/// Checks that `track` is the lap job's track (path and digest).
fn check_track<'a>(
    track: Option<&'a TrackBase>,
    spec: &SweepJobSpec,
) -> Result<&'a TrackBase, JobError> {
    let Some(want) = &spec.track else {
        return Err(JobError::Setting(
            "a lap job without a track (SweepJobSpec.track)".into(),
        ));
    };
    let Some(have) = track.filter(|t| t.path == want.path) else {
        return Err(JobError::Track {
            track: want.path.clone(),
            message: format!(
                "not loaded here (loaded: {})",
                track.map_or("none".into(), |t| t.path.clone())
            ),
        });
    };
    if have.digest != want.digest {
        return Err(JobError::OtherTrack {
            track: want.path.clone(),
            ours: have.digest,
            theirs: want.digest,
        });
    }
    Ok(have)
}

/// Runs one job on `base` (which must be the job's vehicle: its digest is checked) and, for a
/// lap job, on `track` (which must be the job's track: path and digest are checked; `None` for
/// scripted manoeuvres).
pub fn run_job(
    base: &Base,
    track: Option<&TrackBase>,
    spec: &SweepJobSpec,
) -> Result<SweepRunSummary, JobError> {
    if spec.vehicle != base.name {
        return Err(JobError::Vehicle {
            vehicle: spec.vehicle.clone(),
            message: format!("this worker has loaded {}", base.name),
        });
    }
    if spec.vehicle_digest != base.digest {
        return Err(JobError::OtherData {
            vehicle: spec.vehicle.clone(),
            ours: base.digest,
            theirs: spec.vehicle_digest,
        });
    }
    let Some(run) = run_spec(spec) else {
        return run_lap(base, check_track(track, spec)?, spec);
    };
    let setup = apply(&base.setup, &spec.settings)?;
    let mut model = Model::new(setup).map_err(|e| JobError::Model(e.to_string()))?;
    let mut tracker = Tracker::new(spec.spin_sideslip_rad);
    let ch = run_observed(&mut model, &run, 0, &mut |s: &ModelState| {
        tracker.observe(&Sample {
            t: s.t,
            vx: s.velocity[0],
            vy: s.velocity[1],
            ay: s.acceleration[1],
            yaw_rate: s.angular_velocity[2],
        })
    });
    let mut h = Fnv::new();
    for name in ch.names() {
        for v in ch.column(name).unwrap_or_default() {
            h.write(&v.to_bits().to_le_bytes());
        }
    }
    let outcome = tracker.outcome();
    let metrics = match outcome {
        SweepOutcome::Success => {
            let col = |n: &str| ch.column(n).unwrap_or_default();
            steering_metrics(
                col("t"),
                col("ay"),
                col("steer_angle"),
                col("steer_torque"),
                Selection {
                    from_s: Some(METRICS_FROM_S),
                    ..Default::default()
                },
                "sweep run",
            )
            .ok()
        }
        _ => None,
    };
    Ok(tracker.summary(
        outcome,
        metrics.map(|m| {
            (
                m.steering_sensitivity.gradient,
                m.steering_torque_gradient.gradient,
            )
        }),
        h.finish(),
        None,
    ))
}
