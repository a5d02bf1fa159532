//! Brake torque at each wheel from the brake line pressure [Pa] (input in bar at the edge), from
//! `vehicles/<car>/brakes.toml`. Torque = p · A_side · 2 faces · μ_pad · r_eff (opposed-piston
//! caliper). The input pressure is the front circuit; the rear circuit is `rear_pressure_ratio`
//! times it (balance bar). The brake torque opposes wheel spin; near standstill it is applied as
//! a friction limit by the wheel integrator, not as a fixed-sign torque (see `model`).

use crate::datafile::{DataError, DataFile};
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxleBrake {
    /// Piston area per caliper side [m²].
    pub piston_area_per_side: f64,
    pub pad_friction: f64,
    /// [m].
    pub effective_radius: f64,
}

impl AxleBrake {
    /// Brake torque capacity of one wheel [N·m] at circuit pressure `p_pa` [Pa].
    pub fn torque(&self, p_pa: f64) -> f64 {
        p_pa.max(0.0) * self.piston_area_per_side * 2.0 * self.pad_friction * self.effective_radius
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrakeParams {
    /// Highest accepted line pressure [Pa].
    pub max_pressure_pa: f64,
    pub rear_pressure_ratio: f64,
    pub front: AxleBrake,
    pub rear: AxleBrake,
}

impl BrakeParams {
    pub fn load(path: &Path) -> Result<BrakeParams, DataError> {
        let f = DataFile::read(path)?;
        let axle = |a: &str| -> Result<AxleBrake, DataError> {
            Ok(AxleBrake {
                piston_area_per_side: f.scalar(
                    &format!("{a}.piston_area_per_side"),
                    &["cm^2", "m^2"],
                    1e-5,
                    1e-2,
                )?,
                pad_friction: f.scalar(&format!("{a}.pad_friction"), &["1"], 0.05, 1.5)?,
                effective_radius: f.scalar(
                    &format!("{a}.effective_radius"),
                    &["mm", "m"],
                    0.02,
                    0.3,
                )?,
            })
        };
        Ok(BrakeParams {
            max_pressure_pa: f.scalar("max_pressure", &["bar"], 1e5, 300e5)?,
            rear_pressure_ratio: f.scalar("rear_pressure_ratio", &["1"], 0.0, 2.0)?,
            front: axle("front")?,
            rear: axle("rear")?,
        })
    }

    /// Brake torque capacity per wheel (fl, fr, rl, rr) [N·m] for a front line pressure [bar],
    /// clamped to 0..max.
    pub fn wheel_torques(&self, brake_bar: f64) -> [f64; 4] {
        let p = (brake_bar * 1e5).clamp(0.0, self.max_pressure_pa);
        let f = self.front.torque(p);
        let r = self.rear.torque(p * self.rear_pressure_ratio);
        [f, f, r, r]
    }

    /// Share of the brake torque on the front axle [-].
    pub fn front_fraction(&self) -> f64 {
        let t = self.wheel_torques(1.0);
        t[0] / (t[0] + t[2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f312_brake_torque_by_hand() {
        let b = BrakeParams::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312/brakes.toml"),
        )
        .unwrap();
        let t = b.wheel_torques(100.0);
        // Hand: 100e5 Pa · 16.15e-4 m² · 2 · 0.45 · 0.115 m = 1671.5 N·m front.
        assert!((t[0] - 100e5 * 16.15e-4 * 2.0 * 0.45 * 0.115).abs() < 1e-6);
        // Rear: 0.8 · 100e5 · 14.14e-4 · 2 · 0.45 · 0.110 = 1119.9 N·m.
        assert!((t[2] - 0.8 * 100e5 * 14.14e-4 * 2.0 * 0.45 * 0.110).abs() < 1e-6);
        // Balance about 60 % front, as the file says it was chosen for.
        assert!(
            (b.front_fraction() - 0.60).abs() < 0.005,
            "{}",
            b.front_fraction()
        );
        // Clamped at 110 bar.
        assert_eq!(b.wheel_torques(500.0), b.wheel_torques(110.0));
        assert_eq!(b.wheel_torques(-3.0), [0.0; 4]);
    }
}
