//! A test-only vehicle: a dynamic single-track (bicycle) model with saturating tyres,
//! downforce, drag, a power-limited drive, a brake and a 6-speed gearbox — just enough car to
//! close the loop around the driver while the real vehicle model is being written.
//!
//! All numbers are ASSUMED, Formula-3-like (not from the thesis unless said):
//! mass 565 kg (F3 with driver, assumed), 42.2 % of it on the front axle, wheelbase 2.8 m,
//! yaw inertia 750 kg·m², cornering stiffness 60 kN/rad front and 100 kN/rad rear (wider
//! rear tyres; understeer gradient (W_f/C_f − W_r/C_r) = +0.7 mrad per m/s², so the car is
//! stable at all speeds), μ = 1.8, ClA 2.4 m² with 40 % on the front, CdA 0.9 m²,
//! 175 kW, brake force 130 N per bar (110 bar ≈ 2.6 g before grip limits, 60 % front),
//! 6 gears (shift on the paddle press) topping out at 7 500 rpm at 22/32/41/49/57/70 m/s (fuel cut above 7 600 rpm),
//! steering actuator = first-order lag of 20 ms on the steering-wheel angle, ratio 1/12.
//!
//! Tyre lateral force per axle: Fy = −Fmax·tanh(C·α/Fmax), Fmax = sqrt((μFz)² − Fx²): linear
//! for small slip, saturating at the friction ellipse. Integration: explicit Euler at 1 kHz.

#![allow(dead_code)]

use rigsim_driver::{DriverCommand, DriverObservation};

pub const G: f64 = 9.81;
pub const RHO: f64 = 1.225;

#[derive(Debug, Clone)]
pub struct Car {
    pub mass_kg: f64,
    pub yaw_inertia_kgm2: f64,
    pub wheelbase_m: f64,
    pub front_share: f64,
    pub cf_npr: f64,
    pub cr_npr: f64,
    pub mu: f64,
    pub cla_m2: f64,
    pub aero_front_share: f64,
    pub cda_m2: f64,
    pub power_w: f64,
    pub brake_n_per_bar: f64,
    pub brake_front_share: f64,
    pub gear_top_mps: [f64; 6],
    pub rpm_max: f64,
    pub steering_ratio: f64,
    pub steer_lag_s: f64,
}

impl Default for Car {
    fn default() -> Self {
        Car {
            mass_kg: 565.0,
            yaw_inertia_kgm2: 750.0,
            wheelbase_m: 2.8,
            front_share: 0.422,
            cf_npr: 60_000.0,
            cr_npr: 100_000.0,
            mu: 1.8,
            cla_m2: 2.4,
            aero_front_share: 0.4,
            cda_m2: 0.9,
            power_w: 175_000.0,
            brake_n_per_bar: 130.0,
            brake_front_share: 0.6,
            gear_top_mps: [22.0, 32.0, 41.0, 49.0, 57.0, 70.0],
            rpm_max: 7500.0,
            steering_ratio: 1.0 / 12.0,
            steer_lag_s: 0.02,
        }
    }
}

/// Car state in the world frame (x east, y north) and the vehicle frame (u forward, v left).
#[derive(Debug, Clone, Copy, Default)]
pub struct State {
    pub x_m: f64,
    pub y_m: f64,
    pub yaw_rad: f64,
    pub u_mps: f64,
    pub v_mps: f64,
    pub r_radps: f64,
    pub steering_wheel_rad: f64,
    pub gear: i32,
    pub lat_accel_mps2: f64,
    pub time_s: f64,
    /// Paddles on the previous tick (the gearbox shifts on the press).
    pub paddles: (bool, bool),
}

impl Car {
    /// What the driver is told about this car (as the lead would fill it from the vehicle).
    pub fn knowledge(&self) -> rigsim_driver::VehicleKnowledge {
        rigsim_driver::VehicleKnowledge {
            mass_kg: self.mass_kg,
            wheelbase_m: self.wheelbase_m,
            front_weight_share: self.front_share,
            front_cornering_stiffness_npr: self.cf_npr,
            rear_cornering_stiffness_npr: self.cr_npr,
            mu: self.mu,
            cla_m2: self.cla_m2,
            power_w: self.power_w,
            brake_n_per_bar: self.brake_n_per_bar,
            steering_ratio: self.steering_ratio,
        }
    }

