//! Per-tick inputs of the model: closed-loop driver controls or prescribed motion (the thesis's
//! MD model, §5.1.7: measured speed, optionally front wheel speeds, and steering imposed).

/// Driver controls for one 1 ms tick.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DriverControls {
    /// Throttle 0..1 [-].
    pub throttle: f64,
    /// Front brake line pressure [bar], 0..110.
    pub brake_bar: f64,
    /// Upshift paddle held (a press is its rising edge).
    pub gear_up: bool,
    /// Downshift paddle held.
    pub gear_down: bool,
}

/// Prescribed longitudinal motion for one tick.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PrescribedMotion {
    /// Forward speed of the car imposed [m/s].
    pub speed_mps: f64,
    /// Front wheel spin speeds imposed (fl, fr) [rad/s]; `None`: free rolling at the car's speed.
    pub front_wheel_speeds_rad_s: Option<[f64; 2]>,
}

/// How the car is driven this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    ClosedLoop(DriverControls),
    Prescribed(PrescribedMotion),
}

/// Inputs of one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// Steering-wheel angle [rad], positive = left (anticlockwise).
    pub steering_wheel_rad: f64,
    pub drive: Drive,
}

impl Inputs {
    /// Closed-loop inputs.
    pub fn closed(steering_wheel_rad: f64, throttle: f64, brake_bar: f64) -> Inputs {
        Inputs {
            steering_wheel_rad,
            drive: Drive::ClosedLoop(DriverControls {
                throttle,
                brake_bar,
                gear_up: false,
                gear_down: false,
            }),
        }
    }
    /// Prescribed speed and steering, free-rolling front wheels.
    pub fn prescribed(steering_wheel_rad: f64, speed_mps: f64) -> Inputs {
        Inputs {
            steering_wheel_rad,
            drive: Drive::Prescribed(PrescribedMotion {
                speed_mps,
                front_wheel_speeds_rad_s: None,
            }),
        }
    }
}
