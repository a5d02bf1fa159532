//! Follow mode (`rigsim node inputs --follow SUFFIX`): a simulated pedal box driven by another
//! node's pedal demand (the autonomous driver publishing on `rigsim/<rig>/SUFFIX` with
//! `--pedal-topic SUFFIX`), so the rig's official `DriverInputs` come out of the same path as
//! with real pedals:
//!
//! demand (throttle, brake_bar, paddles) → [`PedalBox`]: inverse calibration → 12-bit counts →
//! BU0836 input report → [`SimulatedBoard`] → [`PedalLink`](crate::device::PedalLink)
//! (descriptor parse, axis binding, report decode) → [`PedalProcessor`](crate::PedalProcessor)
//! (volts, bar, low-pass, dead zones, curve, fault windows, disconnect fallback) → `DriverInputs`.
//!
//! What the published message carries: the processed throttle, `brake_bar` and paddles;
//! `steer_target_rad` passed through from the demand (the driver's hands, for a mock wheel);
//! the demand's header tick and sim time (which state it answers); device status `Mock` while
//! the board is live (`Fault` / `Disconnected` as the processing reports them). No demand, or a
//! stale one (the caller decides), is the board being unplugged: the link's disconnect and
//! reopen and the processor's brake fallback apply, as for a real board — except that the
//! simulated board is reopened on the first tick its demand is back (`fallback.retry_ms` is not
//! used: there is no USB re-enumeration to wait for, and a driver stalled for a moment on a busy
//! PC should not cost the car half a second of fallback braking).

use super::pedal_box::PedalBox;
use super::sim_board::{BoardWire, SimulatedBoard};
use super::Pedals;
use crate::calibration::Calibration;
use rigsim_schemas::{DeviceStatus, DriverInputs, Header};

/// The simulated pedal box and the pedal pipeline behind it.
pub struct Follower {
    pedal_box: PedalBox,
    wire: BoardWire,
    pedals: Pedals<SimulatedBoard>,
}

impl Follower {
    /// A pedal box built from the pedal config `cal` (the same file a real rig would use).
    pub fn new(cal: &Calibration) -> Result<Follower, String> {
        let pedal_box = PedalBox::new(cal)?;
        let wire = BoardWire::default();
        let mut board_cal = cal.clone();
        board_cal.fallback.retry_ms = 0.0; // reopen as soon as the demand is back
        let pedals = Pedals::device(SimulatedBoard::new(wire.clone()), &board_cal);
        Ok(Follower {
            pedal_box,
            wire,
            pedals,
        })
    }

    /// One 1 kHz tick at pedal time `t_ns` [ns] with the current demand (`None`: no demand or
    /// a stale one = board unplugged). Returns the message to publish (seq / send time left to
    /// the publisher).
    pub fn step(&mut self, t_ns: i64, demand: Option<&DriverInputs>) -> DriverInputs {
        match demand {
            Some(d) => {
                let reading = self.pedal_box.reading(d);
                self.wire.send(self.pedal_box.report(&reading));
            }
            None => self.wire.unplug(),
        }
        let out = self.pedals.tick(t_ns);
        let mut msg = out.to_driver_inputs();
        if msg.device == DeviceStatus::Live {
            msg.device = DeviceStatus::Mock;
        }
        if let Some(d) = demand {
            msg.steer_target_rad = d.steer_target_rad;
            msg.header = Header {
                tick: d.header.tick,
                sim_time_ns: d.header.sim_time_ns,
                ..Header::default()
            };
        }
        msg
    }

    /// Connect / loss log lines of the simulated board since the last call.
    pub fn take_events(&mut self) -> Vec<String> {
        self.pedals.take_events()
    }

