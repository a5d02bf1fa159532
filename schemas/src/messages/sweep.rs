//! Setup sweeps spread over workers (issue 22 §2): a caller (`rigsim sweep --remote`) sends each
//! run as a zenoh query carrying a [`SweepJob`]; a `rigsim worker` answers with a
//! [`SweepResult`]. Both are plain data in SI, so a run computed by a worker is bit-identical to
//! the same run computed in the caller's process (rigsim-sweep `run_job`).
//!
//! Not pub/sub traffic: the topic is the queryable's key (`rigsim/<rig>/sweep/job/<worker>`), the
//! delivery class is that of a reliable request.

use super::impl_message;
use crate::Header;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// What a run does: a scripted steering input on an open, flat road (as rigsim-physics
/// `manoeuvre::Manoeuvre` but in SI), or laps of a track with the autonomous driver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub enum SweepManoeuvre {
    /// Sinusoidal steering of `amplitude_rad` (steering wheel) at `freq_hz` from t = 1 s.
    Weave { amplitude_rad: f64, freq_hz: f64 },
    /// Steering ramp from t = 1 s at `rate_rad_s` up to `amplitude_rad`, then held.
    RampSteer { amplitude_rad: f64, rate_rad_s: f64 },
    /// Step to `amplitude_rad` at t = 1 s (over 50 ms), then held.
    StepSteer { amplitude_rad: f64 },
    /// Constant-radius cornering on a yaw-rate controller, radius [m] (+ = left turn).
    ConstantRadius { radius_m: f64 },
    /// Linear chirp of `amplitude_rad` from 0.1 Hz to `freq_hz` over the run, from t = 1 s.
    SineSweep { amplitude_rad: f64, freq_hz: f64 },
    /// The autonomous driver laps the job's [`SweepJobSpec::track`] from a rolling start at the
    /// job's speed, for the job's duration or until `laps` timed laps are done (the out-lap from
    /// the grid is not timed). It plans its speed at `grip_share` (0..1) of the car's grip, a
    /// fixed share: no variability, so a job always gives the same result.
    Lap { grip_share: f64, laps: Option<u32> },
}

/// The track of a lap run, which a worker loads from its own disk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SweepTrack {
    /// The track file's path relative to the working directory, inside its `tracks/` directory
    /// (e.g. `tracks/default.toml`).
    pub path: String,
    /// Digest of the file's bytes (rigsim-sweep `track_digest`): a worker whose copy differs
    /// refuses the job.
    pub digest: u64,
}

/// A setup quantity a sweep changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
pub enum SweepParam {
    /// Multiplies the front axle's downforce (options `aero.front_downforce_scale`) [1].
    FrontDownforceScale,
    /// Multiplies the rear axle's downforce (options `aero.rear_downforce_scale`) [1].
    RearDownforceScale,
    /// Front spring rate (springs.toml `front.rate`) in the spring's own SI unit: N·m/rad for a
    /// rotational (torsion) spring, N/m for a linear (coil) one.
    FrontSpringRate,
    /// Rear spring rate (springs.toml `rear.rate`), SI as [`SweepParam::FrontSpringRate`].
    RearSpringRate,
    /// Multiplies the front anti-roll bar's roll stiffness (`suspension.arb_front_scale`) [1].
    FrontArbScale,
    /// Multiplies the rear anti-roll bar's roll stiffness (`suspension.arb_rear_scale`) [1].
    RearArbScale,
    /// Multiplies the manoeuvre's steering amplitude (thesis Table 6.7's δ_steer) [1].
    SteerAmplitudeScale,
}

/// One parameter's value in a run, SI (see [`SweepParam`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SweepSetting {
    pub param: SweepParam,
    pub value: f64,
}

