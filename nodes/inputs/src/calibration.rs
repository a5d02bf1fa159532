//! The calibration file: which axes are the pedals, their raw ranges, the pressure sensor, dead
//! zones, curves, filters, fault windows and the disconnect policy. TOML, every key named with its
//! unit (`_counts`, `_v`, `_bar`, `_frac`, `_ms`, `_bar_per_s`); every key has a default so a
//! partial file works, and unknown keys are refused (a typo must not silently fall back).
//!
//! Loading validates everything and names the file, the key, its unit and what was expected.
//! Saving writes a temporary file in the same directory and renames it over the target, so a
//! crash never leaves half a calibration.

use crate::hid::AxisId;
use crate::processing::curve::Curve;
use crate::processing::pressure::{Adc, PressureSensor};
use crate::processing::shaping::Shaping;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Largest allowed filter time constant [ms]: the filter's ramp lag equals tau, and the task
/// allows at most 2 ms of added lag at 1 kHz.
pub const MAX_FILTER_TAU_MS: f64 = 2.0;

/// Everything the pedal processing needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Calibration {
    pub device: DeviceConfig,
    pub adc: AdcConfig,
    pub throttle: ThrottleConfig,
    pub brake: BrakeConfig,
    pub buttons: ButtonConfig,
    pub fallback: FallbackConfig,
}

/// Which HID device to open. With neither ids nor path, the first joystick found is used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct DeviceConfig {
    /// USB vendor id (TOML accepts hex: `0x1dd2`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vendor_id: Option<u16>,
    /// USB product id.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub product_id: Option<u16>,
    /// hidraw path such as `/dev/hidraw3`; wins over the ids.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AdcConfig {
    /// ADC reference = input voltage at full scale [V]. Default 5 V (sensors supplied at 5 V,
    /// thesis §2.2.2: "a signal between 0 and 5 Volts").
    pub reference_v: f64,
    /// Number of ADC codes [counts]. Default 4096 (12-bit board, thesis §2.2.2).
    pub full_scale_counts: u32,
}

impl Default for AdcConfig {
    fn default() -> Self {
        AdcConfig {
            reference_v: 5.0,
            full_scale_counts: 4096,
        }
    }
}

/// Throttle: a 120° rotary position sensor, 0–5 V (thesis §2.2.2), read as travel 0..1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ThrottleConfig {
    /// Axis name as the descriptor reports it (`X`, `Y`, `Slider`, `Slider#2`, ...).
    pub axis: String,
    /// Reading with the pedal released [counts]. Default 410 ≈ 0.5 V (assumed until calibrated).
    pub released_counts: f64,
    /// Reading at the pedal stop [counts]. Default 3686 ≈ 4.5 V (assumed until calibrated).
    /// Below `released_counts` for a sensor that reads less when pressed: that is the inversion.
    pub pressed_counts: f64,
    /// Travel below this reads 0 [fraction of travel]. Default 0.02.
    pub dead_zone_low_frac: f64,
    /// Travel within this of the stop reads 1 [fraction of travel]. Default 0.02.
    pub dead_zone_high_frac: f64,
    pub curve: Curve,
    /// Low-pass time constant = added lag [ms], 0..=2. Default 1.
    pub filter_tau_ms: f64,
    /// Sensor voltage below which the reading is a fault [V]. Default 0.1: the pedal stop keeps
    /// the sensor off its end stops (thesis §2.2.2), so a rail reading means a broken wire.
    pub fault_below_v: f64,
    /// Sensor voltage above which the reading is a fault [V]. Default 4.9 (same reason).
    pub fault_above_v: f64,
}

impl Default for ThrottleConfig {
    fn default() -> Self {
        ThrottleConfig {
            axis: "X".into(),
            released_counts: 410.0,
            pressed_counts: 3686.0,
            dead_zone_low_frac: 0.02,
            dead_zone_high_frac: 0.02,
            curve: Curve::Linear,
            filter_tau_ms: 1.0,
            fault_below_v: 0.1,
            fault_above_v: 4.9,
        }
    }
}

