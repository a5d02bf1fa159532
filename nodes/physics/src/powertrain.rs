//! Engine, 6-speed sequential gearbox and limited-slip differential (rear-wheel drive), from
//! `vehicles/<car>/powertrain.toml`.
//!
//! Model (documented simplifications):
//! * The clutch is engaged while driving; engine speed follows the mean rear-wheel speed through
//!   the overall ratio, floored at idle (below idle the clutch is taken as slipping, delivering the
//!   idle-speed torque). The engine's inertia is reflected to the rear wheels (`J·i²`, half each).
//! * Engine torque = throttle · curve(rpm) − (1 − throttle) · drag(rpm); zero above the rev limit.
//! * Sequential gearbox: an up/down request (rising edge) starts a shift; for `shift_time` the drive
//!   torque is cut, then the new gear is engaged. Gears 1..6, plus neutral (0) below 1st.
//! * LSD: the drive torque is split equally, plus a locking torque opposing the wheel-speed
//!   difference, capped at `preload + lock_ratio · |drive torque|`.

use crate::datafile::{DataError, DataFile};
use std::path::Path;

/// A rolling start picks the lowest gear that keeps the engine below this share of its rev
/// limit (assumed: a driver short of the limiter, 5950 rpm of 7000).
pub const START_GEAR_REV_SHARE: f64 = 0.85;

#[derive(Debug, Clone, PartialEq)]
pub struct EngineParams {
    /// Full-throttle curve: engine speed [rad/s] and torque [N·m].
    pub curve_w: Vec<f64>,
    pub curve_t: Vec<f64>,
    pub friction_base_nm: f64,
    /// [N·m per rad/s].
    pub friction_per_w: f64,
    pub idle_w: f64,
    pub rev_limit_w: f64,
    pub inertia: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct PowertrainParams {
    pub engine: EngineParams,
    pub ratios: Vec<f64>,
    pub final_drive: f64,
    pub shift_time_s: f64,
    pub efficiency: f64,
    pub diff_preload_nm: f64,
    pub diff_lock_ratio: f64,
    /// [N·m·s/rad].
    pub diff_coupling: f64,
}

impl PowertrainParams {
    pub fn load(path: &Path) -> Result<PowertrainParams, DataError> {
        let f = DataFile::read(path)?;
        let curve_w = f.array("engine.rpm", &["rpm"], 0.0, 2000.0, 2)?;
        let curve_t = f.array("engine.torque", &["N*m"], 0.0, 2000.0, 2)?;
        if curve_w.len() != curve_t.len() {
            return Err(DataError::Key {
                file: path.into(),
                key: "engine.torque".into(),
                message: format!("{} values for {} rpm points", curve_t.len(), curve_w.len()),
            });
        }
        if curve_w.windows(2).any(|w| w[1] <= w[0]) {
            return Err(DataError::Key {
                file: path.into(),
                key: "engine.rpm".into(),
                message: "must increase strictly".into(),
            });
        }
        let ratios = f.array("gearbox.ratios", &["1"], 0.1, 10.0, 1)?;
        if ratios.windows(2).any(|w| w[1] >= w[0]) {
            return Err(DataError::Key {
                file: path.into(),
                key: "gearbox.ratios".into(),
                message: "must decrease from 1st to top gear".into(),
            });
        }
        Ok(PowertrainParams {
            engine: EngineParams {
                curve_w,
                curve_t,
                friction_base_nm: f.scalar("engine.friction_torque_base", &["N*m"], 0.0, 500.0)?,
                friction_per_w: f.scalar(
                    "engine.friction_torque_per_rpm",
                    &["N*m/rpm"],
                    0.0,
                    10.0,
                )?,
                idle_w: f.scalar("engine.idle_rpm", &["rpm"], 0.0, 2000.0)?,
                rev_limit_w: f.scalar("engine.rev_limit_rpm", &["rpm"], 10.0, 2000.0)?,
                inertia: f.scalar("engine.inertia", &["kg*m^2"], 1e-4, 10.0)?,
            },
            ratios,
            final_drive: f.scalar("gearbox.final_drive", &["1"], 0.5, 20.0)?,
            shift_time_s: f.scalar("gearbox.shift_time", &["s", "ms"], 0.0, 2.0)?,
            efficiency: f.scalar("gearbox.efficiency", &["1"], 0.5, 1.0)?,
            diff_preload_nm: f.scalar("differential.preload", &["N*m"], 0.0, 2000.0)?,
            diff_lock_ratio: f.scalar("differential.lock_ratio", &["1"], 0.0, 1.0)?,
            diff_coupling: f.scalar("differential.coupling", &["N*m*s/rad"], 0.0, 690.0)?,
        })
    }

