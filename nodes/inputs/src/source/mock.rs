//! Mock pedals: scripted profiles, each a pure function of time, for tests and the demo.
//!
//! Written on the command line as `NAME[:key=value,...]`:
//! - `constant:throttle=0.3,brake_bar=0` — fixed values (defaults 0, 0).
//! - `ramp:throttle=0..1,brake_bar=0..0,duration_s=2` — linear from the first to the second value
//!   over `duration_s`, then held (defaults as shown).
//! - `braking-zone:peak_bar=100,period_s=10` — a repeating straight / braking zone / exit, see
//!   [`MockProfile::BrakingZone`].
//! - `steps:brake_bar=0/15/30,throttle=0,hold_s=1.5` — levels held `hold_s` each, the last one
//!   for ever (step pressure profiles for braking tests), see [`MockProfile::Steps`].

use rigsim_schemas::{DeviceStatus, DriverInputs};
use std::fmt;

/// Length of a paddle press in the scripted profiles [s].
pub const PADDLE_PULSE_S: f64 = 0.06;

/// A scripted pedal profile.
#[derive(Debug, Clone, PartialEq)]
pub enum MockProfile {
    Constant {
        throttle: f64,
        brake_bar: f64,
    },
    Ramp {
        throttle: (f64, f64),
        brake_bar: (f64, f64),
        duration_s: f64,
    },
    /// One lap-like cycle of `period_s` (≥ 8.5 s), times from the cycle start:
    /// - 0–5 s full throttle, upshift pulses at 1.5, 3.0 and 4.5 s;
    /// - 5.00–5.05 s lift (throttle 1 → 0);
    /// - 5.05–5.15 s brake hit 0 → `peak_bar`, held to 5.65 s;
    /// - 5.65–7.15 s trail-braking, linear `peak_bar` → 0; downshift pulses at 5.4, 5.7, 6.0 s;
    /// - 7.15–7.45 s coast; 7.45–8.45 s throttle 0 → 1; then full throttle to the period's end.
    BrakingZone {
        peak_bar: f64,
        period_s: f64,
    },
    /// Level `i` of each list from `i·hold_s` to `(i + 1)·hold_s`, the last level after that;
    /// changes are instant steps. `throttle` has one level (held throughout) or as many as
    /// `brake_bar`.
    Steps {
        throttle: Vec<f64>,
        brake_bar: Vec<f64>,
        hold_s: f64,
    },
}

fn lerp(a: f64, b: f64, f: f64) -> f64 {
    a + (b - a) * f.clamp(0.0, 1.0)
}

fn pulse_at(tau: f64, starts: &[f64]) -> bool {
    starts.iter().any(|&s| tau >= s && tau < s + PADDLE_PULSE_S)
}

