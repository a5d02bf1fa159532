//! The 14-DOF F312 model (issue 5 §1).
//!
//! Degrees of freedom: the sprung body's 6 (position in the world, roll/pitch/yaw, body-axis
//! velocities and rates), the vertical position of each of the four unsprung masses, and the four
//! wheel spins; plus the tyres' contact-point deflections (relaxation, optional) and the pinion
//! angle when the column is compliant.
//!
//! Forces:
//! * Suspension per corner from the K&C tables at (wheel travel, rack travel): spring through its
//!   motion ratio (front torsion spring: rocker angle × rate × rocker-per-travel; rear coil-over:
//!   compression × rate × ratio), preloaded so the design position carries the static weight;
//!   damper through the damper ratio; anti-roll bar per axle (`k_axle / track²` on the travel
//!   difference); progressive bump stop and droop strap.
//! * Tyres: Magic Formula (rigsim-tyre) with the load from the tyre's vertical stiffness and
//!   damping at the wheel centre's height over the road, slips from the contact-point velocity in
//!   the steered wheel frame (optionally relaxed), camber = K&C camber + body roll.
//! * Contact frame: each tyre works in its road-plane axes (ISO-W): x along the wheel's heading
//!   projected on the road, z the road normal there (`Road::sample`: the road's own normal, or
//!   finite differences of its height), y = z × x. Slips come from the contact-point velocity in these axes, camber is measured to
//!   the road normal, and the contact force Fx·x + Fy·y + Fz·z is a world vector: its vertical
//!   part loads the wheel, its horizontal part moves the car (and acts on the body at the
//!   contact point). So a body pitched or rolled on its springs pushes nothing along the
//!   ground, while grade and banking do (through the normal's tilt).
//! * Linkage reactions: a tyre force F at the contact point drives the wheel travel with the
//!   generalised force `Q = F · d(contact)/d(travel)` (front-view swing-arm slope: roll centre;
//!   side view: anti-dive / anti-squat), applied as an internal pair wheel (+Q) / body (−Q); the
//!   horizontal contact forces act on the body at the contact points.
//! * Aero: downforce front/rear from the ride-height map × dynamic pressure at each axle's centre
//!   line, along the mean road normal; drag at the CG height (assumed) against the CG's velocity.
//!
//! Simplifications (stated): the unsprung masses move with the body horizontally and vertically in
//! the world (small roll/pitch); horizontal (world x/y) dynamics use the total mass, the body's
//! vertical (world z), roll and pitch the sprung mass — translation is integrated in the world
//! frame, where these forces are; wheel gyroscopic moments are not modelled; the tyre's
//! deflection is measured vertically. Integration: semi-implicit Euler at 1 ms / `substeps`.
//!
//! # Stages of a substep (`Model::substep`, in this order)
//! 1. Steering, pinion and rack (`steering_stage::pinion_and_rack`): rack travel [m] from the
//!    steering-wheel angle (rigid column) or the integrated pinion (compliant column).
//! 2. Corner kinematics (`corner_stage::kinematics`): wheel travel and its rate [m, m/s], the
//!    K&C sample at (travel, rack) and the road under each contact point.
//! 3. Drivetrain and brake capacity (`wheel_stage::drive_torques`): rear drive torques and the
//!    brake torque each wheel can take [N·m], from the spins at the start of the substep.
//! 4. Per corner: tyre forces (`tyre_stage::tyre_forces`: load, slips, MF/TBC, bore torque),
//!    suspension force (`corner_stage::suspension_force`), the corner's loads on the body and
//!    wheel (`corner_stage::BodyLoads::add_corner`), the kingpin moment of a front tyre on the
//!    rack (`steering_stage::kingpin_on_rack`) and the wheel-spin update
//!    (`wheel_stage::spin_update`).
//! 5. Aero (`aero_stage::aero`): downforce and drag [N] and their moments on the body.
//! 6. Integration (`integrate::body`): body, unsprung masses and attitude (semi-implicit Euler),
//!    then any prescribed motion (`integrate::impose_prescribed`).
//! 7. Steering column (`steering_stage::column`): the torque at the hands [N·m] (and the
//!    compliant pinion's integration).
//!
//! The larger stage functions are `#[inline]` (each has one caller): left out of line, passing
//! their state and results by reference cost about 2 % more instructions per step (callgrind).

