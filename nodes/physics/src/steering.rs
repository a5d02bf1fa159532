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

use nalgebra::Vector3;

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

/// The unit axes of a tyre's force frame (ISO-W: x along the wheel's heading in the road plane,
/// y = z × x, z the road normal), expressed in the frame of the kingpin geometry (vehicle axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TyreAxes {
    pub x: Vector3<f64>,
    pub y: Vector3<f64>,
    pub z: Vector3<f64>,
}

impl TyreAxes {
    /// The axes of a wheel steered by `steer` [rad] on a road parallel to the body's x-y plane
    /// (no roll or pitch of the body relative to the road).
    pub fn level(steer: f64) -> TyreAxes {
        let (s, c) = steer.sin_cos();
        TyreAxes {
            x: Vector3::new(c, s, 0.0),
            y: Vector3::new(-s, c, 0.0),
            z: Vector3::z(),
        }
    }
}

/// Kingpin moment parts of one wheel: the tyre's loads along and about `axes` (which must be in
/// the same frame as the geometry: with the body rolled or pitched on the road, the road-frame
/// axes seen from the body), `contact` and `axis_point` [m], `axis` the unit kingpin axis
/// (upward).
pub fn kingpin_moment(
    loads: &WheelLoads,
    axes: &TyreAxes,
    contact: Vector3<f64>,
    axis_point: Vector3<f64>,
    axis: Vector3<f64>,
) -> KingpinParts {
    let r = contact - axis_point;
    let about = |f: Vector3<f64>| axis.dot(&r.cross(&f));
    let m = axes.x * loads.mx + axes.y * loads.my + axes.z * loads.mz;
    KingpinParts {
        aligning: axis.dot(&m),
        trail: about(axes.y * loads.fy),
        jacking: about(axes.z * loads.fz),
        scrub: about(axes.x * loads.fx),
    }
}

/// Rate [rad/s] and acceleration [rad/s²] of the steering-wheel angle for the rigid column's
/// damping, friction and inertia terms. Its natural frequency is the setup's
/// `steering.column_filter_frequency` (options.toml; 15 Hz for the F312, chosen as follows).
/// 15 Hz is assumed: above what a
/// driver's hands do (steering inputs up to ~5 Hz: gain 0.90, 37° phase at 5 Hz; 0.98, 15° at
/// 2 Hz — on a term that is ~1 N·m for real steering, J·ω²·A = 0.02·(2π·2)²·0.3), far below the
/// 1 kHz tick: one repeated or skipped bus sample at 1 rad/s of wheel rate moves the inertia torque
/// by at most ωn²·(1 rad/s · 1 ms)·J = 0.18 N·m (J = 0.02 kg m²), where the raw second difference
/// gives 20 to 40 N·m (ω·J/dt, twice that when the next sample catches up). Chosen on session 1
/// of tests/ffb_rig.rs (15 s, mock wheel, loaded 2-core VM): replaying its recorded wheel angles,
/// the largest column torque is 30 N·m at 15 Hz, 44 N·m at 20 Hz, 97 N·m at 30 Hz, against
/// 30 N·m from the tyres alone and 2 700 N·m with the raw second difference.
///
/// Why not finite differences: the angle is the wheel encoder's, sampled from another process
/// over the bus. The physics tick takes the newest sample, so on two unsynchronised 1 kHz clocks
/// a sample is now and then taken twice or skipped (in a recorded 15 s session: the same sample in
/// 23 % of the ticks, two or more samples on in 17 %), and after a stall of either process the
/// angle jumps by rate × stall. The second difference turns that into an acceleration of Δθ/dt²:
/// a 37 mrad jump after a 20-sample gap is 37 000 rad/s², times J = 0.02 kg m² = 740 N·m at the
/// hands for one tick, then the same the other way — the hundreds of N·m "peak requested" at the
/// FFB in `rigsim demo`, while the tyres give at most ~30 N·m.
///
/// Instead a critically damped second-order tracking filter follows the angle:
/// `a = ωn²(θ − x) − 2ωn·v`, `v += a·dt`, `x += v·dt` (semi-implicit Euler). Its outputs are the
/// rate `v` and acceleration `a` of the low-passed angle `x` (transfer θ → x: ωn²/(s + ωn)²).
/// A ramp θ = ω·t is tracked with `v → ω` exactly and `a → 0`; the response to a step Δθ has its
/// largest acceleration at the first tick, `ωn²·Δθ` (the step response of the continuous filter:
/// a(t) = Δθ·ωn²(1 − ωn t)e^(−ωn t)); at 15 Hz the 37 mrad jump gives 329 rad/s² (6.6 N·m)
/// instead of 37 000 rad/s². The first angle after [`new`](Self::new) / [`reset`](Self::reset)
/// only sets the filter (no rate, no acceleration): the wheel may be anywhere when a model starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnKinematics {
    wn: f64,
    primed: bool,
    angle: f64,
    rate: f64,
    acc: f64,
}