    /// The gear for a rolling start with the driven wheels turning at `wheel_w` [rad/s]: the
    /// lowest that keeps the engine below [`START_GEAR_REV_SHARE`] of its rev limit (the top
    /// gear when none does). The one gear choice of `rigsim sim`, the manoeuvres and the
    /// replays.
    pub fn start_gear(&self, wheel_w: f64) -> i8 {
        let n = self.ratios.len() as i8;
        (1..=n)
            .find(|&g| {
                self.overall_ratio(g)
                    .is_some_and(|r| wheel_w * r <= START_GEAR_REV_SHARE * self.engine.rev_limit_w)
            })
            .unwrap_or(n.max(1))
    }

    /// Overall ratio (gear × final drive) of `gear` (1-based), `None` in neutral.
    pub fn overall_ratio(&self, gear: i8) -> Option<f64> {
        if gear >= 1 && (gear as usize) <= self.ratios.len() {
            Some(self.ratios[gear as usize - 1] * self.final_drive)
        } else {
            None
        }
    }

    /// Engine torque [N·m] at speed `w` [rad/s] and throttle 0..1.
    pub fn engine_torque(&self, w: f64, throttle: f64) -> f64 {
        let e = &self.engine;
        let th = throttle.clamp(0.0, 1.0);
        let full = if w >= e.rev_limit_w {
            0.0
        } else {
            interp(&e.curve_w, &e.curve_t, w)
        };
        let drag = e.friction_base_nm + e.friction_per_w * w;
        th * full - (1.0 - th) * drag
    }
}

/// Piecewise-linear interpolation, held constant outside the table.
pub fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if x <= xs[0] {
        return ys[0];
    }
    let n = xs.len();
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let i = xs.partition_point(|v| *v <= x) - 1;
    let t = (x - xs[i]) / (xs[i + 1] - xs[i]);
    ys[i] + t * (ys[i + 1] - ys[i])
}

/// Gearbox state: engaged gear and any shift in progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gearbox {
    pub gear: i8,
    /// Gear being shifted to and the time left [s]; drive is cut meanwhile.
    pub shifting_to: Option<(i8, f64)>,
    prev_up: bool,
    prev_down: bool,
}

impl Gearbox {
    pub fn new(gear: i8) -> Gearbox {
        Gearbox {
            gear,
            shifting_to: None,
            prev_up: false,
            prev_down: false,
        }
    }

    /// Advance by `dt` with the paddle states (held = true); a press is its rising edge.
    pub fn update(&mut self, up: bool, down: bool, n_gears: usize, shift_time: f64, dt: f64) {
        let up_edge = up && !self.prev_up;
        let down_edge = down && !self.prev_down;
        self.prev_up = up;
        self.prev_down = down;
        if let Some((to, left)) = self.shifting_to {
            let left = left - dt;
            if left <= 0.0 {
                self.gear = to;
                self.shifting_to = None;
            } else {
                self.shifting_to = Some((to, left));
            }
            return;
        }
        let target = if up_edge && (self.gear as usize) < n_gears {
            Some(self.gear + 1)
        } else if down_edge && self.gear > 0 {
            Some(self.gear - 1)
        } else {
            None
        };
        if let Some(t) = target {
            if shift_time > 0.0 {
                self.shifting_to = Some((t, shift_time));
            } else {
                self.gear = t;
            }
        }
    }

    /// True while the drive is interrupted by a shift.
    pub fn is_shifting(&self) -> bool {
        self.shifting_to.is_some()
    }
}

/// Output of the driveline for one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Drive {
    /// Drive torque on the rear-left and rear-right wheels [N·m], positive forward.
    pub torque_rl: f64,
    pub torque_rr: f64,
    /// Engine speed [rad/s].
    pub engine_w: f64,
    /// Reflected engine inertia added to each rear wheel [kg·m²].
    pub reflected_inertia_each: f64,
}

