//! The interactive calibration as a state machine fed with samples, so the interaction is tested
//! without a device or a terminal. `rigsim inputs calibrate` feeds it from the device and prints
//! its prompts.
//!
//! Steps:
//! 1. **Rest** — feet off: every axis must stay within [`REST_NOISE_FRAC`] of full scale for
//!    [`REST_S`]; the mean is each axis's rest reading.
//! 2. **Throttle** — press fully, hold, release: the axis that moves furthest (more than
//!    [`THROTTLE_MOVE_FRAC`]) is the throttle; its rest reading is `released_counts`, its furthest
//!    reading `pressed_counts` (below the rest reading for an inverted sensor).
//! 3. **Brake** — press as hard as in the hardest braking zone, release: the axis (not the
//!    throttle's) that moves furthest (more than [`BRAKE_MOVE_FRAC`]) is the brake. Its rest
//!    voltage becomes `sensor_zero_v` (tare), and the peak pressure becomes `max_bar` (100 %
//!    brake = the driver's hardest push).
//!
//! A pedal counts as released again when its axis has been within [`RELEASE_FRAC`] of rest for
//! [`RELEASE_S`].

use crate::calibration::Calibration;
use crate::hid::AxisId;
use std::collections::BTreeMap;
use std::path::Path;

/// Rest window length [s].
pub const REST_S: f64 = 1.0;
/// Largest spread of an axis at rest [fraction of ADC full scale].
pub const REST_NOISE_FRAC: f64 = 0.02;
/// Throttle must move at least this far from rest [fraction of full scale].
pub const THROTTLE_MOVE_FRAC: f64 = 0.2;
/// Brake sensor must move at least this far from rest [fraction of full scale]
/// (0.05 × 5 V = 0.25 V ≈ 10 bar on a 160 bar, 4 V-span sensor).
pub const BRAKE_MOVE_FRAC: f64 = 0.05;
/// "Back at rest" band [fraction of full scale] and how long [s].
pub const RELEASE_FRAC: f64 = 0.03;
pub const RELEASE_S: f64 = 0.5;

/// Where the calibration is.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    Rest,
    Throttle,
    Brake,
    Done,
    Failed(String),
}

#[derive(Debug, Clone, Default)]
struct Window {
    start_ns: Option<i64>,
    min: BTreeMap<AxisId, i32>,
    max: BTreeMap<AxisId, i32>,
    sum: BTreeMap<AxisId, f64>,
    n: u64,
}

/// Tracks one press: the axis moving furthest and its extreme, then the release.
#[derive(Debug, Clone, Default)]
struct Press {
    /// Furthest reading of each axis from rest [counts].
    extreme: BTreeMap<AxisId, i32>,
    /// Axis chosen once it moved past the threshold.
    axis: Option<AxisId>,
    released_since_ns: Option<i64>,
}

/// The calibration state machine.
#[derive(Debug, Clone)]
pub struct Calibrator {
    cal: Calibration,
    step: Step,
    full_scale: f64,
    rest_window: Window,
    rest: BTreeMap<AxisId, f64>,
    press: Press,
    throttle: Option<(AxisId, i32)>,
}

impl Calibrator {
    /// Starts from `base` (ADC, sensor datasheet values, dead zones, curves are kept).
    pub fn new(base: Calibration) -> Self {
        let full_scale = base.adc.full_scale_counts as f64;
        Calibrator {
            cal: base,
            step: Step::Rest,
            full_scale,
            rest_window: Window::default(),
            rest: BTreeMap::new(),
            press: Press::default(),
            throttle: None,
        }
    }

    pub fn step(&self) -> &Step {
        &self.step
    }

    /// What to tell the driver now.
    pub fn prompt(&self) -> String {
        match &self.step {
            Step::Rest => "Take your feet off both pedals and keep still...".into(),
            Step::Throttle => {
                "Press the THROTTLE fully to its stop, hold a moment, then release it.".into()
            }
            Step::Brake => {
                "Press the BRAKE as hard as in the hardest braking zone, then release it.".into()
            }
            Step::Done => "Calibration complete.".into(),
            Step::Failed(why) => format!("Calibration failed: {why}"),
        }
    }

    /// The result once [`Step::Done`].
    pub fn result(&self) -> Option<&Calibration> {
        (self.step == Step::Done).then_some(&self.cal)
    }