/// Brake: one pressure sensor in the hydraulic line (thesis §2.2.2), read as bar.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BrakeConfig {
    pub axis: String,
    /// Sensor output at 0 bar [V]. Default 0.5 (ratiometric 0.5–4.5 V sensor; assumed, the thesis
    /// does not name the sensor). `calibrate` replaces it with the measured rest voltage (tare).
    pub sensor_zero_v: f64,
    /// Sensor output rise from 0 bar to full scale [V]. Default 4.0 (0.5 → 4.5 V).
    pub sensor_span_v: f64,
    /// Pressure at the sensor's full-scale output [bar]. Default 160 (assumed: the smallest
    /// standard range above the ≈110 bar peak of thesis §2.2.2).
    pub sensor_full_scale_bar: f64,
    /// Pressure published at "fully pressed" [bar]: pressures above are saturated here, and the
    /// dead zones and curve work on pressure / max_bar. Default 110 (thesis §2.2.2 peak).
    pub max_bar: f64,
    /// Pressure below this reads 0 [fraction of max_bar]. Default 0.01 (1.1 bar).
    pub dead_zone_low_frac: f64,
    /// Pressure within this of max_bar reads max_bar [fraction]. Default 0.
    pub dead_zone_high_frac: f64,
    pub curve: Curve,
    /// Low-pass time constant = added lag [ms], 0..=2. Default 1.
    pub filter_tau_ms: f64,
    /// Below this the reading is a fault (open wire, short to ground) [V]. Default 0.25.
    pub fault_below_v: f64,
    /// Above this the reading is a fault (short to supply) [V]. Default 4.75.
    pub fault_above_v: f64,
}

impl Default for BrakeConfig {
    fn default() -> Self {
        BrakeConfig {
            axis: "Y".into(),
            sensor_zero_v: 0.5,
            sensor_span_v: 4.0,
            sensor_full_scale_bar: 160.0,
            max_bar: 110.0,
            dead_zone_low_frac: 0.01,
            dead_zone_high_frac: 0.0,
            curve: Curve::Linear,
            filter_tau_ms: 1.0,
            fault_below_v: 0.25,
            fault_above_v: 4.75,
        }
    }
}

/// Paddle buttons (1-based button numbers as the descriptor's Button page numbers them); 0 = none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ButtonConfig {
    /// Upshift paddle. Default 1.
    pub gear_up: u8,
    /// Downshift paddle. Default 2.
    pub gear_down: u8,
}

impl Default for ButtonConfig {
    fn default() -> Self {
        ButtonConfig {
            gear_up: 1,
            gear_down: 2,
        }
    }
}

/// What is published when readings are not live (see [`crate::processing::fallback`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FallbackConfig {
    /// Brake held at its last live value this long after the loss [ms], 0..=200. Default 200.
    pub hold_ms: f64,
    /// Then ramped toward `safe_hold_bar` at this rate [bar/s], > 0. Default 50.
    pub ramp_bar_per_s: f64,
    /// And held there until readings return [bar]. Default 20 (assumed: a gentle stop, about
    /// a fifth of the ≈110 bar peak; 0 = let the car coast).
    pub safe_hold_bar: f64,
    /// A faulted channel must read in range this long before it is live again [ms]. Default 100.
    pub fault_clear_ms: f64,
    /// Time between reopen attempts of a lost device [ms]. Default 500.
    pub retry_ms: f64,
    /// A device that sends no report for this long while open counts as disconnected (throttle
    /// 0, brake on this fallback policy) until reports come again [ms]; 0 = never. Default 250:
    /// a BU0836-style board sends a report every USB poll (1-8 ms) and its 12-bit readings
    /// change with noise, so a quarter of a second of silence is a board that stopped, not a
    /// driver holding still; and it is longer than a USB hiccup. Set 0 for a board that only
    /// reports when a value changes.
    pub stale_ms: f64,
}

impl Default for FallbackConfig {
    fn default() -> Self {
        FallbackConfig {
            hold_ms: 200.0,
            ramp_bar_per_s: 50.0,
            safe_hold_bar: 20.0,
            fault_clear_ms: 100.0,
            retry_ms: 500.0,
            stale_ms: 250.0,
        }
    }
}

/// Why a calibration file could not be used.
#[derive(Debug, Error)]
pub enum CalibrationError {
    #[error("{file}: cannot read: {source}")]
    Read {
        file: PathBuf,
        source: std::io::Error,
    },
    #[error("{file}: {message}")]
    Parse { file: PathBuf, message: String },
    #[error("{file}: key `{key}` = {value} [{unit}]: expected {expected}")]
    Invalid {
        file: PathBuf,
        key: String,
        value: String,
        unit: String,
        expected: String,
    },
    #[error("{file}: cannot write: {source}")]
    Write {
        file: PathBuf,
        source: std::io::Error,
    },
}

