//! The autonomous driver lapping a track offline: the driver library and [`Sim`] stepped one
//! 1 ms tick at a time, converted through `rigsim_driver::wire` and the physics node's
//! stale-input policy exactly as the lockstep driver and physics nodes do over the bus. One
//! place for the gap workflow's synthetic sessions and the setup sweeps' lap runs.
//!
//! Deterministic: no clock, no noise of its own; the same setup, track, grip share and start
//! speed give the same bits.

use crate::inputs::Inputs;
use crate::rt::inputs::StalePolicy;
use crate::rt::sim::Sim;
use crate::{Model, Setup};
use rigsim_driver::wire::{inputs_for, observe, UPSHIFT_RPM};
use rigsim_driver::{Driver, DriverMode, DriverParams};
use rigsim_track::Track;

/// The driver (lap mode, knowing the car from the setup's files) and the car on the track.
pub struct LapDrive<'a> {
    driver: Driver,
    sim: Sim<'a>,
    track: &'a Track,
    policy: StalePolicy,
}

impl<'a> LapDrive<'a> {
    /// `setup` on the grid of `track`, rolling at `start_speed_mps` [m/s]; the driver plans its
    /// speed at `grip_share` (0..1) of the car's grip (`DriverParams::for_vehicle`) and changes
    /// up at `rigsim_driver::wire::UPSHIFT_RPM` (the F312's engine is limited under the
    /// library's default upshift point).
    pub fn new(
        setup: Setup,
        track: &'a Track,
        grip_share: f64,
        start_speed_mps: f64,
    ) -> anyhow::Result<LapDrive<'a>> {
        let knowledge =
            crate::driver_knowledge::driver_knowledge(&setup).map_err(anyhow::Error::msg)?;
        let mut params = DriverParams::for_vehicle(&knowledge, grip_share);
        params.upshift_rpm = UPSHIFT_RPM;
        let driver = Driver::new(params, DriverMode::Lap, track)?;
        let sim = Sim::new(Model::new(setup)?, track, start_speed_mps);
        Ok(LapDrive {
            driver,
            sim,
            track,
            policy: StalePolicy::default(),
        })
    }

    /// One tick: the driver answers the current state, `adjust` may change the inputs it chose
    /// (e.g. a steering wobble), then the car steps 1 ms on the track.
    pub fn step_with(&mut self, adjust: impl FnOnce(&mut Inputs)) {
        let vs = self.sim.vehicle_state();
        let cmd = self.driver.step(&observe(&vs), self.track);
        let di = inputs_for(&cmd, vs.header.tick);
        let mut inputs = self.policy.choose(Some((&di, 0)), None).inputs;
        adjust(&mut inputs);
        self.sim.step(&inputs);
    }

    /// One tick as the driver chose it.
    pub fn step(&mut self) {
        self.step_with(|_| {});
    }

    /// The car on the track (state, lap distance and offset, laps).
    pub fn sim(&self) -> &Sim<'a> {
        &self.sim
    }
}