impl ColumnKinematics {
    /// A filter of natural frequency `natural_hz` [Hz], waiting for its first angle.
    pub fn new(natural_hz: f64) -> Self {
        Self {
            wn: std::f64::consts::TAU * natural_hz,
            primed: false,
            angle: 0.0,
            rate: 0.0,
            acc: 0.0,
        }
    }

    /// Forget the motion (a model reset): the next angle sets the filter at rest.
    pub fn reset(&mut self) {
        self.primed = false;
        self.rate = 0.0;
        self.acc = 0.0;
    }

    /// One step of `dt_s` [s] towards the measured `angle_rad`; returns (rate [rad/s],
    /// acceleration [rad/s²]). A non-finite angle holds the filter's own angle (no kick).
    pub fn update(&mut self, angle_rad: f64, dt_s: f64) -> (f64, f64) {
        if !self.primed {
            if angle_rad.is_finite() {
                self.angle = angle_rad;
                self.primed = true;
            }
            return (0.0, 0.0);
        }
        let target = if angle_rad.is_finite() {
            angle_rad
        } else {
            self.angle
        };
        let wn = self.wn;
        self.acc = wn * wn * (target - self.angle) - 2.0 * wn * self.rate;
        self.rate += self.acc * dt_s;
        self.angle += self.rate * dt_s;
        (self.rate, self.acc)
    }

