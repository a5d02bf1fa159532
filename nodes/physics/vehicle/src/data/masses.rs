//! `masses.toml`: total mass, weight distribution, CG height, wheelbase, chassis and corner parts
//! (thesis Table 5.1) and the rFactor bodies of App. D.

use super::q;
use crate::units::{Dim, RawQuantity, SourceFile};
use crate::LoadError;
use serde::Deserialize;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVehicle {
    total_mass: RawQuantity,
    front_weight_fraction: RawQuantity,
    cg_height: RawQuantity,
    wheelbase: RawQuantity,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawChassis {
    mass: RawQuantity,
    ixx: RawQuantity,
    iyy: RawQuantity,
    izz: RawQuantity,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCorner {
    wheel_mass: RawQuantity,
    wheel_spin_inertia: RawQuantity,
    wheel_tilt_inertia: RawQuantity,
    upright_mass: RawQuantity,
    wishbone_mass: RawQuantity,
    pushrod_mass: RawQuantity,
    tie_rod_mass: RawQuantity,
    rocker_mass: RawQuantity,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSplit {
    link_unsprung_fraction: RawQuantity,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRfactor {
    spindle_mass: RawQuantity,
    spindle_ixx: RawQuantity,
    spindle_iyy: RawQuantity,
    spindle_izz: RawQuantity,
    fuel_tank_mass: RawQuantity,
    fuel_tank_inertia: RawQuantity,
    fuel_tank_x: RawQuantity,
    fuel_tank_y: RawQuantity,
    fuel_tank_z: RawQuantity,
    driver_head_mass: RawQuantity,
    driver_head_inertia: RawQuantity,
    driver_head_x: RawQuantity,
    driver_head_y: RawQuantity,
    driver_head_z: RawQuantity,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    vehicle: RawVehicle,
    chassis: RawChassis,
    front_corner: RawCorner,
    rear_corner: RawCorner,
    split: RawSplit,
    rfactor: RawRfactor,
}

/// The parts of one corner (kg, kg*m^2).
#[derive(Debug, Clone, PartialEq)]
pub struct CornerMasses {
    /// Wheel + tyre + brake disc, kg.
    pub wheel_kg: f64,
    /// Wheel inertia about its spin axis, kg*m^2.
    pub wheel_spin_inertia_kg_m2: f64,
    /// Wheel inertia about a diameter, kg*m^2.
    pub wheel_tilt_inertia_kg_m2: f64,
    /// Upright + spindle + caliper + pads, kg.
    pub upright_kg: f64,
    /// One wishbone (there are two), kg.
    pub wishbone_kg: f64,
    pub pushrod_kg: f64,
    pub tie_rod_kg: f64,
    pub rocker_kg: f64,
}

/// A body of the rFactor PM file as App. D states it (rFactor axes, m, kg, kg*m^2).
#[derive(Debug, Clone, PartialEq)]
pub struct RfBody {
    pub mass_kg: f64,
    /// Inertia about rFactor x, y, z, kg*m^2.
    pub inertia_kg_m2: [f64; 3],
    /// Position in rFactor axes (+x left, +y up, +z rear), m.
    pub pos_m: [f64; 3],
}

/// Masses and inertias in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Masses {
    /// Car + driver, kg.
    pub total_kg: f64,
    /// Share of the static weight on the front axle, 0..1.
    pub front_weight_fraction: f64,
    /// CG height above the ground at static, m.
    pub cg_height_m: f64,
    /// Wheelbase, m.
    pub wheelbase_m: f64,
    /// Chassis (everything sprung that Table 5.1 lumps: monocoque, engine, gearbox, wings, driver), kg.
    pub chassis_kg: f64,
    /// Chassis inertia about its CG in ISO axes (roll, pitch, yaw), kg*m^2.
    pub chassis_inertia_kg_m2: [f64; 3],
    pub front_corner: CornerMasses,
    pub rear_corner: CornerMasses,
    /// Share of each body-to-upright link counted as unsprung, 0..1.
    pub link_unsprung_fraction: f64,
    /// App. D spindle body (front and rear), the mass and inertia the thesis exported.
    pub rf_spindle: RfBody,
    pub rf_fuel_tank: RfBody,
    pub rf_driver_head: RfBody,
}

impl Masses {
    /// Unsprung mass of one corner, kg: wheel + upright + the unsprung share of 2 wishbones, the pushrod
    /// and the tie/track rod. The rocker is on the body.
    pub fn unsprung_kg(&self, front: bool) -> f64 {
        let c = if front {
            &self.front_corner
        } else {
            &self.rear_corner
        };
        c.wheel_kg
            + c.upright_kg
            + self.link_unsprung_fraction * (2.0 * c.wishbone_kg + c.pushrod_kg + c.tie_rod_kg)
    }

    /// Sum of all Table 5.1 parts (chassis + 4 corners), kg: a check against `total_kg`.
    pub fn parts_sum_kg(&self) -> f64 {
        let corner = |c: &CornerMasses| {
            c.wheel_kg
                + c.upright_kg
                + 2.0 * c.wishbone_kg
                + c.pushrod_kg
                + c.tie_rod_kg
                + c.rocker_kg
        };
        self.chassis_kg + 2.0 * corner(&self.front_corner) + 2.0 * corner(&self.rear_corner)
    }

    /// Sprung mass, kg: total minus the four unsprung masses.
    pub fn sprung_kg(&self) -> f64 {
        self.total_kg - 2.0 * self.unsprung_kg(true) - 2.0 * self.unsprung_kg(false)
    }

    /// Distance from the front axle back to the CG, m (= (1 - front fraction) x wheelbase).
    pub fn cg_behind_front_axle_m(&self) -> f64 {
        (1.0 - self.front_weight_fraction) * self.wheelbase_m
    }

    pub(crate) fn load(file: &SourceFile) -> Result<Self, LoadError> {
        let raw: Raw = file.parse()?;
        let v = &raw.vehicle;
        let total_kg = q(
            file,
            "vehicle",
            "total_mass",
            &v.total_mass,
            Dim::Mass,
            (200.0, 2000.0),
        )?;
        let inertia = (0.0, 5000.0);
        let part = (0.0, 100.0);
        let corner = |name: &str, c: &RawCorner| -> Result<CornerMasses, LoadError> {
            Ok(CornerMasses {
                wheel_kg: q(
                    file,
                    name,
                    "wheel_mass",
                    &c.wheel_mass,
                    Dim::Mass,
                    (1.0, 60.0),
                )?,
                wheel_spin_inertia_kg_m2: q(
                    file,
                    name,
                    "wheel_spin_inertia",
                    &c.wheel_spin_inertia,
                    Dim::Inertia,
                    (0.01, 10.0),
                )?,
                wheel_tilt_inertia_kg_m2: q(
                    file,
                    name,
                    "wheel_tilt_inertia",
                    &c.wheel_tilt_inertia,
                    Dim::Inertia,
                    (0.01, 10.0),
                )?,
                upright_kg: q(file, name, "upright_mass", &c.upright_mass, Dim::Mass, part)?,
                wishbone_kg: q(
                    file,
                    name,
                    "wishbone_mass",
                    &c.wishbone_mass,
                    Dim::Mass,
                    part,
                )?,
                pushrod_kg: q(file, name, "pushrod_mass", &c.pushrod_mass, Dim::Mass, part)?,
                tie_rod_kg: q(file, name, "tie_rod_mass", &c.tie_rod_mass, Dim::Mass, part)?,
                rocker_kg: q(file, name, "rocker_mass", &c.rocker_mass, Dim::Mass, part)?,
            })
        };
        let r = &raw.rfactor;
        let rq = |name: &str, x: &RawQuantity, dim: Dim, range: (f64, f64)| {
            q(file, "rfactor", name, x, dim, range)
        };
        let pos = (-5.0, 5.0);
        let m = Self {
            total_kg,
            front_weight_fraction: q(
                file,
                "vehicle",
                "front_weight_fraction",
                &v.front_weight_fraction,
                Dim::Fraction,
                (0.2, 0.8),
            )?,
            cg_height_m: q(
                file,
                "vehicle",
                "cg_height",
                &v.cg_height,
                Dim::Length,
                (0.1, 1.0),
            )?,
            wheelbase_m: q(
                file,
                "vehicle",
                "wheelbase",
                &v.wheelbase,
                Dim::Length,
                (1.5, 4.0),
            )?,
            chassis_kg: q(
                file,
                "chassis",
                "mass",
                &raw.chassis.mass,
                Dim::Mass,
                (100.0, 2000.0),
            )?,
            chassis_inertia_kg_m2: [
                q(
                    file,
                    "chassis",
                    "ixx",
                    &raw.chassis.ixx,
                    Dim::Inertia,
                    inertia,
                )?,
                q(
                    file,
                    "chassis",
                    "iyy",
                    &raw.chassis.iyy,
                    Dim::Inertia,
                    inertia,
                )?,
                q(
                    file,
                    "chassis",
                    "izz",
                    &raw.chassis.izz,
                    Dim::Inertia,
                    inertia,
                )?,
            ],
            front_corner: corner("front_corner", &raw.front_corner)?,
            rear_corner: corner("rear_corner", &raw.rear_corner)?,
            link_unsprung_fraction: q(
                file,
                "split",
                "link_unsprung_fraction",
                &raw.split.link_unsprung_fraction,
                Dim::Fraction,
                (0.0, 1.0),
            )?,
            rf_spindle: RfBody {
                mass_kg: rq("spindle_mass", &r.spindle_mass, Dim::Mass, part)?,
                inertia_kg_m2: [
                    rq("spindle_ixx", &r.spindle_ixx, Dim::Inertia, inertia)?,
                    rq("spindle_iyy", &r.spindle_iyy, Dim::Inertia, inertia)?,
                    rq("spindle_izz", &r.spindle_izz, Dim::Inertia, inertia)?,
                ],
                pos_m: [0.0; 3],
            },
            rf_fuel_tank: RfBody {
                mass_kg: rq("fuel_tank_mass", &r.fuel_tank_mass, Dim::Mass, part)?,
                inertia_kg_m2: [rq(
                    "fuel_tank_inertia",
                    &r.fuel_tank_inertia,
                    Dim::Inertia,
                    inertia,
                )?; 3],
                pos_m: [
                    rq("fuel_tank_x", &r.fuel_tank_x, Dim::Length, pos)?,
                    rq("fuel_tank_y", &r.fuel_tank_y, Dim::Length, pos)?,
                    rq("fuel_tank_z", &r.fuel_tank_z, Dim::Length, pos)?,
                ],
            },
            rf_driver_head: RfBody {
                mass_kg: rq("driver_head_mass", &r.driver_head_mass, Dim::Mass, part)?,
                inertia_kg_m2: [rq(
                    "driver_head_inertia",
                    &r.driver_head_inertia,
                    Dim::Inertia,
                    inertia,
                )?; 3],
                pos_m: [
                    rq("driver_head_x", &r.driver_head_x, Dim::Length, pos)?,
                    rq("driver_head_y", &r.driver_head_y, Dim::Length, pos)?,
                    rq("driver_head_z", &r.driver_head_z, Dim::Length, pos)?,
                ],
            },
        };
        // Table 5.1's chassis mass is the total minus the measured parts, so the parts must add up.
        let sum = m.parts_sum_kg();
        if (sum - total_kg).abs() > 0.01 * total_kg {
            return Err(file.error(
                "vehicle.total_mass",
                Some(v.total_mass.value.span()),
                format!("chassis + corner parts add up to {sum:.1} kg, more than 1 % from total_mass {total_kg:.1} kg"),
            ));
        }
        Ok(m)
    }
}