mod aero_stage;
mod corner_stage;
mod integrate;
mod params;
mod steering_stage;
mod tyre_stage;
mod wheel_stage;

use crate::bore_torque::BoreTwist;
use crate::inputs::{Drive, Inputs};
use crate::model_tyres::ModelTyres;
use crate::powertrain::{driveline, Gearbox};
use crate::road::Road;
use crate::setup::Setup;
use crate::steering::{ColumnKinematics, KingpinParts};
use nalgebra::{Rotation3, Vector3};
use params::{params, Params};
use rigsim_tyre::relax::SlipRelaxation;
use steering_stage::SteeringWheel;

/// Model tick [s].
pub const DT: f64 = 0.001;
/// Standard gravity [m/s²].
pub const G: f64 = 9.80665;

/// Quantities of one corner after a step (vehicle / ISO-W axes, SI).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CornerOut {
    pub fz: f64,
    pub fx: f64,
    pub fy: f64,
    pub mz: f64,
    /// Slip angle fed to the tyre [rad] (ISO: + gives −Fy).
    pub alpha: f64,
    pub kappa: f64,
    /// Inclination to the road, ISO-W sign (+ = top leaning to −y) [rad].
    pub gamma: f64,
    /// Road-wheel steer [rad], + = left.
    pub steer: f64,
    /// Wheel travel from design [m], + = bump.
    pub travel: f64,
    /// Wheel spin [rad/s].
    pub spin: f64,
    /// Effective rolling radius [m] (wheel speed = spin × this).
    pub rolling_radius: f64,
}

/// Steering-torque breakdown (column torque at the hands, + = towards the left) [N·m].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SteeringOut {
    pub column_torque_nm: f64,
    pub rack_force_n: f64,
    /// Tyre contributions at the column [N·m] (aligning, trail, jacking, scrub).
    pub parts_nm: KingpinParts,
    /// Column friction, damping, inertia (or compliance) part [N·m].
    pub column_part_nm: f64,
    pub rack_travel_m: f64,
    /// Pinion angle [rad] (= steering wheel with a rigid column).
    pub pinion_rad: f64,
}

/// Everything the model state exposes after a step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ModelState {
    /// Simulated time [s].
    pub t: f64,
    /// CG position in the world [m].
    pub position: [f64; 3],
    /// Roll, pitch, yaw [rad] (ISO, intrinsic z-y-x).
    pub orientation: [f64; 3],
    /// CG velocity in body axes [m/s].
    pub velocity: [f64; 3],
    /// Body rates p, q, r [rad/s].
    pub angular_velocity: [f64; 3],
    /// Specific force at the CG in body axes [m/s²]: the non-gravitational force per unit mass
    /// (horizontal over the total mass, vertical over the sprung mass), i.e. what a body-fixed
    /// accelerometer reads — a body tilted by θ at rest reads g·sin θ along the tilt.
    pub acceleration: [f64; 3],
    pub speed: f64,
    pub steering_wheel_rad: f64,
    pub corners: [CornerOut; 4],
    pub steering: SteeringOut,
    pub engine_rpm: f64,
    pub gear: i8,
    pub throttle: f64,
    pub brake_bar: f64,
    /// Aero downforce front, rear and drag [N].
    pub aero_n: [f64; 3],
}

/// Side of corner `i` (fl, fr, rl, rr): +1 left, −1 right.
fn side(i: usize) -> f64 {
    if i.is_multiple_of(2) {
        1.0
    } else {
        -1.0
    }
}
fn axle_of(i: usize) -> usize {
    i / 2
}

