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

use crate::bore_torque::{BoreParams, BoreTwist};
use crate::inputs::{Drive, Inputs};
use crate::model_tyres::ModelTyres;
use crate::powertrain::{driveline, Gearbox};
use crate::road::Road;
use crate::setup::Setup;
use crate::steering::{kingpin_moment, ColumnKinematics, KingpinParts, TyreAxes, WheelLoads};
use rigsim_tyre::relax::{RelaxationParams, SlipKinematics, SlipRelaxation};
use rigsim_tyre::{Mode, TyreInput};
use rigsim_vehicle::{Axle, Corner, Spring, Vehicle};

/// Model tick [s].
pub const DT: f64 = 0.001;
/// Standard gravity [m/s²].
pub const G: f64 = 9.80665;
/// The MF mode with turn slip (MFeval 122: limit checks, alpha*, turn slip).
const MODE_TURN_SLIP: Mode = Mode {
    limit_checks: true,
    alpha_star: true,
    turn_slip: true,
};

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

/// Derived constants of a setup (SI, vehicle frame: origin on the ground at the front axle).
#[derive(Debug, Clone)]
struct Params {
    h: f64,
    substeps: usize,
    m_total: f64,
    m_sprung: f64,
    m_unsprung: [f64; 4],
    inertia: [f64; 3],
    cg: [f64; 3],
    design_wc: [[f64; 3]; 4],
    spring_rate: [f64; 4],
    rotational: [bool; 4],
    damper: [f64; 4],
    /// ARB per axle [N/m of travel difference].
    arb: [f64; 2],
    preload: [f64; 4],
    fz_static: [f64; 4],
    r0: [f64; 2],
    kz: [f64; 2],
    cz: [f64; 2],
    j_wheel: [f64; 4],
    pinion_r: f64,
    rack_max: f64,
    axle_x: [f64; 2],
    /// Static ride heights front / rear [m] (setup.toml): the ride heights of the reset state.
    ride_height0: [f64; 2],
    /// Height of the reset state's body over its design position [m] (the tyres' static
    /// deflection, mean of the four corners): the body height at which the ride heights are
    /// `ride_height0`.
    static_offset: f64,
    relax: [RelaxationParams; 2],
    /// Bore-torque model per axle (front, rear).
    bore: [BoreParams; 2],
}

fn side(i: usize) -> f64 {
    if i % 2 == 0 {
        1.0
    } else {
        -1.0
    }
}
fn axle_of(i: usize) -> usize {
    i / 2
}

