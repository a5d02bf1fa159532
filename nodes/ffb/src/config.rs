//! The FFB configuration: one TOML file per rig (the motor, not the car), every value with its unit
//! in its name. Missing keys take the defaults below; unknown keys are refused so a typo is not
//! silently ignored.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// Start-up sign check: before full gain, apply a small positive (anticlockwise) torque and expect
/// the encoder angle to move positive. Catches a motor or encoder wired the other way round, which
/// would turn every aligning torque into a pull towards the lock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SignCheckConfig {
    /// Run the check at start-up. When off, the node goes straight to the fade-in.
    pub enabled: bool,
    /// Test torque [Nm], positive = anticlockwise. Small: the driver may be holding the wheel.
    pub torque_nm: f64,
    /// Angle the wheel must move in the positive direction to pass [rad].
    pub min_angle_rad: f64,
    /// Give up (fail safe: stay at zero and report) when the wheel has not moved this far after
    /// this long [ms] (each loop step counts at most 2 ms, so a stalled loop does not fail a good
    /// wheel: `sign_check::MAX_CHECK_DT_MS`).
    pub timeout_ms: f64,
}

impl Default for SignCheckConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            // 1 Nm: felt, not dangerous; moves a free wheel (J ~ 0.05 kg m²) 0.01 rad in ~32 ms.
            torque_nm: 1.0,
            // 0.01 rad = 0.57 deg = 16 counts of a 10,000 pulse/rev encoder (thesis §2.2.3): well
            // above encoder noise, and reached by 1 Nm against a firm grip (40 Nm/rad → 0.025 rad).
            min_angle_rad: 0.01,
            timeout_ms: 1000.0,
        }
    }
}

/// Everything the signal path needs. Torques [Nm] at the motor unless named otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FfbConfig {
    /// Gain from physics column torque to motor torque [-]. Written by `rigsim ffb calibrate`.
    pub gain: f64,
    /// Largest torque the motor may ever be commanded [Nm], a hard limit. Default 16 Nm: the
    /// Leo Bodnar SimSteering of the thesis rig (§2.2.3, limited by its power supply, §6).
    pub limit_nm: f64,
    /// Knee of the soft limiter as a fraction of `limit_nm` [-]: identity below, tanh compression
    /// above, asymptotic to the limit. 1.0 = hard clip.
    pub knee_fraction: f64,
    /// Largest change of the commanded torque per millisecond [Nm/ms]. 0 = no slew limit.
    pub slew_nm_per_ms: f64,
    /// Extra damping from the wheel rate [Nm s/rad] (torque −c·ω). 0 = off.
    pub damping_nm_s_per_rad: f64,
    /// Friction compensation of the mechanism [Nm] (adds +F·tanh(ω/ω_s)). 0 = off.
    pub friction_comp_nm: f64,
    /// Rate at which the friction compensation reaches 76 % (tanh(1)) of its value [rad/s].
    pub friction_comp_rate_rad_s: f64,
    /// Inertia compensation [kg m²] (adds +J·α, α from the filtered encoder rate). 0 = off.
    pub inertia_comp_kg_m2: f64,
    /// Minimum force [Nm] added to any non-zero output (to overcome motor cogging). 0 = off (default).
    pub min_force_nm: f64,
    /// Steering lock at the wheel [rad]; software end stops beyond it. Default 3.205 rad:
    /// rack_travel_max 25 mm / pinion pitch radius 7.80 mm (vehicles/f312/steering.toml).
    pub lock_rad: f64,
    /// End-stop spring beyond the lock [Nm/rad].
    pub end_stop_stiffness_nm_per_rad: f64,
    /// End-stop damper beyond the lock [Nm s/rad].
    pub end_stop_damping_nm_s_per_rad: f64,
    /// Below this vehicle speed the physics torque is scaled by `parked_factor` [m/s].
    pub parked_speed_mps: f64,
    /// At and above this speed the physics torque is at full scale [m/s] (smooth in between).
    pub full_speed_mps: f64,
    /// Scale of the physics torque when parked [-]. A standing car's scrub torque is huge and of
    /// no use to the driver; 1.0 = no fade.
    pub parked_factor: f64,
    /// No `SteeringTorque` for this long → the watchdog ramps the output to zero [ms].
    pub watchdog_timeout_ms: f64,
    /// Time from full output to zero once the watchdog has fired [ms].
    pub watchdog_ramp_ms: f64,
    /// Time from zero back to full output after data returns or an e-stop is released [ms].
    pub recover_ms: f64,
    /// Fade-in from zero to full output at start (after the sign check) [ms].
    pub fade_in_ms: f64,
    /// Wheel-rim buttons that act as an e-stop while held (bit mask). 0 = none.
    pub estop_button_mask: u32,
    /// Start-up sign check.
    pub sign_check: SignCheckConfig,
}