/// Integrated state.
#[derive(Debug, Clone)]
struct State {
    t: f64,
    /// CG position, world [m].
    pos: Vector3<f64>,
    /// Roll, pitch, yaw [rad].
    euler: [f64; 3],
    /// CG velocity, body axes [m/s].
    vel: Vector3<f64>,
    /// Body rates p, q, r [rad/s].
    omega: Vector3<f64>,
    zu: [f64; 4],
    zu_dot: [f64; 4],
    spin: [f64; 4],
    relax: [SlipRelaxation; 4],
    gearbox: Gearbox,
    pinion: f64,
    pinion_rate: f64,
    sw_prev: f64,
    /// Rate and acceleration of the steering-wheel angle (filtered: the angle is a bus sample).
    sw_kin: ColumnKinematics,
    /// Last slip stiffness per tyre [N] (implicit wheel spin without relaxation).
    kxk: [f64; 4],
    /// Last relaxation lengths per tyre (σx, σy) [m], as the tyre crate gives them.
    sigma: [[f64; 2]; 4],
    road_prev: [f64; 4],
    /// Contact-patch twist per tyre (bore torque at low speed).
    bore: [BoreTwist; 4],
}

/// Errors building a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("setup: {0}")]
    Invalid(String),
}

/// The vehicle model. Build with [`Model::new`], advance with [`Model::step`] (1 ms).
#[derive(Debug, Clone)]
pub struct Model {
    setup: Setup,
    /// The tyres with the setup's `[tyre]` options applied (model_tyres.rs).
    tyres: ModelTyres,
    p: Params,
    s: State,
    out: ModelState,
}

impl Model {
    /// Build a model at standstill at the world origin, heading +x.
    pub fn new(setup: Setup) -> Result<Model, ModelError> {
        let tyres = ModelTyres::build(&setup)?;
        let p = params(&setup, &tyres.mf)?;
        let o = &setup.options;
        let relax =
            |i: usize| SlipRelaxation::new(p.relax[axle_of(i)], o.tyre.relaxation[axle_of(i)]);
        let s = State {
            t: 0.0,
            pos: Vector3::zeros(),
            euler: [0.0; 3],
            vel: Vector3::zeros(),
            omega: Vector3::zeros(),
            zu: [0.0; 4],
            zu_dot: [0.0; 4],
            spin: [0.0; 4],
            relax: [relax(0), relax(1), relax(2), relax(3)],
            gearbox: Gearbox::new(1),
            pinion: 0.0,
            pinion_rate: 0.0,
            sw_prev: 0.0,
            sw_kin: ColumnKinematics::new(o.steering.column_filter_hz),
            kxk: [0.0; 4],
            sigma: [[0.0; 2]; 4],
            road_prev: [0.0; 4],
            bore: [BoreTwist::default(); 4],
        };
        let mut m = Model {
            setup,
            tyres,
            p,
            s,
            out: ModelState::default(),
        };
        m.reset_at(0.0, 1);
        Ok(m)
    }

    /// Replace the setup of a running model (`SimControl` "load another setup"): the new setup is
    /// checked and the model rebuilt first; on error the running model is left untouched. The car
    /// restarts at the current speed and gear, straight, at the origin.
    pub fn replace_setup(&mut self, setup: Setup) -> Result<(), ModelError> {
        let mut fresh = Model::new(setup)?;
        fresh.reset_at(self.out.speed, self.s.gearbox.gear);
        *self = fresh;
        Ok(())
    }

    /// The setup the model runs.
    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    /// The tyres the model evaluates: the setup's files with its `[tyre]` options applied.
    pub fn tyres(&self) -> &ModelTyres {
        &self.tyres
    }

    /// The gear for a rolling start at `speed_mps` (the rear wheels rolling at their unloaded
    /// radius): [`crate::powertrain::PowertrainParams::start_gear`].
    pub fn start_gear(&self, speed_mps: f64) -> i8 {
        self.setup.powertrain.start_gear(speed_mps / self.p.r0[1])
    }

    /// Back to standstill at the origin in 1st gear.
    pub fn reset(&mut self) {
        self.reset_at(0.0, 1);
    }