    /// Feeds one sample: every axis as ADC counts ([`crate::hid::FieldMap::counts`]) at `now_ns`.
    /// Returns true when the step changed (print the new prompt).
    pub fn feed(&mut self, now_ns: i64, counts: &BTreeMap<AxisId, i32>) -> bool {
        let before = self.step.clone();
        match self.step {
            Step::Rest => self.feed_rest(now_ns, counts),
            Step::Throttle => {
                if let Some((axis, extreme)) =
                    self.feed_press(now_ns, counts, THROTTLE_MOVE_FRAC, None)
                {
                    self.throttle = Some((axis, extreme));
                    self.press = Press::default();
                    self.step = Step::Brake;
                }
            }
            Step::Brake => {
                let exclude = self.throttle.map(|t| t.0);
                if let Some((axis, extreme)) =
                    self.feed_press(now_ns, counts, BRAKE_MOVE_FRAC, exclude)
                {
                    self.finish(axis, extreme);
                }
            }
            Step::Done | Step::Failed(_) => {}
        }
        self.step != before
    }

    fn feed_rest(&mut self, now_ns: i64, counts: &BTreeMap<AxisId, i32>) {
        let w = &mut self.rest_window;
        let start = *w.start_ns.get_or_insert(now_ns);
        for (&a, &c) in counts {
            let mn = w.min.entry(a).or_insert(c);
            *mn = (*mn).min(c);
            let mx = w.max.entry(a).or_insert(c);
            *mx = (*mx).max(c);
            *w.sum.entry(a).or_insert(0.0) += c as f64;
        }
        w.n += 1;
        let noisy = w
            .min
            .iter()
            .any(|(a, &mn)| (w.max[a] - mn) as f64 > REST_NOISE_FRAC * self.full_scale);
        if noisy {
            self.rest_window = Window::default(); // Someone is moving: start the window again.
            return;
        }
        if (now_ns - start) as f64 * 1e-9 >= REST_S && w.n > 1 {
            if w.sum.is_empty() {
                self.step = Step::Failed("the device reports no axes".into());
                return;
            }
            self.rest = w.sum.iter().map(|(&a, &s)| (a, s / w.n as f64)).collect();
            self.step = Step::Throttle;
        }
    }

    fn feed_press(
        &mut self,
        now_ns: i64,
        counts: &BTreeMap<AxisId, i32>,
        move_frac: f64,
        exclude: Option<AxisId>,
    ) -> Option<(AxisId, i32)> {
        let dev =
            |a: &AxisId, c: i32| (c as f64 - self.rest.get(a).copied().unwrap_or(c as f64)).abs();
        for (&a, &c) in counts {
            if Some(a) == exclude || !self.rest.contains_key(&a) {
                continue;
            }
            let e = self.press.extreme.entry(a).or_insert(c);
            if dev(&a, c) > dev(&a, *e) {
                *e = c;
            }
        }
        if self.press.axis.is_none() {
            self.press.axis = self
                .press
                .extreme
                .iter()
                .map(|(a, &e)| (*a, dev(a, e)))
                .filter(|&(_, d)| d > move_frac * self.full_scale)
                .max_by(|x, y| x.1.total_cmp(&y.1))
                .map(|(a, _)| a);
        }
        let axis = self.press.axis?;
        let c = *counts.get(&axis)?;
        if dev(&axis, c) <= RELEASE_FRAC * self.full_scale {
            let since = *self.press.released_since_ns.get_or_insert(now_ns);
            if (now_ns - since) as f64 * 1e-9 >= RELEASE_S {
                return Some((axis, self.press.extreme[&axis]));
            }
        } else {
            self.press.released_since_ns = None;
        }
        None
    }

