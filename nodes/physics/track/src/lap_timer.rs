//! Lap counting from lap distance and simulation time (passed in by the caller; no clock).
//!
//! A lap ends when s crosses 0 forwards. Crossing backwards (reversing over the line) creates
//! a debt: the next forward crossing only pays it back and does not count. The first forward
//! crossing starts lap 1 (the out-lap from the grid is not timed). The crossing instant is
//! interpolated linearly between the two updates, so lap times are not quantised to the tick.
//! A jump of more than a quarter lap between two updates (a reset or teleport) abandons the
//! lap in progress.

/// Lap counter and timer. Feed it every tick with [`LapTimer::update`].
#[derive(Debug, Clone)]
pub struct LapTimer {
    lap_length_m: f64,
    prev: Option<(f64, f64)>,
    lap_start_s: Option<f64>,
    laps: u32,
    last_lap_s: Option<f64>,
    best_lap_s: Option<f64>,
    backward_debt: u32,
    now_s: f64,
}

impl LapTimer {
    /// For a closed circuit of `lap_length_m` (m).
    pub fn new(lap_length_m: f64) -> Self {
        assert!(lap_length_m > 0.0, "lap length must be positive");
        LapTimer {
            lap_length_m,
            prev: None,
            lap_start_s: None,
            laps: 0,
            last_lap_s: None,
            best_lap_s: None,
            backward_debt: 0,
            now_s: 0.0,
        }
    }

    /// Forgets the previous position and the lap in progress (e.g. after a reset to grid);
    /// keeps the lap count and the last/best times.
    pub fn reset_position(&mut self) {
        self.prev = None;
        self.lap_start_s = None;
        self.backward_debt = 0;
    }

    /// New sample: lap distance `s_m` (m, in [0, lap length)) at sim time `time_s` (s).
    /// Returns the lap time, s, if a lap was completed by this update.
    pub fn update(&mut self, s_m: f64, time_s: f64) -> Option<f64> {
        self.now_s = time_s;
        let l = self.lap_length_m;
        let (s0, t0) = self.prev.replace((s_m, time_s))?;
        // Signed progress, wrapped to (−L/2, L/2].
        let mut ds = (s_m - s0).rem_euclid(l);
        if ds > 0.5 * l {
            ds -= l;
        }
        if ds.abs() > 0.25 * l {
            self.lap_start_s = None;
            self.backward_debt = 0;
            return None;
        }
        if ds > 0.0 && s0 + ds >= l {
            let frac = (l - s0) / ds;
            let t_cross = t0 + frac * (time_s - t0);
            if self.backward_debt > 0 {
                self.backward_debt -= 1;
                return None;
            }
            let done = self.lap_start_s.map(|start| t_cross - start);
            self.lap_start_s = Some(t_cross);
            if let Some(lap) = done {
                self.laps += 1;
                self.last_lap_s = Some(lap);
                self.best_lap_s = Some(self.best_lap_s.map_or(lap, |b| b.min(lap)));
            }
            return done;
        }
        if ds < 0.0 && s0 + ds < 0.0 {
            self.backward_debt += 1;
        }
        None
    }

    /// Completed timed laps.
    pub fn laps_completed(&self) -> u32 {
        self.laps
    }
    /// Time, s, since the start of the current timed lap (None before the first crossing).
    pub fn current_lap_time_s(&self) -> Option<f64> {
        self.lap_start_s.map(|t| self.now_s - t)
    }
    pub fn last_lap_s(&self) -> Option<f64> {
        self.last_lap_s
    }
    pub fn best_lap_s(&self) -> Option<f64> {
        self.best_lap_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Drives the timer at constant speed v on a lap of length L from s0, step dt.
    fn run(timer: &mut LapTimer, s0: f64, v: f64, dt: f64, steps: usize, t0: f64) -> f64 {
        let mut t = t0;
        for k in 0..=steps {
            t = t0 + k as f64 * dt;
            let s = (s0 + v * (t - t0)).rem_euclid(timer.lap_length_m);
            timer.update(s, t);
        }
        t
    }

    #[test]
    fn constant_speed_laps_time_to_length_over_speed() {
        // Hand: L = 1000 m at 50 m/s → 20 s per lap, whatever the tick phase (interpolated).
        let mut lt = LapTimer::new(1000.0);
        run(&mut lt, 990.0, 50.0, 0.013, 5000, 0.0); // 65 s: crossings at 0.2, 20.2, 40.2, 60.2 s
        assert_eq!(lt.laps_completed(), 3);
        assert!((lt.last_lap_s().unwrap() - 20.0).abs() < 1e-9);
        assert!((lt.best_lap_s().unwrap() - 20.0).abs() < 1e-9);
        // Current lap started at 60.2 s; last update at 65.0 s.
        assert!((lt.current_lap_time_s().unwrap() - 4.8).abs() < 1e-9);
    }

    #[test]
    fn first_crossing_starts_timing_and_best_is_the_minimum() {
        // Updates less than a quarter lap apart (a bigger jump is a teleport).
        let mut lt = LapTimer::new(1000.0);
        assert_eq!(lt.update(950.0, 0.0), None);
        assert_eq!(lt.update(50.0, 1.0), None); // crossing at 0.5 s starts lap 1
        assert_eq!(lt.current_lap_time_s(), Some(0.5));
        for (k, s) in [200.0, 400.0, 600.0, 800.0, 900.0].iter().enumerate() {
            lt.update(*s, 2.0 + k as f64);
        }
        // 900 → 100 between t = 6 and 7: crossing at 6.5 s → lap 6.0 s.
        assert_eq!(lt.update(100.0, 7.0), Some(6.0));
        for (k, s) in [300.0, 500.0, 700.0, 900.0].iter().enumerate() {
            lt.update(*s, 8.0 + k as f64);
        }
        // 900 → 100 between 11 and 12: crossing 11.5 s → lap 5.0 s.
        assert_eq!(lt.update(100.0, 12.0), Some(5.0));
        assert_eq!(
            (lt.laps_completed(), lt.last_lap_s(), lt.best_lap_s()),
            (2, Some(5.0), Some(5.0))
        );
    }

    #[test]
    fn reversing_over_the_line_does_not_count_a_lap() {
        let mut lt = LapTimer::new(1000.0);
        lt.update(950.0, 0.0);
        lt.update(50.0, 1.0); // lap 1 starts
        lt.update(20.0, 2.0);
        lt.update(980.0, 3.0); // backwards over the line
        assert_eq!(lt.update(30.0, 4.0), None); // forwards again: pays the debt only
        assert_eq!(lt.laps_completed(), 0);
        for (k, s) in [200.0, 400.0, 600.0, 800.0, 970.0].iter().enumerate() {
            lt.update(*s, 5.0 + k as f64);
        }
        assert!(lt.update(30.0, 10.0).is_some());
        assert_eq!(lt.laps_completed(), 1);
    }

    #[test]
    fn a_teleport_abandons_the_lap() {
        let mut lt = LapTimer::new(1000.0);
        lt.update(990.0, 0.0);
        lt.update(10.0, 1.0);
        lt.update(600.0, 2.0); // jump of 590 m in one update
        assert_eq!(lt.current_lap_time_s(), None);
        lt.update(990.0, 10.0);
        assert_eq!(lt.update(10.0, 11.0), None); // first crossing after the jump starts a lap
        assert_eq!(lt.laps_completed(), 0);
    }
}