impl Calibration {
    /// Reads and validates a calibration file.
    pub fn load(path: &Path) -> Result<Calibration, CalibrationError> {
        let text = std::fs::read_to_string(path).map_err(|source| CalibrationError::Read {
            file: path.into(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    /// Parses and validates calibration text; `file` is only used in errors.
    pub fn from_toml(text: &str, file: &Path) -> Result<Calibration, CalibrationError> {
        let cal: Calibration = toml::from_str(text).map_err(|e| CalibrationError::Parse {
            file: file.into(),
            message: e.to_string(),
        })?;
        cal.validate(file)?;
        Ok(cal)
    }

    /// Checks every value; the first problem found is returned.
    pub fn validate(&self, file: &Path) -> Result<(), CalibrationError> {
        let bad =
            |key: &str, value: String, unit: &str, expected: &str| CalibrationError::Invalid {
                file: file.into(),
                key: key.into(),
                value,
                unit: unit.into(),
                expected: expected.into(),
            };
        let a = &self.adc;
        if !(a.reference_v.is_finite() && a.reference_v > 0.0) {
            return Err(bad(
                "adc.reference_v",
                a.reference_v.to_string(),
                "V",
                "a voltage > 0",
            ));
        }
        if !(2..=1 << 24).contains(&a.full_scale_counts) {
            return Err(bad(
                "adc.full_scale_counts",
                a.full_scale_counts.to_string(),
                "counts",
                "2..=16777216 (4096 for 12 bit)",
            ));
        }
        let t = &self.throttle;
        let b = &self.brake;
        for (key, name) in [("throttle.axis", &t.axis), ("brake.axis", &b.axis)] {
            if AxisId::parse(name).is_none() {
                return Err(bad(
                    key,
                    format!("{name:?}"),
                    "axis name",
                    &format!(
                        "one of {} (or `Name#2`, or a hex usage)",
                        AxisId::known_names()
                    ),
                ));
            }
        }
        if AxisId::parse(&t.axis) == AxisId::parse(&b.axis) {
            return Err(bad(
                "brake.axis",
                format!("{:?}", b.axis),
                "axis name",
                "a different axis from throttle.axis",
            ));
        }
        let fs = a.full_scale_counts as f64;
        for (key, v) in [
            ("throttle.released_counts", t.released_counts),
            ("throttle.pressed_counts", t.pressed_counts),
        ] {
            if !(v.is_finite() && (0.0..fs).contains(&v)) {
                return Err(bad(
                    key,
                    v.to_string(),
                    "counts",
                    &format!("0..{fs} (adc.full_scale_counts)"),
                ));
            }
        }
        if (t.pressed_counts - t.released_counts).abs() < 0.05 * fs {
            return Err(bad("throttle.pressed_counts", t.pressed_counts.to_string(), "counts", &format!("at least {:.0} counts (5 % of full scale) away from throttle.released_counts = {}", 0.05 * fs, t.released_counts)));
        }
        for (prefix, lo, hi, tau, curve) in [
            (
                "throttle",
                t.dead_zone_low_frac,
                t.dead_zone_high_frac,
                t.filter_tau_ms,
                &t.curve,
            ),
            (
                "brake",
                b.dead_zone_low_frac,
                b.dead_zone_high_frac,
                b.filter_tau_ms,
                &b.curve,
            ),
        ] {
            for (k, v) in [("dead_zone_low_frac", lo), ("dead_zone_high_frac", hi)] {
                if !(v.is_finite() && (0.0..0.5).contains(&v)) {
                    return Err(bad(
                        &format!("{prefix}.{k}"),
                        v.to_string(),
                        "fraction",
                        "0 <= value < 0.5",
                    ));
                }
            }
            if lo + hi >= 0.5 {
                return Err(bad(
                    &format!("{prefix}.dead_zone_high_frac"),
                    hi.to_string(),
                    "fraction",
                    &format!("dead_zone_low_frac + dead_zone_high_frac < 0.5 (low is {lo}): at least half the travel must be live"),
                ));
            }
            if !(tau.is_finite() && (0.0..=MAX_FILTER_TAU_MS).contains(&tau)) {
                return Err(bad(
                    &format!("{prefix}.filter_tau_ms"),
                    tau.to_string(),
                    "ms",
                    "0..=2 (the filter's added lag equals tau)",
                ));
            }
            if let Err(e) = curve.validate() {
                return Err(bad(
                    &format!("{prefix}.curve"),
                    format!("{curve:?}"),
                    "-",
                    &e,
                ));
            }
        }
        for (prefix, lo, hi) in [
            ("throttle", t.fault_below_v, t.fault_above_v),
            ("brake", b.fault_below_v, b.fault_above_v),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(bad(
                    &format!("{prefix}.fault_above_v"),
                    hi.to_string(),
                    "V",
                    &format!("above {prefix}.fault_below_v = {lo}"),
                ));
            }
        }
        for (key, counts) in [
            ("throttle.released_counts", t.released_counts),
            ("throttle.pressed_counts", t.pressed_counts),
        ] {
            let v = self.adc().volts(counts);
            if v <= t.fault_below_v || v >= t.fault_above_v {
                return Err(bad(
                    key,
                    counts.to_string(),
                    "counts",
                    &format!(
                        "a reading inside the fault window {}..{} V (it is {v:.3} V)",
                        t.fault_below_v, t.fault_above_v
                    ),
                ));
            }
        }
        if !(b.sensor_span_v.is_finite() && b.sensor_span_v > 0.0) {
            return Err(bad(
                "brake.sensor_span_v",
                b.sensor_span_v.to_string(),
                "V",
                "a voltage > 0",
            ));
        }
        if !(b.sensor_zero_v.is_finite()
            && b.sensor_zero_v > b.fault_below_v
            && b.sensor_zero_v < b.fault_above_v)
        {
            return Err(bad(
                "brake.sensor_zero_v",
                b.sensor_zero_v.to_string(),
                "V",
                &format!(
                    "inside the fault window {}..{} V (0 bar must not read as a fault)",
                    b.fault_below_v, b.fault_above_v
                ),
            ));
        }
        if !(b.sensor_full_scale_bar.is_finite() && b.sensor_full_scale_bar > 0.0) {
            return Err(bad(
                "brake.sensor_full_scale_bar",
                b.sensor_full_scale_bar.to_string(),
                "bar",
                "a pressure > 0",
            ));
        }
        if !(b.max_bar.is_finite() && b.max_bar > 0.0 && b.max_bar <= b.sensor_full_scale_bar) {
            return Err(bad(
                "brake.max_bar",
                b.max_bar.to_string(),
                "bar",
                &format!(
                    "0 < max_bar <= brake.sensor_full_scale_bar = {}",
                    b.sensor_full_scale_bar
                ),
            ));
        }
        if self.buttons.gear_up > 32 || self.buttons.gear_down > 32 {
            return Err(bad(
                "buttons",
                format!(
                    "gear_up = {}, gear_down = {}",
                    self.buttons.gear_up, self.buttons.gear_down
                ),
                "button number",
                "0 (none) or 1..=32",
            ));
        }
        let f = &self.fallback;
        if !(f.hold_ms.is_finite() && (0.0..=200.0).contains(&f.hold_ms)) {
            return Err(bad(
                "fallback.hold_ms",
                f.hold_ms.to_string(),
                "ms",
                "0..=200 (a held brake must not look live for long)",
            ));
        }
        if !(f.ramp_bar_per_s.is_finite() && f.ramp_bar_per_s > 0.0) {
            return Err(bad(
                "fallback.ramp_bar_per_s",
                f.ramp_bar_per_s.to_string(),
                "bar/s",
                "a rate > 0",
            ));
        }
        if !(f.safe_hold_bar.is_finite() && (0.0..=b.max_bar).contains(&f.safe_hold_bar)) {
            return Err(bad(
                "fallback.safe_hold_bar",
                f.safe_hold_bar.to_string(),
                "bar",
                &format!("0..=brake.max_bar ({})", b.max_bar),
            ));
        }
        for (k, v) in [
            ("fallback.fault_clear_ms", f.fault_clear_ms),
            ("fallback.retry_ms", f.retry_ms),
            ("fallback.stale_ms", f.stale_ms),
        ] {
            if !(v.is_finite() && (0.0..=60_000.0).contains(&v)) {
                return Err(bad(k, v.to_string(), "ms", "0..=60000"));
            }
        }
        Ok(())
    }

    /// The calibration as TOML text, with a header comment naming the units.
    pub fn to_toml(&self) -> String {
        let body = toml::to_string_pretty(self)
            .expect("calibration serialises (plain numbers and strings)");
        format!(
            "# rigsim pedal calibration (rigsim-inputs). Units are in the key names:\n\
             # _counts ADC codes, _v volts, _bar bar, _frac fraction 0..1, _ms milliseconds.\n\n{body}"
        )
    }

    /// Writes the calibration atomically: temp file in the same directory, then rename.
    pub fn save(&self, path: &Path) -> Result<(), CalibrationError> {
        let werr = |source| CalibrationError::Write {
            file: path.into(),
            source,
        };
        let dir = path
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(werr)?;
        tmp.write_all(self.to_toml().as_bytes()).map_err(werr)?;
        tmp.as_file().sync_all().map_err(werr)?;
        tmp.persist(path).map_err(|e| werr(e.error))?;
        Ok(())
    }

    pub fn adc(&self) -> Adc {
        Adc {
            reference_v: self.adc.reference_v,
            full_scale_counts: self.adc.full_scale_counts,
        }
    }

    pub fn pressure_sensor(&self) -> PressureSensor {
        PressureSensor {
            zero_v: self.brake.sensor_zero_v,
            span_v: self.brake.sensor_span_v,
            full_scale_bar: self.brake.sensor_full_scale_bar,
        }
    }

    pub fn throttle_axis(&self) -> AxisId {
        AxisId::parse(&self.throttle.axis).expect("validated")
    }

    pub fn brake_axis(&self) -> AxisId {
        AxisId::parse(&self.brake.axis).expect("validated")
    }

    pub fn throttle_shaping(&self) -> Shaping {
        Shaping {
            dead_zone_low_frac: self.throttle.dead_zone_low_frac,
            dead_zone_high_frac: self.throttle.dead_zone_high_frac,
            curve: self.throttle.curve.clone(),
        }
    }

    pub fn brake_shaping(&self) -> Shaping {
        Shaping {
            dead_zone_low_frac: self.brake.dead_zone_low_frac,
            dead_zone_high_frac: self.brake.dead_zone_high_frac,
            curve: self.brake.curve.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("pedals.toml")
    }

    #[test]
    fn defaults_are_valid_and_round_trip() {
        let c = Calibration::default();
        c.validate(p()).unwrap();
        let back = Calibration::from_toml(&c.to_toml(), p()).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn partial_file_takes_defaults_and_hex_ids() {
        let c = Calibration::from_toml(
            "[device]\nvendor_id = 0x1dd2\n[throttle]\naxis = \"Rz\"\ncurve = { gamma = 1.5 }\n[brake]\ncurve = { points = [[0, 0], [0.5, 0.3], [1, 1]] }\n",
            p(),
        )
        .unwrap();
        assert_eq!(c.device.vendor_id, Some(0x1dd2));
        assert_eq!(c.throttle.axis, "Rz");
        assert_eq!(c.throttle.curve, Curve::Gamma(1.5));
        assert_eq!(c.brake.max_bar, 110.0);
        assert!(matches!(c.brake.curve, Curve::Points(ref v) if v.len() == 3));
    }

    #[test]
    fn errors_name_file_key_unit_and_expectation() {
        let e = Calibration::from_toml("[throttle]\nfilter_tau_ms = 5.0\n", p())
            .unwrap_err()
            .to_string();
        assert_eq!(e, "pedals.toml: key `throttle.filter_tau_ms` = 5 [ms]: expected 0..=2 (the filter's added lag equals tau)");
        let e = Calibration::from_toml("[brake]\nmax_bar = 300\n", p())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`brake.max_bar` = 300 [bar]") && e.contains("160"),
            "{e}"
        );
        let e = Calibration::from_toml(
            "[throttle]\ndead_zone_low_frac = 0.3\ndead_zone_high_frac = 0.3\n",
            p(),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("`throttle.dead_zone_high_frac` = 0.3 [fraction]")
                && e.contains("half the travel"),
            "{e}"
        );
        let e = Calibration::from_toml("[brake]\naxis = \"Pedal\"\n", p())
            .unwrap_err()
            .to_string();
        assert!(e.contains("`brake.axis`") && e.contains("Slider"), "{e}");
        let e = Calibration::from_toml("[brake]\naxis = \"X\"\n", p())
            .unwrap_err()
            .to_string();
        assert!(e.contains("different axis"), "{e}");
        // Unknown keys (a typo such as a missing unit suffix) are refused, with the line.
        let e = Calibration::from_toml("[brake]\nmax = 100\n", p())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("pedals.toml: ")
                && e.contains("unknown field `max`")
                && e.contains("line 2"),
            "{e}"
        );
        // A released reading inside a fault window is refused (it would be a fault at rest).
        let e = Calibration::from_toml("[throttle]\nreleased_counts = 20\n", p())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`throttle.released_counts`") && e.contains("fault window"),
            "{e}"
        );
    }

    #[test]
    fn save_is_atomic_and_loads_back() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("pedals.toml");
        std::fs::write(&path, "old").unwrap();
        let mut c = Calibration::default();
        c.throttle.released_counts = 500.0;
        c.save(&path).unwrap();
        assert_eq!(Calibration::load(&path).unwrap(), c);
        // Only the target remains: the temp file was renamed, not left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let e = Calibration::load(&dir.path().join("missing.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing.toml: cannot read"), "{e}");
    }
}
