//! A simulated steering wheel: rotor + rim inertia, bearing damping, and the driver's hands as a
//! spring-damper pulling towards a target angle (from the autonomous driver's
//! `DriverInputs.steer_target_rad`). It integrates the commanded motor torque with semi-implicit
//! Euler at a fixed sub-step, so a given sequence of commands and targets gives bit-identical
//! angles on every run — no clock inside.
//!
//! Like a PID device playing an effect of finite duration (see [`crate::device::hid::pid`]), the
//! motor holds a commanded torque for [`MockWheelParams::effect_duration_s`] of simulated time and
//! then drops it unless a new command refreshed it: a host that stops commanding leaves no torque.
//!
//! Equation of motion (positive = anticlockwise):
//! J·α = T_motor − c_b·ω + k_h·(θ_target − θ) − c_h·ω   (hands terms only while hands are on).

use super::{WheelDevice, WheelSample};
use rigsim_schemas::DeviceStatus;

/// Mock wheel parameters. All "assumed": typical direct-drive wheel and a relaxed-but-firm grip.
#[derive(Debug, Clone, PartialEq)]
pub struct MockWheelParams {
    /// Rotor + rim inertia [kg m²]. Assumed: a Kollmorgen-class servo rotor plus a 270 mm F3 rim.
    pub inertia_kg_m2: f64,
    /// Bearing/motor damping [Nm s/rad]. Assumed.
    pub damping_nm_s_per_rad: f64,
    /// Hands stiffness to the target angle [Nm/rad]. Assumed: arms braced on the wheel.
    pub hands_stiffness_nm_per_rad: f64,
    /// Hands damping [Nm s/rad]. Assumed: ~0.7 of critical with the values above.
    pub hands_damping_nm_s_per_rad: f64,
    /// Largest torque the simulated motor gives [Nm] (the thesis rig: 16 Nm, §2.2.3).
    pub max_torque_nm: f64,
    /// Integration sub-step [s].
    pub substep_s: f64,
    /// How long a torque command lasts without a new one [s] (the PID effect duration).
    pub effect_duration_s: f64,
}

impl Default for MockWheelParams {
    fn default() -> Self {
        Self {
            inertia_kg_m2: 0.05,
            damping_nm_s_per_rad: 0.05,
            hands_stiffness_nm_per_rad: 40.0,
            // 0.7 × 2·sqrt(40 × 0.05) = 1.98.
            hands_damping_nm_s_per_rad: 2.0,
            max_torque_nm: 16.0,
            substep_s: 2.5e-4,
            effect_duration_s: crate::device::hid::pid::EFFECT_DURATION_S,
        }
    }
}

/// The simulated wheel.
#[derive(Debug, Clone)]
pub struct MockWheel {
    p: MockWheelParams,
    angle_rad: f64,
    rate_rad_s: f64,
    torque_nm: f64,
    /// Simulated time since the last torque command [s].
    since_command_s: f64,
    enabled: bool,
    hands_target_rad: Option<f64>,
    /// Where the hands rest while the start-up sign check runs [rad] (see [`Self::set_driver_hands`]).
    resting_rad: Option<f64>,
    buttons: u32,
}

impl MockWheel {
    pub fn new(p: MockWheelParams) -> Self {
        Self {
            p,
            angle_rad: 0.0,
            rate_rad_s: 0.0,
            torque_nm: 0.0,
            since_command_s: 0.0,
            enabled: false,
            hands_target_rad: None,
            resting_rad: None,
            buttons: 0,
        }
    }

    /// The simulated driver's hands as the FFB node drives them, following the start-up
    /// procedure a driver is given: hands resting on the rim, not steering, while the sign check
    /// runs (`check_over == false`): they hold the angle where they came to rest, a firm grip the
    /// check's test torque must still move (1 Nm against 40 Nm/rad: 0.025 rad, over the 0.01 rad
    /// it needs); once the check is over, they pull towards `driver_target_rad`. A driver who
    /// steers during the check can fail it (the wheel then moves against a test torque): the
    /// check fails safe, output zero until a Reset (tests/mock_loop.rs); the autonomous driver
    /// steers from its first message, so without this rule `rigsim demo` and the rig tests lost
    /// their force feedback whenever the driver started during the ~0.1 s check.
    pub fn set_driver_hands(&mut self, check_over: bool, driver_target_rad: Option<f64>) {
        if check_over {
            self.resting_rad = None;
            self.set_hands_target(driver_target_rad);
        } else {
            let rest = *self.resting_rad.get_or_insert(self.angle_rad);
            self.hands_target_rad = Some(rest);
        }
    }

    /// Where the driver's hands pull the wheel [rad]; `None` = hands off.
    pub fn set_hands_target(&mut self, target_rad: Option<f64>) {
        self.hands_target_rad = target_rad.filter(|t| t.is_finite());
    }

    /// Simulated rim buttons (tests of the e-stop button).
    pub fn set_buttons(&mut self, buttons: u32) {
        self.buttons = buttons;
    }

    /// Torque the motor applies now [Nm]: the last command while enabled and not expired.
    fn motor_torque(&self) -> f64 {
        // Half a sub-step of slack: the sum of sub-steps carries rounding error.
        if self.enabled && self.since_command_s < self.p.effect_duration_s - 0.5 * self.p.substep_s
        {
            self.torque_nm
        } else {
            0.0
        }
    }

    /// Net torque on the wheel at the current state [Nm].
    fn net_torque(&self) -> f64 {
        let motor = self.motor_torque();
        let mut t = motor - self.p.damping_nm_s_per_rad * self.rate_rad_s;
        if let Some(target) = self.hands_target_rad {
            t += self.p.hands_stiffness_nm_per_rad * (target - self.angle_rad)
                - self.p.hands_damping_nm_s_per_rad * self.rate_rad_s;
        }
        t
    }