impl MockProfile {
    /// Parses `NAME[:key=value,...]`; the error says which key or value is wrong and what is
    /// expected.
    pub fn parse(spec: &str) -> Result<MockProfile, String> {
        let (name, args) = spec.split_once(':').unwrap_or((spec, ""));
        let mut kv: Vec<(String, String)> = Vec::new();
        for part in args.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| format!("mock profile `{spec}`: `{part}` is not key=value"))?;
            kv.push((k.trim().to_string(), v.trim().to_string()));
        }
        let num = |k: &str, v: &str| -> Result<f64, String> {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("mock profile `{spec}`: {k} = `{v}` is not a number"))
        };
        let range = |k: &str, v: &str| -> Result<(f64, f64), String> {
            let (a, b) = v
                .split_once("..")
                .ok_or_else(|| format!("mock profile `{spec}`: {k} = `{v}`: expected FROM..TO"))?;
            Ok((num(k, a)?, num(k, b)?))
        };
        let unknown = |k: &str, allowed: &str| {
            format!("mock profile `{spec}`: unknown key `{k}` (expected {allowed})")
        };
        let p = match name {
            "constant" => {
                let (mut throttle, mut brake_bar) = (0.0, 0.0);
                for (k, v) in &kv {
                    match k.as_str() {
                        "throttle" => throttle = num(k, v)?,
                        "brake_bar" => brake_bar = num(k, v)?,
                        _ => return Err(unknown(k, "throttle, brake_bar")),
                    }
                }
                MockProfile::Constant {
                    throttle,
                    brake_bar,
                }
            }
            "ramp" => {
                let (mut throttle, mut brake_bar, mut duration_s) = ((0.0, 1.0), (0.0, 0.0), 2.0);
                for (k, v) in &kv {
                    match k.as_str() {
                        "throttle" => throttle = range(k, v)?,
                        "brake_bar" => brake_bar = range(k, v)?,
                        "duration_s" => duration_s = num(k, v)?,
                        _ => return Err(unknown(k, "throttle, brake_bar, duration_s")),
                    }
                }
                if duration_s <= 0.0 {
                    return Err(format!(
                        "mock profile `{spec}`: duration_s = {duration_s}: expected > 0 s"
                    ));
                }
                MockProfile::Ramp {
                    throttle,
                    brake_bar,
                    duration_s,
                }
            }
            "braking-zone" => {
                let (mut peak_bar, mut period_s) = (100.0, 10.0);
                for (k, v) in &kv {
                    match k.as_str() {
                        "peak_bar" => peak_bar = num(k, v)?,
                        "period_s" => period_s = num(k, v)?,
                        _ => return Err(unknown(k, "peak_bar, period_s")),
                    }
                }
                if period_s < 8.5 {
                    return Err(format!("mock profile `{spec}`: period_s = {period_s}: expected >= 8.5 s (the pattern's length)"));
                }
                MockProfile::BrakingZone { peak_bar, period_s }
            }
            "steps" => {
                let list = |k: &str, v: &str| -> Result<Vec<f64>, String> {
                    v.split('/').map(|x| num(k, x.trim())).collect()
                };
                let (mut throttle, mut brake_bar, mut hold_s) = (vec![0.0], vec![0.0], 1.0);
                for (k, v) in &kv {
                    match k.as_str() {
                        "throttle" => throttle = list(k, v)?,
                        "brake_bar" => brake_bar = list(k, v)?,
                        "hold_s" => hold_s = num(k, v)?,
                        _ => return Err(unknown(k, "throttle, brake_bar, hold_s")),
                    }
                }
                if hold_s <= 0.0 {
                    return Err(format!(
                        "mock profile `{spec}`: hold_s = {hold_s}: expected > 0 s"
                    ));
                }
                if throttle.len() != 1 && throttle.len() != brake_bar.len() {
                    return Err(format!(
                        "mock profile `{spec}`: throttle has {} levels, brake_bar {}: expected 1 throttle level or one per brake level",
                        throttle.len(),
                        brake_bar.len()
                    ));
                }
                MockProfile::Steps {
                    throttle,
                    brake_bar,
                    hold_s,
                }
            }
            _ => {
                return Err(format!(
                    "unknown mock profile `{name}` (expected constant, ramp, braking-zone or steps)"
                ))
            }
        };
        p.check()?;
        Ok(p)
    }

    fn check(&self) -> Result<(), String> {
        let (throttles, brakes): (Vec<f64>, Vec<f64>) = match self {
            MockProfile::Constant {
                throttle,
                brake_bar,
            } => (vec![*throttle], vec![*brake_bar]),
            MockProfile::Ramp {
                throttle,
                brake_bar,
                ..
            } => (vec![throttle.0, throttle.1], vec![brake_bar.0, brake_bar.1]),
            MockProfile::BrakingZone { peak_bar, .. } => (vec![], vec![*peak_bar]),
            MockProfile::Steps {
                throttle,
                brake_bar,
                ..
            } => (throttle.clone(), brake_bar.clone()),
        };
        if throttles.iter().any(|t| !(0.0..=1.0).contains(t)) {
            return Err(format!("mock profile {self}: throttle must be 0..=1"));
        }
        if brakes.iter().any(|b| !(0.0..=200.0).contains(b)) {
            return Err(format!(
                "mock profile {self}: brake_bar must be 0..=200 bar"
            ));
        }
        Ok(())
    }

    /// The pedals at time `t_s` since the profile started [s].
    pub fn sample(&self, t_s: f64) -> DriverInputs {
        let t = t_s.max(0.0);
        let (throttle, brake_bar, gear_up, gear_down) = match self {
            MockProfile::Constant {
                throttle,
                brake_bar,
            } => (*throttle, *brake_bar, false, false),
            MockProfile::Ramp {
                throttle,
                brake_bar,
                duration_s,
            } => {
                let f = t / duration_s;
                (
                    lerp(throttle.0, throttle.1, f),
                    lerp(brake_bar.0, brake_bar.1, f),
                    false,
                    false,
                )
            }
            &MockProfile::BrakingZone { peak_bar, period_s } => {
                let tau = t % period_s;
                let throttle = if tau < 5.0 {
                    1.0
                } else if tau < 5.05 {
                    lerp(1.0, 0.0, (tau - 5.0) / 0.05)
                } else if tau < 7.45 {
                    0.0
                } else {
                    lerp(0.0, 1.0, (tau - 7.45) / 1.0)
                };
                let brake = if !(5.05..7.15).contains(&tau) {
                    0.0
                } else if tau < 5.15 {
                    lerp(0.0, peak_bar, (tau - 5.05) / 0.1)
                } else if tau < 5.65 {
                    peak_bar
                } else {
                    lerp(peak_bar, 0.0, (tau - 5.65) / 1.5)
                };
                (
                    throttle,
                    brake,
                    pulse_at(tau, &[1.5, 3.0, 4.5]),
                    pulse_at(tau, &[5.4, 5.7, 6.0]),
                )
            }
            MockProfile::Steps {
                throttle,
                brake_bar,
                hold_s,
            } => {
                let level = |v: &[f64]| {
                    let i = ((t / hold_s).floor() as usize).min(v.len() - 1);
                    v[i]
                };
                (level(throttle), level(brake_bar), false, false)
            }
        };
        DriverInputs {
            throttle,
            brake_bar,
            gear_up,
            gear_down,
            device: DeviceStatus::Mock,
            ..Default::default()
        }
    }
}

