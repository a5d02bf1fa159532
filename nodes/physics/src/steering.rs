//! Steering torque through the kingpin (issue 5 §2).
//!
//! For each front wheel the tyre's force F (at the contact point C) and moment M are taken about
//! the kingpin axis (unit e through the kingpin ground point A, from the K&C table):
//! `M_kp = e · ((C − A) × F + M)`. It splits exactly into the part from the aligning moment
//! (Mz, with Mx and My), from the lateral force (× mechanical trail and the axis tilt: "trail"),
//! from the vertical load (kingpin inclination and caster: "jacking") and from the longitudinal
//! force (scrub radius). Virtual work through the steering arm gives the rack force:
//! `F_rack = M_kp · dψ/dx`, with dψ/dx = (d steer / d rack) / e_z the rotation about the kingpin
//! per metre of rack. The pinion turns it into a column torque `F_rack · r_pinion`.
//! Signs: a positive moment about the (upward) kingpin axis steers left and pushes the rack left
//! (+), so positive column torque is towards the left (anticlockwise), as `SteeringTorque`.

/// Vector helpers on `[f64; 3]` (vehicle axes).
#[inline]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Contributions to the kingpin moment of one wheel [N·m] (or, scaled, to the rack force or the
/// column torque). `total()` is their sum.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct KingpinParts {
    /// From the tyre moments Mz (aligning, pneumatic trail), Mx, My.
    pub aligning: f64,
    /// From the lateral force (mechanical trail).
    pub trail: f64,
    /// From the vertical load (kingpin inclination and caster).
    pub jacking: f64,
    /// From the longitudinal force (scrub radius).
    pub scrub: f64,
}

impl KingpinParts {
    pub fn total(&self) -> f64 {
        self.aligning + self.trail + self.jacking + self.scrub
    }
    pub fn scaled(&self, k: f64) -> KingpinParts {
        KingpinParts {
            aligning: self.aligning * k,
            trail: self.trail * k,
            jacking: self.jacking * k,
            scrub: self.scrub * k,
        }
    }
    pub fn add(&self, o: &KingpinParts) -> KingpinParts {
        KingpinParts {
            aligning: self.aligning + o.aligning,
            trail: self.trail + o.trail,
            jacking: self.jacking + o.jacking,
            scrub: self.scrub + o.scrub,
        }
    }
}

/// Tyre loads of one wheel in the wheel's heading frame (ISO-W: x along the heading, y left,
/// z up) [N, N·m].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WheelLoads {
    pub fx: f64,
    pub fy: f64,
    pub fz: f64,
    pub mx: f64,
    pub my: f64,
    pub mz: f64,
}

/// Kingpin moment parts of one wheel. `steer` is the wheel heading [rad] (vehicle axes),
/// `contact` and `axis_point` in vehicle axes [m], `axis` the unit kingpin axis (upward).
pub fn kingpin_moment(
    loads: &WheelLoads,
    steer: f64,
    contact: [f64; 3],
    axis_point: [f64; 3],
    axis: [f64; 3],
) -> KingpinParts {
    let (s, c) = steer.sin_cos();
    let xw = [c, s, 0.0];
    let yw = [-s, c, 0.0];
    let r = [
        contact[0] - axis_point[0],
        contact[1] - axis_point[1],
        contact[2] - axis_point[2],
    ];
    let about = |f: [f64; 3]| dot(axis, cross(r, f));
    let m = [
        loads.mx * xw[0] + loads.my * yw[0],
        loads.mx * xw[1] + loads.my * yw[1],
        loads.mz,
    ];
    KingpinParts {
        aligning: dot(axis, m),
        trail: about([loads.fy * yw[0], loads.fy * yw[1], 0.0]),
        jacking: about([0.0, 0.0, loads.fz]),
        scrub: about([loads.fx * xw[0], loads.fx * xw[1], 0.0]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-computed static case: vertical kingpin tilted only by caster θ (top rearward), axis
    /// through the ground point 30 mm ahead of the contact point (mechanical trail t = 0.030 m).
    /// A lateral force Fy = 1000 N (left) at the contact point, wheel straight: moment about the
    /// axis = (r × F)·e with r = (−t, 0, 0), F = (0, Fy, 0): r × F = (0, 0, −t·Fy), e_z = cos θ
    /// → −t·Fy·cos θ = −30·cos θ N·m (restoring: a leftward force behind the axis steers right).
    #[test]
    fn lateral_force_times_mechanical_trail() {
        let th = 10f64.to_radians();
        let axis = [-th.sin(), 0.0, th.cos()];
        let p = kingpin_moment(
            &WheelLoads {
                fy: 1000.0,
                ..Default::default()
            },
            0.0,
            [0.0, 0.8, 0.0],
            [0.03, 0.8, 0.0],
            axis,
        );
        assert!((p.trail + 30.0 * th.cos()).abs() < 1e-12, "{p:?}");
        assert_eq!(p.jacking, 0.0);
        // An aligning moment Mz = 20 N·m contributes Mz·cos θ.
        let p = kingpin_moment(
            &WheelLoads {
                mz: 20.0,
                ..Default::default()
            },
            0.0,
            [0.0, 0.8, 0.0],
            [0.03, 0.8, 0.0],
            axis,
        );
        assert!((p.aligning - 20.0 * th.cos()).abs() < 1e-12);
    }

    /// Jacking: KPI σ only (left wheel, top inboard = −y), scrub radius s (contact outboard of the
    /// ground point by s). r = (0, s, 0), F = (0, 0, Fz): r × F = (s·Fz, 0, 0); e_x = 0 → 0 at
    /// zero steer; with steer the contact point swings and a moment appears. With caster θ only
    /// and the contact point at lateral offset s: e = (−sin θ, 0, cos θ), moment = −s·Fz·sin θ.
    #[test]
    fn vertical_load_through_caster_and_scrub() {
        let th = 8f64.to_radians();
        let axis = [-th.sin(), 0.0, th.cos()];
        let (s, fz) = (0.05, 3000.0);
        let p = kingpin_moment(
            &WheelLoads {
                fz,
                ..Default::default()
            },
            0.0,
            [0.0, 0.75 + s, 0.0],
            [0.0, 0.75, 0.0],
            axis,
        );
        assert!((p.jacking + s * fz * th.sin()).abs() < 1e-9, "{p:?}");
        // Longitudinal force Fx = −1000 N (braking) with scrub s and a vertical axis: r × F = (0,0,−s·Fx)
        let p = kingpin_moment(
            &WheelLoads {
                fx: -1000.0,
                ..Default::default()
            },
            0.0,
            [0.0, 0.75 + s, 0.0],
            [0.0, 0.75, 0.0],
            [0.0, 0.0, 1.0],
        );
        assert!((p.scrub - s * 1000.0).abs() < 1e-9);
    }
}
