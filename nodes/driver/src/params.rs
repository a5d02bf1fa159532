//! Driver parameters. The vehicle-dependent ones (steering ratio, wheelbase, grip, braking,
//! power, gear-shift rpm) should be set by the caller from the vehicle data; the defaults are
//! F3-like guesses ("assumed") so the driver runs on its own.

/// Tuning and vehicle knowledge of the autonomous driver.
#[derive(Debug, Clone, PartialEq)]
pub struct DriverParams {
    /// Road-wheel angle per steering-wheel angle, rad/rad (assumed 1/12).
    pub steering_ratio: f64,
    /// Wheelbase, m (assumed 2.8 m, Dallara F3 class).
    pub wheelbase_m: f64,
    /// Steering-wheel angle limit, rad, each way.
    pub max_steering_wheel_rad: f64,
    /// Steering-wheel rate limit, rad/s (a human reaches ~10 rad/s).
    pub max_steering_wheel_rate_radps: f64,
    /// Understeer compensation: extra road-wheel angle per lateral acceleration, rad/(m/s²).
    pub understeer_gradient_rad_per_mps2: f64,
    /// Lateral acceleration the speed profile plans for at low speed, m/s² (2.0 g).
    pub a_lat_max_mps2: f64,
    /// Downforce term: planned lateral limit = a_lat_max + this × v², 1/m (0 = no aero).
    pub a_lat_per_v2_1pm: f64,
    /// Braking deceleration the profile plans for, m/s².
    pub a_brake_max_mps2: f64,
    /// Acceleration limit (traction) the profile plans for, m/s².
    pub a_accel_max_mps2: f64,
    /// Power-to-mass ratio, W/kg: above a_accel_max·v the drive is power limited.
    pub power_to_mass_wpkg: f64,
    /// Top speed the profile allows, m/s.
    pub max_speed_mps: f64,
    /// Pure-pursuit lookahead = base + time × speed, m and s.
    pub lookahead_base_m: f64,
    pub lookahead_time_s: f64,
    /// Lateral offset of the line to follow from the centreline, m (positive left).
    pub line_offset_m: f64,
    /// Integral gain on lateral offset (removes the steady offset of an understeering car),
    /// rad of road-wheel angle per (m·s); and its clamp, rad.
    pub offset_integral_gain: f64,
    pub offset_integral_max_rad: f64,
    /// The target speed is read this far ahead in time, s (pedal and tyre lag).
    pub speed_preview_s: f64,
    /// Speed controller: commanded acceleration per m/s of speed error, 1/s.
    pub speed_gain_1ps: f64,
    /// Brake pressure per m/s² of commanded deceleration, bar/(m/s²) (vehicle-dependent).
    pub brake_bar_per_mps2: f64,
    /// Brake pressure ceiling, bar.
    pub brake_bar_max: f64,
    /// Gear shift thresholds, rpm, and number of forward gears.
    pub upshift_rpm: f64,
    pub downshift_rpm: f64,
    pub gears: i32,
    /// How long a shift paddle is held per request, s, and the minimum time between two
    /// requests, s (must be longer than the press).
    pub shift_pulse_s: f64,
    pub shift_holdoff_s: f64,
    /// Spacing of the pre-computed speed profile, m.
    pub profile_spacing_m: f64,
}

impl Default for DriverParams {
    fn default() -> Self {
        DriverParams {
            steering_ratio: 1.0 / 12.0,
            wheelbase_m: 2.8,
            max_steering_wheel_rad: 2.5,
            max_steering_wheel_rate_radps: 10.0,
            understeer_gradient_rad_per_mps2: 0.0,
            a_lat_max_mps2: 2.0 * 9.81,
            a_lat_per_v2_1pm: 0.0,
            a_brake_max_mps2: 15.0,
            a_accel_max_mps2: 8.0,
            power_to_mass_wpkg: 300.0,
            max_speed_mps: 80.0,
            lookahead_base_m: 8.0,
            lookahead_time_s: 0.6,
            line_offset_m: 0.0,
            offset_integral_gain: 0.002,
            offset_integral_max_rad: 0.02,
            speed_preview_s: 0.3,
            speed_gain_1ps: 2.0,
            brake_bar_per_mps2: 4.3,
            brake_bar_max: 110.0,
            upshift_rpm: 7300.0,
            downshift_rpm: 4200.0,
            gears: 6,
            shift_pulse_s: 0.05,
            shift_holdoff_s: 0.3,
            profile_spacing_m: 1.0,
        }
    }
}

/// What the driver needs to know about the car, in SI units; the caller fills it from the
/// vehicle data (see [`DriverParams::for_vehicle`]).
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleKnowledge {
    /// Mass with driver, kg.
    pub mass_kg: f64,
    /// Wheelbase, m.
    pub wheelbase_m: f64,
    /// Share of the static weight on the front axle, 0..1.
    pub front_weight_share: f64,
    /// Cornering stiffness of the front and rear axle, N/rad (linear range).
    pub front_cornering_stiffness_npr: f64,
    pub rear_cornering_stiffness_npr: f64,
    /// Peak tyre friction coefficient, -.
    pub mu: f64,
    /// Lift (downforce) coefficient × reference area, m².
    pub cla_m2: f64,
    /// Peak engine power at the wheels, W.
    pub power_w: f64,
    /// Total brake force per bar of line pressure, N/bar.
    pub brake_n_per_bar: f64,
    /// Road-wheel angle per steering-wheel angle, rad/rad.
    pub steering_ratio: f64,
}