    /// The board's state, for logs.
    pub fn describe(&self) -> String {
        format!("simulated pedal box: {}", self.pedals.describe())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::processing::curve::Curve;

    const MS: i64 = 1_000_000;

    fn demand(throttle: f64, brake_bar: f64) -> DriverInputs {
        DriverInputs {
            throttle,
            brake_bar,
            ..Default::default()
        }
    }

    /// Largest error one ADC count of quantisation (half a count each way) can cause in the
    /// processed values of the default calibration (pedals.example.toml), with the slope of the
    /// shaping (dead zones rescale travel by 1/(1 − low − high); `curve_slope` the curve's
    /// largest slope):
    /// throttle: 0.5 count / (3686 − 410) counts / 0.96 = 1.59e-4;
    /// brake: 0.5 count × 5 V/4096 × 160 bar/4 V = 0.0244 bar, / 0.99 = 0.0247 bar.
    fn bounds(curve_slope: f64) -> (f64, f64) {
        let throttle = 0.5 / (3686.0 - 410.0) / 0.96 * curve_slope;
        let brake = 0.5 * 5.0 / 4096.0 * 160.0 / 4.0 / 0.99 * curve_slope;
        (throttle, brake)
    }

    #[test]
    fn steady_demands_come_back_within_quantisation() {
        let (bt, bb) = bounds(1.0);
        let mut worst = (0.0f64, 0.0f64);
        let mut f = Follower::new(&Calibration::default()).unwrap();
        let mut t = 0;
        for &thr in &[0.0, 0.001, 0.1, 0.3333, 0.5, 0.75, 0.999, 1.0] {
            for &bar in &[0.0, 0.3, 1.5, 15.0, 33.3, 55.0, 80.0, 109.9, 110.0] {
                let d = demand(thr, bar);
                // 20 ticks: the 1 ms low-pass (a = 0.5) has settled to 2^-20 of any step.
                let mut m = DriverInputs::default();
                for _ in 0..20 {
                    m = f.step(t, Some(&d));
                    t += MS;
                }
                assert_eq!(m.device, DeviceStatus::Mock);
                let (et, eb) = ((m.throttle - thr).abs(), (m.brake_bar - bar).abs());
                assert!(
                    et <= bt + 1e-9,
                    "throttle {thr}: got {} (error {et:.2e} > {bt:.2e})",
                    m.throttle
                );
                assert!(
                    eb <= bb + 1e-9,
                    "brake {bar} bar: got {} (error {eb:.4} > {bb:.4})",
                    m.brake_bar
                );
                worst = (worst.0.max(et), worst.1.max(eb));
            }
        }
        println!(
            "worst steady round-trip error: throttle {:.2e}, brake {:.4} bar",
            worst.0, worst.1
        );
        // The ends are exact: released reads 0 (inside the dead zones), fully pressed reads 1.
        for _ in 0..20 {
            f.step(t, Some(&demand(0.0, 0.0)));
            t += MS;
        }
        let m = f.step(t, Some(&demand(0.0, 0.0)));
        assert_eq!((m.throttle, m.brake_bar), (0.0, 0.0));
        for _ in 0..20 {
            t += MS;
            f.step(t, Some(&demand(1.0, 0.0)));
        }
        assert_eq!(f.step(t + MS, Some(&demand(1.0, 0.0))).throttle, 1.0);
    }

    #[test]
    fn a_ramp_lags_by_the_filter_time_constant_only() {
        // Brake 0 → 100 bar at 0.2 bar/ms. The default 1 ms low-pass lags a ramp by exactly
        // tau = 1 ms (filter.rs) = 0.2 bar; quantisation adds at most half a count (a weighted
        // mean of quantisation errors is bounded by the largest).
        let (_, bb) = bounds(1.0);
        let mut f = Follower::new(&Calibration::default()).unwrap();
        let mut worst = 0.0f64;
        for k in 0..500i64 {
            let bar = 0.2 * k as f64;
            let m = f.step(k * MS, Some(&demand(0.0, bar)));
            if k >= 30 && bar < 99.0 {
                let e = (m.brake_bar - 0.2 * (k - 1) as f64).abs();
                assert!(
                    e <= bb + 1e-6,
                    "tick {k}: {} bar vs demand 1 ms earlier {}",
                    m.brake_bar,
                    0.2 * (k - 1) as f64
                );
                worst = worst.max(e);
            }
        }
        println!("ramp: worst error against the demand 1 ms earlier {worst:.4} bar");
    }

    #[test]
    fn curves_and_dead_zones_are_inverted_too() {
        let mut cal = Calibration::default();
        cal.throttle.curve = Curve::Gamma(1.5);
        cal.brake.curve = Curve::Points(vec![[0.0, 0.0], [0.5, 0.3], [1.0, 1.0]]);
        cal.brake.dead_zone_low_frac = 0.05;
        // Largest curve slopes: gamma 1.5 → 1.5 at full travel; points → 0.7/0.5 = 1.4.
        let (bt, bb) = bounds(1.5);
        let mut f = Follower::new(&cal).unwrap();
        let mut t = 0;
        for &(thr, bar) in &[(0.05, 2.0), (0.4, 20.0), (0.8, 70.0), (0.97, 100.0)] {
            let mut m = DriverInputs::default();
            for _ in 0..20 {
                m = f.step(t, Some(&demand(thr, bar)));
                t += MS;
            }
            assert!(
                (m.throttle - thr).abs() <= bt + 1e-9,
                "throttle {thr}: {}",
                m.throttle
            );
            assert!(
                (m.brake_bar - bar).abs() <= bb * 0.99 / 0.95 + 1e-9,
                "brake {bar}: {}",
                m.brake_bar
            );
        }
    }

    #[test]
    fn paddles_steering_and_header_pass_through() {
        let mut f = Follower::new(&Calibration::default()).unwrap();
        let mut d = demand(0.2, 0.0);
        d.gear_up = true;
        d.steer_target_rad = Some(-0.25);
        d.header.tick = 42;
        d.header.sim_time_ns = 42 * MS;
        let m = f.step(0, Some(&d));
        assert!(m.gear_up && !m.gear_down, "through board button 1");
        assert_eq!(m.buttons, 1);
        assert_eq!(m.steer_target_rad, Some(-0.25));
        assert_eq!((m.header.tick, m.header.sim_time_ns), (42, 42 * MS));
        d.gear_up = false;
        d.gear_down = true;
        let m = f.step(MS, Some(&d));
        assert!(!m.gear_up && m.gear_down);
    }

    #[test]
    fn lost_demand_is_an_unplugged_board() {
        let cal = Calibration::default(); // fallback: hold 200 ms
        let mut f = Follower::new(&cal).unwrap();
        for k in 0..10 {
            f.step(k * MS, Some(&demand(0.0, 60.0)));
        }
        let m = f.step(10 * MS, None);
        assert_eq!(m.device, DeviceStatus::Disconnected);
        assert_eq!(m.throttle, 0.0);
        assert!(
            (m.brake_bar - 60.0).abs() < 0.05,
            "brake held at the last live value: {}",
            m.brake_bar
        );
        assert_eq!(m.steer_target_rad, None);
        let m = f.step(11 * MS, None);
        assert_eq!(m.device, DeviceStatus::Disconnected);
        // The demand is back: the board is reopened (the same open / descriptor / bind path as
        // a real board) on that very tick, and its first report is live at once.
        let m = f.step(12 * MS, Some(&demand(0.5, 0.0)));
        assert_eq!(m.device, DeviceStatus::Mock);
        assert!((m.throttle - 0.5).abs() < 1e-3, "{}", m.throttle);
        let ev = f.take_events().join("\n");
        assert!(
            ev.contains("pedals lost") && ev.contains("simulated BU0836"),
            "{ev}"
        );
    }

    #[test]
    fn demands_beyond_the_sensor_saturate_without_a_fault() {
        let mut f = Follower::new(&Calibration::default()).unwrap();
        for k in 0..5 {
            let m = f.step(k * MS, Some(&demand(1.5, 500.0)));
            assert_eq!(m.device, DeviceStatus::Mock);
            assert_eq!(
                (m.throttle, m.brake_bar),
                (1.0, 110.0),
                "published at max_bar"
            );
        }
    }
}
