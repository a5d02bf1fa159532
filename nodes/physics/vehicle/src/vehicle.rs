//! `Vehicle`: a loaded, validated vehicle directory, and the per-corner accessors other crates use.

use crate::data::aero::Aero;
use crate::data::anti_roll_bars::AntiRollBars;
use crate::data::dampers::Dampers;
use crate::data::hardpoints::{Hardpoints, PointRole, StrutKind};
use crate::data::masses::Masses;
use crate::data::setup::Setup;
use crate::data::springs::{Spring, Springs};
use crate::data::steering::Steering;
use crate::frames::{Axle, Corner, FrameRefs};
use crate::kinematics::geometry::CornerGeometry;
use crate::kinematics::sample::KcSample;
use crate::kinematics::solver::{CornerPose, SolveError};
use crate::kinematics::table::{KcTable, KcTables};
use crate::units::SourceFile;
use crate::LoadError;
use std::path::{Path, PathBuf};

/// Standard gravity used for weights, m/s^2.
pub const GRAVITY_M_PER_S2: f64 = crate::units::G0_M_PER_S2;

/// A vehicle directory, loaded and validated; all values SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    pub dir: PathBuf,
    pub setup: Setup,
    pub hardpoints: Hardpoints,
    pub masses: Masses,
    pub springs: Springs,
    pub dampers: Dampers,
    pub anti_roll_bars: AntiRollBars,
    pub aero: Aero,
    pub steering: Steering,
}

impl Vehicle {
    /// Loads `dir/setup.toml` and the files it names. Errors name the file, key and line.
    pub fn load(dir: &Path) -> Result<Vehicle, LoadError> {
        let setup_file = SourceFile::read(&dir.join("setup.toml"))?;
        let setup = Setup::load(dir, &setup_file)?;
        let f = &setup.files;
        let hardpoints = Hardpoints::load(&SourceFile::read(&f.hardpoints)?)?;
        let masses = Masses::load(&SourceFile::read(&f.masses)?)?;
        let springs_file = SourceFile::read(&f.springs)?;
        let springs = Springs::load(&springs_file)?;
        let dampers = Dampers::load(&SourceFile::read(&f.dampers)?)?;
        let anti_roll_bars = AntiRollBars::load(&SourceFile::read(&f.anti_roll_bars)?)?;
        let aero = Aero::load(&SourceFile::read(&f.aero)?)?;
        let steering = Steering::load(&SourceFile::read(&f.steering)?)?;
        let v = Vehicle {
            dir: dir.to_path_buf(),
            setup,
            hardpoints,
            masses,
            springs,
            dampers,
            anti_roll_bars,
            aero,
            steering,
        };
        v.check_consistency(&setup_file, &springs_file)?;
        Ok(v)
    }