impl Default for FfbConfig {
    fn default() -> Self {
        Self {
            gain: 1.0,
            limit_nm: 16.0,
            knee_fraction: 0.8,
            // 2 Nm/ms: 0 → 16 Nm in 8 ms; fast enough for kerbs, cuts single-sample steps.
            slew_nm_per_ms: 2.0,
            damping_nm_s_per_rad: 0.0,
            friction_comp_nm: 0.0,
            friction_comp_rate_rad_s: 0.2,
            inertia_comp_kg_m2: 0.0,
            min_force_nm: 0.0,
            lock_rad: 0.025 / 0.0078,
            // 100 Nm/rad: 5 Nm at 0.05 rad (3 deg) past the lock; the limit caps it.
            end_stop_stiffness_nm_per_rad: 100.0,
            end_stop_damping_nm_s_per_rad: 1.0,
            parked_speed_mps: 0.5,
            full_speed_mps: 3.0,
            parked_factor: 0.3,
            watchdog_timeout_ms: 20.0,
            watchdog_ramp_ms: 50.0,
            recover_ms: 200.0,
            fade_in_ms: 1000.0,
            estop_button_mask: 0,
            sign_check: SignCheckConfig::default(),
        }
    }
}

/// A configuration value that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("reading FFB config {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("FFB config {path}: {source}")]
    Parse {
        path: String,
        source: toml::de::Error,
    },
    #[error("FFB config: `{field}` = {value} {unit}: expected {expected}")]
    Invalid {
        field: &'static str,
        value: f64,
        unit: &'static str,
        expected: &'static str,
    },
}