    fn finish(&mut self, brake_axis: AxisId, brake_extreme: i32) {
        let (throttle_axis, throttle_extreme) = self.throttle.expect("throttle step done");
        let mut cal = self.cal.clone();
        cal.throttle.axis = throttle_axis.to_string();
        cal.throttle.released_counts = self.rest[&throttle_axis].round();
        cal.throttle.pressed_counts = throttle_extreme as f64;
        cal.brake.axis = brake_axis.to_string();
        let adc = cal.adc();
        let rest_v = adc.volts(self.rest[&brake_axis]);
        let datasheet_zero_v = self.cal.brake.sensor_zero_v;
        if (rest_v - datasheet_zero_v).abs() > 0.25 {
            self.step = Step::Failed(format!(
                "brake sensor reads {rest_v:.3} V at rest, but brake.sensor_zero_v is {datasheet_zero_v} V: \
                 is the line under pressure, or are the sensor settings wrong? (expected within 0.25 V)"
            ));
            return;
        }
        cal.brake.sensor_zero_v = (rest_v * 1000.0).round() / 1000.0;
        let peak_bar = cal.pressure_sensor().bar(adc.volts(brake_extreme as f64));
        if peak_bar < 20.0 {
            self.step = Step::Failed(format!("brake peak {peak_bar:.1} bar is below 20 bar: press harder, or check the sensor wiring and settings"));
            return;
        }
        cal.brake.max_bar = peak_bar.ceil().min(cal.brake.sensor_full_scale_bar);
        if cal.fallback.safe_hold_bar > cal.brake.max_bar {
            cal.fallback.safe_hold_bar = cal.brake.max_bar;
        }
        match cal.validate(Path::new("(calibration result)")) {
            Ok(()) => {
                self.cal = cal;
                self.step = Step::Done;
            }
            Err(e) => self.step = Step::Failed(e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: i64 = 1_000_000;

    fn ax(n: &str) -> AxisId {
        AxisId::parse(n).unwrap()
    }

    /// Sample with throttle on Rz, brake on Slider (not the defaults X/Y), X idle.
    fn sample(throttle: i32, brake: i32) -> BTreeMap<AxisId, i32> {
        [(ax("X"), 2000), (ax("Rz"), throttle), (ax("Slider"), brake)]
            .into_iter()
            .collect()
    }

    /// Runs a scripted session: (duration ms, throttle counts, brake counts) segments at 1 kHz.
    fn run(c: &mut Calibrator, t: &mut i64, segs: &[(i64, i32, i32)]) {
        for &(ms, th, br) in segs {
            for _ in 0..ms {
                // ±3 counts of ADC noise, deterministic.
                let n = ((*t / MS) % 7 - 3) as i32;
                c.feed(*t, &sample(th + n, br + n));
                *t += MS;
            }
        }
    }

    #[test]
    fn full_session_finds_axes_ranges_tare_and_peak() {
        let mut c = Calibrator::new(Calibration::default());
        let mut t = 0;
        // Brake sensor at rest: 0.52 V = 426 counts (0.52 × 4096 / 5 = 425.98).
        run(&mut c, &mut t, &[(1100, 3600, 426)]); // rest; throttle sensor inverted (3600 at rest)
        assert_eq!(c.step(), &Step::Throttle);
        run(
            &mut c,
            &mut t,
            &[(300, 2000, 426), (300, 500, 426), (600, 3600, 426)],
        );
        assert_eq!(c.step(), &Step::Brake);
        // 3.0 V = 2457.6 counts → use 2458 = 3.0005 V; pressure (3.0005 − 0.52)/4 × 160 = 99.2 bar.
        run(
            &mut c,
            &mut t,
            &[(200, 3600, 1500), (200, 3600, 2458), (600, 3600, 426)],
        );
        assert_eq!(c.step(), &Step::Done, "{}", c.prompt());
        let r = c.result().unwrap();
        assert_eq!(r.throttle.axis, "Rz");
        assert_eq!(r.brake.axis, "Slider");
        assert!((r.throttle.released_counts - 3600.0).abs() <= 1.0);
        assert!(
            (497..=503).contains(&(r.throttle.pressed_counts as i32)),
            "extreme incl. noise"
        );
        assert!(
            (r.brake.sensor_zero_v - 0.52).abs() < 0.002,
            "{}",
            r.brake.sensor_zero_v
        );
        // Peak 2458 + up to 3 noise counts: (2461 × 5/4096 − 0.52)/4 × 160 ≈ 99.36 → ceil 100 bar.
        assert_eq!(r.brake.max_bar, 100.0);
    }

    #[test]
    fn movement_at_rest_restarts_the_window() {
        let mut c = Calibrator::new(Calibration::default());
        let mut t = 0;
        run(
            &mut c,
            &mut t,
            &[(600, 3600, 426), (10, 2000, 426), (600, 3600, 426)],
        );
        assert_eq!(
            c.step(),
            &Step::Rest,
            "restarted at the jump, 600 ms < 1 s since"
        );
        run(&mut c, &mut t, &[(500, 3600, 426)]);
        assert_eq!(c.step(), &Step::Throttle);
    }

    #[test]
    fn weak_brake_push_fails_with_a_reason() {
        let mut c = Calibrator::new(Calibration::default());
        let mut t = 0;
        run(
            &mut c,
            &mut t,
            &[(1100, 400, 410), (300, 3600, 410), (600, 400, 410)],
        );
        // 0.25 V of move passes the threshold, but (0.8 − 0.5)/4 × 160 = 12 bar is too weak.
        run(&mut c, &mut t, &[(200, 400, 655), (600, 400, 410)]);
        match c.step() {
            Step::Failed(why) => assert!(why.contains("press harder"), "{why}"),
            s => panic!("{s:?}"),
        }
    }
}