/// Rotation body → world for roll φ, pitch θ, yaw ψ (R = Rz Ry Rx).
fn rotation(e: [f64; 3]) -> [[f64; 3]; 3] {
    let (sf, cf) = e[0].sin_cos();
    let (st, ct) = e[1].sin_cos();
    let (sp, cp) = e[2].sin_cos();
    [
        [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
        [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
        [-st, ct * sf, ct * cf],
    ]
}
fn mul(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [dot3(r[0], v), dot3(r[1], v), dot3(r[2], v)]
}
fn mul_t(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
        r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
        r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
    ]
}
fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    crate::steering::cross(a, b)
}
fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn v3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Integrated state.
#[derive(Debug, Clone)]
struct State {
    t: f64,
    pos: [f64; 3],
    euler: [f64; 3],
    vel: [f64; 3],
    omega: [f64; 3],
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
            pos: [0.0; 3],
            euler: [0.0; 3],
            vel: [0.0; 3],
            omega: [0.0; 3],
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
        s.vel = [speed_mps, 0.0, 0.0];
        s.omega = [0.0; 3];
        let mut off = 0.0;
        for i in 0..4 {
            let a = axle_of(i);
            let defl = p.fz_static[i] / p.kz[a];
            s.zu[i] = p.r0[a] - defl;
            s.zu_dot[i] = 0.0;
            off += (s.zu[i] - p.design_wc[i][2]) / 4.0;
            s.spin[i] = speed_mps / (p.r0[a] - defl / 3.0);
            s.relax[i].reset();
            let tyre = &self.tyres.mf[a];
            s.kxk[i] = tyre.slip_stiffness(p.fz_static[i]);
            let (sx, sy) = tyre.relaxation_lengths(p.fz_static[i], 0.0);
            s.sigma[i] = [sx, sy];
            s.road_prev[i] = 0.0;
            s.bore[i] = BoreTwist::default();
        }
        s.pos = [0.0, 0.0, p.cg[2] + off];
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
            let sw_k = self.s.sw_prev + (sw - self.s.sw_prev) * frac;
            self.substep(sw_k, sw_rate, sw_acc, throttle, brake_bar, inputs, road);
        }
        self.s.sw_prev = sw;
        self.s.t += DT;
        self.out.t = self.s.t;
        self.out.steering_wheel_rad = sw;
        self.out.throttle = throttle;
        self.out.brake_bar = brake_bar;
    }

    #[allow(clippy::too_many_arguments)]
    fn substep(
        &mut self,
        sw: f64,
        sw_rate: f64,
        sw_acc: f64,
        throttle: f64,
        brake_bar: f64,
        inputs: &Inputs,
        road: &dyn Road,
    ) {
        let p = &self.p;
        let opt = &self.setup.options;
        let st = &opt.steering;
        let h = p.h;
        let s = &mut self.s;
        let rot = rotation(s.euler);

        // --- steering: pinion and rack
        // steering_ratio_scale multiplies the steering ratio (steering-wheel angle per road-wheel
        // angle): > 1 is slower steering, less rack travel per steering-wheel radian.
        let rack_per_rad = p.pinion_r / st.steering_ratio_scale;
        let pinion_limit = p.rack_max / rack_per_rad;
        if !st.column_compliance {
            s.pinion = sw.clamp(-pinion_limit, pinion_limit);
            s.pinion_rate = sw_rate;
        }
        let rack = (s.pinion * rack_per_rad).clamp(-p.rack_max, p.rack_max);

        // --- corners
        let mut travel = [0.0; 4];
        let mut travel_rate = [0.0; 4];
        // Translation in the world frame (the contact forces' frame): the horizontal forces move
        // the whole car (total mass), the vertical ones on the sprung mass move the body.
        let mut f_horizontal = [0.0; 2]; // non-gravity horizontal forces on the car, world x/y
        let mut fz_sprung = 0.0; // non-gravity vertical forces on the sprung mass, world z
        let mut m_body = [0.0; 3];
        let mut wheel_force = [0.0; 4]; // net vertical force on each unsprung mass (no gravity)
        let mut kp_total = KingpinParts::default();
        let mut rack_force = 0.0;
        let mut rl = [0.0; 4];
        let mut vx_wheel = [0.0; 4];
        let mut re_w = [0.0; 4];
        let mut samples = [None; 4];
        let mut r_cw = [[0.0; 3]; 4]; // CG → contact point, world axes
        let mut road_h = [0.0; 4];
        let mut normal = [[0.0; 3]; 4]; // road normal under each contact point, world
        for i in 0..4 {
            let r_wc = sub3(p.design_wc[i], p.cg);
            let wc_world = mul(&rot, r_wc);
            let zb = s.pos[2] + wc_world[2];
            // vertical velocity of the body point: world z of R (v + ω × r)
            let vb = mul(&rot, add3(s.vel, cross3(s.omega, r_wc)));
            travel[i] = s.zu[i] - zb;
            travel_rate[i] = s.zu_dot[i] - vb[2];
            let corner = Corner::ALL[i];
            let kc = self
                .setup
                .kc
                .corner_kc(corner, travel[i], if i < 2 { rack } else { 0.0 });
            // the road under the contact point
            r_cw[i] = mul(&rot, sub3(v3(&kc.contact_point_m), p.cg));
            let (x, y) = (s.pos[0] + r_cw[i][0], s.pos[1] + r_cw[i][1]);
            (road_h[i], normal[i]) = road.sample(x, y);
            samples[i] = Some(kc);
        }
        let mut corner_out = [CornerOut::default(); 4];
        let drive = match inputs.drive {
            Drive::ClosedLoop(_) => driveline(
                &self.setup.powertrain,
                &s.gearbox,
                throttle,
                s.spin[2],
                s.spin[3],
            ),
            Drive::Prescribed(_) => crate::powertrain::Drive::default(),
        };
        let brake_cap = self.setup.brakes.wheel_torques(brake_bar);
        for i in 0..4 {
            let a = axle_of(i);
            let kc = samples[i].unwrap();
            let contact = v3(&kc.contact_point_m);
            let r_c = sub3(contact, p.cg);
            // contact-point velocity, world axes
            let v_cw = mul(&rot, add3(s.vel, cross3(s.omega, r_c)));
            let delta = kc.steer_rad;
            let (sd, cd) = delta.sin_cos();
            // road-plane tyre axes (ISO-W): x along the wheel's heading projected on the road,
            // y = n × x, z = the road normal n
            let n = normal[i];
            let heading = mul(&rot, [cd, sd, 0.0]);
            let tx = unit(sub3(heading, scale3(n, dot3(heading, n))));
            let ty = cross3(n, tx);
            let vx = dot3(v_cw, tx);
            let vy = dot3(v_cw, ty);
            vx_wheel[i] = vx;
            // tyre vertical: wheel centre height over the road under the contact point
            let road_h = road_h[i];
            let road_rate = (road_h - s.road_prev[i]) / h;
            s.road_prev[i] = road_h;
            let centre_h = s.zu[i] - road_h;
            let defl = p.r0[a] - centre_h;
            let fz = if defl > 0.0 {
                (p.kz[a] * defl - p.cz[a] * (s.zu_dot[i] - road_rate)).max(0.0)
            } else {
                0.0
            };
            rl[i] = centre_h.min(p.r0[a]);
            let tyre = &self.tyres.mf[a];
            let re = rigsim_tyre::mf::effective_rolling_radius(
                &tyre.p,
                vx,
                fz.max(1.0),
                0.0,
                0.0,
                Some(s.spin[i]),
            )
            .0;
            re_w[i] = re;
            // the tyre crate's relaxation lengths of the last evaluation (MF 6.x: K/C with the
            // load-dependent carcass stiffness; MF 5.2: PTX/PTY), scaled by the option
            let sig_x = s.sigma[i][0] * opt.tyre.relaxation_length_scale;
            let sig_y = s.sigma[i][1] * opt.tyre.relaxation_length_scale;
            let slip = s.relax[i].step(
                &SlipKinematics {
                    vx_mps: vx,
                    vsx_mps: vx - re * s.spin[i],
                    vsy_mps: vy,
                    sigma_x_m: sig_x,
                    sigma_y_m: sig_y,
                },
                h,
            );
            // inclination to the road: the body's roll relative to the road normal
            let roll_to_road = dot3([rot[0][1], rot[1][1], rot[2][1]], n)
                .clamp(-1.0, 1.0)
                .asin();
            let gamma = (roll_to_road - side(i) * kc.camber_rad) * opt.tyre.camber_sensitivity;
            // The relaxed slip is κ = −Vsx/|Vx|: Fx = F(κ) opposes the sliding in either
            // direction (what the TBC tyre takes). The MF takes κ = −Vsx/Vx and flips Fx for
            // Vx < 0 (MFeval; its ω estimate is (1+κ)·Vx/Re). Without the sign, a wheel turning
            // forward while the car crept backward was pushed further back by the tyre: a car
            // parked in neutral on a flat road ran away in reverse (80 m/s after 5 s).
            let kappa_mf = if vx < 0.0 { -slip.kappa } else { slip.kappa };
            // The wheel's rotation rate about the road normal: the body's yaw about it plus the
            // steering rate of this wheel (rack rate × steer per rack).
            let steer_rate = if i < 2 {
                kc.steer_per_rack_rad_per_m * s.pinion_rate * rack_per_rad
            } else {
                0.0
            };
            let omega_z = dot3(mul(&rot, s.omega), n) + steer_rate;
            // MF 6.1 turn slip φ = −ω_z/V (tyre.turn_slip), weighted by 1 − w(V): it fades to
            // zero at standstill, where φ has no limit and the bore model takes over
            // (bore_torque.rs). Turn-slip mode changes how the MF treats camber (ζ0 = 0), so it
            // is used at every speed once on (no switch, no jump), except the last 1 mm/s,
            // where MF's turn-slip equations have no value.
            let w_low = crate::bore_torque::low_speed_weight(vx, p.bore[a].blend_speed_mps);
            let turn_slip = opt.tyre.turn_slip && vx.abs() > 1e-3;
            let phit = if turn_slip {
                -omega_z / vx.abs() * (1.0 - w_low)
            } else {
                0.0
            };
            let mode = if turn_slip {
                MODE_TURN_SLIP
            } else {
                Mode::M121
            };
            let f = tyre.evaluate_forces(
                &TyreInput {
                    fz_n: fz,
                    kappa: kappa_mf,
                    alpha_rad: slip.alpha_rad,
                    gamma_rad: gamma,
                    phit_per_m: phit,
                    vx_mps: vx,
                    pressure_pa: None,
                    omega_radps: Some(s.spin[i]),
                },
                mode,
            );
            // The MF evaluation also gives the relaxation lengths (TBC too).
            let (fx, fy, mx, my, mz) = match (&self.tyres.tbc, fz > 0.0) {
                (_, false) => (0.0, 0.0, 0.0, 0.0, 0.0),
                (None, true) => (f.fx, f.fy, f.mx, f.my, f.mz),
                (Some(tbc), true) => {
                    let t = tbc[a].evaluate(fz, slip.kappa, slip.alpha_rad, gamma);
                    (t.fx, t.fy, 0.0, 0.0, t.mz)
                }
            };
            // contact-patch bore torque at parking speed and standstill (bore_torque.rs)
            let mz = if opt.tyre.bore_torque {
                mz + s.bore[i].step(&p.bore[a], omega_z, vx, fz, f.muy, h)
            } else {
                mz
            };
            if f.sigmax_m.is_finite() && f.sigmax_m > 0.0 {
                s.sigma[i][0] = f.sigmax_m;
            }
            if f.sigmay_m.is_finite() && f.sigmay_m > 0.0 {
                s.sigma[i][1] = f.sigmay_m;
            }
            if f.kxk_n.is_finite() && f.kxk_n != 0.0 {
                s.kxk[i] = f.kxk_n;
            }
            // the contact force in the world: tyre forces in the road plane, load along n. Its
            // vertical part loads the wheel (and through the suspension the body); its
            // horizontal part moves the car and acts on the body at the contact point.
            let f_contact = add3(add3(scale3(tx, fx), scale3(ty, fy)), scale3(n, fz));
            let f_h = [f_contact[0], f_contact[1], 0.0];
            let f_hb = mul_t(&rot, f_h);
            let (fxb, fyb) = (f_hb[0], f_hb[1]);
            // suspension force at the wheel (+ pushes the body up)
            let spring = p.spring_rate[i]
                * if p.rotational[i] {
                    kc.rocker_rad
                } else {
                    kc.strut_compression_m
                }
                * kc.spring_ratio;
            let damper = p.damper[i] * kc.damper_ratio * kc.damper_ratio * travel_rate[i];
            let other = i ^ 1;
            let arb = p.arb[a] * (travel[i] - travel[other]);
            let mut stop = 0.0;
            if travel[i] > opt.bump_stop_gap {
                let d = travel[i] - opt.bump_stop_gap;
                stop = opt.bump_stop_rate * d * (1.0 + d / opt.bump_stop_progression);
            } else if travel[i] < -opt.droop_limit {
                stop = opt.bump_stop_rate * (travel[i] + opt.droop_limit);
            }
            let f_susp = p.preload[i] + spring + damper + arb + stop;
            // linkage reaction of the horizontal tyre force on the wheel-travel coordinate
            let drive_here = i >= 2 && fx > 0.0 && matches!(inputs.drive, Drive::ClosedLoop(_));
            let fwd = if drive_here {
                kc.centre_forward_per_travel
            } else {
                kc.contact_forward_per_travel
            };
            let q = side(i) * kc.contact_lateral_per_travel * fyb + fwd * fxb;
            wheel_force[i] = f_contact[2] - f_susp + q;
            fz_sprung += f_susp - q;
            f_horizontal[0] += f_h[0];
            f_horizontal[1] += f_h[1];
            // moments on the body: horizontal contact force at the contact point (on the road),
            // suspension force at the wheel, aligning moment about the road normal
            let r_ground = [r_cw[i][0], r_cw[i][1], road_h.min(s.pos[2]) - s.pos[2]];
            let mh = mul_t(&rot, cross3(r_ground, f_h));
            let mv = cross3(r_wc_xy(p.design_wc[i], p.cg), [0.0, 0.0, f_susp - q]);
            let mzb = mul_t(&rot, scale3(n, mz));
            for k in 0..3 {
                m_body[k] += mh[k] + mv[k] + mzb[k];
            }
            // steering: kingpin moment of the front tyres
            if i < 2 {
                let e = v3(&kc.kingpin_axis);
                let mut ap = v3(&kc.kingpin_ground_point_m);
                ap[0] += cd * st.caster_trail_offset;
                ap[1] += sd * st.caster_trail_offset;
                let parts = kingpin_moment(
                    &WheelLoads {
                        fx,
                        fy,
                        fz,
                        mx,
                        my,
                        mz,
                    },
                    // the road-frame tyre axes seen from the (rolled, pitched) body, where the
                    // kingpin geometry is
                    &TyreAxes {
                        x: mul_t(&rot, tx),
                        y: mul_t(&rot, ty),
                        z: mul_t(&rot, n),
                    },
                    contact,
                    ap,
                    e,
                );
                // kingpin rotation per metre of rack (exact: camber couples heading to it)
                let per_rack = kc.kingpin_rotation_per_rack_rad_per_m();
                kp_total = kp_total.add(&parts.scaled(per_rack));
                rack_force += parts.total() * per_rack;
            }
            corner_out[i] = CornerOut {
                fz,
                fx,
                fy,
                mz,
                alpha: slip.alpha_rad,
                kappa: slip.kappa,
                gamma,
                steer: delta,
                travel: travel[i],
                spin: s.spin[i],
                rolling_radius: re,
            };
            // wheel spin
            let j = p.j_wheel[i]
                + if i >= 2 {
                    drive.reflected_inertia_each
                } else {
                    0.0
                };
            let t_drive = match i {
                2 => drive.torque_rl,
                3 => drive.torque_rr,
                _ => 0.0,
            };
            let mut torque = t_drive - fx * rl[i] + my;
            if !opt.tyre.relaxation[a] {
                // implicit in the slip stiffness: stable at low speed
                let v = vx.abs().max(s.relax[i].params.vx_low_mps);
                torque /= 1.0 + h * s.kxk[i].abs() * re * rl[i] / (j * v);
            }
            let w_free = s.spin[i] + h * torque / j;
            let brake_dw = h * brake_cap[i] / j;
            s.spin[i] = if w_free.abs() <= brake_dw {
                0.0
            } else {
                w_free - brake_dw * w_free.signum()
            };
        }

        // --- aero
        let vfwd = s.vel[0];
        let rh = [
            ride_height(p, &rot, s.pos[2], 0),
            ride_height(p, &rot, s.pos[2], 1),
        ];
        let loads = self.setup.vehicle.aero.loads(vfwd.abs(), rh[0], rh[1]);
        let df = [
            loads.front_downforce_n * opt.front_downforce_scale,
            loads.rear_downforce_n * opt.rear_downforce_scale,
        ];
        let drag = loads.drag_n * opt.drag_scale * vfwd.signum();
        // wind axes: drag against the CG's velocity through the (still) air, downforce along
        // the mean road normal under the car
        let v_w = mul(&rot, s.vel);
        let v_mag = dot3(v_w, v_w).sqrt();
        let f_drag = if v_mag > 0.0 {
            scale3(v_w, -drag.abs() / v_mag)
        } else {
            [0.0; 3]
        };
        let n_mean = unit(add3(add3(normal[0], normal[1]), add3(normal[2], normal[3])));
        let f_df = scale3(n_mean, -(df[0] + df[1]));
        f_horizontal[0] += f_drag[0] + f_df[0];
        f_horizontal[1] += f_drag[1] + f_df[1];
        fz_sprung += f_drag[2] + f_df[2];
        let df_dir_b = mul_t(&rot, scale3(n_mean, -1.0));
        for a in 0..2 {
            let r = [p.axle_x[a] - p.cg[0], 0.0, 0.0];
            let m = cross3(r, scale3(df_dir_b, df[a]));
            for k in 0..3 {
                m_body[k] += m[k];
            }
        }

        // --- body dynamics (semi-implicit Euler). Translation is integrated in the world
        // frame, where the forces are (so a body attitude alone pushes nothing along the
        // ground); the body-axis velocity is the new world velocity seen from the new attitude.
        let a_w = [
            f_horizontal[0] / p.m_total,
            f_horizontal[1] / p.m_total,
            fz_sprung / p.m_sprung - G,
        ];
        let acc_spec = mul_t(&rot, [a_w[0], a_w[1], a_w[2] + G]);
        let v_w_new = add3(v_w, scale3(a_w, h));
        let i3 = p.inertia;
        let iw = [i3[0] * s.omega[0], i3[1] * s.omega[1], i3[2] * s.omega[2]];
        let gyro = cross3(s.omega, iw);
        for k in 0..3 {
            s.omega[k] += h * (m_body[k] - gyro[k]) / i3[k];
        }
        for i in 0..4 {
            s.zu_dot[i] += h * (wheel_force[i] / p.m_unsprung[i] - G);
            s.zu[i] += h * s.zu_dot[i];
        }
        let (sf, cf) = s.euler[0].sin_cos();
        let ct = s.euler[1].cos().max(0.05);
        let tt = s.euler[1].tan();
        let (pp, q, r) = (s.omega[0], s.omega[1], s.omega[2]);
        s.euler[0] += h * (pp + (q * sf + r * cf) * tt);
        s.euler[1] += h * (q * cf - r * sf);
        s.euler[2] += h * (q * sf + r * cf) / ct;
        let rot2 = rotation(s.euler);
        s.vel = mul_t(&rot2, v_w_new);
        for k in 0..3 {
            s.pos[k] += h * v_w_new[k];
        }

        // --- prescribed motion: impose forward speed and wheel speeds
        if let Drive::Prescribed(pm) = inputs.drive {
            s.vel[0] = pm.speed_mps;
            for i in 0..4 {
                let a = axle_of(i);
                let _ = a;
                let free = vx_wheel[i] / re_w[i];
                s.spin[i] = match (i, pm.front_wheel_speeds_rad_s) {
                    (0, Some(w)) => w[0],
                    (1, Some(w)) => w[1],
                    _ => free,
                };
            }
        }

        // --- steering column
        let t_rack = rack_force * rack_per_rad;
        let parts_nm = kp_total.scaled(rack_per_rad);
        let fric = |w: f64| st.column_friction * (w / st.friction_velocity).tanh();
        let column_torque = if st.column_compliance {
            // the twisting element: a spring with damping on its rate of twist (without it
            // the pinion's mode, ~40 Hz, would ring on undamped)
            let twist = sw - s.pinion;
            let t_column =
                st.column_stiffness * twist + st.column_twist_damping * (sw_rate - s.pinion_rate);
            let jp = st.column_inertia.max(1e-4);
            let acc =
                (t_rack + t_column - st.column_damping * s.pinion_rate - fric(s.pinion_rate)) / jp;
            s.pinion_rate += h * acc;
            s.pinion = (s.pinion + h * s.pinion_rate).clamp(-pinion_limit, pinion_limit);
            -t_column
        } else {
            t_rack - st.column_inertia * sw_acc - st.column_damping * sw_rate - fric(sw_rate)
        };
        let rack_now = (s.pinion * rack_per_rad).clamp(-p.rack_max, p.rack_max);
        self.out.steering = SteeringOut {
            column_torque_nm: column_torque,
            rack_force_n: rack_force,
            parts_nm,
            column_part_nm: column_torque - parts_nm.total(),
            rack_travel_m: rack_now,
            pinion_rad: s.pinion,
        };

        // --- outputs
        self.out.position = s.pos;
        self.out.orientation = s.euler;
        self.out.velocity = s.vel;
        self.out.angular_velocity = s.omega;
        self.out.acceleration = acc_spec;
        self.out.speed = (s.vel[0] * s.vel[0] + s.vel[1] * s.vel[1]).sqrt();
        for (c, w) in corner_out.iter_mut().zip(s.spin) {
            c.spin = w; // after the wheel update (and any prescribed speed)
        }
        self.out.corners = corner_out;
        self.out.gear = s.gearbox.gear;
        self.out.engine_rpm = match inputs.drive {
            Drive::ClosedLoop(_) => drive.engine_w * 30.0 / std::f64::consts::PI,
            Drive::Prescribed(_) => 0.0,
        };
        self.out.aero_n = [df[0], df[1], drag];
    }
}