impl fmt::Display for MockProfile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MockProfile::Constant {
                throttle,
                brake_bar,
            } => write!(f, "constant:throttle={throttle},brake_bar={brake_bar}"),
            MockProfile::Ramp {
                throttle,
                brake_bar,
                duration_s,
            } => write!(
                f,
                "ramp:throttle={}..{},brake_bar={}..{},duration_s={duration_s}",
                throttle.0, throttle.1, brake_bar.0, brake_bar.1
            ),
            MockProfile::BrakingZone { peak_bar, period_s } => {
                write!(f, "braking-zone:peak_bar={peak_bar},period_s={period_s}")
            }
            MockProfile::Steps {
                throttle,
                brake_bar,
                hold_s,
            } => {
                let join = |v: &[f64]| {
                    v.iter()
                        .map(|x| x.to_string())
                        .collect::<Vec<_>>()
                        .join("/")
                };
                write!(
                    f,
                    "steps:throttle={},brake_bar={},hold_s={hold_s}",
                    join(throttle),
                    join(brake_bar)
                )
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_display_round_trip() {
        for s in [
            "constant:throttle=0.3,brake_bar=0",
            "ramp:throttle=0..1,brake_bar=0..80,duration_s=4",
            "braking-zone:peak_bar=100,period_s=10",
            "steps:throttle=0,brake_bar=0/15/30,hold_s=1.5",
        ] {
            assert_eq!(MockProfile::parse(s).unwrap().to_string(), s);
        }
        assert_eq!(
            MockProfile::parse("constant").unwrap(),
            MockProfile::Constant {
                throttle: 0.0,
                brake_bar: 0.0
            }
        );
        assert!(MockProfile::parse("constant:throttle=2")
            .unwrap_err()
            .contains("0..=1"));
        assert!(MockProfile::parse("ramp:speed=3")
            .unwrap_err()
            .contains("unknown key `speed`"));
        assert!(MockProfile::parse("wobble")
            .unwrap_err()
            .contains("unknown mock profile"));
        assert!(MockProfile::parse("braking-zone:period_s=5")
            .unwrap_err()
            .contains(">= 8.5"));
    }

    #[test]
    fn ramp_by_hand() {
        let p = MockProfile::parse("ramp:throttle=0..1,brake_bar=100..0,duration_s=2").unwrap();
        let s = p.sample(0.5);
        assert_eq!((s.throttle, s.brake_bar), (0.25, 75.0));
        assert_eq!(p.sample(10.0).throttle, 1.0, "held after the ramp");
        assert_eq!(p.sample(0.0).device, DeviceStatus::Mock);
    }

    #[test]
    fn steps_by_hand() {
        let p = MockProfile::parse("steps:brake_bar=0/15/30,hold_s=1.5").unwrap();
        // Level i from i·1.5 s: 0 bar on 0..1.5 s, 15 bar on 1.5..3 s, 30 bar from 3 s on.
        let b = |t: f64| p.sample(t).brake_bar;
        assert_eq!(
            (b(0.0), b(1.499), b(1.5), b(2.999), b(3.0), b(100.0)),
            (0.0, 0.0, 15.0, 15.0, 30.0, 30.0)
        );
        assert_eq!(p.sample(2.0).throttle, 0.0, "default throttle 0");
        let p = MockProfile::parse("steps:throttle=1/0,brake_bar=0/40,hold_s=2").unwrap();
        assert_eq!(
            (p.sample(1.0).throttle, p.sample(1.0).brake_bar),
            (1.0, 0.0)
        );
        assert_eq!(
            (p.sample(2.5).throttle, p.sample(2.5).brake_bar),
            (0.0, 40.0)
        );
        assert!(MockProfile::parse("steps:throttle=0/0/1,brake_bar=0/1")
            .unwrap_err()
            .contains("3 levels"));
        assert!(MockProfile::parse("steps:brake_bar=0/x")
            .unwrap_err()
            .contains("not a number"));
        assert!(MockProfile::parse("steps:brake_bar=0/250")
            .unwrap_err()
            .contains("0..=200"));
        assert!(MockProfile::parse("steps:hold_s=0")
            .unwrap_err()
            .contains("> 0 s"));
    }

    #[test]
    fn braking_zone_pattern() {
        let p = MockProfile::parse("braking-zone:peak_bar=100,period_s=10").unwrap();
        assert_eq!(
            (p.sample(2.0).throttle, p.sample(2.0).brake_bar),
            (1.0, 0.0)
        );
        assert_eq!(p.sample(5.4).brake_bar, 100.0);
        assert_eq!(p.sample(5.4).throttle, 0.0);
        assert!(p.sample(5.41).gear_down);
        // Trail: halfway through 5.65..7.15 s (6.4 s) the pressure is half the peak.
        assert!((p.sample(6.4).brake_bar - 50.0).abs() < 1e-9);
        assert_eq!(p.sample(7.3).brake_bar, 0.0);
        assert!((p.sample(7.95).throttle - 0.5).abs() < 1e-9);
        assert!(p.sample(11.5).gear_up, "repeats every period");
        // Never throttle and brake together.
        for k in 0..10_000 {
            let s = p.sample(k as f64 * 1e-3);
            assert!(!(s.throttle > 0.0 && s.brake_bar > 0.0), "at {k} ms");
        }
    }
}
