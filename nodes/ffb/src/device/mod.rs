//! The steering-wheel device behind the FFB node: a trait, a simulated wheel for CI and desks
//! ([`mock`]), and USB HID PID force-feedback wheels ([`hid`]).

pub mod hid;
pub mod mock;

use rigsim_schemas::DeviceStatus;

/// One reading of the wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelSample {
    /// Steering-wheel angle [rad], positive = anticlockwise, 0 = centre.
    pub angle_rad: f64,
    /// Steering-wheel rate [rad/s], positive = anticlockwise.
    pub rate_rad_s: f64,
    /// Rim buttons, one bit each (bit 0 = button 1).
    pub buttons: u32,
    /// Torque the motor is applying [Nm] (the last command, as far as the device reports it).
    pub motor_torque_nm: f64,
    pub status: DeviceStatus,
}

/// A force-feedback steering wheel.
pub trait WheelDevice {
    /// The newest encoder angle/rate and buttons. Never blocks longer than a fraction of a tick.
    fn read(&mut self) -> anyhow::Result<WheelSample>;
    /// Commands a motor torque [Nm], positive = anticlockwise. The caller guarantees |t| ≤ its
    /// limit; a device clamps again to its own maximum.
    fn write_torque(&mut self, torque_nm: f64) -> anyhow::Result<()>;
    /// Switches the actuators on or off (off: the motor is free, whatever was commanded).
    fn set_enabled(&mut self, enabled: bool) -> anyhow::Result<()>;
    /// Device state as published in `WheelState`.
    fn status(&self) -> DeviceStatus;
    /// Advances a simulated device by one tick of `dt_s` [s]; real devices ignore it (the world
    /// advances them).
    fn advance(&mut self, _dt_s: f64) {}
}
