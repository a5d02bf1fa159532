//! One tick of the physics node without the bus: the model stepped on the track's road, lap
//! timing, and the `VehicleState` / `SteeringTorque` it publishes. The lockstep node, the
//! real-time node and an offline replay all go through [`Sim`], so "same inputs, same bits"
//! holds between them by construction and is tested over the bus in `tests/node_lockstep.rs`.
//!
//! Ticks and sim time are the node's own counters (tick n = n ms of sim time since start), kept
//! monotonic across resets and setup changes (the model's clock restarts at 0 on both).

use super::road::{Anchor, TrackRoad};
use crate::inputs::Inputs;
use crate::model::{Model, DT};
use rigsim_schemas::{SteeringTorque, VehicleState};
use rigsim_track::geometry::wrap_pi;
use rigsim_track::{LapTimer, Track};

/// The model on a track.
pub struct Sim<'a> {
    model: Model,
    track: &'a Track,
    road: TrackRoad<'a>,
    timer: LapTimer,
    tick: u64,
    lap_s_m: f64,
    lateral_offset_m: f64,
}

impl<'a> Sim<'a> {
    /// The car on the grid (track start pose); at rest, or rolling at `start_speed_mps`.
    pub fn new(model: Model, track: &'a Track, start_speed_mps: f64) -> Sim<'a> {
        let mut sim = Sim {
            model,
            track,
            road: TrackRoad::new(track, Anchor::grid(track)),
            timer: LapTimer::new(track.length_m()),
            tick: 0,
            lap_s_m: 0.0,
            lateral_offset_m: 0.0,
        };
        sim.place_on_grid(start_speed_mps);
        sim
    }

    fn place_on_grid(&mut self, speed_mps: f64) {
        let gear = self.model.start_gear(speed_mps);
        self.model.reset_at(speed_mps, gear);
        self.road.set_anchor(Anchor::grid(self.track));
        self.timer.reset_position();
        self.update_position();
    }

    /// `SimControl::Reset`: back to the track's start pose, at rest in 1st gear. The lap count
    /// and best lap stay; the lap in progress is abandoned.
    pub fn reset_to_grid(&mut self) {
        self.place_on_grid(0.0);
    }

    /// A new model (another setup, built off the hot path) takes over at the car's current
    /// place, heading and speed (straight, as `Model::replace_setup` does).
    pub fn replace_model(&mut self, mut fresh: Model) {
        let s = self.model.state();
        let (x, y) = self.road.anchor().to_track(s.position[0], s.position[1]);
        let heading = self.road.anchor().heading_rad + s.orientation[2];
        fresh.reset_at(s.speed, s.gear.max(1));
        self.model = fresh;
        self.road.set_anchor(Anchor::at(self.track, x, y, heading));
    }

    /// Node tick of the current state (0 at start).
    pub fn tick(&self) -> u64 {
        self.tick
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Advance one 1 ms tick.
    pub fn step(&mut self, inputs: &Inputs) {
        self.model.step_on(inputs, &self.road);
        self.tick += 1;
        self.update_position();
    }

    fn update_position(&mut self) {
        let s = self.model.state();
        let (x, y) = self.road.anchor().to_track(s.position[0], s.position[1]);
        let p = self.track.project(x, y, Some(self.lap_s_m));
        self.lap_s_m = p.s_m;
        self.lateral_offset_m = p.lateral_offset_m;
        self.timer.update(p.s_m, self.sim_time_s());
    }

    fn sim_time_s(&self) -> f64 {
        self.tick as f64 * DT
    }

    /// Lap distance [m] and offset from the centreline [m, positive left] of the CG.
    pub fn track_position(&self) -> (f64, f64) {
        (self.lap_s_m, self.lateral_offset_m)
    }

    /// Whether the CG is within the track's width.
    pub fn on_track(&self) -> bool {
        self.lateral_offset_m.abs() <= 0.5 * self.track.width_at(self.lap_s_m)
    }

    pub fn laps(&self) -> u32 {
        self.timer.laps_completed()
    }

    pub fn best_lap_s(&self) -> Option<f64> {
        self.timer.best_lap_s()
    }

    fn stamp(&self, h: &mut rigsim_schemas::Header) {
        h.tick = self.tick;
        h.sim_time_ns = self.tick as i64 * 1_000_000;
    }

    /// The state in the track's frame, with lap fields (header seq / sent time left to the
    /// publisher).
    pub fn vehicle_state(&self) -> VehicleState {
        let mut vs = self.model.to_vehicle_state();
        self.stamp(&mut vs.header);
        let a = self.road.anchor();
        let (x, y) = a.to_track(vs.position_m[0], vs.position_m[1]);
        vs.position_m = [x, y, vs.position_m[2] + a.z_m];
        vs.orientation_rad[2] = wrap_pi(vs.orientation_rad[2] + a.heading_rad);
        vs.lap_distance_m = self.lap_s_m;
        vs.lap = self.timer.laps_completed();
        vs.lap_time_s = self.timer.current_lap_time_s().unwrap_or(0.0);
        vs.last_lap_time_s = self.timer.last_lap_s().unwrap_or(0.0);
        vs
    }

    /// The steering torque of the current state (wheel-state fields left to the node).
    pub fn steering_torque(&self) -> SteeringTorque {
        let mut st = self.model.steering_torque();
        self.stamp(&mut st.header);
        st
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setup::Setup;

    fn load() -> (Model, Track) {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let setup = Setup::load(&root.join("vehicles/f312")).expect("f312 setup");
        let track = Track::load(root.join("tracks/default.toml")).expect("default track");
        (Model::new(setup).expect("model"), track)
    }

    #[test]
    fn starts_on_the_grid_and_rolls_down_the_straight() {
        let (model, track) = load();
        let mut sim = Sim::new(model, &track, 30.0);
        let (x0, y0, h0) = super::super::road::grid_pose(&track);
        let vs = sim.vehicle_state();
        assert_eq!(vs.header.tick, 0);
        assert!((vs.position_m[0] - x0).hypot(vs.position_m[1] - y0) < 1e-9);
        assert!((vs.orientation_rad[2] - wrap_pi(h0)).abs() < 1e-12);
        assert!(sim.on_track());
        // 1 s coasting at 30 m/s: the lap distance grows by about 30 m (drag slows it a bit);
        // distance = speed × time is the check, with 10 % tolerance for the deceleration.
        for _ in 0..1000 {
            sim.step(&Inputs::closed(0.0, 0.0, 0.0));
        }
        let vs = sim.vehicle_state();
        assert_eq!(vs.header.tick, 1000);
        assert_eq!(vs.header.sim_time_ns, 1_000_000_000);
        let (s, _) = sim.track_position();
        // The grid is GRID_BEHIND_LINE_M before the line: the distance covered wraps past s = 0.
        let covered = (s + super::super::road::GRID_BEHIND_LINE_M).rem_euclid(track.length_m());
        assert!(
            covered > 27.0 && covered < 30.5,
            "covered {covered} m after 1 s at 30 m/s"
        );
        assert!(sim.on_track());
        assert!(vs.lap_distance_m == s);
        // Reset: back on the start pose at rest, tick keeps counting.
        sim.reset_to_grid();
        let vs = sim.vehicle_state();
        assert_eq!(vs.header.tick, 1000);
        assert!(vs.speed_mps == 0.0);
        assert!((vs.position_m[0] - x0).hypot(vs.position_m[1] - y0) < 1e-9);
    }

    #[test]
    fn a_new_setup_takes_over_where_the_car_is() {
        let (model, track) = load();
        let fresh = model.clone();
        let mut sim = Sim::new(model, &track, 20.0);
        for _ in 0..500 {
            sim.step(&Inputs::closed(0.0, 0.3, 0.0));
        }
        let before = sim.vehicle_state();
        sim.replace_model(fresh);
        let after = sim.vehicle_state();
        let d = (before.position_m[0] - after.position_m[0])
            .hypot(before.position_m[1] - after.position_m[1]);
        assert!(d < 1e-9, "moved {d} m");
        assert!((before.speed_mps - after.speed_mps).abs() < 1e-9);
        assert_eq!(after.header.tick, 500);
    }

    #[test]
    fn start_gear_rises_with_speed() {
        let (model, _) = load();
        assert_eq!(model.start_gear(0.0), 1);
        assert!(model.start_gear(60.0) > model.start_gear(15.0));
    }
}
