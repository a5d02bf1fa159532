//! Every frame conversion of the crate, and nothing else. Other modules never mix frames by hand.
//!
//! Frames:
//! * **Table frame** (Dallara F312 manual, thesis App. C): millimetres; X forward from *that axle's*
//!   wheel centre; Y lateral, the table lists the **right-hand** corner (Y <= 0) of a right-handed
//!   X-forward/Y-left/Z-up frame; Z up from the table datum, where the design-position tyre contact
//!   point sits at Z = -26.5 mm front / -39.5 mm rear (P9).
//! * **Vehicle frame** (ISO 8855 vehicle axes, body-fixed, SI): x forward, y left, z up, metres.
//!   Origin: on the car's centre line, **on the ground plane below the front wheel centres** at the
//!   design (static) position. The rear axle is at x = -wheelbase. Each axle's table datum is placed
//!   so its design contact point is at z = 0, i.e. at static both contact points lie on the ground
//!   plane z = 0. (If the two tables shared one chassis datum, the 13 mm difference of their P9 heights
//!   would be a 0.27 deg static rake; we put it into the ride heights instead, which does not change
//!   any link geometry within an axle.)
//! * **rFactor frame** (PM file, thesis App. D): metres; +x left, +y up, +z rear; x and z from the
//!   chassis CG, y from **each axle's own** wheel-centre height (0.2685 m front / 0.2782 m rear above
//!   the ground in the vehicle frame) -- that is how the thesis's export wrote App. D, and reproducing
//!   App. D is the point of the exporter.
//!
//! Left/right: the left corner of an axle is the mirror image (y -> -y) of the right.

use nalgebra::Vector3;

/// Front or rear axle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axle {
    Front,
    Rear,
}

/// Left (+y) or right (-y) side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    Left,
    Right,
}

impl Side {
    /// +1 for left, -1 for right: the sign of y of this side's points.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// The four corners, indexable 0..4 in the order FL, FR, RL, RR.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Corner {
    FL,
    FR,
    RL,
    RR,
}

impl Corner {
    pub const ALL: [Corner; 4] = [Corner::FL, Corner::FR, Corner::RL, Corner::RR];

    pub fn axle(self) -> Axle {
        match self {
            Corner::FL | Corner::FR => Axle::Front,
            Corner::RL | Corner::RR => Axle::Rear,
        }
    }

    pub fn side(self) -> Side {
        match self {
            Corner::FL | Corner::RL => Side::Left,
            Corner::FR | Corner::RR => Side::Right,
        }
    }

    /// 0..4 in the order of `ALL`.
    pub fn index(self) -> usize {
        self as usize
    }

    /// "fl", "fr", "rl", "rr" (the rFactor and JSON names).
    pub fn name(self) -> &'static str {
        ["fl", "fr", "rl", "rr"][self as usize]
    }

    /// The corner on the other side of the same axle.
    pub fn mirror(self) -> Corner {
        match self {
            Corner::FL => Corner::FR,
            Corner::FR => Corner::FL,
            Corner::RL => Corner::RR,
            Corner::RR => Corner::RL,
        }
    }
}

fn axle_index(axle: Axle) -> usize {
    match axle {
        Axle::Front => 0,
        Axle::Rear => 1,
    }
}

/// The few numbers that fix the relation between the frames, taken from the vehicle data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameRefs {
    /// Wheelbase, m (rear axle at x = -wheelbase).
    pub wheelbase_m: f64,
    /// Table Z of the design contact point (P9), mm, (front, rear).
    pub ground_z_mm: [f64; 2],
    /// Table Z of the wheel centre (P10), mm, (front, rear).
    pub wheel_centre_z_mm: [f64; 2],
    /// Distance from the front axle back to the CG, m.
    pub cg_behind_front_axle_m: f64,
}

impl FrameRefs {
    /// x of an axle in the vehicle frame, m.
    pub fn axle_x_m(&self, axle: Axle) -> f64 {
        match axle {
            Axle::Front => 0.0,
            Axle::Rear => -self.wheelbase_m,
        }
    }

    /// Height of an axle's design wheel centre above the ground plane, m.
    pub fn wheel_centre_height_m(&self, axle: Axle) -> f64 {
        let i = axle_index(axle);
        (self.wheel_centre_z_mm[i] - self.ground_z_mm[i]) * 1e-3
    }

    /// Table point (mm, right-hand corner) -> vehicle frame (m) for the corner on `side`.
    pub fn table_to_vehicle(&self, axle: Axle, side: Side, p_mm: [f64; 3]) -> Vector3<f64> {
        let i = axle_index(axle);
        // The table's Y is the right-hand corner's (negative) y; the left corner mirrors it.
        let y = match side {
            Side::Right => p_mm[1],
            Side::Left => -p_mm[1],
        };
        Vector3::new(
            p_mm[0] * 1e-3 + self.axle_x_m(axle),
            y * 1e-3,
            (p_mm[2] - self.ground_z_mm[i]) * 1e-3,
        )
    }

    /// Vehicle frame (m) -> table point (mm, as the right-hand-corner table lists it) and the side the
    /// point is on (y >= 0 is left).
    pub fn vehicle_to_table(&self, axle: Axle, p: &Vector3<f64>) -> ([f64; 3], Side) {
        let i = axle_index(axle);
        let side = if p.y >= 0.0 { Side::Left } else { Side::Right };
        let y_right = -p.y.abs();
        (
            [
                (p.x - self.axle_x_m(axle)) * 1e3,
                y_right * 1e3,
                p.z * 1e3 + self.ground_z_mm[i],
            ],
            side,
        )
    }