/// Drive torques at the rear wheels from throttle, gear and the rear wheel speeds [rad/s].
pub fn driveline(p: &PowertrainParams, gb: &Gearbox, throttle: f64, w_rl: f64, w_rr: f64) -> Drive {
    let ratio = if gb.is_shifting() {
        None
    } else {
        p.overall_ratio(gb.gear)
    };
    match ratio {
        None => Drive {
            torque_rl: 0.0,
            torque_rr: 0.0,
            engine_w: p.engine.idle_w,
            reflected_inertia_each: 0.0,
        },
        Some(i) => {
            let w_axle = 0.5 * (w_rl + w_rr);
            let engine_w = (w_axle * i).max(p.engine.idle_w);
            let t_axle = p.engine_torque(engine_w, throttle)
                * i
                * if throttle > 0.0 { p.efficiency } else { 1.0 };
            let cap = p.diff_preload_nm + p.diff_lock_ratio * t_axle.abs();
            let lock = (p.diff_coupling * (w_rl - w_rr)).clamp(-cap, cap);
            Drive {
                torque_rl: 0.5 * t_axle - lock,
                torque_rr: 0.5 * t_axle + lock,
                engine_w,
                reflected_inertia_each: 0.5 * p.engine.inertia * i * i,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f312() -> PowertrainParams {
        PowertrainParams::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312/powertrain.toml"),
        )
        .unwrap()
    }

    #[test]
    fn loads_and_interpolates_the_curve() {
        let p = f312();
        // 4750 rpm lies between the 4500 (285) and 5000 (285) points: 285 N·m at full throttle.
        let w = 4750.0 * std::f64::consts::PI / 30.0;
        assert!((p.engine_torque(w, 1.0) - 285.0).abs() < 1e-9);
        // Closed throttle: drag = 15 + 0.005·4750 = 38.75 N·m.
        assert!((p.engine_torque(w, 0.0) + 38.75).abs() < 1e-9);
        assert_eq!(p.ratios.len(), 6);
    }

    #[test]
    fn sequential_shift_takes_shift_time_and_needs_a_new_press() {
        let p = f312();
        let mut g = Gearbox::new(3);
        g.update(true, false, 6, p.shift_time_s, 0.001);
        assert!(g.is_shifting());
        for _ in 0..60 {
            g.update(true, false, 6, p.shift_time_s, 0.001); // paddle held: one shift only
        }
        assert_eq!(g.gear, 4);
        assert!(!g.is_shifting());
        g.update(false, false, 6, p.shift_time_s, 0.001);
        g.update(false, true, 6, p.shift_time_s, 0.001);
        for _ in 0..60 {
            g.update(false, false, 6, p.shift_time_s, 0.001);
        }
        assert_eq!(g.gear, 3);
    }

    #[test]
    fn lsd_locking_is_capped_and_torques_sum_to_axle_torque() {
        let p = f312();
        let g = Gearbox::new(2);
        let d = driveline(&p, &g, 1.0, 100.0, 120.0);
        let i = p.overall_ratio(2).unwrap();
        let t_axle = p.engine_torque(110.0 * i, 1.0) * i * p.efficiency;
        assert!((d.torque_rl + d.torque_rr - t_axle).abs() < 1e-9);
        // Left wheel slower: it gets more torque, the transfer capped at preload + 0.3·T.
        let transfer = 0.5 * (d.torque_rl - d.torque_rr);
        assert!(
            (transfer - (p.diff_preload_nm + 0.3 * t_axle).min(p.diff_coupling * 20.0)).abs()
                < 1e-9
        );
    }

    #[test]
    fn bad_file_names_key() {
        let dir = tempfile::tempdir().unwrap();
        let src = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312/powertrain.toml"),
        )
        .unwrap();
        let bad = src.replace(
            "final_drive = { value = 2.33, unit = \"1\"",
            "final_drive = { value = 2.33, unit = \"mm\"",
        );
        let path = dir.path().join("powertrain.toml");
        std::fs::write(&path, bad).unwrap();
        let e = PowertrainParams::load(&path).unwrap_err().to_string();
        assert!(e.contains("key 'gearbox.final_drive': unit 'mm'"), "{e}");
    }
}