    pub fn rpm(&self, s: &State) -> f64 {
        if s.gear < 1 {
            return 1000.0;
        }
        let top = self.gear_top_mps[(s.gear as usize - 1).min(5)];
        (s.u_mps / top * self.rpm_max).max(1000.0)
    }

    pub fn observe(&self, s: &State) -> DriverObservation {
        DriverObservation {
            x_m: s.x_m,
            y_m: s.y_m,
            yaw_rad: s.yaw_rad,
            speed_mps: (s.u_mps * s.u_mps + s.v_mps * s.v_mps).sqrt(),
            yaw_rate_radps: s.r_radps,
            lat_accel_mps2: s.lat_accel_mps2,
            gear: s.gear,
            engine_rpm: self.rpm(s),
            time_s: s.time_s,
        }
    }

    /// Advances the state by `dt` under command `c`.
    pub fn step(&self, s: &mut State, c: &DriverCommand, dt: f64) {
        if c.shift_up && !s.paddles.0 && s.gear < 6 {
            s.gear += 1;
        }
        if c.shift_down && !s.paddles.1 && s.gear > 1 {
            s.gear -= 1;
        }
        s.paddles = (c.shift_up, c.shift_down);
        s.steering_wheel_rad +=
            (c.steering_wheel_angle_rad - s.steering_wheel_rad) * (dt / self.steer_lag_s).min(1.0);
        let delta = s.steering_wheel_rad * self.steering_ratio;
        let u = s.u_mps.max(1.0);
        let a = (1.0 - self.front_share) * self.wheelbase_m; // CG to front axle
        let b = self.front_share * self.wheelbase_m; // CG to rear axle
        let q = 0.5 * RHO * u * u;
        let fz_f = self.mass_kg * G * self.front_share + q * self.cla_m2 * self.aero_front_share;
        let fz_r = self.mass_kg * G * (1.0 - self.front_share)
            + q * self.cla_m2 * (1.0 - self.aero_front_share);
        // Longitudinal: power-limited rear drive with fuel cut, brakes split front/rear.
        let rpm = self.rpm(s);
        let drive = if s.gear >= 1 && rpm < self.rpm_max + 100.0 {
            c.throttle.clamp(0.0, 1.0) * (self.power_w / u).min(self.mu * fz_r)
        } else {
            0.0
        };
        let brake = c.brake_bar.clamp(0.0, 110.0)
            * self.brake_n_per_bar
            * if s.u_mps > 0.1 { 1.0 } else { 0.0 };
        let fx_f = -(brake * self.brake_front_share).min(self.mu * fz_f);
        let fx_r =
            (drive - brake * (1.0 - self.brake_front_share)).clamp(-self.mu * fz_r, self.mu * fz_r);
        // Lateral: saturating axle forces inside the friction ellipse.
        let alpha_f = ((s.v_mps + a * s.r_radps) / u).atan() - delta;
        let alpha_r = ((s.v_mps - b * s.r_radps) / u).atan();
        let fmax_f = ((self.mu * fz_f).powi(2) - fx_f * fx_f).max(1.0).sqrt();
        let fmax_r = ((self.mu * fz_r).powi(2) - fx_r * fx_r).max(1.0).sqrt();
        let fy_f = -fmax_f * (self.cf_npr * alpha_f / fmax_f).tanh();
        let fy_r = -fmax_r * (self.cr_npr * alpha_r / fmax_r).tanh();
        let drag = 0.5 * RHO * self.cda_m2 * s.u_mps * s.u_mps;
        let (sd, cd) = delta.sin_cos();
        let fx = fx_f * cd - fy_f * sd + fx_r - drag;
        let fy = fx_f * sd + fy_f * cd + fy_r;
        let mz = a * (fx_f * sd + fy_f * cd) - b * fy_r;
        let du = fx / self.mass_kg + s.v_mps * s.r_radps;
        let dv = fy / self.mass_kg - s.u_mps * s.r_radps;
        let dr = mz / self.yaw_inertia_kgm2;
        s.lat_accel_mps2 = fy / self.mass_kg;
        s.u_mps = (s.u_mps + du * dt).max(0.0);
        s.v_mps += dv * dt;
        s.r_radps += dr * dt;
        s.yaw_rad += s.r_radps * dt;
        let (sy, cy) = s.yaw_rad.sin_cos();
        s.x_m += (s.u_mps * cy - s.v_mps * sy) * dt;
        s.y_m += (s.u_mps * sy + s.v_mps * cy) * dt;
        s.time_s += dt;
    }
}