    /// Reset to straight-line running at `speed_mps` in `gear` at the origin heading +x, with the
    /// wheels at their static deflection and free rolling.
    pub fn reset_at(&mut self, speed_mps: f64, gear: i8) {
        let p = &self.p;
        let s = &mut self.s;
        s.t = 0.0;
        s.euler = [0.0; 3];
        s.vel = Vector3::new(speed_mps, 0.0, 0.0);
        s.omega = Vector3::zeros();
        let mut off = 0.0;
        for i in 0..4 {
            let a = axle_of(i);
            let defl = p.fz_static[i] / p.kz[a];
            s.zu[i] = p.r0[a] - defl;
            s.zu_dot[i] = 0.0;
            off += (s.zu[i] - p.design_wc[i].z) / 4.0;
            s.spin[i] = speed_mps / (p.r0[a] - defl / 3.0);
            s.relax[i].reset();
            let tyre = &self.tyres.mf[a];
            s.kxk[i] = tyre.slip_stiffness(p.fz_static[i]);
            let (sx, sy) = tyre.relaxation_lengths(p.fz_static[i], 0.0);
            s.sigma[i] = [sx, sy];
            s.road_prev[i] = 0.0;
            s.bore[i] = BoreTwist::default();
        }
        s.pos = Vector3::new(0.0, 0.0, p.cg.z + off);
        s.gearbox = Gearbox::new(gear);
        s.pinion = 0.0;
        s.pinion_rate = 0.0;
        s.sw_prev = 0.0;
        s.sw_kin.reset();
        // The engine speed of the reset state (clutch engaged, free-rolling rear wheels): a
        // driver reading the state before the first step must not see 0 rpm (the manoeuvre
        // driver downshifted on it: 2nd -> 1st at 120 km/h, drive cut for two shifts).
        let engine_w = driveline(
            &self.setup.powertrain,
            &s.gearbox,
            0.0,
            s.spin[2],
            s.spin[3],
        )
        .engine_w;
        self.out = ModelState {
            t: 0.0,
            speed: speed_mps,
            gear,
            engine_rpm: engine_w * 30.0 / std::f64::consts::PI,
            ..ModelState::default()
        };
    }

    /// The state after the last step.
    pub fn state(&self) -> &ModelState {
        &self.out
    }

    /// Advance one 1 ms tick on a flat road.
    pub fn step(&mut self, inputs: &Inputs) {
        self.step_on(inputs, &crate::road::FlatRoad);
    }

    /// Advance one 1 ms tick on `road`.
    pub fn step_on(&mut self, inputs: &Inputs, road: &dyn Road) {
        let sw = if inputs.steering_wheel_rad.is_finite() {
            inputs.steering_wheel_rad
        } else {
            self.s.sw_prev
        };
        // Not finite differences: a repeated or skipped wheel sample (or a physics stall) would
        // make J·θ̈ hundreds of N·m for one tick (steering::ColumnKinematics).
        let (sw_rate, sw_acc) = self.s.sw_kin.update(sw, DT);
        let (throttle, brake_bar) = match inputs.drive {
            Drive::ClosedLoop(c) => {
                let n = self.setup.powertrain.ratios.len();
                self.s.gearbox.update(
                    c.gear_up,
                    c.gear_down,
                    n,
                    self.setup.powertrain.shift_time_s,
                    DT,
                );
                (
                    finite_or(c.throttle, 0.0).clamp(0.0, 1.0),
                    finite_or(c.brake_bar, 0.0).clamp(0.0, self.setup.brakes.max_pressure_pa / 1e5),
                )
            }
            Drive::Prescribed(_) => (0.0, 0.0),
        };
        for k in 0..self.p.substeps {
            // Steering-wheel angle interpolated across substeps.
            let frac = (k + 1) as f64 / self.p.substeps as f64;
            let wheel = SteeringWheel {
                angle: self.s.sw_prev + (sw - self.s.sw_prev) * frac,
                rate: sw_rate,
                acc: sw_acc,
            };
            self.substep(&wheel, throttle, brake_bar, inputs, road);
        }
        self.s.sw_prev = sw;
        self.s.t += DT;
        self.out.t = self.s.t;
        self.out.steering_wheel_rad = sw;
        self.out.throttle = throttle;
        self.out.brake_bar = brake_bar;
    }