    /// Integrates `dt_s` [s] in whole sub-steps (rounded to the nearest count).
    pub fn step(&mut self, dt_s: f64) {
        let n = (dt_s / self.p.substep_s).round().max(0.0) as u64;
        for _ in 0..n {
            let alpha = self.net_torque() / self.p.inertia_kg_m2;
            self.rate_rad_s += alpha * self.p.substep_s;
            self.angle_rad += self.rate_rad_s * self.p.substep_s;
            self.since_command_s += self.p.substep_s;
        }
    }
}

impl WheelDevice for MockWheel {
    fn read(&mut self) -> anyhow::Result<WheelSample> {
        Ok(WheelSample {
            angle_rad: self.angle_rad,
            rate_rad_s: self.rate_rad_s,
            buttons: self.buttons,
            motor_torque_nm: self.motor_torque(),
            status: DeviceStatus::Mock,
        })
    }

    fn write_torque(&mut self, torque_nm: f64) -> anyhow::Result<()> {
        let m = self.p.max_torque_nm;
        self.torque_nm = if torque_nm.is_finite() {
            torque_nm.clamp(-m, m)
        } else {
            0.0
        };
        self.since_command_s = 0.0;
        Ok(())
    }

    fn set_enabled(&mut self, enabled: bool) -> anyhow::Result<()> {
        self.enabled = enabled;
        Ok(())
    }

    fn status(&self) -> DeviceStatus {
        DeviceStatus::Mock
    }

    fn advance(&mut self, dt_s: f64) {
        self.step(dt_s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wheel() -> MockWheel {
        let mut w = MockWheel::new(MockWheelParams::default());
        w.set_enabled(true).unwrap();
        w
    }

    #[test]
    fn free_wheel_accelerates_at_t_over_j() {
        let mut w = MockWheel::new(MockWheelParams {
            damping_nm_s_per_rad: 0.0,
            ..Default::default()
        });
        w.set_enabled(true).unwrap();
        w.write_torque(1.0).unwrap();
        w.step(0.1);
        // α = T/J = 1/0.05 = 20 rad/s²: after 0.1 s, ω = 2 rad/s, θ = ½·20·0.01 = 0.1 rad
        // (semi-implicit Euler adds ½·α·h·t = 0.00025 rad with h = 0.25 ms).
        let s = w.read().unwrap();
        assert!((s.rate_rad_s - 2.0).abs() < 1e-9);
        assert!((s.angle_rad - 0.10025).abs() < 1e-9, "{}", s.angle_rad);
    }

    #[test]
    fn hands_hold_against_motor_torque() {
        let mut w = wheel();
        w.set_hands_target(Some(0.2));
        // Commanded every 1 ms tick, as the node does (one command lasts 100 ms).
        for _ in 0..2000 {
            w.write_torque(4.0).unwrap();
            w.step(1e-3);
        }
        // Static balance: 4 Nm = 40 Nm/rad × (θ − 0.2) → θ = 0.3 rad.
        let s = w.read().unwrap();
        assert!((s.angle_rad - 0.3).abs() < 1e-6, "{}", s.angle_rad);
        assert!(s.rate_rad_s.abs() < 1e-6);
    }

    #[test]
    fn disabled_motor_gives_no_torque_and_commands_are_clamped() {
        let mut w = MockWheel::new(MockWheelParams::default());
        w.write_torque(5.0).unwrap();
        w.step(0.5);
        assert_eq!(w.read().unwrap().angle_rad, 0.0);
        w.set_enabled(true).unwrap();
        w.write_torque(1e9).unwrap();
        assert_eq!(w.read().unwrap().motor_torque_nm, 16.0);
        w.write_torque(f64::NAN).unwrap();
        assert_eq!(w.read().unwrap().motor_torque_nm, 0.0);
    }

    /// A command lasts one effect duration (100 ms) of simulated time, like a PID effect: held at
    /// 99.75 ms (399 sub-steps of 0.25 ms), gone at 100 ms (400), back with the next command.
    #[test]
    fn torque_expires_one_effect_duration_after_the_last_command() {
        let mut w = wheel();
        w.write_torque(6.0).unwrap();
        w.step(0.09975);
        assert_eq!(w.read().unwrap().motor_torque_nm, 6.0);
        w.step(0.00025);
        assert_eq!(
            w.read().unwrap().motor_torque_nm,
            0.0,
            "expired after 100 ms"
        );
        let rate = w.read().unwrap().rate_rad_s;
        w.step(0.05);
        assert!(
            w.read().unwrap().rate_rad_s < rate,
            "no motor torque: damping only"
        );
        w.write_torque(-2.0).unwrap();
        assert_eq!(w.read().unwrap().motor_torque_nm, -2.0);
        // Commanded every 1 ms tick (as the node does), it never expires.
        for _ in 0..1000 {
            w.write_torque(3.0).unwrap();
            w.step(1e-3);
        }
        assert_eq!(w.read().unwrap().motor_torque_nm, 3.0);
    }

    #[test]
    fn deterministic() {
        let run = || {
            let mut w = wheel();
            w.set_hands_target(Some(0.1));
            let mut out = Vec::new();
            for i in 0..500 {
                w.write_torque((i as f64 * 0.01).sin() * 8.0).unwrap();
                w.step(1e-3);
                out.push(w.read().unwrap().angle_rad.to_bits());
            }
            out
        };
        assert_eq!(run(), run());
    }
}
