//! A complete, validated model setup: the vehicle (rigsim-vehicle), its K&C tables, the tyres
//! (rigsim-tyre), powertrain, brakes and the model options. [`Setup::load`] reads and checks
//! everything before anything is built, so a bad setup is refused without touching a running model.

use crate::brakes::BrakeParams;
use crate::datafile::{DataError, DataFile};
use crate::measurement::MeasurementOptions;
use crate::powertrain::PowertrainParams;
use rigsim_tyre::Tyre;
use rigsim_vehicle::{KcTables, Vehicle};
use std::path::{Path, PathBuf};

/// Errors loading a setup; each names the file (and key where there is one).
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    #[error("vehicle: {0}")]
    Vehicle(#[from] rigsim_vehicle::LoadError),
    #[error("kinematics of {dir}: {message}")]
    Kinematics { dir: PathBuf, message: String },
    #[error("tyre {file}: {message}")]
    Tyre { file: PathBuf, message: String },
    #[error(transparent)]
    Data(#[from] DataError),
}

/// Which tyre force model the model evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TyreModelKind {
    /// Magic Formula of the .tir files (rigsim-tyre), mode 121.
    MagicFormula,
    /// rFactor TBC model, converted from the .tir files by the thesis's App. B method at setup load
    /// (rigsim-tyre `tbc::convert`). Forces Fx, Fy, Mz only (no Mx, My: no rolling resistance).
    Tbc,
}

/// Tyre options (`[tyre]` of options.toml).
#[derive(Debug, Clone, PartialEq)]
pub struct TyreOptions {
    pub model: TyreModelKind,
    /// First-order slip relaxation on the front and rear axle.
    pub relaxation: [bool; 2],
    /// Multiplies the tyre crate's relaxation lengths (σx, σy) on both axles.
    pub relaxation_length_scale: f64,
    pub load_sensitivity_scale: f64,
    pub grip_scale: f64,
    pub camber_sensitivity: f64,
    /// MF 6.1 turn slip (φ from the wheel's yaw and steering rate) above the low-speed blend.
    pub turn_slip: bool,
    /// Contact-patch bore torque below the low-speed blend (bore_torque.rs).
    pub bore_torque: bool,
    /// Blend speed between the bore model (standstill) and MF turn slip [m/s].
    pub low_speed_blend_mps: f64,
    /// Lateral-only tyre, like the thesis's SimMechanics model (§5.1.9): the tyre is evaluated
    /// at zero slip ratio and gives its lateral force and aligning moment only (Fx, Mx, My = 0).
    /// The car then has no tractive force: drive it with prescribed forward motion
    /// ([`crate::manoeuvre::run_prescribed`], thesis §5.1.7). Optional key `tyre.lateral_only`,
    /// default off (the model is then bit-identical to one without the option).
    pub lateral_only: bool,
}

/// Steering-column options (`[steering]`), SI.
#[derive(Debug, Clone, PartialEq)]
pub struct SteeringOptions {
    pub column_inertia: f64,
    pub column_damping: f64,
    pub column_friction: f64,
    pub friction_velocity: f64,
    /// Natural frequency of the steering-wheel angle's tracking filter (rate and acceleration
    /// for the column terms) [Hz].
    pub column_filter_hz: f64,
    pub column_compliance: bool,
    pub column_stiffness: f64,
    /// Damping of the compliant column's twist (its rate of twist) [N·m·s/rad].
    pub column_twist_damping: f64,
    pub steering_ratio_scale: f64,
    /// Extra mechanical trail [m] (kingpin ground point moved forward).
    pub caster_trail_offset: f64,
}

/// Every switch and tunable of the model (options.toml), SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub substeps: usize,
    pub tyre: TyreOptions,
    pub front_downforce_scale: f64,
    pub rear_downforce_scale: f64,
    pub drag_scale: f64,
    pub arb_front_scale: f64,
    pub arb_rear_scale: f64,
    pub bump_stop_gap: f64,
    pub bump_stop_rate: f64,
    /// Compression over which the bump stop's rate doubles [m] (progressive rubber).
    pub bump_stop_progression: f64,
    pub droop_limit: f64,
    pub steering: SteeringOptions,
    /// The measured channels' sensors (`[measurement.*]`): applied to what a run records, never
    /// to the physics (measurement/).
    pub measurement: MeasurementOptions,
}