    /// Checks that need more than one file.
    fn check_consistency(
        &self,
        setup_file: &SourceFile,
        springs_file: &SourceFile,
    ) -> Result<(), LoadError> {
        for (axle, name, spring, strut) in [
            (
                "front",
                "front.kind",
                self.springs.front,
                self.hardpoints.front.strut,
            ),
            (
                "rear",
                "rear.kind",
                self.springs.rear,
                self.hardpoints.rear.strut,
            ),
        ] {
            let ok = matches!(
                (spring, strut),
                (Spring::Rotational { .. }, StrutKind::Damper)
                    | (Spring::Linear { .. }, StrutKind::Coilover)
            );
            if !ok {
                return Err(springs_file.error_at_key(
                    name,
                    format!("{axle} spring kind does not fit the hardpoints: a rotational spring needs rocker_damper/damper_chassis points, a linear one rocker_coilover/coilover_chassis"),
                ));
            }
        }
        for (i, c, key) in [
            (0, Corner::FR, "static.camber_front"),
            (1, Corner::RR, "static.camber_rear"),
        ] {
            let geom = self.corner_geometry(c);
            let s = geom.pose_metrics(&CornerPose::design());
            let want = self.setup.static_setup.camber_rad[i];
            if (s.camber_rad - want).abs() > 0.05f64.to_radians() {
                return Err(setup_file.error_at_key(
                    key,
                    format!(
                        "static camber {:.3} deg does not match the hardpoints ({:.3} deg from P9/P10); camber is set by the geometry",
                        want.to_degrees(),
                        s.camber_rad.to_degrees()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The numbers that relate the table, vehicle and rFactor frames.
    pub fn frame_refs(&self) -> FrameRefs {
        let z = |a: &crate::data::hardpoints::AxleHardpoints, r: PointRole| a.get(r).z_mm;
        let (f, r) = (&self.hardpoints.front, &self.hardpoints.rear);
        FrameRefs {
            wheelbase_m: self.masses.wheelbase_m,
            ground_z_mm: [z(f, PointRole::ContactPoint), z(r, PointRole::ContactPoint)],
            wheel_centre_z_mm: [z(f, PointRole::WheelCentre), z(r, PointRole::WheelCentre)],
            cg_behind_front_axle_m: self.masses.cg_behind_front_axle_m(),
        }
    }

    /// One corner's linkage in vehicle axes at the design position (static toe applied).
    pub fn corner_geometry(&self, corner: Corner) -> CornerGeometry {
        let (table, toe) = match corner.axle() {
            Axle::Front => (
                &self.hardpoints.front,
                self.setup.static_setup.toe_in_rad[0],
            ),
            Axle::Rear => (&self.hardpoints.rear, self.setup.static_setup.toe_in_rad[1]),
        };
        CornerGeometry::new(corner, table, &self.frame_refs(), toe)
    }

    /// Solves the four corners on the K&C grid (the `[kinematics]` travel range of `setup.toml` x the rack
    /// travel limit of `steering.toml`).
    pub fn build_kc_tables(&self) -> Result<KcTables, SolveError> {
        let range = self.setup.wheel_travel_range_m;
        let rack = self.steering.rack_travel_max_m;
        let build = |c: Corner| KcTable::build(&self.corner_geometry(c), range, rack);
        Ok(KcTables {
            corners: [
                build(Corner::FL)?,
                build(Corner::FR)?,
                build(Corner::RL)?,
                build(Corner::RR)?,
            ],
        })
    }

    /// A corner solved directly (no table) at (wheel travel m, rack travel m).
    pub fn corner_sample(
        &self,
        corner: Corner,
        wheel_travel_m: f64,
        rack_travel_m: f64,
    ) -> Result<KcSample, SolveError> {
        Ok(self
            .corner_geometry(corner)
            .sample(wheel_travel_m, rack_travel_m, &CornerPose::design())?
            .0)
    }

    /// Spring rate of a corner in SI: N*m/rad for a rotational spring (pair with
    /// `KcSample::spring_ratio` in rad/m), N/m for a coil (ratio in m/m).
    pub fn spring_rate_si(&self, corner: Corner) -> f64 {
        match self.spring(corner) {
            Spring::Rotational { rate_n_m_per_rad } => rate_n_m_per_rad,
            Spring::Linear { rate_n_per_m } => rate_n_per_m,
        }
    }

    /// The corner's spring.
    pub fn spring(&self, corner: Corner) -> Spring {
        match corner.axle() {
            Axle::Front => self.springs.front,
            Axle::Rear => self.springs.rear,
        }
    }

    /// Damper coefficient along the damper, N*s/m (pair with `KcSample::damper_ratio`).
    pub fn damper_coefficient_n_s_per_m(&self, corner: Corner) -> f64 {
        match corner.axle() {
            Axle::Front => self.dampers.front_n_s_per_m,
            Axle::Rear => self.dampers.rear_n_s_per_m,
        }
    }

    /// Anti-roll-bar roll stiffness of the corner's axle, N*m/rad of body roll.
    pub fn arb_roll_stiffness_n_m_per_rad(&self, axle: Axle) -> f64 {
        match axle {
            Axle::Front => self.anti_roll_bars.front_n_m_per_rad,
            Axle::Rear => self.anti_roll_bars.rear_n_m_per_rad,
        }
    }

    /// Static vertical load of one wheel (no aero), N: total weight x axle share / 2.
    pub fn static_wheel_load_n(&self, corner: Corner) -> f64 {
        let ff = self.masses.front_weight_fraction;
        let share = match corner.axle() {
            Axle::Front => ff,
            Axle::Rear => 1.0 - ff,
        };
        0.5 * share * self.masses.total_kg * GRAVITY_M_PER_S2
    }
}