impl FfbConfig {
    /// Reads and validates a config file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml_str(&text).map_err(|e| match e {
            ConfigError::Parse { source, .. } => ConfigError::Parse {
                path: path.display().to_string(),
                source,
            },
            other => other,
        })
    }

    /// Parses and validates config text.
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        let cfg: FfbConfig = toml::from_str(text).map_err(|source| ConfigError::Parse {
            path: "<text>".into(),
            source,
        })?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every value's range; the signal path relies on these (e.g. a finite positive limit).
    pub fn validate(&self) -> Result<(), ConfigError> {
        fn check(
            field: &'static str,
            value: f64,
            unit: &'static str,
            ok: bool,
            expected: &'static str,
        ) -> Result<(), ConfigError> {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(ConfigError::Invalid {
                    field,
                    value,
                    unit,
                    expected,
                })
            }
        }
        let c = self;
        check(
            "gain",
            c.gain,
            "",
            c.gain >= 0.0 && c.gain <= 1000.0,
            "0 ≤ gain ≤ 1000",
        )?;
        check(
            "limit_nm",
            c.limit_nm,
            "Nm",
            c.limit_nm > 0.0 && c.limit_nm <= 100.0,
            "0 < limit ≤ 100 Nm",
        )?;
        check(
            "knee_fraction",
            c.knee_fraction,
            "",
            c.knee_fraction > 0.0 && c.knee_fraction <= 1.0,
            "0 < knee ≤ 1",
        )?;
        check(
            "slew_nm_per_ms",
            c.slew_nm_per_ms,
            "Nm/ms",
            c.slew_nm_per_ms >= 0.0,
            "≥ 0 (0 = off)",
        )?;
        check(
            "damping_nm_s_per_rad",
            c.damping_nm_s_per_rad,
            "Nm s/rad",
            c.damping_nm_s_per_rad >= 0.0,
            "≥ 0",
        )?;
        check(
            "friction_comp_nm",
            c.friction_comp_nm,
            "Nm",
            c.friction_comp_nm >= 0.0,
            "≥ 0",
        )?;
        check(
            "friction_comp_rate_rad_s",
            c.friction_comp_rate_rad_s,
            "rad/s",
            c.friction_comp_rate_rad_s > 0.0,
            "> 0",
        )?;
        check(
            "inertia_comp_kg_m2",
            c.inertia_comp_kg_m2,
            "kg m²",
            c.inertia_comp_kg_m2 >= 0.0,
            "≥ 0",
        )?;
        check(
            "min_force_nm",
            c.min_force_nm,
            "Nm",
            c.min_force_nm >= 0.0 && c.min_force_nm < c.limit_nm,
            "0 ≤ min force < limit_nm",
        )?;
        check("lock_rad", c.lock_rad, "rad", c.lock_rad > 0.0, "> 0")?;
        check(
            "end_stop_stiffness_nm_per_rad",
            c.end_stop_stiffness_nm_per_rad,
            "Nm/rad",
            c.end_stop_stiffness_nm_per_rad >= 0.0,
            "≥ 0",
        )?;
        check(
            "end_stop_damping_nm_s_per_rad",
            c.end_stop_damping_nm_s_per_rad,
            "Nm s/rad",
            c.end_stop_damping_nm_s_per_rad >= 0.0,
            "≥ 0",
        )?;
        check(
            "parked_speed_mps",
            c.parked_speed_mps,
            "m/s",
            c.parked_speed_mps >= 0.0,
            "≥ 0",
        )?;
        check(
            "full_speed_mps",
            c.full_speed_mps,
            "m/s",
            c.full_speed_mps > c.parked_speed_mps,
            "> parked_speed_mps",
        )?;
        check(
            "parked_factor",
            c.parked_factor,
            "",
            (0.0..=1.0).contains(&c.parked_factor),
            "0..1",
        )?;
        check(
            "watchdog_timeout_ms",
            c.watchdog_timeout_ms,
            "ms",
            c.watchdog_timeout_ms > 0.0,
            "> 0",
        )?;
        check(
            "watchdog_ramp_ms",
            c.watchdog_ramp_ms,
            "ms",
            c.watchdog_ramp_ms > 0.0,
            "> 0",
        )?;
        check("recover_ms", c.recover_ms, "ms", c.recover_ms > 0.0, "> 0")?;
        check("fade_in_ms", c.fade_in_ms, "ms", c.fade_in_ms > 0.0, "> 0")?;
        let s = &c.sign_check;
        check(
            "sign_check.torque_nm",
            s.torque_nm,
            "Nm",
            s.torque_nm > 0.0 && s.torque_nm <= c.limit_nm,
            "0 < torque ≤ limit_nm",
        )?;
        check(
            "sign_check.min_angle_rad",
            s.min_angle_rad,
            "rad",
            s.min_angle_rad > 0.0,
            "> 0",
        )?;
        check(
            "sign_check.timeout_ms",
            s.timeout_ms,
            "ms",
            s.timeout_ms > 0.0,
            "> 0",
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_round_trip() {
        let c = FfbConfig::default();
        c.validate().unwrap();
        let text = toml::to_string(&c).unwrap();
        assert_eq!(FfbConfig::from_toml_str(&text).unwrap(), c);
    }

    #[test]
    fn default_lock_is_rack_travel_over_pinion_radius() {
        // 25 mm / 7.80 mm = 3.205 rad (vehicles/f312/steering.toml).
        assert!((FfbConfig::default().lock_rad - 3.2051).abs() < 1e-3);
    }

    #[test]
    fn missing_keys_default_unknown_keys_refused() {
        let c = FfbConfig::from_toml_str("gain = 0.5\n").unwrap();
        assert_eq!(c.gain, 0.5);
        assert_eq!(c.limit_nm, 16.0);
        let e = FfbConfig::from_toml_str("gian = 0.5\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("gian"), "{e}");
    }

    #[test]
    fn bad_values_name_field_and_unit() {
        let e = FfbConfig::from_toml_str("limit_nm = -3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("limit_nm") && e.contains("Nm"), "{e}");
        let e = FfbConfig::from_toml_str("knee_fraction = 1.5\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("knee_fraction"), "{e}");
    }
}

#[cfg(test)]
mod example_file {
    /// The documented example config in the crate root is the defaults, key for key.
    #[test]
    fn example_config_is_the_defaults() {
        let text = include_str!("../ffb.toml");
        assert_eq!(
            super::FfbConfig::from_toml_str(text).unwrap(),
            super::FfbConfig::default()
        );
    }

    /// The demo's F312 config is valid and differs from the defaults only in the calibrated gain
    /// (every other value there is documented as the default).
    #[test]
    fn f312_demo_config_is_the_defaults_with_a_calibrated_gain() {
        let text = include_str!("../../../vehicles/f312/ffb.toml");
        let c = super::FfbConfig::from_toml_str(text).unwrap();
        assert!(c.gain > 0.0 && c.gain < 1.0, "gain {}", c.gain);
        assert_eq!(
            super::FfbConfig { gain: 1.0, ..c },
            super::FfbConfig::default()
        );
    }
}