    /// Vehicle frame point (m) -> rFactor PM frame (m), for a point of `axle`.
    pub fn vehicle_to_rfactor(&self, axle: Axle, p: &Vector3<f64>) -> [f64; 3] {
        [
            p.y,
            p.z - self.wheel_centre_height_m(axle),
            -(p.x + self.cg_behind_front_axle_m),
        ]
    }

    /// rFactor PM frame (m) -> vehicle frame (m), for a point of `axle`.
    pub fn rfactor_to_vehicle(&self, axle: Axle, r: [f64; 3]) -> Vector3<f64> {
        Vector3::new(
            -r[2] - self.cg_behind_front_axle_m,
            r[0],
            r[1] + self.wheel_centre_height_m(axle),
        )
    }

    /// A direction (no origin) in the vehicle frame -> rFactor axes.
    pub fn vehicle_dir_to_rfactor(v: &Vector3<f64>) -> [f64; 3] {
        [v.y, v.z, -v.x]
    }

    /// CG position in the vehicle frame, m, for a CG height above the ground.
    pub fn cg_vehicle(&self, cg_height_m: f64) -> Vector3<f64> {
        Vector3::new(-self.cg_behind_front_axle_m, 0.0, cg_height_m)
    }
}

/// Mirror a vehicle-frame point or vector left <-> right (y -> -y).
pub fn mirror_left_right(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, -v.y, v.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refs() -> FrameRefs {
        // F312 numbers: App. C P9/P10 heights, 2800 mm wheelbase, 57.8 % of it to the CG.
        FrameRefs {
            wheelbase_m: 2.8,
            ground_z_mm: [-26.5, -39.5],
            wheel_centre_z_mm: [242.0, 238.7],
            cg_behind_front_axle_m: 0.578 * 2.8,
        }
    }

    #[test]
    fn table_to_vehicle_and_back_for_every_corner() {
        let r = refs();
        let p = [190.5, -50.0, 282.0];
        for c in Corner::ALL {
            let v = r.table_to_vehicle(c.axle(), c.side(), p);
            let (back, side) = r.vehicle_to_table(c.axle(), &v);
            assert_eq!(side, c.side());
            for k in 0..3 {
                assert!((back[k] - p[k]).abs() < 1e-9, "{c:?} {k}");
            }
        }
    }

    #[test]
    fn vehicle_axes_are_iso() {
        let r = refs();
        // Front right wheel centre P10 (0, -781.1, 242.0): on the right (y < 0), 268.5 mm above ground.
        let wc = r.table_to_vehicle(Axle::Front, Side::Right, [0.0, -781.1, 242.0]);
        assert!((wc - Vector3::new(0.0, -0.7811, 0.2685)).norm() < 1e-12);
        // The rear is 2.8 m behind (negative x); its contact point P9 sits on the ground plane.
        let cp = r.table_to_vehicle(Axle::Rear, Side::Left, [0.0, -770.0, -39.5]);
        assert!((cp - Vector3::new(-2.8, 0.770, 0.0)).norm() < 1e-12);
        // A point ahead in the table (X > 0) is ahead in the car (x larger).
        let a = r.table_to_vehicle(Axle::Front, Side::Left, [100.0, 0.0, 0.0]);
        assert!(a.x > 0.0);
        assert_eq!(mirror_left_right(&wc).y, 0.7811);
    }

    #[test]
    fn rfactor_matches_app_d_and_round_trips() {
        let r = refs();
        // App. D: fl_spindle pos=(0.781,0.0,-1.618); rl_spindle pos=(0.757,0.0,1.182).
        let fl = r.table_to_vehicle(Axle::Front, Side::Left, [0.0, -781.1, 242.0]);
        let rf = r.vehicle_to_rfactor(Axle::Front, &fl);
        assert!(
            (rf[0] - 0.781).abs() < 1e-3 && rf[1].abs() < 1e-12 && (rf[2] + 1.618).abs() < 1e-3
        );
        let rl = r.table_to_vehicle(Axle::Rear, Side::Left, [0.0, -757.1, 238.7]);
        let rr = r.vehicle_to_rfactor(Axle::Rear, &rl);
        assert!(
            (rr[0] - 0.757).abs() < 1e-3 && rr[1].abs() < 1e-12 && (rr[2] - 1.182).abs() < 1e-3
        );
        for axle in [Axle::Front, Axle::Rear] {
            let p = Vector3::new(0.3, -0.2, 0.5);
            let back = r.rfactor_to_vehicle(axle, r.vehicle_to_rfactor(axle, &p));
            assert!((back - p).norm() < 1e-12);
        }
        // Directions: forward (+x ISO) is -z in rFactor, left is +x, up is +y.
        assert_eq!(
            FrameRefs::vehicle_dir_to_rfactor(&Vector3::new(1.0, 0.0, 0.0)),
            [0.0, 0.0, -1.0]
        );
        assert_eq!(
            FrameRefs::vehicle_dir_to_rfactor(&Vector3::new(0.0, 1.0, 0.0)),
            [1.0, 0.0, 0.0]
        );
    }
}