/// Everything one run needs, so a worker computes it from its own copy of the vehicle data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SweepJobSpec {
    /// Vehicle directory name under the worker's vehicles directory (e.g. `f312`).
    pub vehicle: String,
    /// Digest of every file of that directory (rigsim-sweep `vehicle_digest`): a worker whose
    /// copy differs refuses the job instead of answering with other physics.
    pub vehicle_digest: u64,
    pub manoeuvre: SweepManoeuvre,
    /// Target speed of the speed-holding driver; for a lap, the rolling start speed [m/s].
    pub speed_mps: f64,
    /// Run length [s].
    pub duration_s: f64,
    /// Body sideslip beyond which the run counts as a spin [rad].
    pub spin_sideslip_rad: f64,
    /// The setup changes, applied to the vehicle's own setup; at most one per parameter.
    pub settings: Vec<SweepSetting>,
    /// The track of a [`SweepManoeuvre::Lap`]; `None` for the scripted manoeuvres.
    pub track: Option<SweepTrack>,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub enum SweepOutcome {
    /// The motion was completed: no spin, the state stayed finite.
    Success,
    /// Body sideslip passed the job's threshold at `t_s` [s] with `sideslip_rad` [rad].
    Spin { t_s: f64, sideslip_rad: f64 },
    /// The state became non-finite at `t_s` [s] (a numerical failure, not a vehicle behaviour).
    Diverged { t_s: f64 },
    /// A lap run left the track: from `t_s` [s] the car's centre of gravity stayed further from
    /// the centreline than the half-width plus the run's margin (rigsim-sweep `outcome.rs`) for
    /// the run's hold time; `lateral_offset_m` [m, + left] is the offset when that was judged.
    OffTrack { t_s: f64, lateral_offset_m: f64 },
}

/// What a lap run covered.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SweepLapSummary {
    /// Distance along the centreline from the grid to where the run ended [m] (progress in lap
    /// distance, backwards counted negative).
    pub distance_m: f64,
    /// Timed laps completed (line to line).
    pub laps: u32,
    /// The fastest timed lap [s]; `None` when no lap was completed.
    pub best_lap_s: Option<f64>,
    /// Largest |lateral offset| of the centre of gravity from the centreline [m].
    pub max_abs_offset_m: f64,
}

/// What a run found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SweepRunSummary {
    pub outcome: SweepOutcome,
    /// Simulated time until the run ended (the full duration, the laps, the spin or the
    /// off-track) [s].
    pub simulated_s: f64,
    /// Largest |lateral acceleration| at the CG [m/s²].
    pub max_abs_ay_mps2: f64,
    /// Largest |body sideslip| [rad].
    pub max_abs_sideslip_rad: f64,
    /// Largest |yaw rate| [rad/s].
    pub max_abs_yaw_rate_rad_s: f64,
    /// Steering sensitivity (thesis §3.3: steering-wheel angle per lateral acceleration) of a
    /// completed run [deg/g] — the thesis's unit, kept at this edge; `None` after a spin, when
    /// the fit had too few samples, and for a lap (not fitted over a lap's mixed speeds).
    pub steering_sensitivity_deg_per_g: Option<f64>,
    /// Steering torque gradient of a completed run [N·m/g]; `None` as above.
    pub steering_torque_gradient_nm_per_g: Option<f64>,
    /// Digest of every logged channel value's bits: equal digests, equal runs.
    pub channels_digest: u64,
    /// A lap run's distance and lap times; `None` for a scripted manoeuvre.
    pub lap: Option<SweepLapSummary>,
}

/// A worker's answer to one job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub enum SweepReply {
    Done(SweepRunSummary),
    /// The worker could not run the job (unknown vehicle, other vehicle data, bad setup); why.
    Refused(String),
}

/// One run of a sweep, sent as a zenoh query to a worker.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SweepJob {
    pub header: Header,
    /// The caller's id of this sweep (answers carry it back).
    pub sweep: String,
    /// The run's index in the sweep's job list.
    pub index: u32,
    pub spec: SweepJobSpec,
}
impl_message!(
    SweepJob,
    id = 8,
    version = 2,
    name = "rigsim.SweepJob",
    topic = "sweep/job",
    delivery = Reliable
);

/// A worker's reply to a [`SweepJob`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SweepResult {
    pub header: Header,
    pub sweep: String,
    pub index: u32,
    /// Name of the worker that ran it.
    pub worker: String,
    pub reply: SweepReply,
}
impl_message!(
    SweepResult,
    id = 9,
    version = 2,
    name = "rigsim.SweepResult",
    topic = "sweep/result",
    delivery = Reliable
);