impl DriverParams {
    /// Parameters matched to a car: steering ratio and wheelbase as given; understeer
    /// feed-forward from the linear bicycle gradient K = m_f/C_f − m_r/C_r (rad per m/s²);
    /// the speed profile plans for `grip_share` (e.g. 0.8) of the peak grip, μ·g plus the
    /// downforce term μ·½ρ·ClA/m per (m/s)² (ρ = 1.225 kg/m³); braking by pressure per
    /// deceleration m / (N/bar); power-to-mass P/m. The rest keeps the defaults.
    pub fn for_vehicle(v: &VehicleKnowledge, grip_share: f64) -> DriverParams {
        const G: f64 = 9.81;
        const RHO: f64 = 1.225;
        DriverParams {
            steering_ratio: v.steering_ratio,
            wheelbase_m: v.wheelbase_m,
            // Floored at 0: a car that is neutral-to-oversteer by its tyres alone (the F312's
            // files give −1.4e-5 rad/(m/s²)) gets no feed-forward; the path follower's feedback
            // handles the rest.
            understeer_gradient_rad_per_mps2: (v.mass_kg
                * (v.front_weight_share / v.front_cornering_stiffness_npr
                    - (1.0 - v.front_weight_share) / v.rear_cornering_stiffness_npr))
                .max(0.0),
            a_lat_max_mps2: grip_share * v.mu * G,
            a_lat_per_v2_1pm: grip_share * v.mu * 0.5 * RHO * v.cla_m2 / v.mass_kg,
            power_to_mass_wpkg: v.power_w / v.mass_kg,
            brake_bar_per_mps2: v.mass_kg / v.brake_n_per_bar,
            ..DriverParams::default()
        }
    }
}

/// A parameter that is out of range.
#[derive(Debug, thiserror::Error)]
#[error("driver parameter `{name}` = {value}: expected {expected}")]
pub struct ParamError {
    pub name: &'static str,
    pub value: f64,
    pub expected: &'static str,
}

impl DriverParams {
    /// Checks every value; the driver refuses to start on a bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        let pos: [(&'static str, f64); 13] = [
            ("steering_ratio", self.steering_ratio),
            ("wheelbase_m", self.wheelbase_m),
            ("max_steering_wheel_rad", self.max_steering_wheel_rad),
            (
                "max_steering_wheel_rate_radps",
                self.max_steering_wheel_rate_radps,
            ),
            ("a_lat_max_mps2", self.a_lat_max_mps2),
            ("a_brake_max_mps2", self.a_brake_max_mps2),
            ("a_accel_max_mps2", self.a_accel_max_mps2),
            ("power_to_mass_wpkg", self.power_to_mass_wpkg),
            ("max_speed_mps", self.max_speed_mps),
            ("lookahead_base_m", self.lookahead_base_m),
            ("speed_gain_1ps", self.speed_gain_1ps),
            ("brake_bar_max", self.brake_bar_max),
            ("profile_spacing_m", self.profile_spacing_m),
        ];
        for (name, value) in pos {
            if !(value.is_finite() && value > 0.0) {
                return Err(ParamError {
                    name,
                    value,
                    expected: "a positive finite number",
                });
            }
        }
        let nonneg: [(&'static str, f64); 7] = [
            (
                "understeer_gradient_rad_per_mps2",
                self.understeer_gradient_rad_per_mps2,
            ),
            ("a_lat_per_v2_1pm", self.a_lat_per_v2_1pm),
            ("lookahead_time_s", self.lookahead_time_s),
            ("offset_integral_gain", self.offset_integral_gain),
            ("offset_integral_max_rad", self.offset_integral_max_rad),
            ("speed_preview_s", self.speed_preview_s),
            ("shift_holdoff_s", self.shift_holdoff_s),
        ];
        for (name, value) in nonneg {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ParamError {
                    name,
                    value,
                    expected: "a finite number ≥ 0",
                });
            }
        }
        if !(self.brake_bar_per_mps2.is_finite() && self.brake_bar_per_mps2 > 0.0) {
            return Err(ParamError {
                name: "brake_bar_per_mps2",
                value: self.brake_bar_per_mps2,
                expected: "a positive finite number",
            });
        }
        if self.downshift_rpm >= self.upshift_rpm || self.downshift_rpm <= 0.0 {
            return Err(ParamError {
                name: "downshift_rpm",
                value: self.downshift_rpm,
                expected: "0 < downshift_rpm < upshift_rpm",
            });
        }
        if !(self.shift_pulse_s > 0.0 && self.shift_pulse_s < self.shift_holdoff_s) {
            return Err(ParamError {
                name: "shift_pulse_s",
                value: self.shift_pulse_s,
                expected: "0 < shift_pulse_s < shift_holdoff_s",
            });
        }
        if self.gears < 1 {
            return Err(ParamError {
                name: "gears",
                value: self.gears as f64,
                expected: "at least 1",
            });
        }
        if !self.line_offset_m.is_finite() {
            return Err(ParamError {
                name: "line_offset_m",
                value: self.line_offset_m,
                expected: "a finite number of m",
            });
        }
        Ok(())
    }
}