    /// One integration substep of `p.h` [s]: the stages of the module doc, in order. `wheel` is
    /// the steering wheel at the end of the substep; `throttle` 0..1, `brake_bar` the line
    /// pressure [bar].
    fn substep(
        &mut self,
        wheel: &SteeringWheel,
        throttle: f64,
        brake_bar: f64,
        inputs: &Inputs,
        road: &dyn Road,
    ) {
        let p = &self.p;
        let opt = &self.setup.options;
        let s = &mut self.s;
        let rot = Rotation3::from_euler_angles(s.euler[0], s.euler[1], s.euler[2]);
        let closed_loop = matches!(inputs.drive, Drive::ClosedLoop(_));

        let rack = steering_stage::pinion_and_rack(p, &opt.steering, s, wheel);
        let geo = corner_stage::kinematics(p, &self.setup.kc, s, &rot, rack.travel_m, road);
        let drive = wheel_stage::drive_torques(&self.setup.powertrain, s, throttle, closed_loop);
        let brake_cap = self.setup.brakes.wheel_torques(brake_bar);

        let mut loads = corner_stage::BodyLoads::default();
        let mut on_rack = steering_stage::RackLoads::default();
        let mut corner_out = [CornerOut::default(); 4];
        let mut vx_wheel = [0.0; 4];
        let mut re_w = [0.0; 4];
        for i in 0..4 {
            let kc = &geo.kc[i];
            let t = tyre_stage::tyre_forces(p, opt, &self.tyres, s, &rot, &geo, &rack, i);
            vx_wheel[i] = t.vx;
            re_w[i] = t.re;
            let f_susp = corner_stage::suspension_force(p, opt, &geo, i);
            loads.add_corner(p, s, &rot, &geo, &t, f_susp, i, closed_loop);
            if i < 2 {
                on_rack.add(&steering_stage::kingpin_on_rack(
                    &opt.steering,
                    &rot,
                    &geo,
                    i,
                    &t,
                ));
            }
            corner_out[i] = CornerOut {
                fz: t.fz,
                fx: t.fx,
                fy: t.fy,
                mz: t.mz,
                alpha: t.alpha,
                kappa: t.kappa,
                gamma: t.gamma,
                steer: kc.steer_rad,
                travel: geo.travel[i],
                spin: s.spin[i],
                rolling_radius: t.re,
            };
            wheel_stage::spin_update(p, opt, s, i, &drive, brake_cap[i], &t);
        }

        let v_w = rot * s.vel;
        let aero = aero_stage::aero(p, opt, &self.setup.vehicle.aero, s, &rot, v_w, &geo.normal);
        aero.add_to(p, &mut loads);

        let acc_spec = integrate::body(p, s, &rot, v_w, &loads);
        if let Drive::Prescribed(pm) = inputs.drive {
            integrate::impose_prescribed(s, &pm, &vx_wheel, &re_w);
        }

        self.out.steering = steering_stage::column(p, &opt.steering, s, &rack, &on_rack, wheel);

        // --- outputs
        self.out.position = s.pos.into();
        self.out.orientation = s.euler;
        self.out.velocity = s.vel.into();
        self.out.angular_velocity = s.omega.into();
        self.out.acceleration = acc_spec.into();
        self.out.speed = (s.vel.x * s.vel.x + s.vel.y * s.vel.y).sqrt();
        for (c, w) in corner_out.iter_mut().zip(s.spin) {
            c.spin = w; // after the wheel update (and any prescribed speed)
        }
        self.out.corners = corner_out;
        self.out.gear = s.gearbox.gear;
        self.out.engine_rpm = match inputs.drive {
            Drive::ClosedLoop(_) => drive.engine_w * 30.0 / std::f64::consts::PI,
            Drive::Prescribed(_) => 0.0,
        };
        self.out.aero_n = [aero.df[0], aero.df[1], aero.drag];
    }
}

fn finite_or(v: f64, d: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        d
    }
}