fn add3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale3(a: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}
/// `a` normalised; +z if `a` is (numerically) zero.
fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = dot3(a, a).sqrt();
    if n > 1e-12 {
        scale3(a, 1.0 / n)
    } else {
        [0.0, 0.0, 1.0]
    }
}

fn r_wc_xy(wc: [f64; 3], cg: [f64; 3]) -> [f64; 3] {
    [wc[0] - cg[0], wc[1] - cg[1], 0.0]
}
fn finite_or(v: f64, d: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        d
    }
}

/// Ride height of axle `a` [m]: the static ride height (setup.toml) plus the body's rise at that
/// axle over the reset state, where the car stands at its static ride heights.
fn ride_height(p: &Params, rot: &[[f64; 3]; 3], z_cg: f64, a: usize) -> f64 {
    let r = [p.axle_x[a] - p.cg[0], 0.0, -p.cg[2]];
    let z = z_cg + mul(rot, r)[2];
    p.ride_height0[a] + z - p.static_offset
}

fn params(setup: &Setup, tyres: &[rigsim_tyre::Tyre; 2]) -> Result<Params, ModelError> {
    let v: &Vehicle = &setup.vehicle;
    let bad = |m: String| ModelError::Invalid(m);
    let m = &v.masses;
    let refs = v.frame_refs();
    let cg = refs.cg_vehicle(m.cg_height_m);
    let cg = [cg.x, cg.y, cg.z];
    let mut design_wc = [[0.0; 3]; 4];
    let mut contact = [[0.0; 3]; 4];
    let mut spring_rate = [0.0; 4];
    let mut rotational = [false; 4];
    let mut damper = [0.0; 4];
    let mut fz_static = [0.0; 4];
    let mut m_unsprung = [0.0; 4];
    let mut j_wheel = [0.0; 4];
    for (i, c) in Corner::ALL.iter().enumerate() {
        let kc = setup.kc.corner_kc(*c, 0.0, 0.0);
        design_wc[i] = v3(&kc.wheel_centre_m);
        contact[i] = v3(&kc.contact_point_m);
        spring_rate[i] = v.spring_rate_si(*c);
        rotational[i] = matches!(v.spring(*c), Spring::Rotational { .. });
        damper[i] = v.damper_coefficient_n_s_per_m(*c);
        fz_static[i] = v.static_wheel_load_n(*c);
        let front = c.axle() == Axle::Front;
        m_unsprung[i] = m.unsprung_kg(front);
        j_wheel[i] = if front {
            m.front_corner.wheel_spin_inertia_kg_m2
        } else {
            m.rear_corner.wheel_spin_inertia_kg_m2
        };
    }
    let track = [contact[0][1] - contact[1][1], contact[2][1] - contact[3][1]];
    let o = &setup.options;
    let arb = [
        v.arb_roll_stiffness_n_m_per_rad(Axle::Front) * o.arb_front_scale / (track[0] * track[0]),
        v.arb_roll_stiffness_n_m_per_rad(Axle::Rear) * o.arb_rear_scale / (track[1] * track[1]),
    ];
    let preload: Vec<f64> = (0..4).map(|i| fz_static[i] - m_unsprung[i] * G).collect();
    let m_total = m.total_kg;
    let m_sprung = m_total - m_unsprung.iter().sum::<f64>();
    if !(m_sprung > 0.0) {
        return Err(bad(format!(
            "unsprung masses {:?} kg exceed the total {m_total} kg",
            m_unsprung
        )));
    }
    let mut izz = m.chassis_inertia_kg_m2[2];
    for i in 0..4 {
        let r = sub3(design_wc[i], cg);
        izz += m_unsprung[i] * (r[0] * r[0] + r[1] * r[1]);
    }
    let t = tyres;
    let r0 = [t[0].p.UNLOADED_RADIUS, t[1].p.UNLOADED_RADIUS];
    let kz = [t[0].p.VERTICAL_STIFFNESS, t[1].p.VERTICAL_STIFFNESS];
    for a in 0..2 {
        if !(r0[a] > 0.1 && kz[a] > 1e4) {
            return Err(bad(format!(
                "tyre {a}: UNLOADED_RADIUS {} m / VERTICAL_STIFFNESS {} N/m not usable",
                r0[a], kz[a]
            )));
        }
    }
    Ok(Params {
        h: DT / o.substeps as f64,
        substeps: o.substeps,
        m_total,
        m_sprung,
        m_unsprung,
        inertia: [m.chassis_inertia_kg_m2[0], m.chassis_inertia_kg_m2[1], izz],
        cg,
        design_wc,
        spring_rate,
        rotational,
        damper,
        arb,
        preload: [preload[0], preload[1], preload[2], preload[3]],
        fz_static,
        r0,
        kz,
        cz: [t[0].p.VERTICAL_DAMPING, t[1].p.VERTICAL_DAMPING],
        j_wheel,
        pinion_r: v.steering.pinion_radius_m(),
        rack_max: v.steering.rack_travel_max_m,
        axle_x: [refs.axle_x_m(Axle::Front), refs.axle_x_m(Axle::Rear)],
        ride_height0: v.setup.static_setup.ride_height_m,
        static_offset: (0..4)
            .map(|i| {
                let a = axle_of(i);
                (r0[a] - fz_static[i] / kz[a] - design_wc[i][2]) / 4.0
            })
            .sum(),
        relax: [
            RelaxationParams::from_tyre(&t[0]),
            RelaxationParams::from_tyre(&t[1]),
        ],
        bore: [
            bore_params(&t[0], fz_static[0], o.tyre.low_speed_blend_mps),
            bore_params(&t[1], fz_static[2], o.tyre.low_speed_blend_mps),
        ],
    })
}

/// The bore-torque constants of a tyre at its static load `fz` (bore_torque.rs): patch half
/// length, cornering stiffness and relaxation length as the Magic Formula gives them there.
fn bore_params(tyre: &rigsim_tyre::Tyre, fz: f64, blend_speed_mps: f64) -> BoreParams {
    let o = tyre.evaluate(
        &TyreInput::new(fz, 0.0, 0.0, 0.0, 0.0, tyre.p.LONGVL),
        Mode::M121,
    );
    BoreParams {
        half_length_m: 0.5 * o.contact_length_m,
        reference_load_n: fz,
        cornering_stiffness_n_per_rad: o.kya_nprad.abs(),
        relaxation_length_m: o.sigmay_m,
        blend_speed_mps,
    }
}