    /// The filtered angle [rad].
    pub fn angle(&self) -> f64 {
        self.angle
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Plain-array vector algebra for the independent hand computations below.
    fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }
    fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }

    /// The F312 file's column filter frequency [Hz] (options.toml).
    const COLUMN_KINEMATICS_HZ: f64 = 15.0;

    /// Hand-computed static case: vertical kingpin tilted only by caster θ (top rearward), axis
    /// through the ground point 30 mm ahead of the contact point (mechanical trail t = 0.030 m).
    /// A lateral force Fy = 1000 N (left) at the contact point, wheel straight: moment about the
    /// axis = (r × F)·e with r = (−t, 0, 0), F = (0, Fy, 0): r × F = (0, 0, −t·Fy), e_z = cos θ
    /// → −t·Fy·cos θ = −30·cos θ N·m (restoring: a leftward force behind the axis steers right).
    #[test]
    fn lateral_force_times_mechanical_trail() {
        let th = 10f64.to_radians();
        let axis = Vector3::new(-th.sin(), 0.0, th.cos());
        let p = kingpin_moment(
            &WheelLoads {
                fy: 1000.0,
                ..Default::default()
            },
            &TyreAxes::level(0.0),
            [0.0, 0.8, 0.0].into(),
            [0.03, 0.8, 0.0].into(),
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
            &TyreAxes::level(0.0),
            [0.0, 0.8, 0.0].into(),
            [0.03, 0.8, 0.0].into(),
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
        let axis = Vector3::new(-th.sin(), 0.0, th.cos());
        let (s, fz) = (0.05, 3000.0);
        let p = kingpin_moment(
            &WheelLoads {
                fz,
                ..Default::default()
            },
            &TyreAxes::level(0.0),
            [0.0, 0.75 + s, 0.0].into(),
            [0.0, 0.75, 0.0].into(),
            axis,
        );
        assert!((p.jacking + s * fz * th.sin()).abs() < 1e-9, "{p:?}");
        // Longitudinal force Fx = −1000 N (braking) with scrub s and a vertical axis: r × F = (0,0,−s·Fx)
        let p = kingpin_moment(
            &WheelLoads {
                fx: -1000.0,
                ..Default::default()
            },
            &TyreAxes::level(0.0),
            [0.0, 0.75 + s, 0.0].into(),
            [0.0, 0.75, 0.0].into(),
            [0.0, 0.0, 1.0].into(),
        );
        assert!((p.scrub - s * 1000.0).abs() < 1e-9);
    }

    /// With the body rolled by φ on the road, the road normal seen from the body is
    /// z_b = (0, sin φ, cos φ) (the sign of φ is the test's choice; both signs are checked). A vertical kingpin axis and a contact point t behind
    /// it (r = (−t, 0, 0)): r × Fz·z_b = (0, t·Fz·cos φ, −t·Fz·sin φ), so the moment about z is
    /// −t·Fz·sin φ — by hand −0.03 × 3000 × sin 2° = −3.14095 N·m, where the level axes give 0.
    #[test]
    fn a_rolled_body_sees_the_road_load_tilted() {
        let (t, fz) = (0.03, 3000.0);
        for phi in [2f64.to_radians(), -2f64.to_radians()] {
            let (sp, cp) = phi.sin_cos();
            let axes = TyreAxes {
                x: [1.0, 0.0, 0.0].into(),
                y: [0.0, cp, -sp].into(),
                z: [0.0, sp, cp].into(),
            };
            let loads = WheelLoads {
                fz,
                ..Default::default()
            };
            let p = kingpin_moment(
                &loads,
                &axes,
                [-t, 0.8, 0.0].into(),
                [0.0, 0.8, 0.0].into(),
                [0.0, 0.0, 1.0].into(),
            );
            assert!((p.jacking + t * fz * sp).abs() < 1e-9, "{phi}: {p:?}");
            let level = kingpin_moment(
                &loads,
                &TyreAxes::level(0.0),
                [-t, 0.8, 0.0].into(),
                [0.0, 0.8, 0.0].into(),
                [0.0, 0.0, 1.0].into(),
            );
            assert_eq!(level.jacking, 0.0);
        }
        // by hand: 0.03 m × 3000 N × sin 2° = 90 × 0.034899 = 3.14095 N·m
        assert!((0.03f64 * 3000.0 * 2f64.to_radians().sin() - 3.14095).abs() < 1e-4);
    }

    /// The split is exact: for a general load (all six components), a steered wheel and a
    /// tilted axis, the four parts add up to the whole moment e · ((C − A) × F + M) computed
    /// from the full force and moment vectors (F = Fx·x_w + Fy·y_w + Fz·z, M = Mx·x_w + My·y_w
    /// + Mz·z, x_w/y_w the wheel heading axes) — linearity of the moment, checked numerically.
    #[test]
    fn parts_sum_to_the_moment_of_the_full_force_and_moment() {
        let loads = WheelLoads {
            fx: -850.0,
            fy: 2300.0,
            fz: 3100.0,
            mx: 40.0,
            my: -25.0,
            mz: 55.0,
        };
        let steer = 0.12;
        let (c, a) = ([0.02, 0.74, -0.005], [0.045, 0.70, 0.0]);
        let e = {
            let v = [-0.12, -0.21, 1.0];
            let n = dot(v, v).sqrt();
            [v[0] / n, v[1] / n, v[2] / n]
        };
        let (sn, cs) = f64::sin_cos(steer);
        let (xw, yw) = ([cs, sn, 0.0], [-sn, cs, 0.0]);
        let f: Vec<f64> = (0..3)
            .map(|k| loads.fx * xw[k] + loads.fy * yw[k] + if k == 2 { loads.fz } else { 0.0 })
            .collect();
        let m: Vec<f64> = (0..3)
            .map(|k| loads.mx * xw[k] + loads.my * yw[k] + if k == 2 { loads.mz } else { 0.0 })
            .collect();
        let r = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let whole = dot(e, cross(r, [f[0], f[1], f[2]])) + dot(e, [m[0], m[1], m[2]]);
        let p = kingpin_moment(
            &loads,
            &TyreAxes::level(steer),
            c.into(),
            a.into(),
            e.into(),
        );
        assert!(
            (p.total() - whole).abs() < 1e-9 * whole.abs(),
            "{p:?} vs {whole}"
        );
        // every part is really there (none is zero for this load)
        for v in [p.aligning, p.trail, p.jacking, p.scrub] {
            assert!(v.abs() > 0.1, "{p:?}");
        }
    }

    const DT: f64 = 1e-3;

    /// Ramp θ = ω·t: a critically damped tracking filter has zero steady-state rate error (a
    /// constant lag 2ω/ωn in angle) and zero acceleration.
    #[test]
    fn column_kinematics_tracks_a_ramp_exactly_in_rate() {
        let mut k = ColumnKinematics::new(COLUMN_KINEMATICS_HZ);
        let w = 1.5;
        let mut out = (0.0, 0.0);
        for i in 1..=2000 {
            out = k.update(w * i as f64 * DT, DT);
        }
        let (rate, acc) = out;
        assert!((rate - w).abs() < 1e-9, "rate {rate}");
        assert!(acc.abs() < 1e-6, "acc {acc}");
        let wn = std::f64::consts::TAU * COLUMN_KINEMATICS_HZ;
        // Lag of the angle: 2ω/ωn (continuous), less ω·dt because the semi-implicit step moves
        // the angle with the new rate.
        let lag = w * 2000.0 * DT - k.angle();
        assert!((lag - (2.0 * w / wn - w * DT)).abs() < 1e-9, "lag {lag}");
    }

    /// A sinusoid θ = A·sin(ωt): in steady state the acceleration amplitude is |H(jω)|·ω²A with
    /// |H| = 1 / (1 + (ω/ωn)²) (hand calculation of ωn²/(s + ωn)²). At 2 Hz and 15 Hz: 0.983.
    #[test]
    fn column_kinematics_keeps_driver_frequencies() {
        let (a, f) = (0.1, 2.0);
        let w = std::f64::consts::TAU * f;
        let wn = std::f64::consts::TAU * COLUMN_KINEMATICS_HZ;
        let mut k = ColumnKinematics::new(COLUMN_KINEMATICS_HZ);
        let mut peak = 0.0f64;
        for i in 1..=3000 {
            let (_, acc) = k.update(a * (w * i as f64 * DT).sin(), DT);
            if i > 2000 {
                peak = peak.max(acc.abs());
            }
        }
        let expected = w * w * a / (1.0 + (w / wn).powi(2));
        assert!(
            (peak - expected).abs() < 0.01 * expected,
            "peak {peak}, expected {expected}"
        );
    }

    /// A step Δθ (the physics tick after a stall): the largest acceleration is ωn²·Δθ at the first
    /// tick, and the rate never overshoots into the wrong direction; the raw second difference
    /// would be Δθ/dt².
    #[test]
    fn column_kinematics_bounds_a_jump() {
        let wn = std::f64::consts::TAU * COLUMN_KINEMATICS_HZ;
        let d = 0.02;
        let mut k = ColumnKinematics::new(COLUMN_KINEMATICS_HZ);
        k.update(0.0, DT);
        let mut peak = 0.0f64;
        for _ in 0..1000 {
            let (rate, acc) = k.update(d, DT);
            assert!(rate >= 0.0);
            peak = peak.max(acc.abs());
        }
        assert!(
            (peak - wn * wn * d).abs() < 1e-9 * wn * wn * d,
            "peak {peak}"
        );
        assert!(
            peak < 0.02 * d / (DT * DT),
            "{peak} vs raw {}",
            d / (DT * DT)
        );
        assert!((k.angle() - d).abs() < 1e-9);
    }

    /// The first angle (a model starting with the wheel already turned: 0.135 rad in a recorded
    /// session, 2 700 N·m of raw "inertia" torque) sets the filter without a kick; so does the
    /// first one after a reset. A non-finite angle neither kicks nor primes.
    #[test]
    fn column_kinematics_first_angle_sets_the_filter() {
        let mut k = ColumnKinematics::new(COLUMN_KINEMATICS_HZ);
        assert_eq!(k.update(f64::NAN, DT), (0.0, 0.0));
        assert_eq!(k.update(0.135, DT), (0.0, 0.0));
        assert_eq!(k.update(0.135, DT), (0.0, 0.0));
        assert_eq!(k.update(f64::NAN, DT), (0.0, 0.0));
        assert_eq!(k.angle(), 0.135);
        k.update(0.3, DT);
        k.reset();
        assert_eq!(k.update(-0.2, DT), (0.0, 0.0));
        assert_eq!(k.update(-0.2, DT), (0.0, 0.0));
        assert_eq!(k.angle(), -0.2);
    }
}