impl Options {
    pub fn load(path: &Path) -> Result<Options, DataError> {
        let f = DataFile::read(path)?;
        if f.has("sensors") {
            return Err(DataError::Key {
                file: path.into(),
                key: "sensors".into(),
                message: "the [sensors] section is now [measurement.steer_angle] and \
                          [measurement.steer_torque] (gain, offset, delay, lag, clip, \
                          quantisation, noise, sample_rate); see vehicles/f312/options.toml"
                    .into(),
            });
        }
        let model = f.string("tyre.model")?;
        let tyre_model = match model.as_str() {
            "mf" => TyreModelKind::MagicFormula,
            "tbc" => TyreModelKind::Tbc,
            _ => {
                return Err(DataError::Key {
                    file: path.into(),
                    key: "tyre.model".into(),
                    message: format!("'{model}': expected \"mf\" (Magic Formula from the .tir files) or \"tbc\" (rFactor TBC converted from them, thesis App. B)"),
                })
            }
        };
        let scale = |k: &str| f.scalar(k, &["1"], 0.0, 10.0);
        Ok(Options {
            substeps: f.scalar("integration.substeps", &["1"], 1.0, 20.0)?.round() as usize,
            tyre: TyreOptions {
                model: tyre_model,
                relaxation: [
                    f.boolean("tyre.relaxation_front")?,
                    f.boolean("tyre.relaxation_rear")?,
                ],
                relaxation_length_scale: f.scalar(
                    "tyre.relaxation_length_scale",
                    &["1"],
                    0.05,
                    20.0,
                )?,
                load_sensitivity_scale: f.scalar(
                    "tyre.load_sensitivity_scale",
                    &["1"],
                    0.1,
                    10.0,
                )?,
                grip_scale: f.scalar("tyre.grip_scale", &["1"], 0.1, 3.0)?,
                camber_sensitivity: scale("tyre.camber_sensitivity")?,
                turn_slip: f.boolean("tyre.turn_slip")?,
                bore_torque: f.boolean("tyre.bore_torque")?,
                low_speed_blend_mps: f.scalar(
                    "tyre.low_speed_blend",
                    &["m/s", "km/h"],
                    0.1,
                    10.0,
                )?,
                lateral_only: f.has("tyre.lateral_only") && f.boolean("tyre.lateral_only")?,
            },
            front_downforce_scale: scale("aero.front_downforce_scale")?,
            rear_downforce_scale: scale("aero.rear_downforce_scale")?,
            drag_scale: scale("aero.drag_scale")?,
            arb_front_scale: scale("suspension.arb_front_scale")?,
            arb_rear_scale: scale("suspension.arb_rear_scale")?,
            bump_stop_gap: f.scalar("suspension.bump_stop_gap", &["mm", "m"], 0.001, 0.2)?,
            bump_stop_rate: f.scalar("suspension.bump_stop_rate", &["N/mm", "N/m"], 0.0, 1e8)?,
            bump_stop_progression: f.scalar(
                "suspension.bump_stop_progression",
                &["mm", "m"],
                1e-4,
                0.1,
            )?,
            droop_limit: f.scalar("suspension.droop_limit", &["mm", "m"], 0.001, 0.2)?,
            steering: SteeringOptions {
                column_inertia: f.scalar("steering.column_inertia", &["kg*m^2"], 0.0, 1.0)?,
                column_damping: f.scalar("steering.column_damping", &["N*m*s/rad"], 0.0, 100.0)?,
                column_friction: f.scalar("steering.column_friction", &["N*m"], 0.0, 50.0)?,
                friction_velocity: f.scalar(
                    "steering.friction_velocity",
                    &["rad/s"],
                    1e-4,
                    10.0,
                )?,
                column_filter_hz: f.scalar(
                    "steering.column_filter_frequency",
                    &["Hz"],
                    1.0,
                    200.0,
                )?,
                column_compliance: f.boolean("steering.column_compliance")?,
                column_stiffness: f.scalar(
                    "steering.column_stiffness",
                    &["N*m/rad", "N*m/deg"],
                    10.0,
                    1e6,
                )?,
                column_twist_damping: f.scalar(
                    "steering.column_twist_damping",
                    &["N*m*s/rad"],
                    0.0,
                    1000.0,
                )?,
                steering_ratio_scale: f.scalar(
                    "steering.steering_ratio_scale",
                    &["1"],
                    0.2,
                    5.0,
                )?,
                caster_trail_offset: f.scalar(
                    "steering.caster_trail_offset",
                    &["mm", "m"],
                    -0.1,
                    0.1,
                )?,
            },
            measurement: MeasurementOptions::from_file(&f)?,
        })
    }
}

/// Everything the model needs, loaded and validated.
#[derive(Debug, Clone)]
pub struct Setup {
    pub vehicle: Vehicle,
    pub kc: KcTables,
    /// Front and rear tyre as their .tir files give them; the `[tyre]` options are applied when
    /// a model is built (`model_tyres.rs`), so changing `options` in memory acts.
    pub tyres: [Tyre; 2],
    pub powertrain: PowertrainParams,
    pub brakes: BrakeParams,
    pub options: Options,
}

impl Setup {
    /// Load `dir` (a vehicle directory such as `vehicles/f312`): the rigsim-vehicle files, the
    /// tyres it names, `powertrain.toml`, `brakes.toml` and `options.toml`.
    pub fn load(dir: &Path) -> Result<Setup, SetupError> {
        Setup::load_with_options(dir, &dir.join("options.toml"))
    }

    /// As [`Setup::load`] with another options file.
    pub fn load_with_options(dir: &Path, options: &Path) -> Result<Setup, SetupError> {
        let vehicle = Vehicle::load(dir)?;
        let options = Options::load(options)?;
        let powertrain = PowertrainParams::load(&dir.join("powertrain.toml"))?;
        let brakes = BrakeParams::load(&dir.join("brakes.toml"))?;
        let kc = vehicle
            .build_kc_tables()
            .map_err(|e| SetupError::Kinematics {
                dir: dir.into(),
                message: e.to_string(),
            })?;
        let load_tyre = |p: &Path| -> Result<Tyre, SetupError> {
            Tyre::from_file(p).map_err(|e| SetupError::Tyre {
                file: p.into(),
                message: e.to_string(),
            })
        };
        let tyres = [
            load_tyre(&vehicle.setup.files.tyre_front)?,
            load_tyre(&vehicle.setup.files.tyre_rear)?,
        ];
        let setup = Setup {
            vehicle,
            kc,
            tyres,
            powertrain,
            brakes,
            options,
        };
        // The tyre options act when a model is built (model_tyres.rs); building them once here
        // refuses a setup whose tyres cannot be converted before any model runs it.
        crate::model_tyres::ModelTyres::build(&setup).map_err(|e| SetupError::Tyre {
            file: setup.vehicle.setup.files.tyre_front.clone(),
            message: e.to_string(),
        })?;
        Ok(setup)
    }
}
